//! The process pool against real hoap-evaluator processes: results identical
//! to in-process evaluation, faults (SIGKILL, hang, garbage, poison job),
//! isolation of concurrent pools, and cleanup of processes and files.

use std::path::PathBuf;

use hoap_coordinator::backend::Backend;
use hoap_coordinator::backend::pool::{PoolConfig, ProcessPool, run_dir};
use hoap_evaluator::task::zdt::{Zdt, ZdtTask};
use hoap_evaluator::{Evaluation, TaskSpec};

/// target/<profile>/hoap-evaluator: this test binary lives in target/<profile>/deps/.
fn evaluator_bin() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let bin = exe
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("hoap-evaluator");
    assert!(
        bin.is_file(),
        "{} missing: build the workspace (cargo test --workspace)",
        bin.display()
    );
    bin
}

/// A private runtime base per test, so tests running in parallel stay apart.
fn runtime_dir(test: &str) -> PathBuf {
    // Short: iceoryx2's socket paths live below it.
    std::env::temp_dir().join(format!("hpt{}{test}", std::process::id()))
}

fn config(test: &str, evaluators: usize) -> PoolConfig {
    PoolConfig {
        evaluators,
        evaluator_bin: Some(evaluator_bin()),
        runtime_dir: Some(runtime_dir(test)),
        ..PoolConfig::default()
    }
}

/// Deterministic genomes in [0, 1].
fn genomes(count: usize, genes: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..count)
        .map(|_| {
            (0..genes)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                })
                .collect()
        })
        .collect()
}

/// The parts of an evaluation that are results (cpu_s is a cost).
fn result_bits(e: &Evaluation) -> (String, Vec<u64>, Vec<u64>, u64) {
    let m = &e.metrics;
    let metrics = [
        m.fitness,
        m.ball_distance_m,
        m.chest_vmax_mps,
        m.max_tilt_rad,
        m.min_zmp_margin_m,
        m.waist_box_distance_m,
        m.max_zmp_error_m,
        m.duration_s,
    ];
    (
        format!("{:?}", e.status),
        e.objectives.iter().map(|v| v.to_bits()).collect(),
        metrics.iter().map(|v| v.to_bits()).collect(),
        e.sim_steps,
    )
}

fn assert_same(a: &[Evaluation], b: &[Evaluation]) {
    assert_eq!(a.len(), b.len());
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(result_bits(x), result_bits(y), "job {i} differs");
    }
}

fn in_process(task: &TaskSpec, genomes: &[Vec<f64>]) -> Vec<Evaluation> {
    genomes.iter().map(|g| task.evaluate(g)).collect()
}

fn process_exists(pid: u32) -> bool {
    std::path::Path::new(&format!("/proc/{pid}")).exists()
        && !std::fs::read_to_string(format!("/proc/{pid}/stat"))
            .unwrap_or_default()
            .contains(") Z ")
}

/// No process, no shared memory, no run directory of the pool is left.
fn assert_clean(pids: &[u32], run_id: &str, run_dir: &std::path::Path) {
    for &pid in pids {
        assert!(!process_exists(pid), "evaluator pid {pid} still running");
    }
    let shm = run_dir::shm_files(run_id);
    assert!(shm.is_empty(), "shared memory left: {shm:?}");
    assert!(
        !run_dir.exists(),
        "run directory {} left",
        run_dir.display()
    );
}

fn zdt() -> TaskSpec {
    TaskSpec::Zdt(ZdtTask {
        problem: Zdt::Zdt1,
        genes: 30,
    })
}

#[test]
fn pool_results_equal_in_process_results_and_nothing_is_left() {
    let task = zdt();
    let batch = genomes(300, 30, 1);
    let mut bad = batch.clone();
    bad[7][3] = 2.0; // out of [0, 1]: lethal, and must stay so through the pool
    let mut pool = ProcessPool::start(task.clone(), config("equal", 2)).unwrap();
    let pids = pool.evaluator_pids();
    let run_id = pool.run_id().to_string();
    let dir = pool.run_dir().to_path_buf();
    assert_eq!(pids.len(), 2);
    assert!(
        !run_dir::shm_files(&run_id).is_empty(),
        "the run's shared memory carries its prefix"
    );
    let first = pool.evaluate_batch(&batch).unwrap();
    assert_same(&first, &in_process(&task, &batch));
    let second = pool.evaluate_batch(&bad).unwrap();
    assert_same(&second, &in_process(&task, &bad));
    assert!(!second[7].status.is_feasible());
    assert!(pool.evaluate_batch(&[]).unwrap().is_empty());
    let stats = pool.stats();
    assert_eq!(stats.evaluations, 600);
    assert_eq!(
        (
            stats.lost_evaluations,
            stats.retried_evaluations,
            stats.evaluator_restarts
        ),
        (0, 0, 0)
    );
    drop(pool);
    assert_clean(&pids, &run_id, &dir);
    let _ = std::fs::remove_dir_all(runtime_dir("equal"));
}
