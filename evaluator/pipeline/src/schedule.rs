//! From keyframes to references: where each foot is at each keyframe
//! (footholds, landings, swing targets), and the phase scheme between
//! keyframes that gives every instant its feet, desired ZMP, waist height and
//! attitude, and arm angles. The waist's horizontal position is left to the
//! balance (`balance`).
//!
//! Decisions:
//! - The first keyframe must be double support; the feet start in the
//!   standard stance, soles at (0, ∓0.039, 0), facing +x.
//! - A foot on the floor in two consecutive keyframes stays put. A foot that
//!   was off the floor lands where the new keyframe's `landing` says (relative
//!   to the previous support ankle, see `pose`). A foot off the floor in a
//!   keyframe is at that keyframe's swing target (relative to the keyframe's
//!   support ankle).
//! - Desired ZMP at a keyframe: the sole rectangle's centre in single support;
//!   the midpoint of the two sole centres in double support (the centre of the
//!   double-support polygon for parallel feet), so a static double-support
//!   keyframe stands with its centre of mass over the middle of its feet.
//! - Phases of the interval between keyframes k-1 and k (τ ∈ [0, 1] its
//!   normalised time): no foot changes contact: one phase; a foot lifts
//!   (double → single): the ZMP moves onto the new support foot during
//!   τ ∈ [0, ½] with both feet down, then the foot lifts during [½, 1]; a foot
//!   lands (single → double): it descends during [0, ½], then the ZMP moves to
//!   the middle during [½, 1]; support changes sides (single → other single):
//!   land [0, ⅓], shift [⅓, ⅔], lift [⅔, 1].
//! - Every phase uses the quintic smooth step s(u) = 10u³ − 15u⁴ + 6u⁵ (zero
//!   velocity and acceleration at both ends), so the robot is at rest at each
//!   keyframe. Waist height and attitude follow it over the whole interval.
//!   Arms follow a cubic spline through all keyframes (natural in the interior,
//!   zero velocity at the first and last keyframe, see `spline`).
//! - A lifting foot rises (and turns, on the same curve as its height) first
//!   and moves horizontally only after [`SWING_LAG`] of its phase; a landing
//!   foot finishes its horizontal motion [`SWING_LAG`] before it touches
//!   down. Near the floor and near the other foot the swing attitude is
//!   restricted ([`restrict_swing`]).
//! - HOAP-1 is close to its ±18° ankle-roll and 20° hip-roll limits when it
//!   stands on one foot (the hips are 0.078 m apart): in single support the
//!   pose's waist roll is relative to a lean of 0.1 rad toward the support
//!   foot ([`nominal_waist_roll`]) and the swing foot's roll relative to the
//!   roll that keeps it perpendicular to its leg ([`nominal_swing_roll`]).
//!   Without them about a third of random single-support poses broke a roll
//!   limit; with them 94% of all random poses are feasible.

use hoap_models::{Robot, Side};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::feasibility::Infeasible;
use super::motion::Motion;
use super::pose::{Landing, Pose, SupportType, Swing, WAIST_WIDTH_M};
use super::spline::CubicSpline;
use super::support::{P2, Support, overlap, sole_centre, sole_corners_2d};
use hoap_evaluation::LethalReason;

/// Fraction of a lift or landing phase during which the foot moves only vertically.
pub(crate) const SWING_LAG: f64 = 0.3;
/// Smallest height of any sole corner of a swinging foot above the floor [m].
pub(crate) const FLOOR_CLEARANCE_M: f64 = 0.005;
/// Below this height of its lowest corner a swinging foot could touch the
/// other foot, so their floor rectangles (grown by [`FOOT_GAP_M`]) must not overlap [m].
pub(crate) const FOOT_TOP_M: f64 = 0.05;
/// Smallest gap between the two soles' rectangles when they could touch [m].
pub(crate) const FOOT_GAP_M: f64 = 0.004;

/// The quintic smooth step on [0, 1] (clamped outside).
pub(crate) fn smooth_step(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 + u * (-15.0 + 6.0 * u))
}

