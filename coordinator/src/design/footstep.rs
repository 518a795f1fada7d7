//! The footstep tool of §3.6: where the foot that lands in the next keyframe
//! may land. The landing point is (r, θ) around the offset origin of the
//! paper's Fig. 5 (the previous support ankle moved by the waist width
//! toward the landing side; θ from the outward axis, positive forward; see
//! `hoap_pipeline::Pose`), its direction φ. The point is not evolved; the
//! user clicks it inside this area and drags the footprint for φ.
//!
//! The area comes from the pipeline itself: r ranges over the motion files'
//! valid range of `landing.r_m`, θ over its range, and a grid point is
//! feasible when the pipeline converts the motion so far plus a probe
//! keyframe that lands there (IK reach, joint limits, the feet not
//! overlapping, the ZMP inside the support polygon) for some φ and some
//! waist placement of the probe (`Session::probe`: poses the next keyframe
//! can take, not only the standing one). Along each ray the limit is the
//! largest r up to which every grid point is feasible; the points beyond the
//! first infeasible one cannot be in the area and are not planned. Between
//! rays the limit is interpolated linearly in θ (the page draws the same).

use hoap_models::Side;
use hoap_pipeline::{Landing, RANGES, WAIST_WIDTH_M};
use rayon::prelude::*;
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
    /// Feasibility of each grid point, `[ray][radius]` (false beyond a
    /// ray's first infeasible point: not planned).
    pub(crate) feasible: Vec<Vec<bool>>,
    /// The landing direction φ with which each grid point was found
    /// feasible (the first that was, see `session::PROBE_PHIS`), `[ray][radius]`;
    /// null where infeasible or not planned.
    #[serde(default)]
    pub(crate) phi: Vec<Vec<Option<f64>>>,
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
    /// `(x, y, yaw)`; `feasible(r, θ)` plans the probe motions of that
    /// landing point and gives the φ of the first feasible one. The rays are
    /// planned in parallel; each ray stops at its first infeasible point.
    pub(crate) fn compute(
        foot: Side,
        support_sole: [f64; 3],
        feasible: impl Fn(f64, f64) -> Option<f64> + Sync,
    ) -> LandingArea {
        let (t0, t1) = range("landing.theta_rad");
        let (_, r1) = range("landing.r_m");
        let thetas: Vec<f64> = (0..RAYS)
            .map(|i| t0 + (t1 - t0) * i as f64 / (RAYS - 1) as f64)
            .collect();
        let n = (r1 / R_STEP_M).round() as usize + 1;
        let radii: Vec<f64> = (0..n).map(|i| (i as f64 * R_STEP_M).min(r1)).collect();
        let phi: Vec<Vec<Option<f64>>> = thetas
            .par_iter()
            .map(|&theta| {
                let mut row = vec![None; radii.len()];
                for (slot, &r) in row.iter_mut().zip(&radii) {
                    *slot = feasible(r, theta);
                    if slot.is_none() {
                        break;
                    }
                }
                row
            })
            .collect();
        let grid: Vec<Vec<bool>> = phi
            .iter()
            .map(|row| row.iter().map(Option::is_some).collect())
            .collect();
        let r_limit = grid
            .iter()
            .map(|row| {
                let limit = row.iter().take_while(|&&ok| ok).count();
                (limit > 0).then(|| radii[limit - 1])
            })
            .collect();
        let [x, y, yaw] = support_sole;
        let sign = foot.sign();
        let forward = [yaw.cos(), yaw.sin()];
        let outward = [-yaw.sin() * sign, yaw.cos() * sign];
        LandingArea {
            foot: foot.name().to_string(),
            thetas,
            radii,
            feasible: grid,
            phi,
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

    /// The φ with which the grid point nearest to (r, θ) at or beyond r (on
    /// the nearest ray) was found feasible, if it was.
    pub(crate) fn phi_near(&self, r: f64, theta: f64) -> Option<f64> {
        let ray = self
            .thetas
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - theta).abs().total_cmp(&(b.1 - theta).abs()))?
            .0;
        let j = self.radii.iter().position(|&x| x >= r - 1e-9)?;
        self.phi.get(ray)?.get(j).copied().flatten()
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
        // Feasible for r <= 0.05 forward (θ > 0; with φ = -0.5 from r = 0.03 on),
        // r <= 0.02 backward, and a point at r = 0.09 forward, behind a gap.
        let calls = std::sync::atomic::AtomicUsize::new(0);
        let area = LandingArea::compute(Side::Right, [0.0, 0.039, 0.0], |r, theta| {
            calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let ok = if theta > 0.0 {
                r <= 0.05 + 1e-9 || (r - 0.09).abs() < 1e-9
            } else {
                r <= 0.02 + 1e-9
            };
            ok.then_some(if r > 0.025 { -0.5 } else { 0.0 })
        });
        assert_eq!(area.foot, "right");
        assert_eq!(area.thetas.len(), RAYS);
        assert_eq!(area.r_limit[RAYS - 1], Some(0.05));
        assert_eq!(area.r_limit[0], Some(0.02));
        // each ray stops at its first infeasible point: r = 0.09 is not planned
        assert!(!area.feasible[RAYS - 1][9]);
        let forward = RAYS / 2 + 1..RAYS; // θ > 0
        let per_ray = |limit: usize| limit + 2; // feasible points, then one infeasible
        let want = forward.len() * per_ray(5) + (RAYS - forward.len()) * per_ray(2);
        assert_eq!(calls.into_inner(), want);
        assert_eq!(area.phi[RAYS - 1][2], Some(0.0));
        assert_eq!(area.phi[RAYS - 1][4], Some(-0.5));
        assert_eq!(area.phi[RAYS - 1][6], None);
        assert_eq!(area.phi_near(0.035, 1.5), Some(-0.5));
        assert_eq!(area.phi_near(0.015, 1.5), Some(0.0));
        assert_eq!(area.phi_near(0.07, 1.5), None);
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
