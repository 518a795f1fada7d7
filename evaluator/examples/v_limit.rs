//! Measures the paper's V_limit, the chest speed at which the robot falls:
//! random kick genomes (the seed plus Gaussian noise of each gene, clamped to
//! [0, 1]) are evaluated; the chest speed reached by the kicks that stood is
//! compared with the speed reached (up to the fall) by those that fell.
//!
//! cargo run --release -p hoap-evaluator --example v_limit -- [N] [SIGMA]

use hoap_evaluator::task::kick::KickTask;
use hoap_evaluator::{Status, TaskSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(60, |s| s.parse().expect("N"));
    let sigma: f64 = args.next().map_or(0.25, |s| s.parse().expect("SIGMA"));
    let task = KickTask::builtin();
    let seed = task.seed_genome().unwrap();
    let spec = TaskSpec::Kick(task);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut stood, mut fell, mut lethal) = (Vec::new(), Vec::new(), 0);
    let mut reasons = std::collections::BTreeMap::new();
    for _ in 0..n {
        let genes: Vec<f64> = seed
            .iter()
            .map(|g| {
                // Box-Muller normal noise.
                let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-12), rng.random());
                let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
                (g + sigma * z).clamp(0.0, 1.0)
            })
            .collect();
        let e = spec.evaluate(&genes);
        match e.status {
            Status::Ok => stood.push((e.metrics.chest_vmax_mps, e.metrics.ball_distance_m)),
            Status::Fell { .. } => fell.push(e.metrics.chest_vmax_mps),
            other => {
                lethal += 1;
                *reasons.entry(format!("{other:?}")).or_insert(0) += 1;
            }
        }
    }
    println!("not simulated: {reasons:?}");
    stood.sort_by(|a, b| a.0.total_cmp(&b.0));
    fell.sort_by(|a, b| a.total_cmp(b));
    let pct = |v: &[f64], p: f64| {
        if v.is_empty() {
            f64::NAN
        } else {
            v[((v.len() - 1) as f64 * p).round() as usize]
        }
    };
    let sv: Vec<f64> = stood.iter().map(|s| s.0).collect();
    println!(
        "{n} genomes (sigma {sigma}): {} stood, {} fell, {lethal} lethal",
        stood.len(),
        fell.len()
    );
    println!(
        "stood: chest Vmax median {:.3}, 90% {:.3}, max {:.3} m/s; best r {:.3} m",
        pct(&sv, 0.5),
        pct(&sv, 0.9),
        pct(&sv, 1.0),
        stood.iter().map(|s| s.1).fold(0.0, f64::max)
    );
    println!(
        "fell:  chest Vmax min {:.3}, 10% {:.3}, median {:.3} m/s",
        pct(&fell, 0.0),
        pct(&fell, 0.1),
        pct(&fell, 0.5)
    );
}
