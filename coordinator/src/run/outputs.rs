//! The run directory's files: config.toml (as run), generations.csv (rewritten
//! after every generation from the checkpointed record), and at the end
//! front.json, front.csv, best.motion.toml (tasks whose genomes are motions),
//! best.genes.toml (the sit task, whose genome is joint keyframes: see `crate::figures::sit`)
//! and the plots; plus the
//! `--json` summary. front.json is deterministic: only results (genes,
//! objectives, status, metrics), no timings, floats in serde_json's shortest
//! round-trip form.

use std::fs;
use std::path::Path;

use std::collections::BTreeMap;

use hoap_evaluation::{LethalReason, Status};
use serde::Serialize;

use super::RunError;
use super::observer::{Observer, Outcome, RunContext};
use super::plots;
use super::record::{GenerationRow, RunRecord};
use crate::search::front_hypervolume;
use crate::search::{GenerationReport, Individual, Problem, Search};

pub(crate) const CONFIG_FILE: &str = "config.toml";

fn write(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), RunError> {
    fs::write(path, contents).map_err(|source| RunError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `config.toml` (the configuration as run).
pub(crate) fn write_config(dir: &Path, toml_text: &str) -> Result<(), RunError> {
    write(&dir.join(CONFIG_FILE), toml_text)
}

/// One member of the final front.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub(crate) struct FrontEntry {
    pub genes: Vec<f64>,
    pub objectives: Vec<f64>,
    pub status: Status,
    /// The task's metrics by name.
    pub metrics: BTreeMap<String, f64>,
}

/// Contents of front.json.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub(crate) struct FrontFile {
    pub task: String,
    pub algorithm: String,
    pub seed: u64,
    pub generations: usize,
    pub evaluations: u64,
    pub objectives: Vec<String>,
    /// The genes' names, in gene order.
    pub gene_names: Vec<String>,
    /// The metrics' names, in the task's order (front.csv's columns).
    pub metric_names: Vec<String>,
    /// The scalar fitness's formula, for tasks that have one.
    pub fitness_formula: Option<String>,
    /// The hypervolume's reference point: each objective's worst value still counted.
    pub hypervolume_reference: Vec<f64>,
    /// Hypervolume of the front (reference: `hypervolume_reference`), if defined.
    pub hypervolume: Option<f64>,
    pub front: Vec<FrontEntry>,
}

