//! The inverse dynamics of a planned motion (`hoap_pipeline::dynamics`)
//! checked by hand on static poses: a joint holds the weight of everything
//! on the far side of it from the floor, m g times the lever arm.

use hoap_models::{JOINT_COUNT, JointVector, Robot, Side};
use hoap_pipeline::dynamics::joint_loads;
use hoap_pipeline::{Frame, Support, Trajectory};
use nalgebra::{Isometry3, Point3, Vector3};

const G: f64 = 9.81;

/// A trajectory holding one pose for `n` frames, standing on `feet`.
fn held(
    robot: &Robot,
    waist: Isometry3<f64>,
    q: JointVector,
    feet: &[Side],
    n: usize,
) -> Trajectory {
    let poses = robot.forward_kinematics(&waist, &q);
    let sole = |side| feet.contains(&side).then(|| robot.sole_pose(side, &poses));
    let com = robot.center_of_mass(&poses);
    let frames = (0..n)
        .map(|i| Frame {
            time_s: i as f64 * 0.002,
            q,
            waist,
            zmp_desired: [com.x, com.y],
            zmp_computed: [com.x, com.y],
            com: [com.x, com.y, com.z],
            support: Support {
                left: sole(Side::Left),
                right: sole(Side::Right),
            },
        })
        .collect();
    Trajectory { dt: 0.002, frames }
}

/// The links of joint `j`'s subtree (its child link and everything below).
fn subtree(robot: &Robot, j: usize) -> Vec<bool> {
    let mut inside = vec![false; robot.links.len()];
    inside[robot.joints[j].child_link] = true;
    for joint in &robot.joints {
        if inside[joint.parent_link] {
            inside[joint.child_link] = true;
        }
    }
    inside
}

/// By hand: the torque about joint `j`'s axis of the weights of the links
/// on one side of it (`inside` its subtree, or outside).
fn weight_torque(
    robot: &Robot,
    waist: &Isometry3<f64>,
    q: &JointVector,
    j: usize,
    inside: bool,
) -> f64 {
    let poses = robot.forward_kinematics(waist, q);
    let child = robot.joints[j].child_link;
    let p = poses[child].translation.vector;
    let axis = poses[child].rotation * robot.joints[j].axis.into_inner();
    let sub = subtree(robot, j);
    robot
        .links
        .iter()
        .enumerate()
        .filter(|(l, _)| sub[*l] == inside)
        .map(|(l, link)| {
            let c = poses[l] * Point3::from(link.com);
            let weight = Vector3::new(0.0, 0.0, -link.mass * G);
            axis.dot(&(c.coords - p).cross(&weight))
        })
        .sum()
}

/// Left single support, the stance knee bent, the right leg lifted, an arm out.
fn one_leg_pose(robot: &Robot) -> (Isometry3<f64>, JointVector) {
    let mut q = [0.0; JOINT_COUNT];
    let j = |name| robot.joint_index(name).unwrap();
    q[j("l_hip_pitch")] = -0.3;
    q[j("l_knee")] = 0.6;
    q[j("l_ankle_pitch")] = -0.3;
    q[j("r_hip_pitch")] = -0.6;
    q[j("r_knee")] = 1.2;
    q[j("r_shoulder_pitch")] = -0.8;
    q[j("l_shoulder_roll")] = 0.5;
    (Isometry3::translation(0.0, 0.0, 0.22), q)
}

#[test]
fn a_stance_knee_and_hip_hold_the_weight_above_them() {
    let robot = Robot::hoap1();
    let (waist, q) = one_leg_pose(&robot);
    let t = held(&robot, waist, q, &[Side::Left], 5);
    let loads = joint_loads(&robot, &t);
    for name in ["l_knee", "l_hip_pitch", "l_ankle_pitch", "l_hip_roll"] {
        let j = robot.joint_index(name).unwrap();
        // The joint gives its child side (towards the floor) what holds
        // the weight on the far side up: a static stance leg carries
        // everything else.
        let hand = weight_torque(&robot, &waist, &q, j, false);
        let id = loads.torque[2][j];
        eprintln!("{name}: inverse dynamics {id:.5} N·m, by hand {hand:.5} N·m");
        if name.ends_with("knee") || name.ends_with("hip_pitch") {
            assert!(
                hand.abs() > 0.1,
                "{name}: too small a load to check ({hand})"
            );
        }
        assert!(
            (id - hand).abs() <= 0.01 * hand.abs(),
            "{name}: {id} against {hand}"
        );
    }
}

