//! A keyframe pose as the paper's Table 1 describes it, its parameter ranges
//! and its gene encoding.
//!
//! Parameters (all SI units, radians):
//! - (a) [`SupportType`]: both feet, left foot or right foot on the floor.
//! - (b) [`Landing`] `(r, θ, φ)`: where a foot that was swinging in the
//!   previous keyframe lands in this one, relative to the previous support
//!   ankle. The origin is the previous support ankle offset by the waist width
//!   ([`WAIST_WIDTH_M`] = 2 × 0.039 m, the hip spacing) perpendicular to that
//!   ankle's heading, toward the landing foot's side; `r` is the distance from
//!   that origin, `θ` the direction measured from the *outward* lateral axis
//!   (positive toward forward, so θ = +π/2 is straight ahead, θ = -π/2 straight
//!   back, and the foot never lands on the other foot's side of the origin),
//!   `φ` the landing foot's yaw relative to the previous support ankle's yaw
//!   (positive = toes outward). `r = 0, φ = 0` is the standard stance: feet
//!   parallel, `WAIST_WIDTH_M` apart. Decision: the landing applies only when a
//!   foot that was off the floor in the previous keyframe is on the floor in
//!   this one; feet that stay on the floor stay put (no sliding).
//! - (c) swing ankle position, cylindrical `(r, θ, h)` around the same kind of
//!   offset origin, taken from the *current* support ankle (the foot on the
//!   floor in this keyframe), with the same θ convention; `h` is the swing ankle's
//!   height above the support ankle (so h = 0 puts the swing sole on the floor).
//! - (d) swing ankle attitude (roll, pitch, yaw) relative to the support
//!   ankle's heading; yaw positive = toes outward, roll positive = sole
//!   tilted outward-up, relative to the nominal roll that keeps the foot
//!   perpendicular to its leg (`schedule::nominal_swing_roll`), pitch positive
//!   = toes down (URDF pitch about +y). The
//!   attitude is scaled down by the pipeline when the foot is near the floor
//!   or near the other foot (see `trajectory`). Ignored in double support.
//! - (e) the 8 arm joint angles, in the URDF's joint convention (e.g. a
//!   negative shoulder pitch raises the arm forward).
//! - (f) waist height: the waist (root link) origin's height above the floor.
//! - (g) waist attitude (roll, pitch, yaw) relative to the support ankle's
//!   heading (the right ankle in double support); in single support the roll
//!   is relative to a lean toward the support foot
//!   (`schedule::nominal_waist_roll`).
//!
//! Every parameter has two ranges: [`ParamRange::gene`], the paper's
//! deliberately narrow range onto which a gene in [0, 1] maps linearly
//! ("because stabilization was the highest priority, the maximum and minimum
//! values ... were set lower than the limit values"), and [`ParamRange::valid`],
//! the wider range a hand-written motion file may use (still inside the joint
//! limits; e.g. a deep squat's waist height). Values outside `valid` are errors.

use serde::{Deserialize, Serialize};

/// Hip spacing of HOAP-1 (2 × 0.039 m): the offset of the landing and swing origins.
pub const WAIST_WIDTH_M: f64 = 0.078;

/// Number of genes of one pose (Table 1: 1 + 3 + 3 + 3 + 8 + 1 + 3).
pub const GENE_COUNT: usize = 22;

/// Which feet are on the floor in a keyframe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SupportType {
    Both,
    Left,
    Right,
}

impl SupportType {
    /// Whether the left foot is on the floor.
    pub fn left_down(self) -> bool {
        !matches!(self, SupportType::Right)
    }
    /// Whether the right foot is on the floor.
    pub fn right_down(self) -> bool {
        !matches!(self, SupportType::Left)
    }
}

/// (b) Landing position and direction of a foot that lands in this keyframe.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Landing {
    pub r_m: f64,
    pub theta_rad: f64,
    pub phi_rad: f64,
}

/// (c), (d) Swing ankle position (cylindrical) and attitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Swing {
    pub r_m: f64,
    pub theta_rad: f64,
    pub h_m: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
}

/// (e) The 8 arm joint angles (URDF convention, radians).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Arms {
    pub r_shoulder_pitch_rad: f64,
    pub r_shoulder_roll_rad: f64,
    pub r_upper_arm_yaw_rad: f64,
    pub r_elbow_rad: f64,
    pub l_shoulder_pitch_rad: f64,
    pub l_shoulder_roll_rad: f64,
    pub l_upper_arm_yaw_rad: f64,
    pub l_elbow_rad: f64,
}