/// The final front, sorted by objective.
pub(crate) fn front_file(ctx: &RunContext, search: &dyn Search) -> FrontFile {
    let front = search.archive().sorted();
    let description = ctx.task.describe();
    let metric_names: Vec<String> = description.metrics.iter().map(|m| m.name.clone()).collect();
    FrontFile {
        task: ctx.problem.task.clone(),
        algorithm: ctx.config.algorithm.name().to_string(),
        seed: ctx.config.seed,
        generations: search.generation().unwrap_or(0),
        evaluations: search.evaluations(),
        objectives: ctx
            .problem
            .objectives
            .iter()
            .map(|o| o.name.clone())
            .collect(),
        gene_names: description.gene_names,
        fitness_formula: ctx.problem.fitness.as_ref().map(|f| f.formula.clone()),
        hypervolume_reference: ctx.problem.objectives.iter().map(|o| o.reference).collect(),
        hypervolume: ctx
            .problem
            .has_hypervolume
            .then(|| front_hypervolume(&front)),
        front: front
            .iter()
            .map(|i| FrontEntry {
                genes: i.genes.clone(),
                objectives: i.evaluation.objectives.clone(),
                status: i.evaluation.status,
                metrics: metric_names
                    .iter()
                    .cloned()
                    .zip(i.evaluation.metrics.iter().copied())
                    .collect(),
            })
            .collect(),
        metric_names,
    }
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// A table (with its header, if any) written with the csv crate (quoting as
/// needed) into a string.
fn csv_table(header: Option<Vec<String>>, rows: impl Iterator<Item = Vec<String>>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let written = header
        .into_iter()
        .chain(rows)
        .try_for_each(|r| w.write_record(&r));
    let bytes = written
        .and_then(|()| w.into_inner().map_err(|e| e.into_error().into()))
        .expect("writing CSV into memory cannot fail");
    String::from_utf8(bytes).expect("the cells are UTF-8")
}

/// `lethal_ik_unreachable` for `LethalReason::IkUnreachable`.
fn lethal_column(reason: LethalReason) -> String {
    let mut name = String::from("lethal");
    for c in format!("{reason:?}").chars() {
        if c.is_uppercase() {
            name.push('_');
        }
        name.push(c.to_ascii_lowercase());
    }
    name
}

/// generations.csv from the record, a row per generation and island: the
/// counters, the island's best fitness and the task's headlines (their own
/// columns), the island's hypervolume, the status counts, the evaluation
/// rate; then the run's best individual so far (its fitness and headline
/// quantities: `best_so_far_ball_distance_m`), each objective's mean and
/// sample standard deviation over the island's feasible evaluations of the
/// generation, the whole run's archive hypervolume, and the lethal
/// evaluations by reason.
pub(crate) fn generations_csv(problem: &Problem, record: &RunRecord) -> String {
    csv_table(
        Some(generations_header(problem)),
        record
            .rows
            .iter()
            .map(|r| generation_cells(problem, record, r)),
    )
}

/// generations.csv's column names.
fn generations_header(problem: &Problem) -> Vec<String> {
    let mut header: Vec<String> = ["generation", "island", "evaluations", "best_fitness"]
        .map(String::from)
        .to_vec();
    header.extend(problem.headlines.iter().map(|h| h.column.clone()));
    header.extend(
        [
            "hypervolume",
            "feasible",
            "lethal",
            "fallen",
            "errors",
            "evaluations_per_s",
            "evaluators",
        ]
        .map(String::from),
    );
    header.push("best_so_far_fitness".into());
    header.extend(
        problem
            .headlines
            .iter()
            .map(|h| format!("best_so_far_{}", h.key)),
    );
    for o in &problem.objectives {
        header.push(format!("{}_mean", o.name));
        header.push(format!("{}_sd", o.name));
    }
    header.push("archive_hypervolume".into());
    header.extend(LethalReason::ALL.into_iter().map(lethal_column));
    header
}

/// The cells of one row of generations.csv.
fn generation_cells(problem: &Problem, record: &RunRecord, r: &GenerationRow) -> Vec<String> {
    let per_headline = |v: &[Option<f64>]| {
        (0..problem.headlines.len())
            .map(|i| opt(v.get(i).copied().flatten()))
            .collect::<Vec<_>>()
    };
    let mut cells = vec![
        r.generation.to_string(),
        r.island.to_string(),
        r.evaluations.to_string(),
        opt(r.best_fitness),
    ];
    cells.extend(per_headline(&r.headlines));
    cells.extend([
        opt(r.hypervolume),
        r.feasible.to_string(),
        r.lethal.to_string(),
        r.fallen.to_string(),
        r.errors.to_string(),
        format!("{:.1}", r.evaluations_per_s),
        r.evaluators.map_or(String::new(), |n| n.to_string()),
    ]);
    cells.push(opt(r.best_so_far_fitness));
    cells.extend(per_headline(&r.best_so_far));
    for k in 0..problem.objective_count() {
        cells.push(opt(r.objective_mean.get(k).copied().flatten()));
        cells.push(opt(r.objective_sd.get(k).copied().flatten()));
    }
    // The whole run's archive, one value per generation.
    cells.push(opt(record
        .archive_hypervolume
        .get(r.generation)
        .copied()
        .flatten()));
    cells.extend(
        (0..LethalReason::ALL.len())
            .map(|i| r.lethal_by_reason.get(i).map_or(0, |n| *n).to_string()),
    );
    cells
}

fn status_name(s: &Status) -> String {
    match s {
        Status::Ok => "ok".into(),
        Status::Lethal(r) => format!("lethal:{r:?}"),
        Status::Fell { at_s } => format!("fell:{at_s}"),
        Status::Error(e) => format!("error:{e:?}"),
    }
}

/// front.csv: one row per front member: status, objectives, the task's
/// metrics, genes (by name); every column once.
pub(crate) fn front_csv(file: &FrontFile) -> String {
    let genes = file.front.first().map_or(0, |e| e.genes.len());
    let mut header = vec!["status".to_string()];
    header.extend(file.objectives.iter().cloned());
    header.extend(file.metric_names.iter().cloned());
    header.extend(file.gene_names.iter().take(genes).cloned());
    let rows = file.front.iter().map(|e| {
        let mut cells = vec![status_name(&e.status)];
        cells.extend(e.objectives.iter().map(|v| v.to_string()));
        cells.extend(
            file.metric_names
                .iter()
                .map(|n| e.metrics.get(n).map_or(String::new(), f64::to_string)),
        );
        cells.extend(e.genes.iter().map(|v| v.to_string()));
        cells
    });
    csv_table(Some(header), rows)
}

/// The `--json` summary of a run.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub run_dir: String,
    pub task: String,
    pub algorithm: String,
    pub finished: bool,
    pub generations: usize,
    pub evaluations: u64,
    pub wall_s: f64,
    /// The best individual by scalar fitness: its fitness and its value of
    /// each headline, by the headline's key (`ball_distance_m`).
    pub best: serde_json::Map<String, serde_json::Value>,
    pub hypervolume: Option<f64>,
    /// The hypervolume's reference point (raw objective values).
    pub hypervolume_reference: Vec<f64>,
    /// The scalar fitness's formula, for tasks that have one.
    pub fitness_formula: Option<String>,
    /// Objective vectors of the front, sorted.
    pub front: Vec<Vec<f64>>,
    pub lost_evaluations: u64,
    pub retried_evaluations: u64,
    /// Each host's part in the whole run, the local host first.
    pub hosts: Vec<HostTotal>,
    /// The joint limits the plans were held to (`[limits] joints`: `hoap1`,
    /// or `none`, the paper's unlimited planner); absent for a benchmark task.
    pub limits: Option<&'static str>,
}

