//! Measures the cost of converting a motion (default: the shipped kick) into a
//! balanced trajectory: the median and spread of wall time over repeats, on
//! one thread. Run: `scripts/bench_pipeline.sh [MOTION.toml] [REPEATS]`.

use std::time::Instant;

use hoap_models::Robot;
use hoap_pipeline::{Balancer, Motion, PipelineSettings, plan_with};

fn main() {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| {
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/motions/kick.toml"
        )
        .into()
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
    let cpu_before = process_cpu_s();
    let mut report = None;
    for _ in 0..repeats {
        let t = Instant::now();
        let plan =
            plan_with(&mut balancer, &robot, &motion, &settings).unwrap_or_else(|e| panic!("{e}"));
        times.push(t.elapsed().as_secs_f64());
        report = Some((plan.report, plan.trajectory.frames.len()));
    }
    let cpu_per_plan = (process_cpu_s() - cpu_before) / repeats as f64;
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
    if cpu_per_plan.is_finite() {
        println!(
            "plan: mean CPU time {:.2} ms (process user+system time / repeats; wall times include waiting on a busy machine)",
            cpu_per_plan * 1e3
        );
    }
}

/// User + system CPU time of this process from /proc (Linux; NaN elsewhere), 10 ms ticks.
fn process_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let Some(rest) = stat.rsplit(')').next() else {
        return f64::NAN;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        fields
            .get(i)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    (ticks(11) + ticks(12)) / 100.0
}
