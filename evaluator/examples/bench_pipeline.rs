//! Measures the cost of converting a motion (default: the shipped kick) into a
//! balanced trajectory: the median and spread of wall time over repeats, on
//! one thread. Run: `scripts/bench_pipeline.sh [MOTION.toml] [REPEATS]`.

use std::time::Instant;

use hoap_evaluator::pipeline::{Motion, PipelineSettings, balance::Balancer, plan_with};
use hoap_models::Robot;

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../models/motions/kick.toml").into()
    });
    let repeats: usize = args
        .next()
        .map(|a| a.parse().expect("REPEATS must be a number"))
        .unwrap_or(50);
    let motion = Motion::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let robot = Robot::hoap1();
    let settings = PipelineSettings::default();
    let mut balancer = Balancer::default();
    let mut times = Vec::with_capacity(repeats);
    let mut report = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let plan =
            plan_with(&mut balancer, &robot, &motion, &settings).unwrap_or_else(|e| panic!("{e}"));
        times.push(t.elapsed().as_secs_f64());
        report = Some((plan.report, plan.trajectory.frames.len()));
    }
    times.sort_by(f64::total_cmp);
    let (report, frames) = report.expect("at least one repeat");
    println!(
        "{path}: {:.2} s, {frames} frames, {} iterations, max ZMP error {:.3} mm",
        motion.duration(),
        report.iterations,
        report.max_zmp_error_m * 1e3
    );
    println!(
        "plan: median {:.2} ms, min {:.2} ms, max {:.2} ms over {repeats} repeats ({:.2} us per frame)",
        times[repeats / 2] * 1e3,
        times[0] * 1e3,
        times[repeats - 1] * 1e3,
        times[repeats / 2] * 1e6 / frames as f64
    );
}