/// One host's part in a whole run (the sum of its [`HostRow`](super::record::HostRow)s).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HostTotal {
    pub host: String,
    /// Jobs its evaluators answered.
    pub evaluations: usize,
    /// The most evaluators it had in service at the end of a batch.
    pub most_evaluators: usize,
}

/// Each host's part in the whole run, in the order hosts first appear (the
/// local host first in every batch).
fn host_totals(record: &RunRecord) -> Vec<HostTotal> {
    let mut totals: Vec<HostTotal> = Vec::new();
    for row in record.hosts.iter().flatten() {
        let i = match totals.iter().position(|t| t.host == row.host) {
            Some(i) => i,
            None => {
                totals.push(HostTotal {
                    host: row.host.clone(),
                    evaluations: 0,
                    most_evaluators: 0,
                });
                totals.len() - 1
            }
        };
        totals[i].evaluations += row.evaluations;
        totals[i].most_evaluators = totals[i].most_evaluators.max(row.connected);
    }
    totals
}

pub(crate) fn summary(
    ctx: &RunContext,
    search: &dyn Search,
    record: &RunRecord,
    outcome: Outcome,
) -> Summary {
    let file = front_file(ctx, search);
    let mut best = serde_json::Map::new();
    let b: Option<&Individual> = record.best.as_ref();
    if ctx.problem.has_scalar_fitness() {
        let fitness = b.map(|b| b.fitness);
        best.insert("fitness".into(), fitness.into());
    }
    for h in &ctx.problem.headlines {
        best.insert(
            h.key.clone(),
            b.map(|b| h.quantity.of(&b.evaluation)).into(),
        );
    }
    Summary {
        run_dir: ctx.dir.display().to_string(),
        task: file.task.clone(),
        algorithm: file.algorithm.clone(),
        finished: outcome == Outcome::Finished,
        generations: file.generations,
        evaluations: file.evaluations,
        wall_s: record.wall_s,
        best,
        hypervolume: file.hypervolume,
        hypervolume_reference: file.hypervolume_reference.clone(),
        fitness_formula: file.fitness_formula.clone(),
        front: file.front.iter().map(|e| e.objectives.clone()).collect(),
        lost_evaluations: record.backend.lost_evaluations,
        retried_evaluations: record.backend.retried_evaluations,
        hosts: host_totals(record),
        // The robot tasks' plans are held to them.
        limits: ctx
            .task
            .nominal_robot()
            .map(|_| ctx.config.tasks.limits.joints.name()),
    }
}

