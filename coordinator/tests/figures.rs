//! `figures` on a real (tiny) kick run: the individuals it shows are the
//! best per generation of evaluations.csv (recomputed here from the file),
//! simulating their genes again gives the recorded ball distance, and every
//! figure is written.

use std::path::{Path, PathBuf};

use hoap_coordinator::backend::ThreadsBackend;
use hoap_coordinator::figures::kick_figures;
use hoap_coordinator::run::session::{self, SessionOptions, Start};
use hoap_coordinator::run::{BackendKind, ConfigSource, RunConfig};
use hoap_coordinator::search::AlgorithmKind;
use hoap_tasks::{BallProfile, ServoProfile, TaskKind};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hoap-evo-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// (generation, best fitness so far among the rows that stood), read with
/// plain string handling rather than the figures' reader.
fn best_so_far(evaluations: &Path) -> Vec<(usize, f64)> {
    let text = std::fs::read_to_string(evaluations).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (g, status, fitness) = (col("generation"), col("status"), col("fitness"));
    let mut out: Vec<(usize, f64)> = Vec::new();
    let mut best = f64::NEG_INFINITY;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let generation: usize = cells[g].parse().unwrap();
        if cells[status] == "ok" {
            best = best.max(cells[fitness].parse().unwrap());
        }
        match out.last_mut() {
            Some((last, b)) if *last == generation => *b = best,
            _ => out.push((generation, best)),
        }
    }
    out
}

#[test]
fn kick_figures_show_the_best_individuals_of_the_run() {
    let mut c = RunConfig {
        task: TaskKind::Kick,
        algorithm: AlgorithmKind::Ga,
        backend: BackendKind::Threads,
        ..RunConfig::default()
    };
    c.islands = 1;
    c.population = 4;
    c.generations = 1;
    c.seed = 3;
    c.tasks.kick.motion =
        Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/motions/kick_paper.toml"));
    c.tasks.kick.servo = ServoProfile::Paper;
    c.tasks.kick.ball = BallProfile::Golf;
    // The paper's unlimited planner, as scripts/configs/reproduce-kick.toml:
    // under the default limits no individual of this short run stands.
    c.tasks.limits = hoap_tasks::LimitsOptions::UNLIMITED;
    let task = c.build_task().unwrap();
    let dir = temp_dir("figures");
    let mut backend = ThreadsBackend::new(task.clone(), 2).unwrap();
    let options = SessionOptions {
        stop_after: None,
        quiet: true,
    };
    let (_, summary) = session::execute(
        &dir,
        &c,
        &ConfigSource::default(),
        &task,
        &mut backend,
        Start::Fresh,
        options,
    )
    .unwrap();
    let out = dir.join("figures");
    std::fs::create_dir_all(&out).unwrap();
    let figures = kick_figures(&dir, &task, &out).unwrap();

    let expected = best_so_far(&dir.join("evaluations.csv"));
    assert_eq!(expected.len(), 2, "generations 0 and 1");
    assert_eq!(figures.first.generation, 0);
    assert_eq!(figures.first.fitness, expected[0].1);
    assert_eq!(figures.last.generation, 1);
    assert_eq!(figures.last.fitness, expected[1].1);
    assert_eq!(Some(figures.last.fitness), summary.best["fitness"].as_f64());
    // The evaluation is deterministic: the genes simulated again give the same r.
    for s in [&figures.first, &figures.last] {
        assert_eq!(s.resimulated_status, "Ok");
        assert_eq!(s.resimulated_ball_distance_m, s.ball_distance_m);
        assert_eq!(s.keyframe_times_s.len(), 7);
    }
    let fig17 = std::fs::read_to_string(out.join("fig17_fitness.csv")).unwrap();
    let fitness: Vec<f64> = fig17
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(fitness, expected.iter().map(|e| e.1).collect::<Vec<_>>());
    for f in &figures.files {
        let text = std::fs::read_to_string(f).unwrap();
        if f.extension().is_some_and(|e| e == "svg") {
            assert!(
                text.starts_with("<svg") && text.len() > 2000,
                "{}",
                f.display()
            );
        }
    }
    // Seven panels of a robot of many boxes each.
    let snapshots = std::fs::read_to_string(out.join("fig19_final_best.svg")).unwrap();
    assert!(snapshots.matches("<polygon").count() >= 7 * 15);
    let _ = std::fs::remove_dir_all(&dir);
}