#[test]
fn a_free_leg_and_an_arm_hold_their_own_weight() {
    let robot = Robot::hoap1();
    let (waist, q) = one_leg_pose(&robot);
    let t = held(&robot, waist, q, &[Side::Left], 5);
    let loads = joint_loads(&robot, &t);
    for name in [
        "r_knee",
        "r_hip_pitch",
        "r_shoulder_pitch",
        "l_shoulder_roll",
        "r_elbow",
    ] {
        let j = robot.joint_index(name).unwrap();
        // The joint holds up its own subtree against gravity.
        let hand = -weight_torque(&robot, &waist, &q, j, true);
        let id = loads.torque[2][j];
        eprintln!("{name}: inverse dynamics {id:.5} N·m, by hand {hand:.5} N·m");
        if name.ends_with("knee") || name.ends_with("hip_pitch") {
            assert!(
                hand.abs() > 0.1,
                "{name}: too small a load to check ({hand})"
            );
        }
        assert!(
            (id - hand).abs() <= 0.01 * hand.abs() + 1e-9,
            "{name}: {id} against {hand}"
        );
    }
    // Holding still asks for no speed.
    assert_eq!(loads.max_speed(&t).value, 0.0);
}

#[test]
fn both_feet_share_the_weight_by_where_the_zmp_lies() {
    let robot = Robot::hoap1();
    let pose = robot.standing_pose();
    let t = held(&robot, pose.waist, pose.q, &[Side::Left, Side::Right], 5);
    let loads = joint_loads(&robot, &t);
    // Standing upright and symmetric: mirror joints carry mirror torques.
    let j = |name| robot.joint_index(name).unwrap();
    let tau = &loads.torque[2];
    for (l, r, mirror) in [
        ("l_knee", "r_knee", 1.0),
        ("l_hip_pitch", "r_hip_pitch", 1.0),
        ("l_ankle_roll", "r_ankle_roll", -1.0),
        ("l_hip_roll", "r_hip_roll", -1.0),
    ] {
        let (a, b) = (tau[j(l)], tau[j(r)]);
        eprintln!("{l} {a:.6}, {r} {b:.6}");
        assert!((a - mirror * b).abs() < 1e-6, "{l} {a}, {r} {b}");
    }
    // Leaning on the left foot, the ZMP beyond its ankle: it carries all
    // the weight, and its knee holds everything else up, as in single
    // support.
    let mut q = pose.q;
    let lean = [0.3, -0.3]
        .into_iter()
        .find(|&a| {
            let mut q = pose.q;
            for name in ["l_hip_roll", "r_hip_roll"] {
                q[j(name)] = a;
            }
            for name in ["l_ankle_roll", "r_ankle_roll"] {
                q[j(name)] = -a;
            }
            let poses = robot.forward_kinematics(&pose.waist, &q);
            let com = robot.center_of_mass(&poses);
            let left = poses[robot.foot_link(Side::Left)].translation.y;
            com.y > left + 0.002
        })
        .expect("one of the leans puts the centre of mass over the left foot");
    for name in ["l_hip_roll", "r_hip_roll"] {
        q[j(name)] = lean;
    }
    for name in ["l_ankle_roll", "r_ankle_roll"] {
        q[j(name)] = -lean;
    }
    let t = held(&robot, pose.waist, q, &[Side::Left, Side::Right], 5);
    let loads = joint_loads(&robot, &t);
    for name in ["l_knee", "l_hip_roll", "l_ankle_roll"] {
        let hand = weight_torque(&robot, &pose.waist, &q, j(name), false);
        let id = loads.torque[2][j(name)];
        eprintln!("leaning left, {name}: inverse dynamics {id:.5} N·m, by hand {hand:.5} N·m");
        assert!(
            (id - hand).abs() <= 0.01 * hand.abs() + 1e-9,
            "{name}: {id} against {hand}"
        );
    }
}

