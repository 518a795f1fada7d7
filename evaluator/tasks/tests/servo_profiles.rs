//! The servo profiles as the simulator plays them: a step command on an arm
//! joint of the standing robot reaches its target within each profile's stated
//! time (`hoap_sim::ServoProfile`'s docs), and with `hoap1` the joint speed
//! stays near its 5 rad/s top speed. The top speed caps the *command*; the
//! soft position motor lags it and, catching up, moves the joint up to 10 %
//! faster (5.41 rad/s measured on this 0.5 rad step).

use hoap_models::Robot;
use hoap_sim::{BodyModel, SceneParams, ServoProfile, SimSettings, Simulation, TraceRow};

/// Right shoulder pitch (joint order: 0-5 right leg, 6-9 right arm).
const JOINT: usize = 6;
const STEP_RAD: f64 = 0.5;
const DT: f64 = 0.002;

/// Plays a step of `STEP_RAD` on `JOINT` for 0.5 s; the trace of every step.
fn step_response(profile: ServoProfile) -> Vec<TraceRow> {
    let robot = Robot::hoap1();
    let plan = BodyModel::from_robot(&robot);
    let pose = robot.standing_pose();
    let mut settings = SimSettings::new(SceneParams::plain());
    settings.servo = profile.params();
    let mut sim = Simulation::new(&plan, &settings, &pose.waist, &pose.q).unwrap();
    let mut target = pose.q;
    target[JOINT] += STEP_RAD;
    let frames = vec![target; 250];
    let out = hoap_sim::run(&mut sim, frames.iter().map(|f| &f[..]), true);
    assert!(
        out.fell.is_none() && out.error.is_none(),
        "{:?} {:?}",
        out.fell,
        out.error
    );
    out.trace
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
fn hoap1_servos_reach_a_step_in_0_15_s_near_their_5_rad_per_s_top_speed() {
    let start = Robot::hoap1().standing_pose().q[JOINT];
    let trace = step_response(ServoProfile::Hoap1);
    let t = settling_time(&trace, start);
    let top = top_joint_speed(&trace);
    eprintln!("hoap1: settled in {t:.3} s, top joint speed {top:.2} rad/s");
    // 0.5 rad at 5 rad/s takes 0.1 s; the servo settles within 50 ms more.
    assert!((0.1..=0.15).contains(&t), "settled in {t} s");
    assert!(top <= 5.0 * 1.1, "a joint moved at {top} rad/s");
}

#[test]
fn paper_servos_reach_a_step_in_0_06_s() {
    let start = Robot::hoap1().standing_pose().q[JOINT];
    let trace = step_response(ServoProfile::Paper);
    let t = settling_time(&trace, start);
    let top = top_joint_speed(&trace);
    eprintln!("paper: settled in {t:.3} s, top joint speed {top:.2} rad/s");
    assert!(t <= 0.06, "settled in {t} s");
    // Faster than the hoap1 servo could ever move: the speed is not capped at 5.
    assert!(top > 10.0, "top joint speed {top} rad/s");
}
