//! Benchmark of ranking time against the population size N, for MOGA and
//! NSGA-II, on ZDT1 (30 genes; an evaluation costs about a microsecond, so a
//! generation's time is its ranking, sharing, selection and breeding), or
//! with `--dtlz2` on DTLZ2 (12 genes, 3 objectives: MOGA's ranks by
//! comparing each individual with those no worse in the first cost).
//! Measures, asserts nothing. Driven by scripts/bench_ranking.sh.
//!
//! `bench_ranking [--dtlz2] [--nsga2-max N] N...`
//!   For every N: one island of N, the threads backend with one worker; the
//!   wall time of the first step and of the second. An island breeds as
//!   soon as its generation is in, so the first step is the evaluation of
//!   N and the breeding of generation 1 (MOGA: ranking and sharing of N,
//!   roulette; NSGA-II: the non-dominated sort of N, tournament), the
//!   second the evaluation of generation 1, the survival (NSGA-II: the sort
//!   of 2N) and the breeding of generation 2. NSGA-II's sort
//!   keeps every domination list (O(N^2) memory), so it runs only up to
//!   `--nsga2-max` (default 10000).

use std::time::Instant;

use hoap_coordinator::backend::ThreadsBackend;
use hoap_coordinator::search::{
    self, AlgorithmKind, CrossoverConfig, GaConfig, InitConfig, MigrationConfig, MogaConfig,
    MutationConfig, Problem, SearchConfig,
};
use hoap_tasks::{DtlzTask, TaskSpec, Zdt, ZdtTask};

fn config(algorithm: AlgorithmKind, population: usize) -> SearchConfig {
    SearchConfig {
        algorithm,
        islands: 1,
        population,
        generations: 1,
        seed: 1,
        crossover: CrossoverConfig::default(),
        mutation: MutationConfig::default(),
        migration: MigrationConfig::default(),
        ga: GaConfig::default(),
        moga: MogaConfig::default(),
        init: InitConfig::default(),
        archive_capacity: 200,
    }
}

/// Seconds of the initial generation and of generation 1.
fn time(task: &TaskSpec, algorithm: AlgorithmKind, population: usize) -> (f64, f64) {
    let task = task.clone();
    let problem = Problem::new(task.describe()).expect("a benchmark problem");
    let mut backend = ThreadsBackend::new(task, 1).expect("a threads backend");
    let mut s = search::start(config(algorithm, population), problem, None).expect("valid");
    let t0 = Instant::now();
    s.step(&mut backend).expect("generation 0");
    let t1 = Instant::now();
    s.step(&mut backend).expect("generation 1");
    let t2 = Instant::now();
    ((t1 - t0).as_secs_f64(), (t2 - t1).as_secs_f64())
}

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let mut nsga2_max = 10_000usize;
    let mut sizes = Vec::new();
    let mut task = TaskSpec::Zdt(ZdtTask {
        problem: Zdt::Zdt1,
        genes: 30,
    });
    while let Some(a) = args.next() {
        if a == "--dtlz2" {
            task = TaskSpec::Dtlz(DtlzTask { genes: 12 });
        } else if a == "--nsga2-max" {
            nsga2_max = args
                .next()
                .and_then(|v| v.parse().ok())
                .expect("--nsga2-max N");
        } else {
            sizes.push(a.parse::<usize>().expect("a population size"));
        }
    }
    if sizes.is_empty() {
        sizes = vec![1_000, 3_000, 10_000, 30_000, 100_000];
    }
    println!("{}", task.describe().name);
    println!("algorithm  population  generation0_s  generation1_s");
    for &n in &sizes {
        for algorithm in [AlgorithmKind::Moga, AlgorithmKind::Nsga2] {
            if algorithm == AlgorithmKind::Nsga2 && n > nsga2_max {
                println!(
                    "{:<9}  {n:>10}  (skipped: above --nsga2-max {nsga2_max})",
                    "nsga2"
                );
                continue;
            }
            let (g0, g1) = time(&task, algorithm, n);
            println!("{:<9}  {n:>10}  {g0:>13.3}  {g1:>13.3}", algorithm.name());
        }
    }
}
