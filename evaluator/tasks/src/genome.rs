//! The kick genome of the paper's §4.2: 41 genes in [0, 1].
//!
//! The base motion (`kick.toml`, 4 keyframes K0..K3) gets 3 intermediate
//! keyframes, one halfway (in time) between each pair, 7 in all:
//! K0 I1 K1 I2 K2 I3 K3. Each of the 5 interior keyframes (I1 K1 I2 K2 I3)
//! carries 8 genes, in this order:
//!
//! | gene | meaning | range (around the base value b) |
//! |---|---|---|
//! | 0 | duration of the segment ending at this keyframe [s] | [0.3 b, 3 b] |
//! | 1 | waist pitch [rad] | b ± 0.2 |
//! | 2 | waist roll [rad] | b ± 0.1 |
//! | 3 | right shoulder pitch [rad] | b ± 1.2 |
//! | 4 | left shoulder pitch [rad] | b ± 1.2 |
//! | 5, 6, 7 | right ankle position x, y, z, world frame [m] | b ± 0.08, b ± 0.04, b ± 0.04 |
//!
//! each cut to what a pose can express (see `gene_ranges`: e.g. the ankle never
//! crosses the swing origin line toward the left foot, so a base foot on that
//! line ranges outward only), and gene 40 is the duration of the last segment
//! (so the last keyframe's time), range [0.3 b, 3 b]. Durations rather than
//! times keep the keyframe times increasing for every genome.
//! [`KickGenome::seed`] encodes the base values, so it reproduces the base
//! motion (with its intermediate keyframes).
//!
//! The right ankle position applies where the robot stands on its left foot; it
//! becomes the pose's swing parameters (r, θ, h) relative to the left ankle as
//! the pipeline defines them (see `pipeline::pose`). A position the pose
//! parameters cannot express (e.g. on the left foot's side of the swing origin,
//! or past its valid ranges) is lethal, as in the paper ("a lethal gene
//! results"). In double support the right foot is on the floor and the three
//! ankle genes are ignored.
//!
//! The intermediate keyframes of the base: support type of the base trajectory
//! at that time; the right ankle halfway between the neighbours' (a foot on the
//! floor counts at the standard stance); every other parameter the mean of the
//! two neighbours'.

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use super::simulate::{gene_to, to_gene};
use hoap_evaluation::LethalReason;
use hoap_pipeline::{GENE_COUNT as POSE_PARAMS_PLUS_ONE, RANGES, WAIST_WIDTH_M};
use hoap_pipeline::{Keyframe, Motion, Pose, SupportType, Trajectory};

/// Genes of the kick genome.
pub(crate) const GENE_COUNT: usize = 41;
/// Genes per interior keyframe.
pub(crate) const GENES_PER_KEYFRAME: usize = 8;
/// Interior keyframes.
pub(crate) const INTERIOR: usize = 5;

/// What the genes of an interior keyframe set, in gene order.
const KEYFRAME_GENE_NAMES: [&str; GENES_PER_KEYFRAME] = [
    "duration",
    "waist_pitch",
    "waist_roll",
    "r_shoulder_pitch",
    "l_shoulder_pitch",
    "ankle_x",
    "ankle_y",
    "ankle_z",
];

/// The genes' names: `k1.duration` ... `k5.ankle_z`, then `k6.duration`,
/// numbered by the keyframe of the 7-keyframe motion they set.
pub(crate) fn gene_names() -> Vec<String> {
    let mut names: Vec<String> = (1..=INTERIOR)
        .flat_map(|k| KEYFRAME_GENE_NAMES.iter().map(move |g| format!("k{k}.{g}")))
        .collect();
    names.push(format!("k{}.duration", INTERIOR + 1));
    names
}

/// Half widths of the ranges around the base values (genes 1..8 of a keyframe).
pub(crate) const HALF_RANGES: [f64; 7] = [0.2, 0.1, 1.2, 1.2, 0.08, 0.04, 0.04];
/// Duration ranges as multiples of the base duration.
pub(crate) const DURATION_SCALE: (f64, f64) = (0.3, 3.0);

/// The left (support) ankle at a keyframe: pose of the ankle point with the
/// sole's heading.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SupportAnkle {
    pub position: Point3<f64>,
    pub yaw: f64,
}