impl Arms {
    /// In joint order: right (pitch, roll, yaw, elbow), then left.
    pub fn to_array(&self) -> [f64; 8] {
        [
            self.r_shoulder_pitch_rad,
            self.r_shoulder_roll_rad,
            self.r_upper_arm_yaw_rad,
            self.r_elbow_rad,
            self.l_shoulder_pitch_rad,
            self.l_shoulder_roll_rad,
            self.l_upper_arm_yaw_rad,
            self.l_elbow_rad,
        ]
    }
    pub fn from_array(a: [f64; 8]) -> Self {
        Arms {
            r_shoulder_pitch_rad: a[0],
            r_shoulder_roll_rad: a[1],
            r_upper_arm_yaw_rad: a[2],
            r_elbow_rad: a[3],
            l_shoulder_pitch_rad: a[4],
            l_shoulder_roll_rad: a[5],
            l_upper_arm_yaw_rad: a[6],
            l_elbow_rad: a[7],
        }
    }
}

/// (f), (g) Waist height above the floor and attitude relative to the support ankle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Waist {
    pub height_m: f64,
    pub roll_rad: f64,
    pub pitch_rad: f64,
    pub yaw_rad: f64,
}

/// One keyframe pose (Table 1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub support: SupportType,
    pub landing: Landing,
    pub swing: Swing,
    pub arms: Arms,
    pub waist: Waist,
}

/// A parameter's two ranges (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamRange {
    /// Dotted field name as in motion files, e.g. `waist.height_m`.
    pub name: &'static str,
    /// Range a gene in [0, 1] maps onto.
    pub gene: (f64, f64),
    /// Range a motion file may use.
    pub valid: (f64, f64),
}

const fn p(name: &'static str, gene: (f64, f64), valid: (f64, f64)) -> ParamRange {
    ParamRange { name, gene, valid }
}

const D: f64 = std::f64::consts::PI / 180.0;
const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;

/// Ranges of the 21 continuous parameters, in gene order (gene 0 is the support type).
pub const RANGES: [ParamRange; GENE_COUNT - 1] = [
    p("landing.r_m", (0.0, 0.04), (0.0, 0.10)),
    p(
        "landing.theta_rad",
        (-HALF_PI, HALF_PI),
        (-HALF_PI, HALF_PI),
    ),
    p("landing.phi_rad", (-0.2, 0.2), (-0.5, 0.5)),
    p("swing.r_m", (0.0, 0.04), (0.0, 0.12)),
    p("swing.theta_rad", (-HALF_PI, HALF_PI), (-HALF_PI, HALF_PI)),
    p("swing.h_m", (0.015, 0.05), (0.0, 0.12)),
    p("swing.roll_rad", (-0.15, 0.15), (-0.4, 0.4)),
    p("swing.pitch_rad", (-0.25, 0.25), (-0.6, 0.6)),
    p("swing.yaw_rad", (-0.25, 0.25), (-0.5, 0.5)),
    p(
        "arms.r_shoulder_pitch_rad",
        (-90.0 * D, 30.0 * D),
        (-178.0 * D, 58.0 * D),
    ),
    p(
        "arms.r_shoulder_roll_rad",
        (-45.0 * D, -5.0 * D),
        (-93.0 * D, 0.0),
    ),
    p(
        "arms.r_upper_arm_yaw_rad",
        (-45.0 * D, 45.0 * D),
        (-88.0 * D, 88.0 * D),
    ),
    p("arms.r_elbow_rad", (-80.0 * D, 0.0), (-88.0 * D, 0.0)),
    p(
        "arms.l_shoulder_pitch_rad",
        (-90.0 * D, 30.0 * D),
        (-178.0 * D, 58.0 * D),
    ),
    p(
        "arms.l_shoulder_roll_rad",
        (5.0 * D, 45.0 * D),
        (0.0, 93.0 * D),
    ),
    p(
        "arms.l_upper_arm_yaw_rad",
        (-45.0 * D, 45.0 * D),
        (-88.0 * D, 88.0 * D),
    ),
    p("arms.l_elbow_rad", (-80.0 * D, 0.0), (-88.0 * D, 0.0)),
    p("waist.height_m", (0.195, 0.225), (0.10, 0.232)),
    p("waist.roll_rad", (-0.08, 0.08), (-0.3, 0.3)),
    p("waist.pitch_rad", (-0.08, 0.25), (-0.3, 0.9)),
    p("waist.yaw_rad", (-0.2, 0.2), (-0.5, 0.5)),
];

impl Pose {
    /// The upright standing pose: double support, knees slightly bent, arms
    /// hanging with a small roll and elbow bend. The first and last keyframe of
    /// the random three-keyframe motions (the paper's Table 3 setup).
    pub fn upright() -> Self {
        Pose {
            support: SupportType::Both,
            landing: Landing {
                r_m: 0.0,
                theta_rad: 0.0,
                phi_rad: 0.0,
            },
            swing: Swing {
                r_m: 0.0,
                theta_rad: 0.0,
                h_m: 0.03,
                roll_rad: 0.0,
                pitch_rad: 0.0,
                yaw_rad: 0.0,
            },
            arms: Arms::from_array([0.0, -0.15, 0.0, -0.3, 0.0, 0.15, 0.0, -0.3]),
            waist: Waist {
                height_m: 0.215,
                roll_rad: 0.0,
                pitch_rad: 0.0,
                yaw_rad: 0.0,
            },
        }
    }

