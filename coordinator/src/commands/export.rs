//! `hoap-evo export MOTION.toml --out DIR`: converts a motion file into a
//! balanced trajectory and writes the files of `hoap_pipeline::export`
//! (joints.csv with velocities and accelerations, waist.csv, zmp.csv,
//! trajectory.json, joint_trajectory.json). A motion file that cannot be read or
//! parsed, or a motion the pipeline finds infeasible, is bad input (exit 2);
//! with `--json` the verdict is printed on stdout either way.

use anyhow::anyhow;
use hoap_models::Robot;
use hoap_pipeline::export::{self, Provenance};
use hoap_pipeline::{Motion, PipelineSettings};
use serde::Serialize;

use super::{Context, print_json};
use crate::cli::ExportArgs;
use crate::error::{Failure, ResultExt};

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct ExportSummary {
    motion: String,
    feasible: bool,
    /// The lethal reason when infeasible.
    reason: Option<String>,
    detail: Option<String>,
    /// When the infeasibility was found [s].
    at_s: Option<f64>,
    frames: usize,
    duration_s: f64,
    iterations: usize,
    max_zmp_error_m: Option<f64>,
    min_support_margin_m: Option<f64>,
    /// CoM projection vs desired ZMP in the first/last frame (see the pipeline's balance docs).
    rest_zmp_offset_m: Option<f64>,
    out: Option<String>,
    /// The plan's worst joint speed and torque (feasible motions).
    #[serde(flatten)]
    planned: Option<super::PlannedLimits>,
    /// Why the plan is beyond the joints' speed or torque limits, if it is.
    over_limits: Option<String>,
}

pub(crate) fn run(args: &ExportArgs, ctx: Context) -> Result<(), Failure> {
    if super::group::is_group_file(&args.motion) {
        return super::group::export(args, ctx);
    }
    let motion = Motion::load(&args.motion).input()?;
    super::writable_dir(&args.out, "--out")?;
    let robot = Robot::hoap1();
    let name = args.motion.display().to_string();
    let result = hoap_pipeline::plan(&robot, &motion, &PipelineSettings::default());
    let plan = match result {
        Ok(plan) => plan,
        Err(infeasible) => {
            if ctx.json {
                print_json(&ExportSummary {
                    motion: name.clone(),
                    feasible: false,
                    reason: Some(format!("{:?}", infeasible.reason)),
                    detail: Some(infeasible.detail.clone()),
                    at_s: Some(infeasible.time_s),
                    frames: 0,
                    duration_s: motion.duration(),
                    iterations: 0,
                    max_zmp_error_m: None,
                    min_support_margin_m: None,
                    rest_zmp_offset_m: None,
                    out: None,
                    planned: None,
                    over_limits: None,
                })?;
            }
            return Err(Failure::Input(anyhow!(
                "{name}: the motion is infeasible: {infeasible}"
            )));
        }
    };
    let peaks = hoap_pipeline::dynamics::planned_peaks(&robot, &plan.trajectory);
    let planned = super::PlannedLimits::of(&peaks);
    let over_limits = over_limits(&planned);
    let report = plan.report;
    let frames = plan.trajectory.frames.len();
    // The summary of a feasible plan, written to `out` or not written.
    let summary = |out: Option<String>| ExportSummary {
        motion: name.clone(),
        feasible: true,
        reason: None,
        detail: None,
        at_s: None,
        frames,
        duration_s: plan.trajectory.duration(),
        iterations: report.iterations,
        max_zmp_error_m: Some(report.max_zmp_error_m),
        min_support_margin_m: Some(report.min_support_margin_m),
        rest_zmp_offset_m: Some(report.rest_zmp_offset_m),
        out,
        planned: Some(super::PlannedLimits::of(&peaks)),
        over_limits: over_limits.clone(),
    };
    if let (Some(why), false) = (&over_limits, args.over_limits) {
        if ctx.json {
            print_json(&summary(None))?;
        }
        return Err(Failure::Input(anyhow!(
            "{name}: the plan is beyond HOAP-1's limits: {why}; not written (--over-limits writes it anyway)"
        )));
    }
    let source = Provenance {
        motion: name.clone(),
        urdf: export::HOAP1_URDF_PATH.to_string(),
        over_limits: over_limits.clone(),
    };
    export::write_all(&args.out, &robot, &plan.trajectory, &source)
        .map_err(|e| anyhow!("{}: cannot write the export: {e}", args.out.display()))
        .internal()?;
    if ctx.json {
        print_json(&summary(Some(args.out.display().to_string())))?;
    } else {
        if let Some(why) = &over_limits {
            eprintln!("warning: {name}: written with --over-limits, beyond HOAP-1's limits: {why}");
        }
        println!(
            "{name}: feasible; {frames} frames ({:.3} s at {} ms); {} balance iterations; max ZMP error {:.3} mm; \
             min support margin {:.1} mm; {}; wrote {} to {}",
            plan.trajectory.duration(),
            plan.trajectory.dt * 1e3,
            report.iterations,
            report.max_zmp_error_m * 1e3,
            report.min_support_margin_m * 1e3,
            planned.line(),
            export::FILE_NAMES.join(", "),
            args.out.display()
        );
    }
    Ok(())
}

/// Why a plan asks a joint for more than the default `[limits]` allow (a
/// run's and a design's: `hoap1`, 90 % of the URDF's limits, so that a servo
/// can still catch up), naming the joint, the time, the value and the limit;
/// `None` within them.
pub(crate) fn over_limits(p: &super::PlannedLimits) -> Option<String> {
    let share = hoap_tasks::LimitsOptions::default()
        .joint_limits()
        .map_or(1.0, |l| l.share);
    let mut why = Vec::new();
    let allowed = p.joint_speed_limit_rad_s * share;
    if p.planned_max_joint_speed_rad_s > allowed {
        why.push(format!(
            "{} at {:.3} s moves at {:.2} rad/s, over the {allowed:.2} rad/s it may use ({} % of its {} rad/s)",
            p.planned_max_joint_speed_joint,
            p.planned_max_joint_speed_at_s,
            p.planned_max_joint_speed_rad_s,
            share * 100.0,
            p.joint_speed_limit_rad_s
        ));
    }
    let allowed = p.joint_torque_limit_nm * share;
    if p.planned_max_joint_torque_nm > allowed {
        why.push(format!(
            "{} at {:.3} s needs {:.2} N·m, over the {allowed:.2} N·m it may use ({} % of its {} N·m)",
            p.planned_max_joint_torque_joint,
            p.planned_max_joint_torque_at_s,
            p.planned_max_joint_torque_nm,
            share * 100.0,
            p.joint_torque_limit_nm
        ));
    }
    (!why.is_empty()).then(|| why.join("; "))
}