/// The base of the kick genome: the 7-keyframe base motion and what the genes
/// are ranged around.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KickGenome {
    /// K0 I1 K1 I2 K2 I3 K3.
    pub base: Motion,
    /// Base segment durations (6).
    pub durations: Vec<f64>,
    /// Per interior keyframe: base waist pitch, roll, shoulder pitches, right ankle x, y, z.
    pub centres: Vec<[f64; 7]>,
    /// Per interior keyframe: the left ankle of the base trajectory at that time.
    pub left_ankles: Vec<SupportAnkle>,
    /// Per interior keyframe: the physical range of genes 1..8.
    pub ranges: Vec<[(f64, f64); 7]>,
}

/// Right ankle position (world) of swing parameters (r, θ, h) relative to the left ankle.
pub(crate) fn swing_to_world(left: &SupportAnkle, r: f64, theta: f64, h: f64) -> Point3<f64> {
    // Swing origin: the left ankle offset by the waist width to the right,
    // perpendicular to its heading; θ from the outward (right) axis toward forward.
    let (s, c) = left.yaw.sin_cos();
    let forward = Vector3::new(c, s, 0.0);
    let right = Vector3::new(s, -c, 0.0);
    let origin = left.position + right * WAIST_WIDTH_M;
    origin + right * (r * theta.cos()) + forward * (r * theta.sin()) + Vector3::z() * h
}

/// Swing parameters (r, θ, h) of a right ankle position (world), the inverse of [`swing_to_world`].
pub(crate) fn world_to_swing(left: &SupportAnkle, p: &Point3<f64>) -> (f64, f64, f64) {
    let (s, c) = left.yaw.sin_cos();
    let forward = Vector3::new(c, s, 0.0);
    let right = Vector3::new(s, -c, 0.0);
    let origin = left.position + right * WAIST_WIDTH_M;
    let d = p - origin;
    let (a, b) = (d.dot(&right), d.dot(&forward));
    let r = a.hypot(b);
    let mut theta = b.atan2(a);
    // Straight ahead or behind, rounding can put the angle a hair past ±π/2
    // (or flip it to ±π when the foot is right on the origin): snap it back.
    let half_pi = std::f64::consts::FRAC_PI_2;
    if a.abs() <= 1e-12 * r.max(1e-12) {
        theta = half_pi.copysign(b);
    }
    if r < 1e-12 {
        theta = 0.0;
    }
    (r, theta, p.z - left.position.z)
}

fn mean_pose(a: &Pose, b: &Pose, support: SupportType) -> Pose {
    let pa = a.params();
    let pb = b.params();
    let mut v = [0.0; POSE_PARAMS_PLUS_ONE - 1];
    for i in 0..v.len() {
        v[i] = 0.5 * (pa[i] + pb[i]);
    }
    let mut p = Pose::from_params(support, &v);
    // Landings are not averaged: a foot that lands at the intermediate
    // keyframe lands where the later keyframe puts it.
    p.landing = b.landing;
    p
}

/// Parameters within `SNAP` of their valid range (rounding of the
/// coordinate conversions and of the base trajectory's kinematics) are moved
/// onto it; anything further out stays invalid.
const SNAP: f64 = 1e-6;

fn snap_into_valid(pose: &mut Pose) {
    let mut v = pose.params();
    for (x, r) in v.iter_mut().zip(RANGES.iter()) {
        if *x < r.valid.0 && *x > r.valid.0 - SNAP {
            *x = r.valid.0;
        }
        if *x > r.valid.1 && *x < r.valid.1 + SNAP {
            *x = r.valid.1;
        }
    }
    *pose = Pose::from_params(pose.support, &v);
}

