//! `evaluations.csv`: one row per evaluation, written as the run goes.
//!
//! Columns: `generation`, `island`, `evaluation` (the evaluation's number in
//! the run, from 0), `status` (`ok`, `fell`, `lethal`, `error`), `reason`
//! (the lethal reason or error kind, the fall's time for a fall; empty when
//! ok; a lethal reason's data after it: `JointSpeed: joint 2 at 1.642 s,
//! 20.58 over 4.5`, the joint by its index in the robot's joint order), `fitness` (if the task has one), then the genes by name
//! (`k2.ankle_x`), the objectives by name, and the other metrics the task
//! measures (`TaskDescription::metrics`); a ZDT run has no robot columns.
//! A task scored on K robots (`[robots] count = K`) adds every robot's own
//! values, `robot0.ball_distance_m` ... `robot{K-1}.fell`
//! (`TaskDescription::robot_values`: each robot's objectives, then 1 if it
//! fell, else 0); the objective columns hold the aggregate.
//! Missing values (the objectives of a lethal genome) are empty cells.
//!
//! Rows are serialised by the `csv` crate, one generation at a time, flushed
//! and synced *before* that generation's checkpoint, whose record holds the
//! file's length then. A resumed run cuts the file back to that length, so
//! its rows are exactly a straight run's, whenever the first session ended.

use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom};
use std::path::{Path, PathBuf};

use hoap_evaluation::Status;
use hoap_tasks::TaskDescription;
use serde::Serialize;

use super::RunError;
use crate::search::{GenerationReport, Individual, Problem};

/// The file's name in the run directory.
pub(crate) const FILE_NAME: &str = "evaluations.csv";

/// One cell of a row.
#[derive(Serialize)]
#[serde(untagged)]
enum Cell<'a> {
    Count(u64),
    Text(&'a str),
    Owned(String),
    Number(Option<f64>),
}

/// The appending writer of a run's `evaluations.csv`.
pub(crate) struct EvaluationLog {
    path: PathBuf,
    file: File,
    columns: Columns,
}

/// What the columns are.
struct Columns {
    /// The task's gene, objective and metric names.
    task: TaskDescription,
    has_fitness: bool,
    /// Indices into `Evaluation::metrics` of the metric columns: every
    /// metric but the fitness, which has its own column.
    metric_columns: Vec<usize>,
}

/// Where the log stands, kept in the run record (and so in the checkpoint).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Deserialize, Serialize)]
pub struct LogPosition {
    /// Bytes of the file written so far (header included).
    pub bytes: u64,
    /// Rows written so far: the next row's `evaluation`.
    pub rows: u64,
}

impl EvaluationLog {
    /// Creates the file with its header (a fresh run) or reopens it at
    /// `position` (a resumed run), cutting off rows written after the checkpoint.
    pub(crate) fn open(
        dir: &Path,
        task: TaskDescription,
        problem: &Problem,
        position: Option<LogPosition>,
    ) -> Result<(EvaluationLog, LogPosition), RunError> {
        let path = dir.join(FILE_NAME);
        let io = |source| RunError::Io {
            path: path.clone(),
            source,
        };
        let has_fitness = problem.has_scalar_fitness();
        let fitness = task.fitness.as_ref().map(|f| f.metric);
        let metric_columns = (0..task.metrics.len())
            .filter(|&i| Some(i) != fitness)
            .collect();
        let file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(io)?;
        let mut log = EvaluationLog {
            path: path.clone(),
            file,
            columns: Columns {
                task,
                has_fitness,
                metric_columns,
            },
        };
        let position = match position {
            Some(p) => {
                let len = log.file.metadata().map_err(io)?.len();
                if len < p.bytes {
                    return Err(RunError::Output(format!(
                        "{}: {len} bytes, shorter than the {} its checkpoint recorded: rows were lost",
                        path.display(),
                        p.bytes
                    )));
                }
                log.file.set_len(p.bytes).map_err(io)?;
                p
            }
            None => {
                log.file.set_len(0).map_err(io)?;
                let header = log.columns.header();
                write(&mut log.file, &path, |w| w.write_record(&header))?;
                LogPosition {
                    bytes: log.file.metadata().map_err(io)?.len(),
                    rows: 0,
                }
            }
        };
        log.file.seek(SeekFrom::Start(position.bytes)).map_err(io)?;
        Ok((log, position))
    }
}