#[test]
fn a_swinging_arm_asks_for_its_speed_and_more_torque_than_holding_it() {
    let robot = Robot::hoap1();
    let pose = robot.standing_pose();
    let j = robot.joint_index("r_shoulder_pitch").unwrap();
    let dt = 0.002;
    // The arm swings as 0.5 sin(2π t): top speed π rad/s at t = 0.
    let frames: Vec<Frame> = held(&robot, pose.waist, pose.q, &[Side::Left, Side::Right], 501)
        .frames
        .into_iter()
        .enumerate()
        .map(|(i, mut f)| {
            let t = i as f64 * dt;
            f.q[j] = 0.5 * (2.0 * std::f64::consts::PI * t).sin();
            f
        })
        .collect();
    let t = Trajectory { dt, frames };
    let loads = joint_loads(&robot, &t);
    let top = loads.max_speed(&t);
    assert_eq!(top.joint, j);
    assert!(
        (top.value.abs() - std::f64::consts::PI).abs() < 1e-3,
        "{top:?}"
    );
    // At the swing's ends (t = 0.25 s: angle 0.5, acceleration -2π² rad/s²)
    // the shoulder gives the arm its angular acceleration on top of its weight.
    let end = 125;
    let held_only = -weight_torque(&robot, &t.frames[end].waist, &t.frames[end].q, j, true);
    let tau = loads.torque[end][j];
    eprintln!("shoulder at the swing's end: {tau} N·m, its weight alone {held_only} N·m");
    assert!((tau - held_only).abs() > 0.01, "{tau} {held_only}");
}

fn shipped(name: &str) -> hoap_pipeline::Motion {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models/motions")
        .join(name);
    hoap_pipeline::Motion::load(&path).unwrap()
}

/// With HOAP-1's limits (90 % of 5 rad/s), the paper's unlimited best kick
/// is infeasible for its right hip pitch's 20.6 rad/s at 1.64 s; without
/// limits (the paper's planner) it plans.
#[test]
fn a_plan_over_the_speed_limit_is_infeasible_with_its_joint_time_and_speed() {
    use hoap_pipeline::{JointLimits, LethalReason, PipelineSettings, plan};
    let robot = Robot::hoap1();
    let motion = shipped("unlimited/kick_paper_best.toml");
    assert!(plan(&robot, &motion, &PipelineSettings::default()).is_ok());
    let limited = PipelineSettings {
        limits: Some(JointLimits::HOAP1),
        ..PipelineSettings::default()
    };
    let e = plan(&robot, &motion, &limited).unwrap_err();
    assert_eq!(e.reason, LethalReason::JointSpeed);
    let d = e.data.expect("the speed and the limit");
    assert_eq!(
        d.joint,
        Some(robot.joint_index("r_hip_pitch").unwrap() as u32)
    );
    assert!((d.at_s.unwrap() - 1.64).abs() < 0.01, "{d:?}");
    assert!(d.value > 20.0 && (d.limit - 4.5).abs() < 1e-12, "{d:?}");
    assert!(e.detail.contains("r_hip_pitch"), "{}", e.detail);
    // The shipped kick keeps within them.
    assert!(plan(&robot, &shipped("kick.toml"), &limited).is_ok());
}

/// A robot whose servos give 1 N·m (the URDF's `effort`) cannot stand with
/// its knees bent as stand.toml does: 1.02 N·m at the left knee.
#[test]
fn a_plan_over_the_torque_limit_is_infeasible_with_its_joint_time_and_torque() {
    use hoap_pipeline::{JointLimits, LethalReason, PipelineSettings, plan};
    let mut weak = Robot::hoap1();
    for j in &mut weak.joints {
        j.effort = 1.0;
    }
    let limited = PipelineSettings {
        limits: Some(JointLimits::HOAP1),
        ..PipelineSettings::default()
    };
    let motion = shipped("stand.toml");
    assert!(plan(&Robot::hoap1(), &motion, &limited).is_ok());
    let e = plan(&weak, &motion, &limited).unwrap_err();
    assert_eq!(e.reason, LethalReason::JointTorque);
    let d = e.data.expect("the torque and the limit");
    let knee = d.joint.unwrap() as usize;
    assert!(hoap_models::JOINT_NAMES[knee].ends_with("knee"), "{d:?}");
    assert!(d.value > 0.9 && (d.limit - 0.9).abs() < 1e-12, "{d:?}");
}
