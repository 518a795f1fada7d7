//! The footstep tool of §3.6: where the foot that lands in the next keyframe
//! may land. The landing point is (r, θ) around the offset origin of the
//! paper's Fig. 5 (the previous support ankle moved by the waist width
//! toward the landing side; θ from the outward axis, positive forward; see
//! `hoap_pipeline::Pose`), its direction φ. The point is not evolved; the
//! user clicks it inside this area and drags the footprint for φ.
//!
//! The area comes from the pipeline itself: r ranges over the motion files'
//! valid range of `landing.r_m`, θ over its range, and each grid point is
//! feasible when the pipeline converts the motion so far plus a standing
//! probe keyframe that lands there (IK reach, joint limits, the feet not
//! overlapping, the ZMP inside the support polygon). Along each ray the
//! limit is the largest r up to which every grid point is feasible; between
//! rays the limit is interpolated linearly in θ (the page draws the same).

use hoap_models::Side;
use hoap_pipeline::{Landing, RANGES, WAIST_WIDTH_M};
use serde::{Deserialize, Serialize};

/// Rays of the grid (θ from -90° to 90° in 15° steps).
const RAYS: usize = 13;
/// Grid step of r [m].
const R_STEP_M: f64 = 0.01;

/// Where a landing point is feasible, and the floor frame the page draws it in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct LandingArea {
    /// The foot that lands: "right" or "left".
    pub(crate) foot: String,
    /// θ of each ray [rad].
    pub(crate) thetas: Vec<f64>,
    /// r of each grid point [m].
    pub(crate) radii: Vec<f64>,
    /// Feasibility of each grid point, `[ray][radius]`.
    pub(crate) feasible: Vec<Vec<bool>>,
    /// Per ray, the largest r up to which every grid point is feasible (null: not even r = 0).
    pub(crate) r_limit: Vec<Option<f64>>,
    /// The offset origin on the floor (x, y) [m].
    pub(crate) origin: [f64; 2],
    /// Unit vectors of the outward and forward axes on the floor.
    pub(crate) outward: [f64; 2],
    pub(crate) forward: [f64; 2],
    /// The previous support sole on the floor: x, y [m], yaw [rad].
    pub(crate) support_sole: [f64; 3],
    /// +1 for the left foot, -1 for the right (φ is toes outward).
    pub(crate) side_sign: f64,
    /// Range of φ accepted [rad].
    pub(crate) phi_range: (f64, f64),
}

fn range(name: &str) -> (f64, f64) {
    RANGES
        .iter()
        .find(|r| r.name == name)
        .map(|r| r.valid)
        .expect("a pose parameter")
}

impl LandingArea {
    /// The area for `foot` landing relative to the previous support sole
    /// `(x, y, yaw)`; `feasible(landing)` plans the probe motion.
    pub(crate) fn compute(
        foot: Side,
        support_sole: [f64; 3],
        mut feasible: impl FnMut(&Landing) -> bool,
    ) -> LandingArea {
        let (t0, t1) = range("landing.theta_rad");
        let (_, r1) = range("landing.r_m");
        let thetas: Vec<f64> = (0..RAYS)
            .map(|i| t0 + (t1 - t0) * i as f64 / (RAYS - 1) as f64)
            .collect();
        let n = (r1 / R_STEP_M).round() as usize + 1;
        let radii: Vec<f64> = (0..n).map(|i| (i as f64 * R_STEP_M).min(r1)).collect();
        let mut grid = Vec::with_capacity(RAYS);
        let mut r_limit = Vec::with_capacity(RAYS);
        for &theta in &thetas {
            let row: Vec<bool> = radii
                .iter()
                .map(|&r| {
                    feasible(&Landing {
                        r_m: r,
                        theta_rad: theta,
                        phi_rad: 0.0,
                    })
                })
                .collect();
            let limit = row.iter().take_while(|&&ok| ok).count();
            r_limit.push((limit > 0).then(|| radii[limit - 1]));
            grid.push(row);
        }
        let [x, y, yaw] = support_sole;
        let sign = foot.sign();
        let forward = [yaw.cos(), yaw.sin()];
        let outward = [-yaw.sin() * sign, yaw.cos() * sign];
        LandingArea {
            foot: foot.name().to_string(),
            thetas,
            radii,
            feasible: grid,
            r_limit,
            origin: [
                x + outward[0] * WAIST_WIDTH_M,
                y + outward[1] * WAIST_WIDTH_M,
            ],
            outward,
            forward,
            support_sole,
            side_sign: sign,
            phi_range: range("landing.phi_rad"),
        }
    }

