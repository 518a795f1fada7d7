//! One episode: a joint trajectory played from a standing start in a task's
//! scene, the last frame held, and the kicked ball rolled to rest afterwards;
//! summarised as a [`Simulated`]. A panic inside rapier becomes
//! `ErrorKind::Exploded`, never passed on.

use std::sync::OnceLock;

use hoap_evaluation::ErrorKind;
use hoap_models::{JointVector, Robot};
use nalgebra::Isometry3;
use rapier3d::prelude::*;

use crate::robot::{BodyError, BodyModel};
use crate::scene::Props;
use crate::simulation::{self, RollParams, SimOutcome, SimSettings, Simulation};

/// The built-in HOAP-1 model and its simulation plan, built once per process.
pub fn hoap1() -> &'static (Robot, BodyModel) {
    static MODEL: OnceLock<(Robot, BodyModel)> = OnceLock::new();
    MODEL.get_or_init(|| {
        let robot = Robot::hoap1();
        let plan = BodyModel::from_robot(&robot);
        (robot, plan)
    })
}

/// A simulated motion, summarised for scoring.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulated {
    pub outcome: SimOutcome,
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
) -> Result<Simulated, BodyError> {
    let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        simulate_unguarded(settings, root, q0, frames, record)
    }));
    caught.unwrap_or_else(|_| {
        Ok(Simulated {
            outcome: simulation::SimOutcome {
                fell: None,
                error: Some(ErrorKind::Exploded),
                steps: 0,
                chest_vmax_mps: 0.0,
                max_tilt_rad: 0.0,
                min_zmp_margin_m: 0.0,
                ball: None,
                max_tracking_error_rad: 0.0,
                ball_contact: None,
                final_root: Isometry3::identity(),
                box_first_contact_s: None,
                seated_s: 0.0,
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
) -> Result<Simulated, BodyError> {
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
