//! `hoap-evo figures DIR [--out OUT]`: the paper's figures of a kick run
//! (Figs. 17-20) or of a sit run (Figs. 15 and 16, from DIR/best.genes.toml:
//! see `sit_figures`).

use super::run::build_task;
use super::{Context, print_json, writable_dir};
use crate::cli::FiguresArgs;
use crate::error::{Failure, ResultExt};
use crate::figures::kick_figures;
use crate::run::session;

pub(crate) fn run(args: &FiguresArgs, ctx: Context) -> Result<(), Failure> {
    let (config, _) = session::read_run_config(&args.dir).input()?;
    let task = build_task(&config)?;
    let out = args.out.clone().unwrap_or_else(|| args.dir.join("figures"));
    writable_dir(&out, "--out")?;
    if let hoap_tasks::TaskSpec::Sit(_) = task {
        return super::sit_figures::draw(&args.dir.join("best.genes.toml"), &out, 6, ctx);
    }
    tracing::info!("simulating the two individuals shown and drawing the figures");
    let figures =
        kick_figures(&args.dir, &task, &out).map_err(|e| Failure::Input(anyhow::anyhow!(e)))?;
    if ctx.json {
        return print_json(&figures);
    }
    for (what, s) in [
        ("generation-0 best", &figures.first),
        ("final best", &figures.last),
    ] {
        println!(
            "{what:18} generation {:3}  r {:.3} m (again: {:.3} m, {})  Vmax {:.3} m/s  fitness {:.4}  tracking {:.4} rad  toe {:.2} planned, {:.2} simulated m/s",
            s.generation,
            s.ball_distance_m,
            s.resimulated_ball_distance_m,
            s.resimulated_status,
            s.chest_vmax_mps,
            s.fitness,
            s.max_tracking_error_rad,
            s.toe_speed_planned_mps,
            s.toe_speed_simulated_mps,
        );
    }
    println!("r grew {:.1}x", figures.distance_ratio);
    for f in &figures.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}
