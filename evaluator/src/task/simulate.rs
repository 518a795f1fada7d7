//! Shared by the motion tasks: the built-in robot, simulating a joint
//! trajectory in a task's scene (with the kicked ball rolled to rest
//! afterwards), and turning a run into an [`Evaluation`] whose numbers are all
//! finite.

use std::sync::OnceLock;

use hoap_models::Robot;
use nalgebra::{Isometry3, Point3};
use rapier3d::prelude::*;

use crate::evaluation::{ErrorKind, Evaluation, Metrics, Status};
use crate::pipeline::JointVector;
use crate::sim::robot::{BodyPlan, PlanError};
use crate::sim::scene::Props;
use crate::sim::simulation::{self, RollParams, RunOutcome, SimSettings, Simulation};

/// The built-in HOAP-1 model and its simulation plan, built once per process.
pub fn hoap1() -> &'static (Robot, BodyPlan) {
    static MODEL: OnceLock<(Robot, BodyPlan)> = OnceLock::new();
    MODEL.get_or_init(|| {
        let robot = Robot::hoap1();
        let plan = BodyPlan::from_robot(&robot);
        (robot, plan)
    })
}

/// A simulated motion, summarised for scoring.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulated {
    pub outcome: RunOutcome,
    /// Horizontal distance from the ball's start to where it came to rest [m]
    /// (0 without a ball, after a fall or an error).
    pub ball_distance_m: f64,
    /// Steps of the ball-alone world.
    pub roll_steps: u64,
    /// Distance from the waist link's colliders to the box at the end [m]
    /// (0 without a box).
    pub waist_box_distance_m: f64,
}

/// Simulates `frames` (one joint vector per step) from the robot at
/// (`root`, `q0`), then holds the last frame for `settings.hold_s`; rolls the
/// ball to rest if the scene has one and the robot did not fall.
///
/// A panic inside the physics engine (which in practice comes from a state
/// gone non-finite) is caught and reported as `ErrorKind::Exploded`, never
/// passed on: the world is thrown away.
pub fn simulate(
    settings: &SimSettings,
    root: &Isometry3<f64>,
    q0: &JointVector,
    frames: &[JointVector],
    record: bool,
) -> Result<Simulated, PlanError> {
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        simulate_unguarded(settings, root, q0, frames, record)
    }));
    caught.unwrap_or_else(|_| {
        Ok(Simulated {
            outcome: simulation::RunOutcome {
                fell: None,
                error: Some(ErrorKind::Exploded),
                steps: 0,
                chest_vmax_mps: 0.0,
                max_tilt_rad: 0.0,
                min_zmp_margin_m: 0.0,
                ball: None,
                final_root: Isometry3::identity(),
                trace: Vec::new(),
            },
            ball_distance_m: 0.0,
            roll_steps: 0,
            waist_box_distance_m: 0.0,
        })
    })
}

fn simulate_unguarded(
    settings: &SimSettings,
    root: &Isometry3<f64>,
    q0: &JointVector,
    frames: &[JointVector],
    record: bool,
) -> Result<Simulated, PlanError> {
    let (_, plan) = hoap1();
    let mut sim = Simulation::new(plan, settings, root, q0)?;
    let outcome = simulation::run(&mut sim, frames.iter().map(|f| &f[..]), record);
    let mut ball_distance_m = 0.0;
    let mut roll_steps = 0;
    let mut outcome = outcome;
    if let (Props::Ball(ball), Some(end), None, None) = (
        settings.scene.props,
        outcome.ball,
        outcome.fell,
        outcome.error,
    ) {
        match simulation::roll_to_rest(&settings.scene.floor, &ball, &RollParams::default(), &end) {
            Ok((rest, steps)) => {
                ball_distance_m = (rest - end.start).xy().norm();
                roll_steps = steps;
            }
            Err(e) => outcome.error = Some(e),
        }
    }
    let waist_box_distance_m = match sim.box_collider {
        Some(b) if outcome.error.is_none() => waist_box_distance(&sim, b),
        _ => 0.0,
    };
    Ok(Simulated {
        outcome,
        ball_distance_m,
        roll_steps,
        waist_box_distance_m,
    })
}

/// Smallest distance between the root link's colliders and the box collider [m].
fn waist_box_distance(sim: &Simulation, box_collider: ColliderHandle) -> f64 {
    let b = &sim.world.colliders[box_collider];
    let mut best = f64::INFINITY;
    for &c in &sim.robot.colliders[sim.plan.root] {
        let w = &sim.world.colliders[c];
        if let Ok(d) =
            rapier3d::parry::query::distance(w.position(), w.shape(), b.position(), b.shape())
        {
            best = best.min(f64::from(d.distance));
        }
    }
    if best.is_finite() { best } else { 0.0 }
}

/// Builds an evaluation, downgrading any non-finite number to `Error(NonFinite)`.
pub fn finish(
    status: Status,
    objectives: Vec<f64>,
    metrics: Metrics,
    sim_steps: u64,
    cpu_s: f64,
) -> Evaluation {
    let all_finite =
        objectives.iter().all(|v| v.is_finite()) && metrics.values().iter().all(|v| v.is_finite());
    if all_finite {
        Evaluation {
            status,
            objectives,
            metrics,
            sim_steps,
            cpu_s,
        }
    } else {
        let n = objectives.len();
        Evaluation {
            sim_steps,
            cpu_s,
            ..Evaluation::rejected(Status::Error(ErrorKind::NonFinite), n)
        }
    }
}

/// The status of a finished run: an error first, then a fall, else Ok.
pub fn run_status(outcome: &RunOutcome) -> Status {
    if let Some(e) = outcome.error {
        Status::Error(e)
    } else if let Some((at_s, _)) = outcome.fell {
        Status::Fell { at_s }
    } else {
        Status::Ok
    }
}

/// The ball's start in the world (for traces and reports).
pub fn ball_start(outcome: &RunOutcome) -> Option<Point3<f64>> {
    outcome.ball.map(|b| b.start)
}

/// Converts a motion with the project's pipeline settings: trajectory and report.
pub fn plan_motion_full(
    motion: &crate::pipeline::Motion,
) -> Result<crate::pipeline::Plan, crate::pipeline::Infeasible> {
    let (robot, _) = hoap1();
    crate::pipeline::plan(robot, motion, &crate::pipeline::PipelineSettings::default())
}

/// Converts a motion to its joint trajectory with the project's pipeline settings.
pub fn plan_motion(
    motion: &crate::pipeline::Motion,
) -> Result<crate::pipeline::Trajectory, crate::pipeline::Infeasible> {
    let (robot, _) = hoap1();
    crate::pipeline::plan(robot, motion, &crate::pipeline::PipelineSettings::default())
        .map(|p| p.trajectory)
}

/// Checks a genome: the right length, every gene finite and in [0, 1].
pub fn genome_ok(genes: &[f64], count: usize) -> bool {
    genes.len() == count
        && genes
            .iter()
            .all(|g| g.is_finite() && (0.0..=1.0).contains(g))
}

/// Maps a gene in [0, 1] onto [lo, hi].
pub fn gene_to(g: f64, (lo, hi): (f64, f64)) -> f64 {
    lo + g * (hi - lo)
}

/// Maps a value in [lo, hi] onto a gene in [0, 1] (clamped).
pub fn to_gene(v: f64, (lo, hi): (f64, f64)) -> f64 {
    ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
}