/// Writes the run directory's tables and plots.
#[derive(Default)]
pub(crate) struct RunDirectory {
    /// Rows of the record in generations.csv, once this session wrote it whole.
    generations_written: Option<usize>,
}

impl RunDirectory {
    /// Brings generations.csv up to `record`: the whole file the first time
    /// in a session (a resumed run's file may lack the last generation, or
    /// be gone), then only the new rows, appended, so that a generation costs
    /// the same however many came before it.
    fn write_generations(&mut self, ctx: &RunContext, record: &RunRecord) -> Result<(), RunError> {
        let path = ctx.dir.join(GENERATIONS_FILE);
        match self.generations_written {
            None => write(&path, generations_csv(ctx.problem, record))?,
            Some(written) => {
                let rows = record.rows[written..]
                    .iter()
                    .map(|r| generation_cells(ctx.problem, record, r));
                append(&path, csv_table(None, rows))?;
            }
        }
        self.generations_written = Some(record.rows.len());
        Ok(())
    }
}

/// The run directory's table of generations.
const GENERATIONS_FILE: &str = "generations.csv";

/// Appends `contents` to the file at `path`.
fn append(path: &Path, contents: impl AsRef<[u8]>) -> Result<(), RunError> {
    use std::io::Write;
    let io = |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = fs::OpenOptions::new().append(true).open(path).map_err(io)?;
    file.write_all(contents.as_ref()).map_err(io)
}

impl Observer for RunDirectory {
    fn on_generation(
        &mut self,
        ctx: &RunContext,
        _search: &dyn Search,
        _report: &GenerationReport,
        record: &RunRecord,
    ) -> Result<(), RunError> {
        self.write_generations(ctx, record)
    }

    fn on_finish(
        &mut self,
        ctx: &RunContext,
        search: &dyn Search,
        record: &RunRecord,
        _: Outcome,
    ) -> Result<(), RunError> {
        self.write_generations(ctx, record)?;
        let file = front_file(ctx, search);
        let json = serde_json::to_string_pretty(&file).expect("a front is serialisable");
        write(&ctx.dir.join("front.json"), json + "\n")?;
        write(&ctx.dir.join("front.csv"), front_csv(&file))?;
        if let Some(best) = &record.best {
            let files = ctx.task.genome_files(&best.genes).map_err(|reason| {
                RunError::Output(format!("the best genome does not decode: {reason:?}"))
            })?;
            for file in files {
                write(&ctx.dir.join(format!("best.{}", file.suffix)), file.text)?;
            }
        }
        plots::fitness_svg(&ctx.dir.join("fitness.svg"), ctx.problem, record)
            .map_err(RunError::Output)?;
        let front = search.archive().sorted();
        let evaluated = crate::figures::read_evaluations(
            &ctx.dir.join(super::evaluations::FILE_NAME),
            &ctx.task.describe(),
        )
        .map_err(RunError::Output)?;
        plots::front_svg(&ctx.dir.join("front.svg"), ctx.problem, &evaluated, &front)
            .map_err(RunError::Output)?;
        Ok(())
    }
}