    /// The largest feasible r in direction θ (None: θ outside the rays' span,
    /// or no feasible r there). A ray with no feasible point counts as r = 0
    /// in the interpolation.
    pub(crate) fn limit(&self, theta: f64) -> Option<f64> {
        let (first, last) = (self.thetas[0], self.thetas[self.thetas.len() - 1]);
        if !(theta >= first - 1e-12 && theta <= last + 1e-12) {
            return None;
        }
        let step = (last - first) / (self.thetas.len() - 1) as f64;
        let u = ((theta - first) / step).clamp(0.0, (self.thetas.len() - 1) as f64);
        let i = (u.floor() as usize).min(self.thetas.len() - 2);
        let f = u - i as f64;
        let a = self.r_limit[i];
        let b = self.r_limit[i + 1];
        if a.is_none() && b.is_none() {
            return None;
        }
        Some(a.unwrap_or(0.0) * (1.0 - f) + b.unwrap_or(0.0) * f)
    }

    /// Why `landing` is outside the area, if it is.
    pub(crate) fn refuse(&self, l: &Landing) -> Option<String> {
        if ![l.r_m, l.theta_rad, l.phi_rad]
            .iter()
            .all(|v| v.is_finite())
        {
            return Some("the landing point must be finite numbers".into());
        }
        if !(l.phi_rad >= self.phi_range.0 && l.phi_rad <= self.phi_range.1) {
            return Some(format!(
                "landing φ = {:.3} rad is outside [{}, {}]",
                l.phi_rad, self.phi_range.0, self.phi_range.1
            ));
        }
        if l.r_m < 0.0 {
            return Some(format!("landing r = {} m is negative", l.r_m));
        }
        match self.limit(l.theta_rad) {
            None => Some(format!(
                "landing θ = {:.3} rad: no feasible landing point in that direction (θ spans [{:.3}, {:.3}])",
                l.theta_rad,
                self.thetas[0],
                self.thetas[self.thetas.len() - 1]
            )),
            Some(r) if l.r_m > r + 1e-9 => Some(format!(
                "landing r = {:.4} m at θ = {:.3} rad is outside the feasible area (r ≤ {r:.4} m there)",
                l.r_m, l.theta_rad
            )),
            Some(_) => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_is_the_feasible_prefix_of_each_ray_interpolated_in_theta() {
        // Feasible for r <= 0.05 forward (θ > 0), r <= 0.02 backward, and a hole at r = 0.08 forward.
        let area = LandingArea::compute(Side::Right, [0.0, 0.039, 0.0], |l| {
            if l.theta_rad > 0.0 {
                l.r_m <= 0.05 + 1e-9 || (l.r_m - 0.09).abs() < 1e-9
            } else {
                l.r_m <= 0.02 + 1e-9
            }
        });
        assert_eq!(area.foot, "right");
        assert_eq!(area.thetas.len(), RAYS);
        assert_eq!(area.r_limit[RAYS - 1], Some(0.05));
        assert_eq!(area.r_limit[0], Some(0.02));
        let half = |t: f64| Landing {
            r_m: 0.045,
            theta_rad: t,
            phi_rad: 0.0,
        };
        assert!(area.refuse(&half(1.0)).is_none());
        assert!(area.refuse(&half(-1.0)).is_some());
        // the isolated feasible point at r = 0.09 is not inside the area
        assert!(
            area.refuse(&Landing {
                r_m: 0.09,
                ..half(1.0)
            })
            .is_some()
        );
        assert!(
            area.refuse(&Landing {
                phi_rad: 0.9,
                ..half(1.0)
            })
            .is_some()
        );
        assert!(area.refuse(&half(2.0)).is_some());
        assert!(area.refuse(&half(f64::NAN)).is_some());
        // right foot: outward is -y; the origin is the waist width out of the support sole
        assert!((area.outward[1] + 1.0).abs() < 1e-12);
        assert!((area.origin[1] - (0.039 - WAIST_WIDTH_M)).abs() < 1e-12);
    }
}
