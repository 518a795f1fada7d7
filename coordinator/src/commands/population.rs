//! `hoap-evo evaluate MOTION --robots N [--seed S] [--scale X]`: one motion
//! played on N robots drawn from the distribution of robots that differ
//! (`hoap_sim::RobotDistribution::default`, its ranges times X), each in a
//! world of its own: robot k is robot k of a run's `[robots]` sample with
//! the same seed and ranges (pushes are timed within the task's built-in base
//! motion, as a run's are within its base motion). The motion is planned once per part of the population
//! (one part per worker thread and a few more, for progress); the per-robot
//! values do not depend on the parts. Reports how many stand, each
//! objective's quantiles, and the worst robot with its parameters.

use std::sync::atomic::{AtomicUsize, Ordering};

use hoap_pipeline::Motion;
use hoap_tasks::{
    Aggregate, BallProfile, PopulationSummary, RobotDistribution, RobotParameters, Robustness,
    ServoProfile, Status, TaskSpec, thread_cpu_seconds,
};
use rayon::prelude::*;
use serde::Serialize;

use super::Context;
use crate::cli::EvaluateArgs;
use crate::error::Failure;

/// What `evaluate --robots` prints.
#[derive(Debug, Serialize)]
struct PopulationReport {
    motion: String,
    task: &'static str,
    servo: &'static str,
    ball: Option<&'static str>,
    /// The joint limits the plan was held to: `hoap1` or `none`.
    limits: &'static str,
    seed: u64,
    scale: f64,
    /// "ok" if the motion was played, else "lethal" or "error" (then no robot played).
    status: &'static str,
    detail: String,
    /// What each robot's row holds (its objectives, then `fell`).
    value_names: Vec<String>,
    #[serde(flatten)]
    summary: Option<PopulationSummary>,
    /// Every robot's values, in the order of `value_names`.
    per_robot: Vec<Vec<f64>>,
    /// Plans made (one per part).
    plans: usize,
    /// CPU time of every part, summed [s].
    cpu_s: f64,
}

/// A population's play of one motion.
pub(crate) struct Played {
    /// The robots, in order.
    pub population: Robustness,
    /// "ok" if the motion was played, else "lethal" or "error".
    pub status: &'static str,
    pub detail: String,
    pub value_names: Vec<String>,
    pub per_robot: Vec<Vec<f64>>,
    pub summary: Option<PopulationSummary>,
    pub plans: usize,
    pub cpu_s: f64,
}

/// Plays `motion` in `spec`'s scene on `n` robots drawn with `seed` from the
/// default ranges times `scale`, split over the cores.
pub(crate) fn play(
    spec: &TaskSpec,
    motion: &Motion,
    n: usize,
    seed: u64,
    scale: f64,
) -> Result<Played, Failure> {
    let nominal = spec
        .nominal_robot()
        .expect("evaluate's tasks have a robot")
        .clone();
    let distribution = RobotDistribution::default().scaled(scale);
    if let Err((field, message)) = distribution.validate() {
        return Err(Failure::Input(anyhow::anyhow!(
            "--scale {scale}: the distribution's {field} {message}"
        )));
    }
    // The robots a run's `[robots]` table draws with this seed: robot k here
    // is robot k there.
    let population = spec
        .robot_sample(&distribution, seed, n, Aggregate::Worst)
        .ok_or_else(|| {
            Failure::Input(anyhow::anyhow!(
                "--robots: the {} task is scored on the nominal robot only (robots: kick, dance)",
                spec.name()
            ))
        })?;
    let parts = population.split(4 * rayon::current_num_threads());
    let done = AtomicUsize::new(0);
    tracing::info!("{n} robots in {} parts", parts.len());
    let results: Vec<_> = parts
        .par_iter()
        .map(|part| {
            let cpu0 = thread_cpu_seconds();
            let task = spec.on_robots(part.clone()).expect("a robot task");
            let (report, _) = task.evaluate_motion(motion, false).expect("a motion task");
            let played = done.fetch_add(part.robots.len(), Ordering::Relaxed) + part.robots.len();
            tracing::info!("{played}/{n} robots played");
            (report.evaluation, thread_cpu_seconds() - cpu0)
        })
        .collect();
    let cpu_s = results.iter().map(|(_, c)| c).sum();
    let description = spec
        .on_robots(population.clone())
        .expect("a robot task")
        .describe();
    let value_names = description
        .robot_values
        .iter()
        .map(|v| v.name.clone())
        .collect();
    let unplayed = results
        .iter()
        .map(|(e, _)| e)
        .find(|e| matches!(e.status, Status::Lethal(_) | Status::Error(_)));
    let (status, detail, per_robot) = match unplayed.map(|e| e.status) {
        Some(Status::Lethal(r)) => ("lethal", format!("{r:?}"), Vec::new()),
        Some(s) => ("error", format!("{s:?}"), Vec::new()),
        None => (
            "ok",
            String::new(),
            results
                .iter()
                .flat_map(|(e, _)| e.robots.iter().cloned())
                .collect::<Vec<_>>(),
        ),
    };
    let summary = PopulationSummary::of(&description, &population, &nominal, &per_robot);
    Ok(Played {
        population,
        status,
        detail,
        value_names,
        per_robot,
        summary,
        plans: parts.len(),
        cpu_s,
    })
}