/// The physical ranges of a keyframe's genes 1..8: the base value ± the half
/// range, cut to what a pose can express: waist attitude and shoulder pitch
/// inside their valid ranges (`pipeline::pose::RANGES`), the right ankle not
/// past the swing origin toward the left foot (θ within ±π/2) and not below
/// the left ankle (h >= 0).
fn gene_ranges(c: &[f64; 7], left: &SupportAnkle) -> [(f64, f64); 7] {
    let valid = |name: &str| {
        RANGES
            .iter()
            .find(|r| r.name == name)
            .map(|r| r.valid)
            .expect("pose parameter")
    };
    let limits = [
        valid("waist.pitch_rad"),
        valid("waist.roll_rad"),
        valid("arms.r_shoulder_pitch_rad"),
        valid("arms.l_shoulder_pitch_rad"),
        (f64::NEG_INFINITY, f64::INFINITY),
        // The swing origin line (straight left foot heading assumed for y).
        (
            f64::NEG_INFINITY,
            left.position.y - WAIST_WIDTH_M * left.yaw.cos(),
        ),
        (left.position.z, f64::INFINITY),
    ];
    std::array::from_fn(|j| {
        let lo = (c[j] - HALF_RANGES[j]).max(limits[j].0).min(c[j]);
        let hi = (c[j] + HALF_RANGES[j]).min(limits[j].1).max(c[j]);
        (lo, hi)
    })
}

/// The right ankle of a keyframe pose: its swing position in left support,
/// the standard stance (feet parallel, the waist width apart) otherwise.
fn right_ankle_of(pose: &Pose, left: &SupportAnkle) -> Point3<f64> {
    match pose.support {
        SupportType::Left => {
            swing_to_world(left, pose.swing.r_m, pose.swing.theta_rad, pose.swing.h_m)
        }
        _ => swing_to_world(left, 0.0, 0.0, 0.0),
    }
}

fn frame_at(traj: &Trajectory, t: f64) -> usize {
    ((t / traj.dt).round() as usize).min(traj.frames.len().saturating_sub(1))
}

fn left_ankle(traj: &Trajectory, t: f64, ankle_height: f64) -> Option<SupportAnkle> {
    let f = &traj.frames[frame_at(traj, t)];
    let sole = f.support.left?;
    let position = sole * Point3::new(0.0, 0.0, ankle_height);
    let (_, _, yaw) = sole.rotation.euler_angles();
    Some(SupportAnkle { position, yaw })
}

impl KickGenome {
    /// Builds the genome around a 4-keyframe base motion and its trajectory.
    pub fn new(
        robot: &hoap_models::Robot,
        motion: &Motion,
        traj: &Trajectory,
    ) -> Result<KickGenome, String> {
        let k = &motion.keyframes;
        if k.len() != 4 {
            return Err(format!(
                "a kick base motion has 4 keyframes, this one has {}",
                k.len()
            ));
        }
        let mut keys: Vec<Keyframe> = Vec::with_capacity(7);
        for i in 0..4 {
            keys.push(k[i]);
            if i < 3 {
                let t = 0.5 * (k[i].time_s + k[i + 1].time_s);
                let f = &traj.frames[frame_at(traj, t)];
                let support = match (f.support.left.is_some(), f.support.right.is_some()) {
                    (true, true) => SupportType::Both,
                    (true, false) => SupportType::Left,
                    (false, true) => SupportType::Right,
                    (false, false) => return Err(format!("no foot on the floor at t = {t:.3} s")),
                };
                let mut pose = mean_pose(&k[i].pose, &k[i + 1].pose, support);
                if support == SupportType::Left {
                    let left = left_ankle(traj, t, robot.ankle_height()).ok_or("no left sole")?;
                    let a = right_ankle_of(&k[i].pose, &left);
                    let b = right_ankle_of(&k[i + 1].pose, &left);
                    let (r, theta, h) =
                        world_to_swing(&left, &Point3::from((a.coords + b.coords) / 2.0));
                    pose.swing.r_m = r;
                    pose.swing.theta_rad = theta;
                    pose.swing.h_m = h;
                }
                snap_into_valid(&mut pose);
                keys.push(Keyframe { time_s: t, pose });
            }
        }
        let durations: Vec<f64> = keys.windows(2).map(|w| w[1].time_s - w[0].time_s).collect();
        let mut centres = Vec::with_capacity(INTERIOR);
        let mut left_ankles = Vec::with_capacity(INTERIOR);
        for key in &keys[1..6] {
            let left = left_ankle(traj, key.time_s, robot.ankle_height()).unwrap_or(SupportAnkle {
                position: Point3::new(0.0, WAIST_WIDTH_M / 2.0, robot.ankle_height()),
                yaw: 0.0,
            });
            let p = &key.pose;
            let ankle = swing_to_world(&left, p.swing.r_m, p.swing.theta_rad, p.swing.h_m);
            centres.push([
                p.waist.pitch_rad,
                p.waist.roll_rad,
                p.arms.r_shoulder_pitch_rad,
                p.arms.l_shoulder_pitch_rad,
                ankle.x,
                ankle.y,
                ankle.z,
            ]);
            left_ankles.push(left);
        }
        let ranges = centres
            .iter()
            .zip(&left_ankles)
            .map(|(c, left)| gene_ranges(c, left))
            .collect();
        Ok(KickGenome {
            base: Motion { keyframes: keys },
            durations,
            centres,
            left_ankles,
            ranges,
        })
    }

