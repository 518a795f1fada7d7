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
pub fn assert_plan_invariants(robot: &Robot, plan: &Plan, name: &str) {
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
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/motions")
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
            Err(err) => *reasons.entry(format!("{:?}", err.reason)).or_default() += 1,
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
    assert_eq!(e.reason, crate::LethalReason::KeyframeTimes);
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
    assert_eq!(e.reason, crate::LethalReason::IkUnreachable, "{e}");
}
