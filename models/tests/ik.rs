//! The analytic leg IK against forward kinematics: 10,000 random joint
//! vectors inside the limits (fixed seed), out-of-reach targets, limit
//! violations, non-finite and random targets.

use hoap_models::{
    IkError, JOINT_COUNT, JointVector, Robot, Side, leg_angles, leg_joints, set_leg,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SAMPLES: usize = 10_000;
const POSE_TOL: f64 = 1e-9;
const ANGLE_TOL: f64 = 1e-9;
/// The knee angle below which the knee solution is ill-conditioned (acos near
/// 1): there only the pose, not q, is compared.
const KNEE_EPS: f64 = 1e-4;
/// |cos| of the hip direction in the ankle-pitch frame below which the hip is
/// (nearly) on the foot's x axis line and the ankle roll is undetermined.
const ROLL_EPS: f64 = 1e-4;

fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> JointVector {
    std::array::from_fn(|i| {
        let j = &robot.joints[i];
        rng.random_range(j.lower..=j.upper)
    })
}

fn random_waist(rng: &mut ChaCha8Rng) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(0.0..0.5),
        ),
        UnitQuaternion::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        ),
    )
}

/// Whether the solution for this leg is unique and well-conditioned.
fn well_conditioned(robot: &Robot, side: Side, leg: &[f64; 6]) -> bool {
    let g = robot.leg(side);
    let (knee, ankle_pitch) = (leg[3], leg[4]);
    let hip_dir = (-g.thigh * knee.sin()).atan2(g.thigh * knee.cos() + g.shank) - ankle_pitch;
    knee > KNEE_EPS && hip_dir.cos().abs() > ROLL_EPS
}

#[test]
fn ik_inverts_fk_for_random_joint_vectors() {
    let robot = Robot::hoap1();
    let mut rng = ChaCha8Rng::seed_from_u64(20080601);
    let (mut compared, mut skipped) = (0usize, 0usize);
    let (mut worst_pos, mut worst_rot, mut worst_q) = (0.0f64, 0.0f64, 0.0f64);
    for n in 0..SAMPLES {
        let q = random_q(&robot, &mut rng);
        let waist = random_waist(&mut rng);
        let poses = robot.forward_kinematics(&waist, &q);
        let mut solved = q;
        for side in Side::BOTH {
            let sole = robot.sole_pose(side, &poses);
            let leg = robot
                .leg_ik(side, &waist, &sole)
                .unwrap_or_else(|e| panic!("sample {n}: {e}"));
            assert!(leg.iter().all(|a| a.is_finite()));
            set_leg(&mut solved, side, &leg);
            let original = leg_angles(&q, side);
            if well_conditioned(&robot, side, &original) {
                compared += 1;
                for k in 0..6 {
                    let err = (leg[k] - original[k]).abs();
                    worst_q = worst_q.max(err);
                    assert!(
                        err < ANGLE_TOL,
                        "sample {n} {side} joint {k}: {} vs {}",
                        leg[k],
                        original[k]
                    );
                }
            } else {
                skipped += 1;
            }
        }
        assert!(robot.within_limits(&solved));
        let again = robot.forward_kinematics(&waist, &solved);
        for side in Side::BOTH {
            let want = robot.sole_pose(side, &poses);
            let got = robot.sole_pose(side, &again);
            let pos = (want.translation.vector - got.translation.vector).norm();
            let rot = want.rotation.angle_to(&got.rotation);
            worst_pos = worst_pos.max(pos);
            worst_rot = worst_rot.max(rot);
            assert!(pos < POSE_TOL, "sample {n} {side}: position off by {pos}");
            assert!(rot < POSE_TOL, "sample {n} {side}: rotation off by {rot}");
        }
    }
    println!(
        "legs compared on q: {compared}, skipped (ill-conditioned): {skipped}; \
         worst position {worst_pos:e} m, rotation {worst_rot:e} rad, angle {worst_q:e} rad"
    );
    // The uniqueness filter must leave almost every sample in.
    assert!(skipped * 100 < 2 * SAMPLES, "skipped {skipped}");
}

#[test]
fn standing_pose_solves_to_zero() {
    let robot = Robot::hoap1();
    let stand = robot.standing_pose();
    let poses = robot.forward_kinematics(&stand.waist, &stand.q);
    let soles = Side::BOTH.map(|s| robot.sole_pose(s, &poses));
    let mut q = [1.0; JOINT_COUNT];
    robot.solve_legs(&stand.waist, &soles, &mut q).unwrap();
    for side in Side::BOTH {
        for j in leg_joints(side) {
            assert!(q[j].abs() < 1e-12, "joint {j}: {}", q[j]);
        }
    }
    // Arms untouched.
    assert_eq!(q[6], 1.0);
}

