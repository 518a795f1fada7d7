//! Whole-pipeline tests: shipped motions, random poses, invariants of the output.

use std::collections::BTreeMap;

use hoap_models::{Robot, Side};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::support::support_polygon;
use super::*;

/// Checks the done-when invariants on a plan by forward kinematics of its
/// output joints: ZMP within 1 mm of the desired one and inside the support
/// polygon, supporting soles flat and fixed during their support phase, joints
/// within their limits.
pub(crate) fn assert_plan_invariants(robot: &Robot, plan: &Plan, name: &str) {
    let frames = &plan.trajectory.frames;
    assert!(frames.len() >= 2, "{name}: frames");
    let mut fixed: [Option<nalgebra::Isometry3<f64>>; 2] = [None, None];
    for f in frames {
        let e = (f.zmp_desired[0] - f.zmp_computed[0]).hypot(f.zmp_desired[1] - f.zmp_computed[1]);
        assert!(e <= 1e-3, "{name} t={:.3}: ZMP error {e}", f.time_s);
        let polygon = support_polygon(&f.support, &robot.sole);
        assert!(
            polygon.margin(f.zmp_computed) > 0.0,
            "{name} t={:.3}: ZMP outside",
            f.time_s
        );
        assert!(
            robot.within_limits(&f.q),
            "{name} t={:.3}: joint limits",
            f.time_s
        );
        let poses = robot.forward_kinematics(&f.waist, &f.q);
        for side in Side::BOTH {
            let target = match side {
                Side::Right => f.support.right,
                Side::Left => f.support.left,
            };
            let i = side.index();
            let Some(target) = target else {
                fixed[i] = None;
                continue;
            };
            let sole = robot.sole_pose(side, &poses);
            // Flat on the floor, at the support pose, and not moving during the phase.
            let reference = *fixed[i].get_or_insert(sole);
            for (a, b) in [(&sole, &target), (&sole, &reference)] {
                let d = (a.translation.vector - b.translation.vector).norm();
                let angle = a.rotation.angle_to(&b.rotation);
                assert!(
                    d < 1e-4 && angle < 0.01,
                    "{name} t={:.3} {side}: sole moved {d} m, {angle} rad",
                    f.time_s
                );
            }
            assert!(
                sole.translation.z.abs() < 1e-4,
                "{name}: sole off the floor"
            );
            let tilt = (sole.rotation * nalgebra::Vector3::z()).angle(&nalgebra::Vector3::z());
            assert!(
                tilt < 0.01,
                "{name} t={:.3} {side}: sole tilted {tilt} rad",
                f.time_s
            );
        }
    }
    let r = &plan.report;
    assert!(
        r.max_zmp_error_m <= 1e-3 && r.min_support_margin_m > 0.0,
        "{name}: report {r:?}"
    );
}

fn motions_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/motions")
}

#[test]
fn shipped_motions_are_balanced_and_feasible() {
    let robot = Robot::hoap1();
    let settings = PipelineSettings::default();
    for name in ["stand", "kick", "sit", "dance"] {
        let path = motions_dir().join(format!("{name}.toml"));
        let motion = Motion::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let plan = plan(&robot, &motion, &settings).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!((plan.trajectory.duration() - motion.duration()).abs() < 1e-9);
        assert_plan_invariants(&robot, &plan, name);
        // See `balance`: the centre of mass at rest in the first and last frame.
        assert!(
            plan.report.rest_zmp_offset_m < 0.01,
            "{name}: {:?}",
            plan.report
        );
        println!("{name}: {:?}", plan.report);
    }
}

#[test]
fn random_three_keyframe_motions_are_mostly_feasible() {
    let robot = Robot::hoap1();
    let settings = PipelineSettings::default();
    let mut rng = ChaCha8Rng::seed_from_u64(20080101);
    let genomes: Vec<Vec<f64>> = (0..1000)
        .map(|_| (0..GENE_COUNT).map(|_| rng.random()).collect())
        .collect();
    let results: Vec<(SupportType, Result<PlanReport, Infeasible>)> = genomes
        .par_iter()
        .map(|g| {
            let m = random_three_keyframe_motion(g);
            let r = plan(&robot, &m, &settings);
            if let (Ok(p), true) = (&r, g[1] < 0.05) {
                // Spot-check the invariants on some of them.
                assert_plan_invariants(&robot, p, "random");
            }
            (m.keyframes[1].pose.support, r.map(|p| p.report))
        })
        .collect();
    let mut reasons: BTreeMap<String, usize> = BTreeMap::new();
    let mut by_support: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    let mut iterations: BTreeMap<usize, usize> = BTreeMap::new();
    for (support, r) in &results {
        let e = by_support.entry(format!("{support:?}")).or_default();
        e.1 += 1;
        match r {
            Ok(p) => {
                e.0 += 1;
                *iterations.entry(p.iterations).or_default() += 1;
            }
            Err(err) => {
                let joint = err
                    .detail
                    .split(' ')
                    .next()
                    .filter(|_| err.reason == hoap_evaluation::LethalReason::JointLimit);
                *reasons
                    .entry(format!("{:?} {}", err.reason, joint.unwrap_or("")))
                    .or_default() += 1
            }
        }
    }
    let feasible = results.iter().filter(|(_, r)| r.is_ok()).count();
    println!("feasible {feasible}/1000; by support (feasible, total) {by_support:?}");
    println!("infeasible reasons {reasons:?}; iterations histogram {iterations:?}");
    assert!(feasible > 900, "only {feasible}/1000 feasible: {reasons:?}");
}