/// The world state a keyframe asks for (except the waist's x, y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct KeyState {
    pub time_s: f64,
    pub support: SupportType,
    /// Sole poses indexed by `Side::index` (right 0, left 1): on the floor, or
    /// the swing target in the air.
    pub soles: [Isometry3<f64>; 2],
    pub waist_z: f64,
    /// World roll, pitch, yaw of the waist (URDF rpy).
    pub waist_rpy: [f64; 3],
    pub zmp: P2,
}

/// What happens to the feet between two keyframes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Transition {
    /// No foot changes contact.
    Hold,
    /// A foot lifts: shift, then lift.
    Lift(Side),
    /// A foot lands: land, then shift.
    Land(Side),
    /// One foot lands, then the ZMP shifts, then the other lifts.
    Swap { lands: Side, lifts: Side },
}

fn is_down(s: SupportType, side: Side) -> bool {
    match side {
        Side::Left => s.left_down(),
        Side::Right => s.right_down(),
    }
}

fn yaw_of(iso: &Isometry3<f64>) -> f64 {
    iso.rotation.euler_angles().2
}

/// The offset origin of Fig. 5 and 6: `from`'s ankle point moved by the waist
/// width toward `side`, and that side's outward and forward unit vectors.
fn offset_frame(from: &Isometry3<f64>, side: Side) -> (Point3<f64>, Vector3<f64>, Vector3<f64>) {
    let yaw = yaw_of(from);
    let forward = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
    let outward = Vector3::new(-yaw.sin(), yaw.cos(), 0.0) * side.sign();
    let origin = Point3::from(from.translation.vector) + outward * WAIST_WIDTH_M;
    (Point3::new(origin.x, origin.y, 0.0), outward, forward)
}

/// The sole pose where a foot of `side` lands, relative to the previous support sole.
pub(crate) fn landing_pose(
    prev_support: &Isometry3<f64>,
    side: Side,
    l: &Landing,
) -> Isometry3<f64> {
    let (o, out, fwd) = offset_frame(prev_support, side);
    let p = o + (out * l.theta_rad.cos() + fwd * l.theta_rad.sin()) * l.r_m;
    let yaw = yaw_of(prev_support) + side.sign() * l.phi_rad;
    Isometry3::from_parts(
        Translation3::new(p.x, p.y, 0.0),
        UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
    )
}

/// The sole pose of a swinging foot for swing parameters scaled by `attitude`
/// (1 = as given, 0 = flat and parallel to the support foot).
fn swing_pose(
    robot: &Robot,
    support: &Isometry3<f64>,
    side: Side,
    s: &Swing,
    waist_z: f64,
    attitude: f64,
) -> Isometry3<f64> {
    let (o, out, fwd) = offset_frame(support, side);
    let p = o + (out * s.theta_rad.cos() + fwd * s.theta_rad.sin()) * s.r_m;
    let ankle = Point3::new(p.x, p.y, robot.ankle_height + s.h_m);
    let sign = side.sign();
    let roll = nominal_swing_roll(robot, s, waist_z) + s.roll_rad;
    let rot = UnitQuaternion::from_euler_angles(
        sign * roll * attitude,
        s.pitch_rad * attitude,
        yaw_of(support) + sign * s.yaw_rad * attitude,
    );
    let sole = ankle - rot * Vector3::new(0.0, 0.0, robot.ankle_height);
    Isometry3::from_parts(Translation3::from(sole.coords), rot)
}

/// The swing foot's roll (outward edge up) that keeps it perpendicular to its
/// leg in the frontal plane when the waist stands above the support ankle: the
/// support of a single-support keyframe carries the centre of mass over its
/// sole, so the swing hip is about half the waist width inside the swing
/// origin, and a flat swing foot would need an ankle roll near HOAP-1's ±18°
/// limit. The pose's swing roll is relative to this nominal roll.
pub(crate) fn nominal_swing_roll(robot: &Robot, s: &Swing, waist_z: f64) -> f64 {
    let lateral = WAIST_WIDTH_M / 2.0 + s.r_m * s.theta_rad.cos();
    let vertical = (waist_z - robot.ankle_height - s.h_m).max(0.05);
    lateral.atan2(vertical)
}

