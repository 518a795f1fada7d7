//! The runs of a comparison, read back from their directories (config.toml
//! and evaluations.csv), and the checks that make them comparable: one task,
//! one evaluation budget, every run finished.
//!
//! A directory with `external.toml` in place of config.toml holds a run of
//! another program on a benchmark problem (pymoo's NSGA-II, written by
//! scripts/pymoo_nsga2.py): its algorithm's name, task, gene count, seed,
//! population and generations, and an evaluations.csv with the columns
//! generation, evaluation, status and the task's objectives (no genes). It
//! is compared as this project's runs are, from its evaluations.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use hoap_tasks::{TaskDescription, TaskKind, TaskSpec, TaskTables, ZdtOptions};

use crate::figures::{EvaluationRow, read_evaluations};
use crate::run::session::read_run_config;

/// The file that marks a run of another program.
pub(super) const EXTERNAL_FILE: &str = "external.toml";

/// This project's algorithms, in the order of every table; other
/// programs' (external runs) follow, by name.
const OWN_ALGORITHMS: [&str; 3] = ["ga", "moga", "nsga2"];

/// The sort key of an algorithm's name: this project's first, in their
/// order, then the others by name.
pub(super) fn algorithm_order(name: &str) -> (usize, String) {
    let own = OWN_ALGORITHMS.iter().position(|&a| a == name);
    (own.unwrap_or(OWN_ALGORITHMS.len()), name.to_string())
}

/// `external.toml`: a finished run of another program.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExternalRun {
    /// Its name in the tables (`pymoo-nsga2`): lower-case letters, digits
    /// and `-`, none of this project's algorithms.
    algorithm: String,
    task: TaskKind,
    seed: u64,
    /// Individuals per generation.
    population: usize,
    /// Generations after the initial one.
    generations: usize,
    /// The run's CPU and wall seconds, as the program measured them.
    cpu_s: Option<f64>,
    wall_s: Option<f64>,
    /// The program and its version.
    software: Option<String>,
    #[serde(default)]
    zdt: ZdtOptions,
}

/// One finished run, as the comparison uses it.
#[derive(Clone, Debug)]
pub struct ComparedRun {
    pub dir: PathBuf,
    /// Its algorithm's name: config.toml's (`ga`, `moga`, `nsga2`) or an
    /// external run's (`pymoo-nsga2`).
    pub algorithm: String,
    pub seed: u64,
    /// Individuals per generation (all islands).
    pub individuals: usize,
    /// Generations after the first.
    pub generations: usize,
    /// The CPU and wall seconds an external run reports, and its program
    /// (none for this project's runs).
    pub cpu_s: Option<f64>,
    pub wall_s: Option<f64>,
    pub software: Option<String>,
    /// Whether it is another program's run (external.toml).
    pub external: bool,
    pub task: TaskSpec,
    pub description: TaskDescription,
    /// Its evaluations in the order they were numbered.
    pub rows: Vec<EvaluationRow>,
}

impl ComparedRun {
    /// Reads the configuration of the run in `dir` (its evaluations come
    /// with [`ComparedRun::read_evaluations`]); an error names the file at fault.
    fn open(dir: &Path) -> Result<ComparedRun, String> {
        if dir.join(EXTERNAL_FILE).exists() {
            return Self::open_external(dir);
        }
        let (config, _) = read_run_config(dir).map_err(|e| e.to_string())?;
        let task = config
            .build_task()
            .map_err(|e| format!("{}: {e}", dir.join("config.toml").display()))?;
        let description = task.describe();
        Ok(ComparedRun {
            dir: dir.to_path_buf(),
            algorithm: config.algorithm.name().to_string(),
            seed: config.seed,
            individuals: config.islands * config.population,
            generations: config.generations,
            cpu_s: None,
            wall_s: None,
            software: None,
            external: false,
            task,
            description,
            rows: Vec::new(),
        })
    }