    fn duration_range(&self, i: usize) -> (f64, f64) {
        let b = self.durations[i];
        (DURATION_SCALE.0 * b, DURATION_SCALE.1 * b)
    }

    /// The genome of the base motion.
    pub fn seed(&self) -> Vec<f64> {
        let mut genes = Vec::with_capacity(GENE_COUNT);
        for i in 0..INTERIOR {
            genes.push(to_gene(self.durations[i], self.duration_range(i)));
            genes.extend((0..7).map(|j| to_gene(self.centres[i][j], self.ranges[i][j])));
        }
        genes.push(to_gene(
            self.durations[INTERIOR],
            self.duration_range(INTERIOR),
        ));
        genes
    }

    /// The 7-keyframe motion of a genome (41 genes, each in [0, 1]); a genome
    /// whose poses leave their parameters' valid ranges is lethal.
    pub fn decode(&self, genes: &[f64]) -> Result<Motion, LethalReason> {
        if genes.len() != GENE_COUNT
            || genes
                .iter()
                .any(|g| !(g.is_finite() && (0.0..=1.0).contains(g)))
        {
            return Err(LethalReason::BadGenome);
        }
        let mut keys = self.base.keyframes.clone();
        let mut t = 0.0;
        for i in 0..INTERIOR {
            let g = &genes[i * GENES_PER_KEYFRAME..(i + 1) * GENES_PER_KEYFRAME];
            t += gene_to(g[0], self.duration_range(i));
            let v: [f64; 7] = std::array::from_fn(|j| gene_to(g[j + 1], self.ranges[i][j]));
            let key = &mut keys[i + 1];
            key.time_s = t;
            let p = &mut key.pose;
            p.waist.pitch_rad = v[0];
            p.waist.roll_rad = v[1];
            p.arms.r_shoulder_pitch_rad = v[2];
            p.arms.l_shoulder_pitch_rad = v[3];
            if p.support == SupportType::Left {
                let (r, theta, h) =
                    world_to_swing(&self.left_ankles[i], &Point3::new(v[4], v[5], v[6]));
                p.swing.r_m = r;
                p.swing.theta_rad = theta;
                p.swing.h_m = h;
            }
            snap_into_valid(p);
            if let Some((range, _)) = p.first_invalid() {
                return Err(if range.name.starts_with("swing") {
                    LethalReason::IkUnreachable
                } else {
                    LethalReason::JointLimit
                });
            }
        }
        t += gene_to(genes[GENE_COUNT - 1], self.duration_range(INTERIOR));
        keys[6].time_s = t;
        Ok(Motion { keyframes: keys })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swing_coordinates_round_trip() {
        let left = SupportAnkle {
            position: Point3::new(0.01, 0.039, 0.04),
            yaw: 0.2,
        };
        let p = swing_to_world(&left, 0.03, 0.7, 0.02);
        let (r, th, h) = world_to_swing(&left, &p);
        assert!((r - 0.03).abs() < 1e-12 && (th - 0.7).abs() < 1e-12 && (h - 0.02).abs() < 1e-12);
        // r = 0 is the standard stance: waist width to the right of the left ankle.
        let q = swing_to_world(
            &SupportAnkle {
                position: Point3::new(0.0, 0.039, 0.04),
                yaw: 0.0,
            },
            0.0,
            0.0,
            0.0,
        );
        assert!((q - Point3::new(0.0, -0.039, 0.04)).norm() < 1e-12);
    }
}