/// Lean of the waist toward the support foot in single support [rad].
pub(crate) const SINGLE_SUPPORT_LEAN_RAD: f64 = 0.1;

/// The waist roll a pose's roll is relative to: 0 in double support, a lean of
/// [`SINGLE_SUPPORT_LEAN_RAD`] toward the support foot in single support. Over
/// one foot, HOAP-1's support leg tilts inward by about 17°, close to its ±18°
/// ankle-roll and 20° hip-roll limits; leaning the upper body over the support
/// foot moves the centre of mass there with less waist travel and unloads
/// the hip roll.
pub(crate) fn nominal_waist_roll(support: SupportType) -> f64 {
    match support {
        SupportType::Both => 0.0,
        SupportType::Left => -SINGLE_SUPPORT_LEAN_RAD,
        SupportType::Right => SINGLE_SUPPORT_LEAN_RAD,
    }
}

/// Lowest sole corner of a foot (world z).
pub(crate) fn lowest_corner(robot: &Robot, sole: &Isometry3<f64>) -> f64 {
    robot
        .sole
        .corners(sole)
        .iter()
        .map(|c| c.z)
        .fold(f64::INFINITY, f64::min)
}

/// Whether a foot at `a` and one at `b` might touch: the lower of the two is
/// below `FOOT_TOP_M` and their floor rectangles, grown by `FOOT_GAP_M`, overlap.
pub(crate) fn feet_collide(robot: &Robot, a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
    if lowest_corner(robot, a).min(lowest_corner(robot, b)) > FOOT_TOP_M {
        return false;
    }
    let grow = |iso: &Isometry3<f64>| {
        let mut rect = robot.sole;
        rect.half_length += FOOT_GAP_M / 2.0;
        rect.half_width += FOOT_GAP_M / 2.0;
        sole_corners_2d(&rect, iso)
    };
    overlap(&grow(a), &grow(b))
}

