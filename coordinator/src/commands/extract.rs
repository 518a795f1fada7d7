//! `hoap-evo extract DIR (--member K | --best) --out FILE`: a front member of
//! a run (from front.json) or its best individual (from evaluations.csv) as a
//! motion file that `evaluate`, `export`, `view` and a run's base motion take
//! (kick, dance), or, for a sit run, whose genomes are joint-space splines and
//! not keyframe motions, as a sit genome file (`NAME.genes.toml`, the format
//! of the run's `best.genes.toml`) that `evaluate --task sit` and
//! `sit-figures` take. A member of a group dance (`[dance] group`) is a
//! group file at FILE with its dance beside it (`NAME.motion.toml`).

use std::path::Path;

use anyhow::anyhow;
use hoap_tasks::{SitTask, TaskSpec};

use super::run::build_task;
use super::{Context, print_json};
use crate::cli::ExtractArgs;
use crate::error::{Failure, ResultExt};
use crate::figures::{best_per_generation, read_evaluations};
use crate::run::session;

pub(crate) fn run(args: &ExtractArgs, ctx: Context) -> Result<(), Failure> {
    let (config, _) = session::read_run_config(&args.dir).input()?;
    let task = build_task(&config)?;
    if matches!(task, TaskSpec::Sit(_)) {
        require_genes_name(&args.out)?;
    }
    let (genes, which) = match args.member {
        Some(k) => (member_genes(args, k)?, format!("front member {k}")),
        None => {
            let path = args.dir.join("evaluations.csv");
            let rows = read_evaluations(&path, &task.describe())
                .map_err(|e| Failure::Input(anyhow!(e)))?;
            let Some(&(_, best)) = best_per_generation(&rows).last() else {
                return Err(Failure::Input(anyhow!(
                    "{}: no individual of the run stood",
                    path.display()
                )));
            };
            let which = format!("the best individual (evaluation {})", rows[best].evaluation);
            (rows[best].genes.clone(), which)
        }
    };
    let text = match &task {
        TaskSpec::Sit(sit) => sit_genes_text(sit, &genes, &which)?,
        _ => motion_text(args, &task, &genes, &which)?,
    };
    let write = |path: &Path, text: &str| {
        std::fs::write(path, text)
            .map_err(|e| Failure::Input(anyhow!("--out {}: {e}", path.display())))
    };
    // A group dance's member is a group file, with the dance beside it.
    let group_motion = match &task {
        TaskSpec::Dance(d) => d.group.as_ref().map(|g| (g, motion_beside(&args.out))),
        _ => None,
    };
    match &group_motion {
        Some((group, (motion_path, motion_name))) => {
            write(motion_path, &text)?;
            let mut group = (*group).clone();
            for m in &mut group.members {
                m.motion_file = motion_name.clone();
            }
            write(&args.out, &group.to_toml_string())?;
        }
        None => write(&args.out, &text)?,
    }
    if ctx.json {
        return print_json(&serde_json::json!({
            "run_dir": args.dir.display().to_string(),
            "extracted": which,
            "out": args.out.display().to_string(),
            "motion_out": group_motion.map(|(_, (p, _))| p.display().to_string()),
        }));
    }
    println!(
        "wrote {which} of {} to {}",
        args.dir.display(),
        args.out.display()
    );
    Ok(())
}

/// Where a group file's motion goes: NAME.motion.toml beside NAME.toml
/// (its path, and its name as the group file refers to it).
fn motion_beside(out: &Path) -> (std::path::PathBuf, String) {
    let stem = out
        .file_stem()
        .map_or_else(|| "group".into(), |s| s.to_string_lossy().into_owned());
    let name = format!("{stem}.motion.toml");
    (out.with_file_name(&name), name)
}

/// The motion file of `genes`, for the tasks whose genomes are motions.
fn motion_text(
    args: &ExtractArgs,
    task: &TaskSpec,
    genes: &[f64],
    which: &str,
) -> Result<String, Failure> {
    let motion = task
        .motion_of(genes)
        .ok_or_else(|| {
            Failure::Input(anyhow!(
                "{}: a {} run; its genomes are not keyframe motions",
                args.dir.display(),
                task.describe().name
            ))
        })?
        .map_err(|r| Failure::Input(anyhow!("{which}: its genes do not decode ({r:?})")))?;
    Ok(motion.to_toml_string())
}

/// The sit genome file of `genes`, with the servos the run used.
fn sit_genes_text(sit: &SitTask, genes: &[f64], which: &str) -> Result<String, Failure> {
    if !SitTask::genes_ok(genes) {
        return Err(Failure::Input(anyhow!(
            "{which}: its {} genes are not a sit genome (8 genes in [0, 1])",
            genes.len()
        )));
    }
    Ok(sit.genes_toml(genes))
}

/// A sit genome file must be named `NAME.genes.toml`: `evaluate` and
/// `sit-figures` tell it from a motion file by that ending.
fn require_genes_name(out: &Path) -> Result<(), Failure> {
    if crate::figures::sit::is_genes_file(out) {
        return Ok(());
    }
    Err(Failure::Input(anyhow!(
        "--out {}: a sit run's individuals are sit genomes, not motions; name the file          NAME.genes.toml (evaluate --task sit and sit-figures recognise it by that ending)",
        out.display()
    )))
}

/// The genes of front member `k` of the run's front.json.
fn member_genes(args: &ExtractArgs, k: usize) -> Result<Vec<f64>, Failure> {
    let path = args.dir.join("front.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Failure::Input(anyhow!(
            "{}: {e} (is the run finished? front.json is written at its end)",
            path.display()
        ))
    })?;
    let file: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Failure::Input(anyhow!("{}: {e}", path.display())))?;
    let front = file["front"]
        .as_array()
        .ok_or_else(|| Failure::Input(anyhow!("{}: no front", path.display())))?;
    let member = front.get(k).ok_or_else(|| {
        Failure::Input(anyhow!(
            "--member {k}: the front of {} has {} members (0 to {})",
            path.display(),
            front.len(),
            front.len().saturating_sub(1)
        ))
    })?;
    member["genes"]
        .as_array()
        .and_then(|g| g.iter().map(|v| v.as_f64()).collect::<Option<Vec<f64>>>())
        .ok_or_else(|| Failure::Input(anyhow!("{}: member {k} has no genes", path.display())))
}
