//! End to end: two runs on the process pool at once on one machine (issue 5).
//! Both complete with the front they have alone, and neither sees the other's
//! services: different run ids, private iceoryx2 roots holding only their
//! own services, shared memory under their own prefix. (ZDT1: the pool's
//! isolation does not depend on the task, and its cheap evaluations make
//! many round trips in a few seconds.)

use std::time::{Duration, Instant};

use hoap_tests::{
    Background, PoolRun, RunFlags, describe, evaluator_children, files_below, front, hoap_evo,
    output, pool_run_of, scratch_dir, shm_files,
};

/// A ZDT1 NSGA-II run of 250 generations.
fn zdt(seed: u64, backend: &str) -> RunFlags<'_> {
    RunFlags {
        task: "zdt1",
        algorithm: "nsga2",
        islands: 2,
        population: 20,
        generations: 250,
        seed,
        backend,
        evaluators: 2,
    }
}

/// What one run's pool looked like at a moment when both runs were live.
#[derive(Debug)]
struct Seen {
    runs: Vec<PoolRun>,
    files: Vec<String>,
    service_names: Vec<String>,
    shm: usize,
}

fn look(coordinator: u32) -> Option<Seen> {
    let children = evaluator_children(coordinator);
    let runs: Vec<PoolRun> = children.iter().filter_map(|&p| pool_run_of(p)).collect();
    let root = runs.first()?.iceoryx2_root.clone();
    let files = files_below(&root);
    let service_names = files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "service"))
        .filter_map(|f| std::fs::read_to_string(f).ok())
        .filter_map(|text| {
            let line = text.lines().find(|l| l.starts_with("service_name"))?;
            Some(line.split('"').nth(1)?.to_string())
        })
        .collect();
    Some(Seen {
        shm: shm_files(&runs[0].run_id).len(),
        files: files
            .iter()
            .filter_map(|f| Some(f.file_name()?.to_string_lossy().into_owned()))
            .collect(),
        service_names,
        runs,
    })
}

#[test]
fn two_runs_at_once_complete_alone_and_never_meet() {
    let root = scratch_dir("isolation");
    let (a_dir, b_dir) = (root.join("a"), root.join("b"));
    let a = Background::start(&zdt(1, "processes").args(&a_dir), &root, "a");
    let b = Background::start(&zdt(2, "processes").args(&b_dir), &root, "b");

    // Watch both pools until a moment when both are live.
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut both = None;
    while both.is_none() && Instant::now() < deadline {
        if let (Some(sa), Some(sb)) = (look(a.pid()), look(b.pid()))
            && !sa.service_names.is_empty()
            && !sb.service_names.is_empty()
        {
            both = Some((sa, sb));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let a = a.finish();
    let b = b.finish();
    assert_eq!(a.code, Some(0), "{a}");
    assert_eq!(b.code, Some(0), "{b}");
    let (sa, sb) = both.expect("the two runs were never live at the same time");

    let (ra, rb) = (&sa.runs[0], &sb.runs[0]);
    assert_ne!(ra.run_id, rb.run_id);
    assert_ne!(ra.dir, rb.dir);
    for (seen, own, other) in [(&sa, ra, rb), (&sb, rb, ra)] {
        // Every evaluator of a run belongs to that run.
        assert!(seen.runs.iter().all(|r| r == own), "{seen:?}");
        let own_prefix = format!("hoap_{}_", own.run_id);
        let other_prefix = format!("hoap_{}_", other.run_id);
        for f in &seen.files {
            assert!(
                f.starts_with(&own_prefix) && !f.starts_with(&other_prefix),
                "{f} in the iceoryx2 root of run {}",
                own.run_id
            );
        }
        let own_services = format!("hoap-evo/{}/", own.run_id);
        for name in &seen.service_names {
            assert!(
                name.starts_with(&own_services),
                "service {name} seen by run {}",
                own.run_id
            );
        }
        assert!(seen.shm > 0, "run {} had no shared memory", own.run_id);
    }

    // Both finished with the front they have alone (threads: no pool at all).
    let (a_alone, b_alone) = (root.join("a-alone"), root.join("b-alone"));
    for (seed, dir) in [(1, &a_alone), (2, &b_alone)] {
        let o = output(hoap_evo().args(zdt(seed, "threads").args(dir)));
        assert!(o.status.success(), "{}", describe(&o));
    }
    assert_eq!(front(&a_dir), front(&a_alone), "run a");
    assert_eq!(front(&b_dir), front(&b_alone), "run b");
    // Different seeds, different fronts: results crossing over would show.
    assert_ne!(a.summary()["front"], b.summary()["front"]);
    for s in [a.summary(), b.summary()] {
        assert_eq!(s["lost_evaluations"], 0, "{s}");
        assert_eq!(s["retried_evaluations"], 0, "{s}");
    }
    let _ = std::fs::remove_dir_all(&root);
}