/// The swing target with its attitude restricted (the paper's "we restricted
/// the attitude of the ankle to avoid collision"): the largest attitude scale
/// in [0, 1] (bisection, 1/64 resolution) keeping every sole corner
/// `FLOOR_CLEARANCE_M` above the floor and the foot clear of the support foot.
/// Infeasible if even the flat foot violates that.
pub(crate) fn restrict_swing(
    robot: &Robot,
    support: &Isometry3<f64>,
    side: Side,
    s: &Swing,
    waist_z: f64,
    time_s: f64,
) -> Result<Isometry3<f64>, Infeasible> {
    let ok = |scale: f64| {
        let pose = swing_pose(robot, support, side, s, waist_z, scale);
        lowest_corner(robot, &pose) >= FLOOR_CLEARANCE_M - 1e-12
            && !feet_collide(robot, &pose, support)
    };
    if ok(1.0) {
        return Ok(swing_pose(robot, support, side, s, waist_z, 1.0));
    }
    if !ok(0.0) {
        return Err(Infeasible::new(
            LethalReason::FeetInterpenetrate,
            time_s,
            format!("the {side} swing foot touches the floor or the other foot even when flat"),
        ));
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..6 {
        let mid = 0.5 * (lo + hi);
        if ok(mid) { lo = mid } else { hi = mid }
    }
    Ok(swing_pose(robot, support, side, s, waist_z, lo))
}

/// The initial standard stance: sole frames under the hips' standard spacing.
pub(crate) fn initial_soles() -> [Isometry3<f64>; 2] {
    let h = WAIST_WIDTH_M / 2.0;
    [
        Isometry3::translation(0.0, -h, 0.0),
        Isometry3::translation(0.0, h, 0.0),
    ]
}

fn desired_zmp(robot: &Robot, support: SupportType, soles: &[Isometry3<f64>; 2]) -> P2 {
    let r = sole_centre(&robot.sole, &soles[0]);
    let l = sole_centre(&robot.sole, &soles[1]);
    match support {
        SupportType::Both => [(r[0] + l[0]) / 2.0, (r[1] + l[1]) / 2.0],
        SupportType::Left => l,
        SupportType::Right => r,
    }
}

fn reference_sole(support: SupportType, soles: &[Isometry3<f64>; 2]) -> &Isometry3<f64> {
    match support {
        SupportType::Left => &soles[1],
        SupportType::Both | SupportType::Right => &soles[0],
    }
}

fn key_state(
    robot: &Robot,
    prev: Option<&KeyState>,
    time_s: f64,
    pose: &Pose,
) -> Result<KeyState, Infeasible> {
    let support = pose.support;
    let mut soles = initial_soles();
    if let Some(prev) = prev {
        for side in Side::BOTH {
            let (was, now) = (is_down(prev.support, side), is_down(support, side));
            if was && now {
                soles[side.index()] = prev.soles[side.index()];
            } else if !was && now {
                // The other foot was the single support of the previous keyframe.
                let from = prev.soles[side.opposite().index()];
                soles[side.index()] = landing_pose(&from, side, &pose.landing);
            }
        }
    } else if support != SupportType::Both {
        return Err(Infeasible::new(
            LethalReason::StartNotStanding,
            time_s,
            "the first keyframe must stand on both feet",
        ));
    }
    if support == SupportType::Both && feet_collide(robot, &soles[0], &soles[1]) {
        return Err(Infeasible::new(
            LethalReason::FeetInterpenetrate,
            time_s,
            "the landing foot overlaps the other foot",
        ));
    }
    let reference = *reference_sole(support, &soles);
    for side in Side::BOTH {
        if !is_down(support, side) {
            soles[side.index()] = restrict_swing(
                robot,
                &reference,
                side,
                &pose.swing,
                pose.waist.height_m,
                time_s,
            )?;
        }
    }
    let w = &pose.waist;
    Ok(KeyState {
        time_s,
        support,
        soles,
        waist_z: w.height_m,
        waist_rpy: [
            nominal_waist_roll(support) + w.roll_rad,
            w.pitch_rad,
            yaw_of(&reference) + w.yaw_rad,
        ],
        zmp: desired_zmp(robot, support, &soles),
    })
}

/// The keyframe states of a motion, in order. Checks keyframe times and that
/// every pose parameter is finite (`BadGenome` otherwise; ranges are the
/// motion file's and the genome's business, see `motion` and `pose`).
pub(crate) fn key_states(robot: &Robot, motion: &Motion) -> Result<Vec<KeyState>, Infeasible> {
    let mut out: Vec<KeyState> = Vec::with_capacity(motion.keyframes.len());
    for (k, key) in motion.keyframes.iter().enumerate() {
        let t = key.time_s;
        let bad_time = match out.last() {
            None => t != 0.0,
            Some(prev) => t <= prev.time_s,
        };
        if bad_time || !t.is_finite() || t > crate::motion::MAX_PLAN_DURATION_S {
            return Err(Infeasible::new(
                LethalReason::KeyframeTimes,
                t,
                format!(
                    "keyframe {k} at {t} s: times must start at 0, strictly increase and end by {} s",
                    crate::motion::MAX_PLAN_DURATION_S
                ),
            ));
        }
        if let Some((i, _)) = key
            .pose
            .params()
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(Infeasible::new(
                LethalReason::BadGenome,
                t,
                format!(
                    "keyframe {k}: {} is not a finite number",
                    super::pose::RANGES[i].name
                ),
            ));
        }
        let state = key_state(robot, out.last(), t, &key.pose)?;
        out.push(state);
    }
    if out.is_empty() {
        return Err(Infeasible::new(
            LethalReason::KeyframeTimes,
            0.0,
            "a motion needs a keyframe",
        ));
    }
    Ok(out)
}