impl Columns {
    /// The column names.
    fn header(&self) -> Vec<String> {
        let mut names: Vec<String> = ["generation", "island", "evaluation", "status", "reason"]
            .map(String::from)
            .into();
        if self.has_fitness {
            names.push("fitness".into());
        }
        names.extend(self.task.gene_names.iter().cloned());
        names.extend(self.task.objectives.iter().map(|o| o.name.clone()));
        names.extend(
            self.metric_columns
                .iter()
                .map(|&i| self.task.metrics[i].name.clone()),
        );
        for k in 0..self.task.robot_count {
            names.extend(
                self.task
                    .robot_values
                    .iter()
                    .map(|v| format!("robot{k}.{}", v.name)),
            );
        }
        names
    }
}

impl EvaluationLog {
    /// Appends a generation's evaluations and syncs the file; the new position.
    pub(crate) fn append(
        &mut self,
        report: &GenerationReport,
        position: LogPosition,
    ) -> Result<LogPosition, RunError> {
        let mut rows = position.rows;
        let mut cells = Vec::new();
        let columns = &self.columns;
        write(&mut self.file, &self.path, |w| {
            for (island, ind) in &report.evaluated {
                cells.clear();
                row(&mut cells, report.generation, *island, rows, ind, columns);
                w.serialize(&cells)?;
                rows += 1;
            }
            Ok(())
        })?;
        let io = |source| RunError::Io {
            path: self.path.clone(),
            source,
        };
        self.file.sync_data().map_err(io)?;
        Ok(LogPosition {
            bytes: self.file.stream_position().map_err(io)?,
            rows,
        })
    }
}

/// Runs `f` on a csv writer over `file` (at `path`) and flushes it.
fn write(
    file: &mut File,
    path: &Path,
    f: impl FnOnce(&mut csv::Writer<&mut File>) -> csv::Result<()>,
) -> Result<(), RunError> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(file);
    let result = f(&mut w).and_then(|()| w.flush().map_err(csv::Error::from));
    drop(w);
    result.map_err(|e| RunError::Output(format!("{}: {e}", path.display())))
}

/// The cells of one evaluation's row.
fn row<'a>(
    cells: &mut Vec<Cell<'a>>,
    generation: usize,
    island: usize,
    evaluation: u64,
    ind: &'a Individual,
    log: &Columns,
) {
    let e = &ind.evaluation;
    let (status, reason) = status_cells(e);
    cells.push(Cell::Count(generation as u64));
    cells.push(Cell::Count(island as u64));
    cells.push(Cell::Count(evaluation));
    cells.push(Cell::Text(status));
    cells.push(Cell::Owned(reason));
    if log.has_fitness {
        cells.push(Cell::Number(Some(ind.fitness)));
    }
    cells.extend(ind.genes.iter().map(|&g| Cell::Number(Some(g))));
    let objective = |i: usize| e.objectives.get(i).copied().filter(|v| v.is_finite());
    cells.extend((0..log.task.objectives.len()).map(|i| {
        Cell::Number(
            if e.status.is_feasible() || matches!(e.status, Status::Fell { .. }) {
                objective(i)
            } else {
                None
            },
        )
    }));
    let simulated = matches!(e.status, Status::Ok | Status::Fell { .. });
    cells.extend(
        log.metric_columns
            .iter()
            .map(|&i| Cell::Number(e.metrics.get(i).copied().filter(|_| simulated))),
    );
    let values = log.task.robot_values.len();
    for k in 0..log.task.robot_count {
        let robot = e.robots.get(k).filter(|_| simulated);
        cells.extend((0..values).map(|i| Cell::Number(robot.and_then(|r| r.get(i).copied()))));
    }
}

/// The `status` and `reason` cells of an evaluation; a lethal reason with
/// data gives it: `JointSpeed: joint 2 at 1.642 s, 20.58 over 4.5`.
fn status_cells(e: &hoap_evaluation::Evaluation) -> (&'static str, String) {
    match e.status {
        Status::Ok => ("ok", String::new()),
        Status::Fell { at_s } => ("fell", format!("at {at_s:.3} s")),
        Status::Lethal(r) => {
            let mut reason = format!("{r:?}");
            if let Some(d) = e.lethal {
                reason.push(':');
                if let Some(j) = d.joint {
                    reason.push_str(&format!(" joint {j}"));
                }
                if let Some(t) = d.at_s {
                    reason.push_str(&format!(" at {t:.3} s,"));
                }
                reason.push_str(&format!(" {} over {}", d.value, d.limit));
            }
            ("lethal", reason)
        }
        Status::Error(k) => ("error", format!("{k:?}")),
    }
}
