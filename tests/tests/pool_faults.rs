//! End to end: evaluators SIGKILLed in the middle of a kick run on the
//! process pool (issue 5). The run completes, loses nothing, retries the
//! killed evaluators' jobs, and writes the front.json of a run without faults.

use std::time::Duration;

use hoap_tests::{
    Background, RunFlags, evaluator_children, front, proc_stat, scratch_dir, signal, wait_for,
};

/// A kick MOGA run of 2 islands and 2 generations.
fn kick(backend: &str) -> RunFlags<'_> {
    RunFlags {
        task: "kick",
        algorithm: "moga",
        islands: 2,
        population: 4,
        generations: 2,
        seed: 11,
        backend,
        evaluators: 2,
    }
}

#[test]
fn two_sigkilled_evaluators_lose_nothing_and_change_nothing() {
    let root = scratch_dir("faults");
    let calm_dir = root.join("calm");
    let faulty_dir = root.join("faulty");
    // The run without faults goes alongside (threads: no pool to disturb).
    let calm = Background::start(&kick("threads").args(&calm_dir), &root, "calm");
    let faulty = Background::start(&kick("processes").args(&faulty_dir), &root, "faulty");
    let coordinator = faulty.pid();

    let first = wait_for(Duration::from_secs(60), || {
        let c = evaluator_children(coordinator);
        (c.len() == 2).then_some(c)
    })
    .expect("the pool starts 2 evaluators");
    // Kill an evaluator once it is busy evaluating (0.3 s of CPU; starting
    // up costs ~0.01 s), not while the pool is still starting.
    let busy = |pid: u32| {
        wait_for(Duration::from_secs(60), || {
            proc_stat(pid)
                .is_some_and(|s| s.cpu_ticks >= 30)
                .then_some(())
        })
        .unwrap_or_else(|| panic!("evaluator {pid} never got busy"))
    };
    let victim1 = first[0];
    busy(victim1);
    signal(victim1, "-9");

    // Wait for the replacement, then kill the other original evaluator.
    let replaced = wait_for(Duration::from_secs(60), || {
        let c = evaluator_children(coordinator);
        (c.len() == 2 && !c.contains(&victim1)).then_some(c)
    })
    .expect("a replacement evaluator is started");
    let replacement = *replaced
        .iter()
        .find(|p| !first.contains(p))
        .expect("a new pid");
    busy(replacement);
    let victim2 = first[1];
    assert!(
        replaced.contains(&victim2),
        "the second evaluator {victim2} should still be running: {replaced:?}"
    );
    signal(victim2, "-9");

    let faulty = faulty.finish();
    let calm = calm.finish();
    assert_eq!(faulty.code, Some(0), "{faulty}");
    assert_eq!(calm.code, Some(0), "{calm}");
    for victim in [victim1, victim2] {
        assert!(
            faulty.stderr.contains(&format!("(pid {victim}) died")),
            "the pool did not report the death of {victim}:\n{faulty}"
        );
    }
    let s = faulty.summary();
    assert_eq!(s["finished"], true, "{s}");
    assert_eq!(s["lost_evaluations"], 0, "{s}");
    assert!(
        s["retried_evaluations"].as_u64().is_some_and(|n| n > 0),
        "no job of a killed evaluator was retried: {s}"
    );
    assert_eq!(s["evaluations"], 2 * 4 * 3, "{s}");
    assert_eq!(calm.summary()["retried_evaluations"], 0);
    assert_eq!(
        front(&faulty_dir),
        front(&calm_dir),
        "front.json with faults differs from the run without"
    );
    let _ = std::fs::remove_dir_all(&root);
}