/// The transition between two keyframe states.
pub(crate) fn transition(a: &KeyState, b: &KeyState) -> Transition {
    let mut lands = None;
    let mut lifts = None;
    for side in Side::BOTH {
        match (is_down(a.support, side), is_down(b.support, side)) {
            (false, true) => lands = Some(side),
            (true, false) => lifts = Some(side),
            _ => {}
        }
    }
    match (lands, lifts) {
        (None, None) => Transition::Hold,
        (None, Some(s)) => Transition::Lift(s),
        (Some(s), None) => Transition::Land(s),
        (Some(lands), Some(lifts)) => Transition::Swap { lands, lifts },
    }
}

/// Everything the balance needs of one frame but the waist's x, y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameRef {
    pub time_s: f64,
    /// Sole poses (right, left), on the floor or in the air.
    pub soles: [Isometry3<f64>; 2],
    /// Which soles are on the floor (right, left).
    pub down: [bool; 2],
    pub waist_z: f64,
    pub waist_rotation: UnitQuaternion<f64>,
    /// Arm angles: right (pitch, roll, yaw, elbow), then left.
    pub arms: [f64; 8],
    pub zmp_desired: P2,
}

impl FrameRef {
    /// The feet on the floor.
    pub fn support(&self) -> Support {
        Support {
            right: self.down[0].then_some(self.soles[0]),
            left: self.down[1].then_some(self.soles[1]),
        }
    }
}

fn lerp(a: f64, b: f64, s: f64) -> f64 {
    a + (b - a) * s
}

fn lerp2(a: P2, b: P2, s: f64) -> P2 {
    [lerp(a[0], b[0], s), lerp(a[1], b[1], s)]
}

/// A sole moving from `a` to `b`: height and attitude with `s_up`, horizontal with `s_side`.
/// Attitude and height share one curve, so a corner that the tilt lowers
/// never goes below the floor while the target pose keeps its clearance.
fn foot_path(a: &Isometry3<f64>, b: &Isometry3<f64>, s_up: f64, s_side: f64) -> Isometry3<f64> {
    let (pa, pb) = (a.translation.vector, b.translation.vector);
    let p = Vector3::new(
        lerp(pa.x, pb.x, s_side),
        lerp(pa.y, pb.y, s_side),
        lerp(pa.z, pb.z, s_up),
    );
    Isometry3::from_parts(Translation3::from(p), a.rotation.slerp(&b.rotation, s_up))
}

/// The arm splines through all keyframes.
pub(crate) fn arm_splines(motion: &Motion) -> [CubicSpline; 8] {
    let t: Vec<f64> = motion.keyframes.iter().map(|k| k.time_s).collect();
    std::array::from_fn(|j| {
        let y: Vec<f64> = motion
            .keyframes
            .iter()
            .map(|k| k.pose.arms.to_array()[j])
            .collect();
        CubicSpline::clamped(&t, &y, 0.0, 0.0)
    })
}