#[test]
fn out_of_reach_targets_are_unreachable() {
    let robot = Robot::hoap1();
    let waist = Isometry3::translation(0.0, 0.0, 0.237);
    // 1 cm lower than the stretched leg can reach.
    let sole = Isometry3::translation(0.0, 0.039, -0.01);
    match robot.leg_ik(Side::Left, &waist, &sole) {
        Err(IkError::Unreachable {
            side,
            distance,
            reach,
        }) => {
            assert_eq!(side, Side::Left);
            assert!((reach - 0.197).abs() < 1e-12);
            assert!((distance - 0.207).abs() < 1e-12, "{distance}");
        }
        other => panic!("{other:?}"),
    }
    // Far to the side.
    let sole = Isometry3::translation(0.0, -0.5, 0.0);
    assert!(matches!(
        robot.leg_ik(Side::Right, &waist, &sole),
        Err(IkError::Unreachable {
            side: Side::Right,
            ..
        })
    ));
    // Too close: the hip inside the ankle's reach hole (|thigh - shank| = 3 mm).
    let sole = Isometry3::translation(0.0, 0.039, 0.237 - 0.040);
    assert!(matches!(
        robot.leg_ik(Side::Left, &waist, &sole),
        Err(IkError::Unreachable { .. })
    ));
}

#[test]
fn limit_violations_are_typed() {
    let robot = Robot::hoap1();
    let waist = Isometry3::translation(0.0, 0.0, 0.237);
    // Left foot turned 100 degrees outwards: the hip yaw limit is 90.
    let sole = Isometry3::from_parts(
        Translation3::new(0.0, 0.039, 0.02),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 100f64.to_radians()),
    );
    match robot.leg_ik(Side::Left, &waist, &sole) {
        Err(IkError::JointLimit {
            joint,
            value,
            lower,
            upper,
        }) => {
            assert_eq!(joint, "l_hip_yaw");
            assert!((value - 100f64.to_radians()).abs() < 1e-9, "{value}");
            assert!((lower + 30f64.to_radians()).abs() < 1e-12);
            assert!((upper - 90f64.to_radians()).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    // The same target without the limit check solves exactly.
    let raw = robot.leg_ik_unchecked(Side::Left, &waist, &sole).unwrap();
    assert!((raw[0] - 100f64.to_radians()).abs() < 1e-9);
    // Right foot turned 40 degrees inwards (to +z): right hip yaw allows 30.
    let sole = Isometry3::from_parts(
        Translation3::new(0.0, -0.039, 0.02),
        UnitQuaternion::from_euler_angles(0.0, 0.0, 40f64.to_radians()),
    );
    assert!(matches!(
        robot.leg_ik(Side::Right, &waist, &sole),
        Err(IkError::JointLimit { joint, .. }) if joint == "r_hip_yaw"
    ));
    // Ankle tilted 30 degrees in roll: the ankle roll limit is 18.
    let sole = Isometry3::from_parts(
        Translation3::new(0.0, 0.039, 0.02),
        UnitQuaternion::from_euler_angles(30f64.to_radians(), 0.0, 0.0),
    );
    let err = robot.leg_ik(Side::Left, &waist, &sole).unwrap_err();
    assert!(matches!(err, IkError::JointLimit { .. }), "{err:?}");
}

#[test]
fn non_finite_targets_are_errors() {
    let robot = Robot::hoap1();
    let waist = Isometry3::translation(0.0, f64::NAN, 0.237);
    let sole = Isometry3::translation(0.0, 0.039, 0.0);
    assert_eq!(
        robot.leg_ik(Side::Left, &waist, &sole),
        Err(IkError::NonFinite { side: Side::Left })
    );
    let waist = Isometry3::translation(0.0, 0.0, 0.237);
    let sole = Isometry3::translation(f64::INFINITY, 0.039, 0.0);
    assert!(matches!(
        robot.leg_ik(Side::Left, &waist, &sole),
        Err(IkError::NonFinite { .. })
    ));
}

#[test]
fn random_targets_never_give_nan() {
    let robot = Robot::hoap1();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut solved = 0;
    for _ in 0..SAMPLES {
        let waist = Isometry3::translation(0.0, 0.0, 0.2);
        let sole = Isometry3::from_parts(
            Translation3::new(
                rng.random_range(-0.25..0.25),
                rng.random_range(-0.25..0.25),
                rng.random_range(-0.1..0.3),
            ),
            UnitQuaternion::from_euler_angles(
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
                rng.random_range(-0.5..0.5),
            ),
        );
        for side in Side::BOTH {
            match robot.leg_ik_unchecked(side, &waist, &sole) {
                Ok(leg) => assert!(leg.iter().all(|a| a.is_finite()), "{leg:?}"),
                Err(IkError::Unreachable { distance, .. }) => assert!(distance.is_finite()),
                Err(e) => panic!("{e:?}"),
            }
            if let Ok(leg) = robot.leg_ik(side, &waist, &sole) {
                solved += 1;
                let mut q = [0.0; JOINT_COUNT];
                set_leg(&mut q, side, &leg);
                assert!(robot.within_limits(&q));
                // A solution within limits reaches the target.
                let poses = robot.forward_kinematics(&waist, &q);
                let got = robot.sole_pose(side, &poses);
                assert!((got.translation.vector - sole.translation.vector).norm() < POSE_TOL);
                assert!(got.rotation.angle_to(&sole.rotation) < POSE_TOL);
            }
        }
    }
    assert!(solved > 100, "only {solved} targets solved");
}
