//! What a genome scored on K robots costs (`scripts/bench_robots.sh`): one
//! job plans the motion once and simulates it on each robot, so it should
//! cost no more than the plan plus K simulations.
//!
//! Each round, alternating, on the seed kick (models/motions/kick.toml) and
//! on one thread: the plan alone (the pipeline and the inverse dynamics of
//! the peaks, as a job makes them once), the nominal robot's evaluation (a
//! plan and one simulation), and the K-robot evaluation. Robots differ in
//! how many steps they simulate (a ball kicked further rolls longer), so the
//! simulations are priced per step, at the nominal evaluation's price:
//! `bound = plan + steps_K × (nominal - plan) / steps_nominal`, and the
//! report is `K-robot job / bound` (at most 1: no more than K simulations and
//! one plan). Medians over the rounds; thread CPU time.
//!
//! Usage: bench_robots [K] [ROUNDS]   (default 8 robots, 9 rounds)

use hoap_tasks::{Aggregate, KickTask, RobotDistribution, thread_cpu_seconds};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let k: usize = args.next().map_or(8, |a| a.parse().expect("K: a number"));
    let rounds: usize = args
        .next()
        .map_or(9, |a| a.parse().expect("ROUNDS: a number"));
    let nominal = KickTask::builtin();
    let genes = nominal.seed_genome().expect("the kick has a seed genome");
    let motion = nominal.decode_motion(&genes).expect("the seed decodes");
    let robots =
        KickTask::builtin().with_robustness(&RobotDistribution::default(), 1, k, Aggregate::Worst);
    let (mut plan, mut one, mut many, mut ratio) = (vec![], vec![], vec![], vec![]);
    let (mut steps_one, mut steps_many) = (0, 0);
    for round in 0..rounds {
        let t = thread_cpu_seconds();
        let traj = hoap_tasks::plan_motion(&motion).expect("the seed plans");
        let _ = hoap_pipeline::dynamics::planned_peaks(hoap_models::Robot::hoap1_ref(), &traj);
        let p = thread_cpu_seconds() - t;
        let t = thread_cpu_seconds();
        let e1 = nominal.evaluate(&genes);
        let o = thread_cpu_seconds() - t;
        let t = thread_cpu_seconds();
        let ek = robots.evaluate(&genes);
        let m = thread_cpu_seconds() - t;
        steps_one = e1.sim_steps;
        steps_many = ek.sim_steps;
        let bound = p + steps_many as f64 * (o - p) / steps_one as f64;
        eprintln!(
            "round {round}: plan {p:.4} s, nominal {o:.4} s ({steps_one} steps), {k} robots {m:.4} s ({steps_many} steps), bound {bound:.4} s, ratio {:.3}",
            m / bound
        );
        plan.push(p);
        one.push(o);
        many.push(m);
        ratio.push(m / bound);
    }
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    println!("CPU: {cpu}; medians of {rounds} rounds, thread CPU time");
    println!("plan (pipeline + inverse dynamics):  {:.4} s", median(plan));
    println!(
        "nominal evaluation (plan + 1 sim):   {:.4} s, {steps_one} steps",
        median(one)
    );
    println!(
        "{k}-robot evaluation (one job):       {:.4} s, {steps_many} steps",
        median(many)
    );
    println!(
        "{k}-robot job / (plan + its steps at the nominal price): {:.3}",
        median(ratio)
    );
}