/// The reference of every frame at period `dt` from 0 to the last keyframe.
pub(crate) fn frame_refs(keys: &[KeyState], arms: &[CubicSpline; 8], dt: f64) -> Vec<FrameRef> {
    let duration = keys.last().map_or(0.0, |k| k.time_s);
    let n = (duration / dt).round() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let mut k = 1;
    for i in 0..n {
        let t = (i as f64 * dt).min(duration);
        while k + 1 < keys.len() && t > keys[k].time_s {
            k += 1;
        }
        let arms = std::array::from_fn(|j| arms[j].eval(t));
        if keys.len() == 1 {
            let a = &keys[0];
            out.push(FrameRef {
                time_s: t,
                soles: a.soles,
                down: [true, true],
                waist_z: a.waist_z,
                waist_rotation: UnitQuaternion::from_euler_angles(
                    a.waist_rpy[0],
                    a.waist_rpy[1],
                    a.waist_rpy[2],
                ),
                arms,
                zmp_desired: a.zmp,
            });
            continue;
        }
        let (a, b) = (&keys[k - 1], &keys[k]);
        let tau = ((t - a.time_s) / (b.time_s - a.time_s)).clamp(0.0, 1.0);
        let sw = smooth_step(tau);
        let rpy: [f64; 3] = std::array::from_fn(|j| lerp(a.waist_rpy[j], b.waist_rpy[j], sw));
        let mut soles = a.soles;
        let mut down = [
            is_down(a.support, Side::Right),
            is_down(a.support, Side::Left),
        ];
        let zmp;
        match transition(a, b) {
            Transition::Hold => {
                for side in Side::BOTH {
                    let i = side.index();
                    if !down[i] {
                        soles[i] = foot_path(&a.soles[i], &b.soles[i], sw, sw);
                    }
                }
                zmp = lerp2(a.zmp, b.zmp, sw);
            }
            Transition::Lift(side) => {
                let u = 2.0 * tau - 1.0;
                zmp = lerp2(a.zmp, b.zmp, smooth_step(2.0 * tau));
                if u > 0.0 {
                    lift(&mut soles, &mut down, a, b, side, u);
                }
            }
            Transition::Land(side) => {
                let u = 2.0 * tau;
                land(&mut soles, &mut down, a, b, side, u);
                zmp = lerp2(a.zmp, b.zmp, smooth_step(2.0 * tau - 1.0));
            }
            Transition::Swap { lands, lifts } => {
                land(&mut soles, &mut down, a, b, lands, 3.0 * tau);
                zmp = lerp2(a.zmp, b.zmp, smooth_step(3.0 * tau - 1.0));
                let u = 3.0 * tau - 2.0;
                if u > 0.0 {
                    lift(&mut soles, &mut down, a, b, lifts, u);
                }
            }
        }
        out.push(FrameRef {
            time_s: t,
            soles,
            down,
            waist_z: lerp(a.waist_z, b.waist_z, sw),
            waist_rotation: UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            arms,
            zmp_desired: zmp,
        });
    }
    out
}

fn lift(
    soles: &mut [Isometry3<f64>; 2],
    down: &mut [bool; 2],
    a: &KeyState,
    b: &KeyState,
    side: Side,
    u: f64,
) {
    let i = side.index();
    down[i] = false;
    let s_side = smooth_step((u - SWING_LAG) / (1.0 - SWING_LAG));
    soles[i] = foot_path(&a.soles[i], &b.soles[i], smooth_step(u), s_side);
}

