//! Comparing runs (`hoap-evo compare`, `hoap-evo benchmark`): GA against
//! MOGA against NSGA-II over seeds and problems, from the runs' directories
//! alone (config.toml and evaluations.csv). Every measure is taken at one
//! evaluation count for every run of a problem; the spread over seeds is the
//! median and the interquartile range; each pair of algorithms gets a
//! two-sided Mann–Whitney U test and the Vargha–Delaney effect size. The
//! report of a problem is report.json, report.md and SVG figures: the
//! paper's Fig. 21 and Fig. 17 over seeds, the hypervolume against
//! evaluations, and for sit runs Fig. 16. Over problems (and for one), the
//! suite: per indicator (hypervolume, IGD+) median [IQR], rank-sum tests
//! against a control with Holm's adjustment and +/−/≈, the Friedman test with
//! Holm's post-hoc tests and Nemenyi's CD (suite.json, suite.md, suite.tex,
//! CD plots, boxplots). Knows nothing of how the runs were searched or evaluated.

mod distributions;
mod friedman;
mod holm;
mod igd;
mod markdown;
mod measures;
mod plots;
mod ranksum;
mod report;
mod runs;
mod sit;
mod stats;
mod suite;
mod suite_plots;
mod suite_tables;
mod verdict;

use std::path::{Path, PathBuf};

use serde::Serialize;

pub use distributions::{chi_square_sf, f_sf, normal_sf};
pub use friedman::{
    Friedman, PostHoc, friedman, holm_against_control, nemenyi_cd, nemenyi_q, problem_ranks,
};
pub use holm::holm;
pub use igd::igd_plus;
pub use measures::{GenerationBest, best_per_generation_of, hypervolume, nondominated};
pub use plots::{hypervolume_counts, plane_points};
pub use ranksum::{RankSum, rank_sum};
pub use report::{ATTAINMENT_FRACTIONS, Measure, PairTest, Report, RunEntry, compare};
pub use runs::{ComparedRun, group_by_task, load_runs};
pub use sit::SitBest;
pub use stats::{Method, Spread, UTest, mann_whitney, quantile};
pub use suite::{ALPHA, Cell, FRIEDMAN_POWER_NOTE, IndicatorTable, Suite, SuitePostHoc, suite};
pub use verdict::{Verdict, tally};

/// How runs are compared; every field has a default.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CompareOptions {
    /// The algorithm every other is tested against (default: nsga2 if
    /// compared, else the first algorithm).
    pub control: Option<String>,
    /// Every measure over each run's first this many evaluations (default:
    /// the least any run made); a run with fewer is refused.
    pub budget: Option<usize>,
    /// First-objective values at which the best second objective is compared,
    /// fixed before the runs (default: [`ATTAINMENT_FRACTIONS`] of the way to
    /// the weakest run's best); runs of one task only.
    pub thresholds: Option<Vec<f64>>,
}

/// What `compare` wrote.
#[derive(Clone, Debug, Serialize)]
pub struct Written {
    /// The report of the only problem compared (several: in `problems`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub report: Option<Report>,
    /// With several problems, the report of each (written into `OUT/<task>/`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub problems: Vec<Report>,
    /// The comparison over the problems (for one problem too).
    pub suite: Suite,
    /// Fig. 16 of sit runs.
    pub sit: Vec<SitBest>,
    pub files: Vec<PathBuf>,
}

impl Written {
    /// Every problem's report.
    pub fn reports(&self) -> impl Iterator<Item = &Report> {
        self.report.iter().chain(&self.problems)
    }
}

/// The control when none is given: nsga2 if compared, else the first algorithm.
fn default_control(reports: &[Report]) -> String {
    let all: Vec<&String> = reports.iter().flat_map(|r| &r.algorithms).collect();
    if all.iter().any(|a| *a == "nsga2") {
        "nsga2".into()
    } else {
        all.first().map_or("nsga2".into(), |a| a.to_string())
    }
}

/// Writes `text` into `out/name`.
fn write_file(out: &Path, name: &str, text: String) -> Result<PathBuf, String> {
    let path = out.join(name);
    std::fs::write(&path, text).map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    Ok(path)
}

