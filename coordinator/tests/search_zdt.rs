//! The search core on ZDT1-3 (30 genes) with the threads backend: NSGA-II
//! reaches the hypervolumes at reference (1, 1); MOGA's figures are
//! printed beside them (`cargo test --release -p hoap-coordinator --test
//! search_zdt -- --nocapture`); the same seed gives the same front.

use hoap_coordinator::backend::ThreadsBackend;
use hoap_coordinator::search::GaConfig;
use hoap_coordinator::search::MigrationConfig;
use hoap_coordinator::search::MogaConfig;
use hoap_coordinator::search::{self, AlgorithmKind, Problem, Search, SearchConfig};
use hoap_coordinator::search::{CrossoverConfig, MutationConfig};
use hoap_coordinator::search::{InitConfig, front_hypervolume};
use hoap_tasks::TaskSpec;
use hoap_tasks::{Zdt, ZdtTask};

fn config(
    algorithm: AlgorithmKind,
    islands: usize,
    population: usize,
    generations: usize,
    seed: u64,
) -> SearchConfig {
    SearchConfig {
        algorithm,
        islands,
        population,
        generations,
        seed,
        crossover: CrossoverConfig::default(),
        mutation: MutationConfig::default(),
        migration: MigrationConfig::default(),
        ga: GaConfig::default(),
        moga: MogaConfig::default(),
        init: InitConfig::default(),
        archive_capacity: 200,
    }
}

/// Runs to the end; returns (hypervolume of the final population, of the archive, the search).
fn run(problem: Zdt, config: SearchConfig) -> (f64, f64, Box<dyn Search>) {
    let task = TaskSpec::Zdt(ZdtTask { problem, genes: 30 });
    let p = Problem::new(task.describe()).unwrap();
    let mut backend = ThreadsBackend::new(task, 2).unwrap();
    let mut search = search::start(config, p, None).unwrap();
    while !search.is_finished() {
        search.step(&mut backend).unwrap();
    }
    let all: Vec<_> = search.islands().iter().flatten().cloned().collect();
    let population_hv = front_hypervolume(&all);
    let archive_hv = front_hypervolume(&search.archive().members);
    (population_hv, archive_hv, search)
}

fn nsga2_reaches(problem: Zdt, target: f64) {
    let (pop_hv, archive_hv, search) = run(problem, config(AlgorithmKind::Nsga2, 1, 100, 250, 1));
    let evaluations = search.evaluations();
    println!(
        "NSGA-II {problem:?}: population hv {pop_hv:.4}, archive hv {archive_hv:.4}, {evaluations} evaluations"
    );
    assert_eq!(evaluations, 100 * 251);
    assert!(
        pop_hv >= target,
        "NSGA-II on {problem:?}: hypervolume {pop_hv} < {target}"
    );
}

#[test]
fn nsga2_zdt1() {
    nsga2_reaches(Zdt::Zdt1, 0.655);
}

#[test]
fn nsga2_zdt2() {
    nsga2_reaches(Zdt::Zdt2, 0.322);
}

#[test]
fn nsga2_zdt3() {
    nsga2_reaches(Zdt::Zdt3, 1.025);
}

/// MOGA (population 100, 250 generations, roulette, no elitism: Fonseca and
/// Fleming's generational scheme) is reported, not held to NSGA-II's targets;
/// it must still get within 15 % of the true front's hypervolume.
#[test]
fn moga_figures() {
    for (problem, true_hv) in [
        (Zdt::Zdt1, 2.0 / 3.0),
        (Zdt::Zdt2, 1.0 / 3.0),
        (Zdt::Zdt3, 1.04442),
    ] {
        let (initial, _, _) = run(problem, config(AlgorithmKind::Moga, 1, 100, 0, 1));
        let (pop_hv, archive_hv, _) = run(problem, config(AlgorithmKind::Moga, 1, 100, 250, 1));
        println!(
            "MOGA {problem:?}: population hv {pop_hv:.4}, archive hv {archive_hv:.4} (true front {true_hv:.4}, initial {initial:.4})"
        );
        assert!(
            archive_hv >= 0.85 * true_hv,
            "MOGA on {problem:?}: archive hypervolume {archive_hv}"
        );
    }
}

#[test]
fn same_seed_same_front_and_islands_migrate() {
    let c = config(AlgorithmKind::Nsga2, 3, 20, 12, 42);
    let (_, _, a) = run(Zdt::Zdt1, c.clone());
    let (_, _, b) = run(Zdt::Zdt1, c.clone());
    assert_eq!(a.archive().sorted(), b.archive().sorted());
    assert_eq!(a.save(), b.save());
    let (_, _, other) = run(Zdt::Zdt1, SearchConfig { seed: 43, ..c });
    assert_ne!(a.archive().sorted(), other.archive().sorted());
}