fn land(
    soles: &mut [Isometry3<f64>; 2],
    down: &mut [bool; 2],
    a: &KeyState,
    b: &KeyState,
    side: Side,
    u: f64,
) {
    let i = side.index();
    if u >= 1.0 {
        down[i] = true;
        soles[i] = b.soles[i];
        return;
    }
    down[i] = false;
    let s_side = smooth_step(u / (1.0 - SWING_LAG));
    soles[i] = foot_path(&a.soles[i], &b.soles[i], smooth_step(u), s_side);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::three_keyframe_motion;
    use crate::pose::Pose;
    use std::f64::consts::FRAC_PI_2;

    fn left_support_pose() -> Pose {
        let mut p = Pose::upright();
        p.support = SupportType::Left;
        p.swing = Swing {
            r_m: 0.02,
            theta_rad: 0.3,
            h_m: 0.03,
            roll_rad: 0.0,
            pitch_rad: 0.0,
            yaw_rad: 0.0,
        };
        p
    }

    #[test]
    fn landing_is_relative_to_the_offset_origin() {
        let left = Isometry3::translation(0.1, 0.039, 0.0);
        let stance = landing_pose(
            &left,
            Side::Right,
            &Landing {
                r_m: 0.0,
                theta_rad: 0.0,
                phi_rad: 0.0,
            },
        );
        assert!((stance.translation.vector - Vector3::new(0.1, -0.039, 0.0)).norm() < 1e-12);
        let forward = landing_pose(
            &left,
            Side::Right,
            &Landing {
                r_m: 0.03,
                theta_rad: FRAC_PI_2,
                phi_rad: 0.2,
            },
        );
        assert!((forward.translation.vector - Vector3::new(0.13, -0.039, 0.0)).norm() < 1e-12);
        // Toes outward: the right foot turns clockwise.
        assert!((yaw_of(&forward) + 0.2).abs() < 1e-12);
        let outward = landing_pose(
            &left,
            Side::Right,
            &Landing {
                r_m: 0.03,
                theta_rad: 0.0,
                phi_rad: 0.0,
            },
        );
        assert!((outward.translation.y + 0.069).abs() < 1e-12);
    }

    #[test]
    fn phases_shift_the_zmp_before_lifting_and_after_landing() {
        let robot = Robot::hoap1();
        let motion = three_keyframe_motion(left_support_pose());
        let keys = key_states(&robot, &motion).unwrap();
        assert_eq!(
            transition(&keys[0], &keys[1]),
            Transition::Lift(Side::Right)
        );
        assert_eq!(
            transition(&keys[1], &keys[2]),
            Transition::Land(Side::Right)
        );
        let refs = frame_refs(&keys, &arm_splines(&motion), 0.002);
        assert_eq!(refs.len(), 1501);
        let left_centre = sole_centre(&robot.sole, &keys[0].soles[1]);
        let at = |t: f64| &refs[(t / 0.002).round() as usize];
        assert!(
            (at(0.0).zmp_desired[1]).abs() < 1e-12,
            "starts between the feet"
        );
        // Shift during [0, 0.75] s with both feet down, then lift.
        assert_eq!(at(0.7).down, [true, true]);
        assert!((at(0.75).zmp_desired[1] - left_centre[1]).abs() < 1e-12);
        assert_eq!(at(0.8).down, [false, true]);
        assert!((at(1.5).soles[0].translation.z - 0.03).abs() < 0.01);
        // Land during [1.5, 2.25] s, then shift back.
        assert_eq!(at(2.2).down, [false, true]);
        assert_eq!(at(2.26).down, [true, true]);
        assert!((at(2.25).zmp_desired[1] - left_centre[1]).abs() < 1e-12);
        assert!(at(3.0).zmp_desired[1].abs() < 1e-12);
        assert_eq!(at(3.0).soles, keys[0].soles);
        // The swing foot rises before it moves sideways.
        let lift = at(0.75 + 0.1);
        assert!(lift.soles[0].translation.z > 0.0);
        assert!((lift.soles[0].translation.x - keys[0].soles[0].translation.x).abs() < 1e-4);
    }

    #[test]
    fn swing_attitude_is_restricted_near_the_floor() {
        let robot = Robot::hoap1();
        let support = initial_soles()[1];
        let s = Swing {
            r_m: 0.0,
            theta_rad: 0.0,
            h_m: 0.012,
            roll_rad: 0.0,
            pitch_rad: 0.6,
            yaw_rad: 0.0,
        };
        let full = swing_pose(&robot, &support, Side::Right, &s, 0.215, 1.0);
        assert!(
            lowest_corner(&robot, &full) < FLOOR_CLEARANCE_M,
            "the test pose must need restricting"
        );
        let restricted = restrict_swing(&robot, &support, Side::Right, &s, 0.215, 0.0).unwrap();
        assert!(lowest_corner(&robot, &restricted) >= FLOOR_CLEARANCE_M - 1e-12);
        let flat = Swing {
            h_m: 0.0,
            pitch_rad: 0.0,
            ..s
        };
        let e = restrict_swing(&robot, &support, Side::Right, &flat, 0.215, 1.0).unwrap_err();
        assert_eq!(e.reason, LethalReason::FeetInterpenetrate);
    }

    #[test]
    fn a_landing_onto_the_other_foot_is_infeasible() {
        let robot = Robot::hoap1();
        let mut m = three_keyframe_motion(left_support_pose());
        m.keyframes[2].pose.landing = Landing {
            r_m: 0.0,
            theta_rad: 0.0,
            phi_rad: -0.5,
        };
        let e = key_states(&robot, &m).unwrap_err();
        assert_eq!(e.reason, LethalReason::FeetInterpenetrate);
        assert_eq!(e.time_s, 3.0);
        let mut m = three_keyframe_motion(left_support_pose());
        m.keyframes[0].pose = left_support_pose();
        assert_eq!(
            key_states(&robot, &m).unwrap_err().reason,
            LethalReason::StartNotStanding
        );
    }
}