    /// Reads `dir/external.toml`; an error names the file and the field.
    fn open_external(dir: &Path) -> Result<ComparedRun, String> {
        let path = dir.join(EXTERNAL_FILE);
        let fail = |what: String| format!("{}: {what}", path.display());
        let text = std::fs::read_to_string(&path).map_err(|e| fail(e.to_string()))?;
        let run: ExternalRun = toml::from_str(&text).map_err(|e| fail(e.to_string()))?;
        let name_ok = !run.algorithm.is_empty()
            && run
                .algorithm
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-');
        if !name_ok || OWN_ALGORITHMS.contains(&run.algorithm.as_str()) {
            return Err(fail(format!(
                "algorithm {:?}: give another program's algorithm a name of lower-case \
                 letters, digits and '-' that is none of {}",
                run.algorithm,
                OWN_ALGORITHMS.join(", ")
            )));
        }
        if matches!(run.task, TaskKind::Kick | TaskKind::Sit | TaskKind::Dance) {
            return Err(fail(format!(
                "task {}: an external run must be of a benchmark problem (zdt1-zdt4, zdt6, dtlz2)",
                run.task.name()
            )));
        }
        if run.population == 0 {
            return Err(fail("population: must be at least 1".into()));
        }
        for (field, value) in [("cpu_s", run.cpu_s), ("wall_s", run.wall_s)] {
            if let Some(v) = value.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(fail(format!(
                    "{field} {v}: must be a number of seconds >= 0"
                )));
            }
        }
        let tables = TaskTables {
            zdt: run.zdt,
            ..TaskTables::default()
        };
        tables.validate(run.task).map_err(|e| fail(e.to_string()))?;
        let task = TaskSpec::build(run.task, &tables).map_err(|e| fail(e.to_string()))?;
        let description = task.describe();
        Ok(ComparedRun {
            dir: dir.to_path_buf(),
            algorithm: run.algorithm,
            seed: run.seed,
            individuals: run.population,
            generations: run.generations,
            cpu_s: run.cpu_s,
            wall_s: run.wall_s,
            software: run.software,
            external: true,
            task,
            description,
            rows: Vec::new(),
        })
    }

    /// Reads evaluations.csv, in evaluation order; refuses an unfinished run.
    fn read_evaluations(&mut self) -> Result<(), String> {
        let dir = &self.dir;
        let path = dir.join("evaluations.csv");
        let mut rows = if self.external {
            // Another program's evaluations carry no genes.
            let mut columns = self.description.clone();
            columns.gene_names.clear();
            read_evaluations(&path, &columns)?
        } else {
            read_evaluations(&path, &self.description)?
        };
        rows.sort_by_key(|r| r.evaluation);
        let done = rows.iter().map(|r| r.generation).max();
        if self.external && done == Some(self.generations) {
            let wanted = (self.generations + 1) * self.individuals;
            if rows.len() != wanted {
                return Err(format!(
                    "{}: {} evaluations, but {} says {} generations after the first of {}: \
                     {wanted} expected",
                    path.display(),
                    rows.len(),
                    EXTERNAL_FILE,
                    self.generations,
                    self.individuals
                ));
            }
        }
        if done != Some(self.generations) && self.external {
            return Err(format!(
                "{}: the run is not finished ({} of {} generations in evaluations.csv); \
                 run it again (scripts/pymoo_nsga2.py)",
                path.display(),
                done.map_or("none".to_string(), |g| (g + 1).to_string()),
                self.generations + 1,
            ));
        }
        if done != Some(self.generations) {
            return Err(format!(
                "{}: the run is not finished ({} of {} generations in evaluations.csv); \
                 finish it with `hoap-evo resume {}`",
                dir.display(),
                done.map_or("none".to_string(), |g| (g + 1).to_string()),
                self.generations + 1,
                dir.display()
            ));
        }
        self.rows = rows;
        Ok(())
    }

    /// Its algorithm's name, as config.toml writes it (`ga`, `moga`,
    /// `nsga2`) or external.toml (`pymoo-nsga2`).
    pub fn algorithm(&self) -> &str {
        &self.algorithm
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Individuals per generation (all islands) and generations after the first.
    pub fn budget(&self) -> (usize, usize) {
        (self.individuals, self.generations)
    }

    /// Its name in the report: `<algorithm> seed <seed>`.
    pub fn label(&self) -> String {
        format!("{} seed {}", self.algorithm(), self.seed())
    }
}

/// `dirs` grouped by the task of their runs (one group per task and task
/// settings, in the order each first appears), from their config.toml alone.
pub fn group_by_task(dirs: &[PathBuf]) -> Result<Vec<Vec<PathBuf>>, String> {
    if dirs.is_empty() {
        return Err("no run directories to compare".into());
    }
    let mut groups: Vec<(u64, String, Vec<PathBuf>)> = Vec::new();
    for dir in dirs {
        let run = ComparedRun::open(dir)?;
        let hash = run.task.hash();
        let name = run.description.name.clone();
        if let Some(other) = groups.iter().find(|g| g.0 != hash && g.1 == name) {
            return Err(format!(
                "{} and {} are runs of {name} with different settings (see their config.toml); \
                 the runs of one problem must share them",
                other.2[0].display(),
                dir.display()
            ));
        }
        match groups.iter_mut().find(|g| g.0 == hash) {
            Some(g) => g.2.push(dir.clone()),
            None => groups.push((hash, name, vec![dir.clone()])),
        }
    }
    Ok(groups.into_iter().map(|g| g.2).collect())
}

/// Reads `dirs` and refuses runs that cannot be compared: of different
/// tasks (or task settings), of different budgets, two runs of one
/// algorithm with one seed, or an unfinished run.
pub fn load_runs(dirs: &[PathBuf]) -> Result<Vec<ComparedRun>, String> {
    if dirs.is_empty() {
        return Err("no run directories to compare".into());
    }
    let mut runs: Vec<ComparedRun> = dirs
        .iter()
        .map(|d| ComparedRun::open(d))
        .collect::<Result<_, _>>()?;
    let first = &runs[0];
    for run in &runs[1..] {
        if run.task.hash() != first.task.hash() {
            return Err(format!(
                "{} and {} are runs of different tasks ({} and {}, or the same task with \
                 other settings: see their config.toml); only runs of one task can be compared",
                first.dir.display(),
                run.dir.display(),
                first.description.name,
                run.description.name
            ));
        }
        if run.budget() != first.budget() {
            let (a, b) = (first.budget(), run.budget());
            return Err(format!(
                "{} and {} have different evaluation budgets ({} individuals for {} generations \
                 against {} for {}); only runs of one budget can be compared",
                first.dir.display(),
                run.dir.display(),
                a.0,
                a.1,
                b.0,
                b.1
            ));
        }
    }
    for (i, a) in runs.iter().enumerate() {
        if let Some(b) = runs[..i]
            .iter()
            .find(|b| b.algorithm() == a.algorithm() && b.seed() == a.seed())
        {
            return Err(format!(
                "{} and {} are both {}: give each algorithm and seed once",
                b.dir.display(),
                a.dir.display(),
                a.label()
            ));
        }
    }
    for run in &mut runs {
        run.read_evaluations()?;
    }
    Ok(runs)
}