#[test]
fn ga_on_zdt_is_refused() {
    let task = TaskSpec::Zdt(ZdtTask {
        problem: Zdt::Zdt1,
        genes: 30,
    });
    let p = Problem::new(task.describe()).unwrap();
    let err = search::start(config(AlgorithmKind::Ga, 1, 10, 1, 1), p, None)
        .err()
        .unwrap();
    assert!(err.to_string().contains("algorithm"), "{err}");
}

/// A backend scoring the scalar fitness 1 - |x - 0.3|^2 / n, with genomes
/// whose first gene is above 0.95 "falling" (infeasible) to exercise
/// constraint handling.
#[derive(Default)]
struct Sphere {
    /// Submitted genomes not yet evaluated, with their tickets.
    queued: Vec<(u64, Vec<f64>)>,
    next_ticket: u64,
}

fn sphere(g: &[f64]) -> hoap_tasks::Evaluation {
    use hoap_tasks::{Evaluation, Status};
    let d: f64 = g.iter().map(|x| (x - 0.3).powi(2)).sum::<f64>() / g.len() as f64;
    let fell = g[0] > 0.95;
    Evaluation {
        status: if fell {
            Status::Fell { at_s: 1.0 }
        } else {
            Status::Ok
        },
        objectives: vec![1.0 - d, d],
        // Metric 0: the fitness.
        metrics: vec![if fell { 0.0 } else { 1.0 - d }],
        ..Evaluation::ok(Vec::new())
    }
}

impl hoap_coordinator::backend::Backend for Sphere {
    fn submit(
        &mut self,
        genomes: Vec<Vec<f64>>,
    ) -> Result<u64, hoap_coordinator::backend::BackendError> {
        let first = self.next_ticket;
        for g in genomes {
            self.queued.push((self.next_ticket, g));
            self.next_ticket += 1;
        }
        Ok(first)
    }

    fn next_results(
        &mut self,
    ) -> Result<Vec<(u64, hoap_tasks::Evaluation)>, hoap_coordinator::backend::BackendError> {
        Ok(self
            .queued
            .drain(..)
            .map(|(ticket, g)| (ticket, sphere(&g)))
            .collect())
    }

    fn stats(&self) -> hoap_coordinator::backend::BackendStats {
        Default::default()
    }
}

#[test]
fn elitist_ga_improves_monotonically_on_a_scalar_fitness() {
    use hoap_tasks::{ObjectiveSpec, Sense};
    let problem = Problem {
        task: "sphere".into(),
        gene_count: 10,
        objectives: vec![
            ObjectiveSpec {
                name: "fitness".into(),
                sense: Sense::Maximise,
                reference: 0.0,
            },
            ObjectiveSpec {
                name: "d".into(),
                sense: Sense::Minimise,
                reference: 1.0,
            },
        ],
        fitness: Some(hoap_tasks::Fitness {
            formula: "1 - |x - 0.3|^2 / n".into(),
            metric: 0,
        }),
        headlines: Vec::new(),
        has_hypervolume: false,
    };
    let mut c = config(AlgorithmKind::Ga, 2, 20, 40, 3);
    c.crossover.operator = hoap_coordinator::search::CrossoverKind::Blx;
    c.mutation.operator = hoap_coordinator::search::MutationKind::Gaussian;
    let mut search = search::start(c, problem, None).unwrap();
    let mut backend = Sphere::default();
    let mut bests = Vec::new();
    while !search.is_finished() {
        let r = search.step(&mut backend).unwrap();
        bests.push(
            r.islands
                .iter()
                .filter_map(|s| s.best_fitness)
                .fold(f64::MIN, f64::max),
        );
    }
    assert!(
        bests.windows(2).all(|w| w[1] >= w[0]),
        "elitism lost the best: {bests:?}"
    );
    let (first, last) = (bests[0], *bests.last().unwrap());
    println!("GA sphere: best fitness {first:.4} -> {last:.4}");
    assert!(last > 0.999 && last > first, "{first} -> {last}");
    // Elites are not re-evaluated: 2 x 20 initial + 40 x 2 x 19 offspring.
    assert_eq!(search.evaluations(), 40 + 40 * 38);
}

/// A backend that answers one job per call, the newest first (the reverse
/// of submission), and notes at each submission how many submissions ago
/// the oldest job still out was submitted.
struct Newest {
    task: TaskSpec,
    /// Ticket, genes and the submission it came in.
    queued: Vec<(u64, Vec<f64>, usize)>,
    next_ticket: u64,
    oldest_out_at_submit: Vec<Option<usize>>,
}

impl hoap_coordinator::backend::Backend for Newest {
    fn submit(
        &mut self,
        genomes: Vec<Vec<f64>>,
    ) -> Result<u64, hoap_coordinator::backend::BackendError> {
        let submission = self.oldest_out_at_submit.len();
        let oldest = self.queued.iter().map(|q| q.2).min();
        self.oldest_out_at_submit
            .push(oldest.map(|s| submission - s));
        let first = self.next_ticket;
        for g in genomes {
            self.queued.push((self.next_ticket, g, submission));
            self.next_ticket += 1;
        }
        Ok(first)
    }

