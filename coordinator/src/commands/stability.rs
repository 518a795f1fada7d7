//! `hoap-evo stability --trials N [--seed S]`: the paper's Table 3. N random
//! three-keyframe motions per method (`3dcg`: random joint angles, no balance;
//! `zmp`: random pose genes through the pipeline), simulated in parallel
//! (rayon); the zmp trials are split by the middle pose's support type.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};

use hoap_pipeline::GENE_COUNT;
use hoap_tasks::stability::{self, Row};
use indicatif::{ProgressBar, ProgressStyle};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::Context;
use crate::cli::StabilityArgs;
use crate::error::{Failure, ResultExt};

/// Trials done: a bar on a terminal, else a log line every 10 %.
struct Progress {
    bar: Option<ProgressBar>,
    total: usize,
    done: AtomicUsize,
}

impl Progress {
    fn new(total: usize) -> Progress {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total as u64);
            bar.set_style(
                ProgressStyle::with_template("stability [{bar:30}] {pos}/{len} trials, eta {eta}")
                    .expect("a valid template")
                    .progress_chars("=> "),
            );
            bar
        });
        Progress {
            bar,
            total,
            done: AtomicUsize::new(0),
        }
    }

    fn tick(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(bar) => bar.inc(1),
            None if done.is_multiple_of((self.total / 10).max(1)) => {
                tracing::info!("stability: {done}/{} trials simulated", self.total);
            }
            None => {}
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

#[derive(Debug, Serialize)]
struct StabilityReport {
    trials: usize,
    seed: u64,
    rows: Vec<Row>,
    wall_s: f64,
}

/// The random numbers of trial `i` of a stream: one generator per trial, so the
/// draws do not depend on the order the threads run them in.
fn draws(seed: u64, stream: u64, i: usize, n: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng.set_word_pos(i as u128 * 64);
    (0..n).map(|_| rng.random::<f64>()).collect()
}

pub(crate) fn run(args: &StabilityArgs, ctx: Context) -> Result<(), Failure> {
    // Two methods' results are held per trial: bounded before anything is allocated.
    const MAX_TRIALS: usize = 1_000_000;
    if !(1..=MAX_TRIALS).contains(&args.trials) {
        return Err(Failure::Input(anyhow::anyhow!(
            "--trials {} is outside [1, {MAX_TRIALS}]",
            args.trials
        )));
    }
    let start = std::time::Instant::now();
    let upright = stability::upright_frame()
        .map_err(|e| {
            anyhow::anyhow!(
                "the upright pose is infeasible: {:?} {}",
                e.reason,
                e.detail
            )
        })
        .internal()?;
    let progress = Progress::new(2 * args.trials);
    let cg3d: Vec<_> = (0..args.trials)
        .into_par_iter()
        .map(|i| {
            let u = draws(args.seed, 1, i, 20);
            let u: [f64; 20] = std::array::from_fn(|j| u[j]);
            let outcome = stability::cg3d_trial(&u, &upright);
            progress.tick();
            outcome
        })
        .collect();
    let zmp: Vec<_> = (0..args.trials)
        .into_par_iter()
        .map(|i| {
            let outcome = stability::zmp_trial(&draws(args.seed, 2, i, GENE_COUNT));
            progress.tick();
            outcome
        })
        .collect();
    progress.finish();
    let rows = stability::table(&cg3d, &zmp);
    let report = StabilityReport {
        trials: args.trials,
        seed: args.seed,
        rows,
        wall_s: start.elapsed().as_secs_f64(),
    };
    if ctx.json {
        super::print_json(&report)
    } else {
        println!(
            "{:<18} {:>9} {:>9} {:>8}   (fell / lethal / error)",
            "method", "successes", "failures", "rate %"
        );
        for r in &report.rows {
            println!(
                "{:<18} {:>9} {:>9} {:>8.1}   ({} / {} / {})",
                r.method, r.successes, r.failures, r.rate_percent, r.fell, r.lethal, r.errors
            );
        }
        println!(
            "{} trials per method, seed {}, {:.1} s",
            report.trials, report.seed, report.wall_s
        );
        Ok(())
    }
}