/// Compares the runs in `dirs` and writes the report into `out` (which
/// exists): runs of one task as that problem's report; runs of several
/// tasks, each task's into `out/<task>/`. The suite (over the problems,
/// against the control) goes into `out`.
pub fn write_report(
    dirs: &[PathBuf],
    out: &Path,
    options: &CompareOptions,
) -> Result<Written, String> {
    let groups = group_by_task(dirs)?;
    if options.thresholds.is_some() && groups.len() > 1 {
        return Err(format!(
            "--thresholds: the runs are of {} tasks; thresholds are values of one task's \
             first objective, so give the runs of one task",
            groups.len()
        ));
    }
    let mut reports = Vec::new();
    let mut sit = Vec::new();
    let mut files = Vec::new();
    let several = groups.len() > 1;
    for group in &groups {
        let runs = load_runs(group)?;
        let dir = if several {
            let dir = out.join(&runs[0].description.name);
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
            dir
        } else {
            out.to_path_buf()
        };
        let (report, mut problem_sit, problem_files) =
            write_problem(&runs, options, &dir, several)?;
        sit.append(&mut problem_sit);
        files.extend(problem_files);
        reports.push(report);
    }
    let control = options
        .control
        .clone()
        .unwrap_or_else(|| default_control(&reports));
    let suite = suite(&reports, &control)?;
    files.extend(write_suite(&suite, &reports, out)?);
    let (report, problems) = if several {
        (None, reports)
    } else {
        (reports.pop(), Vec::new())
    };
    files.push(out.join("report.json"));
    let written = Written {
        report,
        problems,
        suite,
        sit,
        files,
    };
    let json = serde_json::to_string_pretty(&written).map_err(|e| e.to_string())?;
    write_file(out, "report.json", json + "\n")?;
    Ok(written)
}

/// The suite's files: suite.md, suite.tex, suite.json, a CD plot per
/// indicator with a Friedman test, boxplots per indicator.
fn write_suite(suite: &Suite, reports: &[Report], out: &Path) -> Result<Vec<PathBuf>, String> {
    let mut figures: Vec<(String, String)> = Vec::new();
    for table in &suite.indicators {
        if table.friedman.is_some() && table.nemenyi_cd.is_some() {
            let name = format!("cd_{}.svg", table.name);
            suite_plots::cd_svg(&out.join(&name), suite, table)?;
            figures.push((
                format!(
                    "{}: Nemenyi critical-difference diagram of the Friedman ranks",
                    table.label
                ),
                name,
            ));
        }
        let name = format!("boxplots_{}.svg", table.name);
        suite_plots::boxplots_svg(&out.join(&name), suite, reports, table)?;
        figures.push((
            format!("{}: boxplots per problem over seeds", table.label),
            name,
        ));
    }
    let mut files: Vec<PathBuf> = figures.iter().map(|f| out.join(&f.1)).collect();
    files.push(write_file(
        out,
        "suite.md",
        suite_tables::markdown(suite, &figures),
    )?);
    files.push(write_file(out, "suite.tex", suite_tables::latex(suite))?);
    let json = serde_json::to_string_pretty(suite).map_err(|e| e.to_string())?;
    files.push(write_file(out, "suite.json", json + "\n")?);
    Ok(files)
}

/// One problem's report, its figures and report.md in `out`, and with
/// `own_json` its report.json (else the whole comparison's is there).
fn write_problem(
    runs: &[ComparedRun],
    options: &CompareOptions,
    out: &Path,
    own_json: bool,
) -> Result<(Report, Vec<SitBest>, Vec<PathBuf>), String> {
    let report = compare(runs, options)?;
    let upto = report.common_evaluations;
    let algorithms = &report.algorithms;
    let mut figures: Vec<(String, String)> = Vec::new();
    if runs[0].description.objectives.len() >= 2 {
        plots::objectives_svg(&out.join("fig21_objectives.svg"), runs, algorithms, upto)?;
        figures.push((
            "Fig. 21: the GA's best individual per generation and the Pareto fronts".into(),
            "fig21_objectives.svg".into(),
        ));
    }
    plots::progress_svg(&out.join("fig17_progress.svg"), runs, algorithms)?;
    figures.push((
        "Fig. 17: the best individual per generation, median and interquartile band over seeds"
            .into(),
        "fig17_progress.svg".into(),
    ));
    if runs[0].description.has_hypervolume {
        plots::hypervolume_svg(&out.join("hypervolume.svg"), runs, algorithms, upto)?;
        figures.push((
            "Hypervolume against evaluations, median and interquartile band over seeds".into(),
            "hypervolume.svg".into(),
        ));
    }
    let sit = if matches!(runs[0].task, hoap_tasks::TaskSpec::Sit(_)) {
        sit::fig16(runs, algorithms, upto, out)?
    } else {
        Vec::new()
    };
    let sit_section = (!sit.is_empty()).then(|| sit::section(&sit));
    let mut files: Vec<PathBuf> = figures.iter().map(|f| out.join(&f.1)).collect();
    files.extend(sit.iter().filter_map(|b| b.figure.clone()));
    let md = markdown::render(&report, &figures, sit_section.as_deref());
    files.push(write_file(out, "report.md", md)?);
    if !own_json {
        return Ok((report, sit, files));
    }
    #[derive(Serialize)]
    struct ProblemJson<'a> {
        report: &'a Report,
        sit: &'a [SitBest],
    }
    let json = serde_json::to_string_pretty(&ProblemJson {
        report: &report,
        sit: &sit,
    })
    .map_err(|e| e.to_string())?;
    files.push(write_file(out, "report.json", json + "\n")?);
    Ok((report, sit, files))
}