    fn next_results(
        &mut self,
    ) -> Result<Vec<(u64, hoap_tasks::Evaluation)>, hoap_coordinator::backend::BackendError> {
        Ok(self
            .queued
            .pop()
            .map(|(ticket, g, _)| (ticket, self.task.evaluate(&g)))
            .into_iter()
            .collect())
    }

    fn stats(&self) -> hoap_coordinator::backend::BackendStats {
        Default::default()
    }
}

/// Islands do not wait for each other: an island breeds its next generation
/// while another's offspring are still out (here the backend answers the
/// newest job first, so the island submitted last runs ahead), and the
/// search ends exactly as with the threads backend, migrations included.
/// Behind a barrier, the 4 islands would submit in rounds of 4, and a job
/// still out at a submission would be at most 3 submissions old.
#[test]
fn islands_breed_without_a_barrier_and_the_order_of_results_changes_nothing() {
    for algorithm in [AlgorithmKind::Nsga2, AlgorithmKind::Moga] {
        let mut c = config(algorithm, 4, 10, 12, 7);
        c.migration.interval = 3;
        let (_, _, in_order) = run(Zdt::Zdt2, c.clone());
        let task = TaskSpec::Zdt(ZdtTask {
            problem: Zdt::Zdt2,
            genes: 30,
        });
        let mut newest = Newest {
            task: task.clone(),
            queued: Vec::new(),
            next_ticket: 0,
            oldest_out_at_submit: Vec::new(),
        };
        let mut search = search::start(c, Problem::new(task.describe()).unwrap(), None).unwrap();
        while !search.is_finished() {
            search.step(&mut newest).unwrap();
        }
        assert_eq!(search.save(), in_order.save(), "{algorithm:?}");
        // 4 islands x 13 generations, each island's offspring one submission.
        assert_eq!(newest.oldest_out_at_submit.len(), 4 * 13);
        let ahead = newest
            .oldest_out_at_submit
            .iter()
            .filter(|age| age.is_some_and(|a| a > 3))
            .count();
        assert!(
            ahead >= 13,
            "{algorithm:?}: only {ahead} submissions ran ahead of an earlier generation: {:?}",
            newest.oldest_out_at_submit
        );
    }
}

/// A backend that says a stop was requested once it has returned
/// `stop_after` results, and counts the genomes submitted to it.
struct Stoppable {
    inner: ThreadsBackend,
    stop_after: Option<usize>,
    returned: usize,
    submitted: usize,
}

impl search::Backend for Stoppable {
    fn submit(&mut self, genomes: Vec<Vec<f64>>) -> Result<u64, search::BackendError> {
        self.submitted += genomes.len();
        self.inner.submit(genomes)
    }

    fn next_results(&mut self) -> Result<Vec<(u64, hoap_tasks::Evaluation)>, search::BackendError> {
        let arrived = self.inner.next_results()?;
        self.returned += arrived.len();
        Ok(arrived)
    }

    fn stop_requested(&self) -> bool {
        self.stop_after.is_some_and(|n| self.returned >= n)
    }

    fn stats(&self) -> search::BackendStats {
        self.inner.stats()
    }
}

/// Issue 30: a stop requested once generation 0's results are all in ends
/// the step in the ranking that breeds generation 1 (MOGA's ranking and
/// sharing, NSGA-II's sort): nothing of generation 1 is submitted. Started
/// again, the search ends on the front of a run never stopped.
#[test]
fn a_stop_request_ends_the_ranking_before_anything_is_submitted() {
    for algorithm in [AlgorithmKind::Moga, AlgorithmKind::Nsga2] {
        let task = TaskSpec::Zdt(ZdtTask {
            problem: Zdt::Zdt1,
            genes: 30,
        });
        let p = Problem::new(task.describe()).unwrap();
        let mut backend = Stoppable {
            inner: ThreadsBackend::new(task, 2).unwrap(),
            stop_after: Some(200),
            returned: 0,
            submitted: 0,
        };
        let mut s = search::start(config(algorithm, 1, 200, 5, 3), p, None).unwrap();
        let stopped = s.step(&mut backend);
        assert!(
            matches!(stopped, Err(search::BackendError::Interrupted)),
            "{algorithm:?}: not interrupted ({:?})",
            stopped.map(|r| r.generation)
        );
        assert_eq!(backend.returned, 200);
        assert_eq!(backend.submitted, 200, "{algorithm:?} bred generation 1");
        assert_eq!(s.generation(), None);
        backend.stop_after = None;
        while !s.is_finished() {
            s.step(&mut backend).unwrap();
        }
        let (_, _, straight) = run(Zdt::Zdt1, config(algorithm, 1, 200, 5, 3));
        assert_eq!(s.islands(), straight.islands(), "{algorithm:?}");
    }
}