#[test]
fn keyframe_times_must_increase() {
    let robot = Robot::hoap1();
    let mut m = motion::three_keyframe_motion(pose::Pose::upright());
    m.keyframes[2].time_s = 1.0;
    let e = plan(&robot, &m, &PipelineSettings::default()).unwrap_err();
    assert_eq!(e.reason, hoap_evaluation::LethalReason::KeyframeTimes);
}

#[test]
fn unreachable_waist_height_is_ik_unreachable() {
    let robot = Robot::hoap1();
    let mut pose = pose::Pose::upright();
    pose.waist.height_m = 0.30;
    let e = plan(
        &robot,
        &motion::three_keyframe_motion(pose),
        &PipelineSettings::default(),
    )
    .unwrap_err();
    assert_eq!(
        e.reason,
        hoap_evaluation::LethalReason::IkUnreachable,
        "{e}"
    );
}

#[test]
fn kick_sweeps_the_right_toe_through_the_ball_area() {
    // The sim's ball sits 0.05-0.10 m ahead of the right toe, on the floor:
    // the toe must get 0.10 m ahead of where it stood while low.
    let robot = Robot::hoap1();
    let motion = Motion::load(motions_dir().join("kick.toml")).unwrap();
    let plan = plan(&robot, &motion, &PipelineSettings::default()).unwrap();
    let toe_local = nalgebra::Point3::new(
        robot.sole.center_offset_x + robot.sole.half_length,
        0.0,
        0.0,
    );
    let toe = |f: &Frame| {
        robot.sole_pose(Side::Right, &robot.forward_kinematics(&f.waist, &f.q)) * toe_local
    };
    let start = toe(&plan.trajectory.frames[0]);
    let (mut best_x, mut height_there) = (f64::NEG_INFINITY, 0.0);
    for f in &plan.trajectory.frames {
        let p = toe(f);
        assert!(
            p.z > -1e-6,
            "t={:.3}: the toe goes into the floor",
            f.time_s
        );
        if p.x > best_x {
            best_x = p.x;
            height_there = p.z;
        }
    }
    assert!(
        best_x - start.x >= 0.099,
        "the toe only gets {:.3} m ahead",
        best_x - start.x
    );
    assert!(
        height_there < 0.04,
        "the toe passes {height_there:.3} m above the floor"
    );
    let end = toe(plan.trajectory.frames.last().unwrap());
    assert!((end - start).norm() < 1e-6, "the foot returns to its spot");
}

#[test]
fn degenerate_inputs_are_rejected_or_planned_without_panicking() {
    let robot = Robot::hoap1();
    let settings = PipelineSettings::default();
    // One keyframe: a single static frame.
    let one = Motion {
        keyframes: vec![Keyframe {
            time_s: 0.0,
            pose: pose::Pose::upright(),
        }],
    };
    let p = plan(&robot, &one, &settings).unwrap();
    assert_eq!(p.trajectory.frames.len(), 1);
    assert!(p.report.max_zmp_error_m <= settings.zmp_tolerance_m);
    // Non-finite genes give a non-finite pose, which is infeasible, not a panic.
    for k in [1, 5, 12, 18] {
        let mut genes = vec![0.5; GENE_COUNT];
        genes[0] = 0.5;
        genes[k] = f64::NAN;
        let e = plan(&robot, &random_three_keyframe_motion(&genes), &settings).unwrap_err();
        assert_eq!(
            e.reason,
            hoap_evaluation::LethalReason::BadGenome,
            "gene {k}"
        );
    }
    assert!(plan(&robot, &Motion { keyframes: vec![] }, &settings).is_err());
}