    /// The continuous parameters in gene order (matches [`RANGES`]).
    pub fn params(&self) -> [f64; GENE_COUNT - 1] {
        let l = &self.landing;
        let s = &self.swing;
        let a = self.arms.to_array();
        let w = &self.waist;
        [
            l.r_m,
            l.theta_rad,
            l.phi_rad,
            s.r_m,
            s.theta_rad,
            s.h_m,
            s.roll_rad,
            s.pitch_rad,
            s.yaw_rad,
            a[0],
            a[1],
            a[2],
            a[3],
            a[4],
            a[5],
            a[6],
            a[7],
            w.height_m,
            w.roll_rad,
            w.pitch_rad,
            w.yaw_rad,
        ]
    }

    /// Builds a pose from its support type and continuous parameters in gene order.
    pub fn from_params(support: SupportType, v: &[f64; GENE_COUNT - 1]) -> Self {
        Pose {
            support,
            landing: Landing {
                r_m: v[0],
                theta_rad: v[1],
                phi_rad: v[2],
            },
            swing: Swing {
                r_m: v[3],
                theta_rad: v[4],
                h_m: v[5],
                roll_rad: v[6],
                pitch_rad: v[7],
                yaw_rad: v[8],
            },
            arms: Arms::from_array([v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16]]),
            waist: Waist {
                height_m: v[17],
                roll_rad: v[18],
                pitch_rad: v[19],
                yaw_rad: v[20],
            },
        }
    }

    /// Decodes `GENE_COUNT` genes in [0, 1] (values outside are clamped; a
    /// non-finite gene stays non-finite and `plan` rejects the pose as `BadGenome`).
    /// Gene 0 picks the support type: [0, 1/3) both, [1/3, 2/3) left, else right.
    /// Gene k > 0 maps linearly onto `RANGES[k - 1].gene`.
    ///
    /// # Panics
    /// If `genes.len() != GENE_COUNT`.
    pub fn from_genes(genes: &[f64]) -> Self {
        assert_eq!(genes.len(), GENE_COUNT, "a pose has {GENE_COUNT} genes");
        let g0 = genes[0].clamp(0.0, 1.0);
        let support = if g0 < 1.0 / 3.0 {
            SupportType::Both
        } else if g0 < 2.0 / 3.0 {
            SupportType::Left
        } else {
            SupportType::Right
        };
        let mut v = [0.0; GENE_COUNT - 1];
        for (k, r) in RANGES.iter().enumerate() {
            let g = genes[k + 1].clamp(0.0, 1.0);
            v[k] = r.gene.0 + g * (r.gene.1 - r.gene.0);
        }
        Pose::from_params(support, &v)
    }

    /// Encodes the pose as genes: the inverse of [`Pose::from_genes`] for a pose
    /// inside the gene ranges (values outside are clamped to [0, 1]; the support
    /// type encodes as the middle of its third).
    pub fn to_genes(&self) -> Vec<f64> {
        let mut genes = Vec::with_capacity(GENE_COUNT);
        genes.push(match self.support {
            SupportType::Both => 1.0 / 6.0,
            SupportType::Left => 0.5,
            SupportType::Right => 5.0 / 6.0,
        });
        for (v, r) in self.params().iter().zip(RANGES.iter()) {
            genes.push(((v - r.gene.0) / (r.gene.1 - r.gene.0)).clamp(0.0, 1.0));
        }
        genes
    }

    /// The first parameter outside its valid range, with its value.
    pub fn first_invalid(&self) -> Option<(&'static ParamRange, f64)> {
        self.params()
            .into_iter()
            .zip(RANGES.iter())
            .find(|(v, r)| !(v.is_finite() && *v >= r.valid.0 && *v <= r.valid.1))
            .map(|(v, r)| (r, v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gene_ranges_lie_inside_valid_ranges() {
        for r in &RANGES {
            assert!(r.gene.0 < r.gene.1, "{}", r.name);
            assert!(r.valid.0 <= r.gene.0 && r.gene.1 <= r.valid.1, "{}", r.name);
        }
    }

    #[test]
    fn genes_round_trip() {
        let genes: Vec<f64> = (0..GENE_COUNT)
            .map(|k| ((k * 37) % 101) as f64 / 100.0)
            .collect();
        let pose = Pose::from_genes(&genes);
        let back = pose.to_genes();
        for k in 1..GENE_COUNT {
            assert!((back[k] - genes[k]).abs() < 1e-12, "gene {k}");
        }
        assert_eq!(Pose::from_genes(&back), pose);
    }

    #[test]
    fn support_gene_thirds() {
        let mut g = vec![0.5; GENE_COUNT];
        for (x, s) in [
            (0.0, SupportType::Both),
            (0.34, SupportType::Left),
            (0.9, SupportType::Right),
            (1.0, SupportType::Right),
        ] {
            g[0] = x;
            assert_eq!(Pose::from_genes(&g).support, s);
        }
    }

    #[test]
    fn upright_is_valid() {
        assert!(Pose::upright().first_invalid().is_none());
    }
}