pub(crate) fn run(
    args: &EvaluateArgs,
    spec: &TaskSpec,
    motion: &Motion,
    n: usize,
    servo: ServoProfile,
    ball: Option<BallProfile>,
    ctx: Context,
) -> Result<(), Failure> {
    let seed = args.population.seed.unwrap_or(0);
    let scale = args.population.scale.unwrap_or(1.0);
    let played = play(spec, motion, n, seed, scale)?;
    let report = PopulationReport {
        motion: args.motion.display().to_string(),
        task: spec.name(),
        servo: servo.name(),
        ball: ball.map(BallProfile::name),
        limits: super::evaluate::limits_name(args),
        seed,
        scale,
        status: played.status,
        detail: played.detail,
        value_names: played.value_names,
        summary: played.summary,
        per_robot: played.per_robot,
        plans: played.plans,
        cpu_s: played.cpu_s,
    };
    if ctx.json {
        return super::print_json(&report);
    }
    print_text(&report);
    Ok(())
}

fn print_text(r: &PopulationReport) {
    println!("motion            {}", r.motion);
    println!("task              {}", r.task);
    println!("servo             {}", r.servo);
    if let Some(ball) = r.ball {
        println!("ball              {ball}");
    }
    println!("limits            {}", r.limits);
    println!("robots            seed {}, ranges x {}", r.seed, r.scale);
    let Some(s) = &r.summary else {
        println!(
            "status            {} {} (no robot played it)",
            r.status, r.detail
        );
        return;
    };
    println!(
        "standing          {} of {} ({:.1} %)",
        s.standing,
        s.robots,
        100.0 * s.standing_share
    );
    let qs: Vec<String> = s.quantiles.iter().map(|q| format!("{q:>8}")).collect();
    println!("quantile          {}", qs.join(" "));
    for o in &s.objectives {
        let row = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:>8.4}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        println!("{:<18}{}", o.name, row(&o.all));
        if o.standing.is_empty() {
            println!("{:<18}(none stood)", format!("  standing"));
        } else {
            println!("{:<18}{}", "  standing", row(&o.standing));
        }
    }
    println!(
        "worst robot       #{}: {}",
        s.worst,
        r.per_robot[s.worst]
            .iter()
            .zip(&r.value_names)
            .map(|(v, n)| format!("{n} {v:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    println!("  its parameters  {}", parameters_line(&s.worst_parameters));
    println!("plans             {}", r.plans);
    println!("cpu_s             {:.3}", r.cpu_s);
}

/// A robot's parameters on one line, as a person reads them.
pub(crate) fn parameters_line(p: &RobotParameters) -> String {
    let mut line = format!(
        "mass x{:.3}, CoM shift {:.4} m, zero offset {:.4} rad, backlash {:.4} rad, stiffness x{:.3}, damping x{:.3}, sole friction {:.3}, floor tilt ({:.4}, {:.4}) rad, latency {} steps",
        p.mass_factor,
        p.max_com_shift_m,
        p.max_zero_offset_rad,
        p.max_backlash_rad,
        p.stiffness_factor,
        p.damping_factor,
        p.sole_friction,
        p.floor_tilt_rad[0],
        p.floor_tilt_rad[1],
        p.latency_steps
    );
    for push in &p.pushes {
        let f = push.force_n;
        line.push_str(&format!(
            ", pushed {:.2} N ({:.2}, {:.2}) at {:.3} s for {:.3} s",
            (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt(),
            f[0],
            f[1],
            push.at_s,
            push.duration_s
        ));
    }
    line
}
