//! The servo profiles as the simulator plays them: a step command on an arm
//! joint of the standing robot reaches its target within each profile's stated
//! time (`hoap_sim::ServoProfile`'s docs), and with `hoap1` no joint moves
//! faster than its 5 rad/s top speed, on the step and in the shipped kick.
//!
//! "Faster" allows [`SOLVER_SLACK`]: the speed-limited servo's velocity motor is
//! one constraint of rapier's 4-iteration PGS solve, which leaves it a residual
//! (5.0044 rad/s measured on the step). The position servo it replaced moved
//! the same joint at 5.41 rad/s, 8 % over, catching up with its command.
//!
//! What this does not hold for: a whole-body motion that overloads many
//! servos at once. `models/motions/unlimited/kick_paper_best.toml` (a kick evolved with
//! the `paper` servos) plans 20.6 rad/s; played with `hoap1` it falls, and
//! on its way joints move at up to 6.33 rad/s (7.85 with the position servo;
//! 5.59 with 4 substeps, 5.50 with 16 PGS iterations: the residual of rapier's
//! solve of many coupled saturated motors and contacts, not the servo law).

use hoap_models::Robot;
use hoap_sim::{
    SceneParams, ServoControl, ServoParams, ServoProfile, SimSettings, Simulation, Start, TraceRow,
};

/// Right shoulder pitch (joint order: 0-5 right leg, 6-9 right arm).
const JOINT: usize = 6;
const STEP_RAD: f64 = 0.5;
const DT: f64 = 0.002;

/// How far over its top speed a joint may be measured: 0.2 %, the solver's
/// residual (see the module doc).
const SOLVER_SLACK: f64 = 1.002;

/// Plays a step of `STEP_RAD` on `JOINT` for 0.5 s; the trace of every step.
fn step_response(profile: ServoProfile) -> Vec<TraceRow> {
    let robot = Robot::hoap1();
    let pose = robot.standing_pose();
    let settings = SimSettings::new(SceneParams::plain()).with_servo(profile.params());
    let mut sim = Simulation::new(
        &settings,
        &[Start {
            root: &pose.waist,
            q: &pose.q,
        }],
    )
    .unwrap();
    let mut target = pose.q;
    target[JOINT] += STEP_RAD;
    let frames = vec![target; 250];
    let mut out = hoap_sim::run(&mut sim, &[&frames], true);
    assert!(
        out.first().fell.is_none() && out.error.is_none(),
        "{:?} {:?}",
        out.first().fell,
        out.error
    );
    out.robots.remove(0).trace
}

/// The first time [s] the joint is within 1 % of the step from its target and stays there.
fn settling_time(trace: &[TraceRow], start: f64) -> f64 {
    let target = start + STEP_RAD;
    let last_out = trace
        .iter()
        .rposition(|r| (r.q[JOINT] - target).abs() > 0.01 * STEP_RAD)
        .map_or(0, |i| i + 1);
    (last_out + 1) as f64 * DT
}

/// The fastest any joint moved over one step [rad/s].
fn top_joint_speed(trace: &[TraceRow]) -> f64 {
    trace
        .windows(2)
        .flat_map(|w| w[0].q.iter().zip(&w[1].q).map(|(a, b)| (b - a).abs() / DT))
        .fold(0.0, f64::max)
}

#[test]
fn hoap1_servos_reach_a_step_in_0_1_s_at_their_5_rad_per_s_top_speed() {
    let start = Robot::hoap1().standing_pose().q[JOINT];
    let trace = step_response(ServoProfile::Hoap1);
    let t = settling_time(&trace, start);
    let top = top_joint_speed(&trace);
    eprintln!("hoap1: settled in {t:.3} s, top joint speed {top:.6} rad/s");
    // 0.5 rad at 5 rad/s takes 0.1 s; the servo settles within 10 ms more.
    assert!((0.1..=0.11).contains(&t), "settled in {t} s");
    // It moved at its top speed, and no faster.
    assert!(top >= 5.0 * 0.99, "the joint moved at only {top} rad/s");
    assert!(top <= 5.0 * SOLVER_SLACK, "a joint moved at {top} rad/s");
}

/// Plays `models/motions/NAME.toml` as a kick with `servo`; the top joint
/// speed played and planned [rad/s], and the evaluation.
fn kick_speeds(name: &str, servo: ServoParams) -> (f64, f64, hoap_tasks::Evaluation) {
    let mut task = hoap_tasks::KickTask::builtin();
    task.settings = task.settings.clone().with_servo(servo);
    let motion = hoap_pipeline::Motion::load(format!(
        "{}/../../models/motions/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let report = task.evaluate_motion(&motion, true);
    let plan = report.trajectory.expect("a feasible kick");
    let planned = plan
        .frames
        .windows(2)
        .flat_map(|w| {
            w[0].q
                .iter()
                .zip(&w[1].q)
                .map(|(a, b)| (b - a).abs() / plan.dt)
        })
        .fold(0.0, f64::max);
    let played = top_joint_speed(&report.trace);
    eprintln!(
        "{name}, {} N·m: top joint speed {played:.4} rad/s, planned {planned:.3} rad/s, {:?}",
        servo.max_torque_nm, report.evaluation.status
    );
    (played, planned, report.evaluation)
}

#[test]
fn hoap1_kick_moves_no_joint_faster_than_5_rad_per_s() {
    let hoap1 = ServoProfile::Hoap1.params();
    // The shipped kick plans under the top speed and plays as planned.
    let (played, planned, e) = kick_speeds("kick", hoap1);
    assert_eq!(e.status, hoap_tasks::Status::Ok);
    assert!(planned < 5.0 && (played - planned).abs() < 0.05 * planned);
    assert!(
        played <= 5.0 * SOLVER_SLACK,
        "a joint moved at {played} rad/s"
    );
}

#[test]
fn hoap1_servos_hold_a_20_rad_per_s_plan_closer_to_5_rad_per_s_than_position_servos() {
    // A kick evolved with the paper's servos plans four times the top speed
    // and, under hoap1's servos, falls. While it does, several saturated
    // servos, the stance foot's contacts and rapier's one-substep solve let
    // joints exceed the top speed (see the module doc): the speed-limited
    // servo less than a position servo with the same limits.
    let hoap1 = ServoProfile::Hoap1.params();
    let (speed_limited, planned, e) = kick_speeds("unlimited/kick_paper_best", hoap1);
    assert!(planned > 15.0, "planned {planned} rad/s");
    assert!(
        matches!(e.status, hoap_tasks::Status::Fell { .. }),
        "{:?}",
        e.status
    );
    let position = ServoParams {
        control: ServoControl::Position,
        ..hoap1
    };
    let (position, _, _) = kick_speeds("unlimited/kick_paper_best", position);
    assert!(
        speed_limited < position - 1.0,
        "speed-limited {speed_limited} rad/s, position {position} rad/s"
    );
}
