//! The mapping between an [`Evaluation`] and a wire [`Reply`], both ways, and
//! the task file that carries the run's task to every evaluator.
//!
//! Metrics travel in this fixed order (`Reply::metrics[i]`):
//! 0 fitness, 1 ball_distance_m, 2 chest_vmax_mps, 3 max_tilt_rad,
//! 4 min_zmp_margin_m, 5 waist_box_distance_m, 6 max_zmp_error_m, 7 duration_s,
//! 8 max_tracking_error_rad, 9 toe_speed_planned_mps, 10 toe_speed_simulated_mps
//! (`Metrics::NAMES`).
//!
//! Status: `Ok`; `Lethal` with the [`LethalReason`] code as `reason`; `Fell`
//! with `fell_at_s`; `Error` with the [`ErrorKind`] code as `reason`.
//!
//! The task file: the 8 bytes `HOAPTASK`, the wire version as u32
//! little-endian, then the task's own encoding (`TaskSpec::encode()`).

use std::path::Path;

use crate::{MAX_OBJECTIVES, METRIC_COUNT, RefusalCode, Reply, StatusCode, WIRE_VERSION};

use hoap_evaluation::{ErrorKind, Evaluation, LethalReason, Metrics, Status};

// The wire holds exactly the metrics there are.
const _: () = assert!(METRIC_COUNT == Metrics::COUNT);

/// Metrics as the fixed-order array of a [`Reply`].
fn metrics_to_wire(m: &Metrics) -> [f64; METRIC_COUNT] {
    m.values()
}

/// The inverse of [`metrics_to_wire`].
fn metrics_from_wire(w: &[f64; METRIC_COUNT]) -> Metrics {
    Metrics::from_values(*w)
}

/// The status as (status code, reason, fell-at time).
fn status_to_wire(status: &Status) -> (StatusCode, u32, f64) {
    match *status {
        Status::Ok => (StatusCode::Ok, 0, 0.0),
        Status::Lethal(r) => (StatusCode::Lethal, r as u32, 0.0),
        Status::Fell { at_s } => (StatusCode::Fell, 0, at_s),
        Status::Error(k) => (StatusCode::Error, k as u32, 0.0),
    }
}

/// A reply carrying `evaluation` for `job_id`. `None` when the evaluation has
/// more objectives than [`MAX_OBJECTIVES`] (a task bug).
pub fn reply_for(
    job_id: u64,
    task_hash: u64,
    evaluator_id: u32,
    evaluation: &Evaluation,
    eval_time_s: f64,
) -> Option<Reply> {
    if evaluation.objectives.len() > MAX_OBJECTIVES {
        return None;
    }
    let (status, reason, fell_at_s) = status_to_wire(&evaluation.status);
    let mut objectives = [0.0; MAX_OBJECTIVES];
    objectives[..evaluation.objectives.len()].copy_from_slice(&evaluation.objectives);
    Some(Reply {
        job_id,
        task_hash,
        evaluator_id,
        status: status as u32,
        reason,
        objective_count: evaluation.objectives.len() as u32,
        fell_at_s,
        objectives,
        metrics: metrics_to_wire(&evaluation.metrics),
        sim_steps: evaluation.sim_steps,
        eval_time_s,
        eval_cpu_s: evaluation.cpu_s,
    })
}

/// A refusal of `job_id`.
pub fn refusal(job_id: u64, task_hash: u64, evaluator_id: u32, why: RefusalCode) -> Reply {
    Reply {
        job_id,
        task_hash,
        evaluator_id,
        status: StatusCode::Refused as u32,
        reason: why as u32,
        objective_count: 0,
        fell_at_s: 0.0,
        objectives: [0.0; MAX_OBJECTIVES],
        metrics: [0.0; METRIC_COUNT],
        sim_steps: 0,
        eval_time_s: 0.0,
        eval_cpu_s: 0.0,
    }
}

/// Why a reply does not decode into an evaluation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplyError {
    #[error("unknown status code {0}")]
    UnknownStatus(u32),
    #[error("unknown reason code {reason} for status {status:?}")]
    UnknownReason { status: StatusCode, reason: u32 },
    #[error("the evaluator refused the job: {0}")]
    Refused(String),
    #[error("{got} objectives where the task has {expected}")]
    ObjectiveCount { got: u32, expected: usize },
    #[error("a non-finite number in the fall time, objectives or metrics")]
    NonFinite,
}

/// Decodes a reply into the evaluation it carries. `objective_count` is the
/// task's number of objectives. `cpu_s` is the evaluator's measured CPU time.
pub fn evaluation_from_reply(
    reply: &Reply,
    objective_count: usize,
) -> Result<Evaluation, ReplyError> {
    let code = StatusCode::from_u32(reply.status).ok_or(ReplyError::UnknownStatus(reply.status))?;
    let unknown = || ReplyError::UnknownReason {
        status: code,
        reason: reply.reason,
    };
    let status = match code {
        StatusCode::Ok => Status::Ok,
        StatusCode::Lethal => {
            Status::Lethal(LethalReason::from_code(reply.reason).ok_or_else(unknown)?)
        }
        StatusCode::Fell => Status::Fell {
            at_s: reply.fell_at_s,
        },
        StatusCode::Error => Status::Error(ErrorKind::from_code(reply.reason).ok_or_else(unknown)?),
        StatusCode::Refused => {
            let why = RefusalCode::from_u32(reply.reason).ok_or_else(unknown)?;
            return Err(ReplyError::Refused(format!("{why:?}")));
        }
    };
    if reply.objective_count as usize != objective_count {
        return Err(ReplyError::ObjectiveCount {
            got: reply.objective_count,
            expected: objective_count,
        });
    }
    let objectives = reply.objectives[..objective_count].to_vec();
    let finite = reply.fell_at_s.is_finite()
        && objectives.iter().all(|v| v.is_finite())
        && reply.metrics.iter().all(|v| v.is_finite());
    if !finite {
        return Err(ReplyError::NonFinite);
    }
    Ok(Evaluation {
        status,
        objectives,
        metrics: metrics_from_wire(&reply.metrics),
        sim_steps: reply.sim_steps,
        cpu_s: reply.eval_cpu_s,
    })
}

const TASK_FILE_MAGIC: &[u8; 8] = b"HOAPTASK";

/// Why a task file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum TaskFileError {
    #[error("cannot read task file {path}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("task file {path} is not a hoap-evo task file (bad magic)")]
    Magic { path: String },
    #[error("task file {path} has wire version {found}, this evaluator speaks {expected}")]
    Version {
        path: String,
        found: u32,
        expected: u32,
    },
    #[error("task file {path}: the task spec does not decode: {message}")]
    Decode { path: String, message: String },
}

/// The bytes of a task file carrying `task` (the task's own encoding): what
/// the iceoryx2 evaluators read from the task file and remote evaluators
/// fetch over the network.
pub fn task_bytes(task: &[u8]) -> Vec<u8> {
    let mut bytes = TASK_FILE_MAGIC.to_vec();
    bytes.extend_from_slice(&WIRE_VERSION.to_le_bytes());
    bytes.extend_from_slice(task);
    bytes
}

/// Writes a task file carrying `task` at `path`.
pub fn write_task_file(path: &Path, task: &[u8]) -> std::io::Result<()> {
    std::fs::write(path, task_bytes(task))
}

/// Reads a task file written by [`write_task_file`] and decodes its payload
/// with `decode` (the task's own decoder).
pub fn read_task_file<T, E: std::fmt::Display>(
    path: &Path,
    decode: impl FnOnce(&[u8]) -> Result<T, E>,
) -> Result<T, TaskFileError> {
    let p = || path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| TaskFileError::Io { path: p(), source })?;
    decode_task_bytes(&bytes, &p(), decode)
}

/// Checks the framing of task bytes (see [`task_bytes`]) from `origin` (a
/// path, or where they were fetched from, for the error) and decodes their
/// payload with `decode`.
pub fn decode_task_bytes<T, E: std::fmt::Display>(
    bytes: &[u8],
    origin: &str,
    decode: impl FnOnce(&[u8]) -> Result<T, E>,
) -> Result<T, TaskFileError> {
    let p = || origin.to_string();
    if bytes.len() < 12 || &bytes[..8] != TASK_FILE_MAGIC {
        return Err(TaskFileError::Magic { path: p() });
    }
    let found = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if found != WIRE_VERSION {
        return Err(TaskFileError::Version {
            path: p(),
            found,
            expected: WIRE_VERSION,
        });
    }
    decode(&bytes[12..]).map_err(|e| TaskFileError::Decode {
        path: p(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(status: Status) -> Evaluation {
        Evaluation {
            status,
            objectives: vec![1.5, -2.0],
            metrics: Metrics {
                fitness: 1.0,
                ball_distance_m: 2.0,
                chest_vmax_mps: 3.0,
                max_tilt_rad: 4.0,
                min_zmp_margin_m: 5.0,
                waist_box_distance_m: 6.0,
                max_zmp_error_m: 7.0,
                duration_s: 8.0,
                max_tracking_error_rad: 9.0,
                toe_speed_planned_mps: 10.0,
                toe_speed_simulated_mps: 11.0,
            },
            sim_steps: 42,
            cpu_s: 0.25,
        }
    }

    #[test]
    fn every_status_round_trips() {
        let statuses = [
            Status::Ok,
            Status::Lethal(LethalReason::ZmpNotConverged),
            Status::Lethal(LethalReason::IkUnreachable),
            Status::Fell { at_s: 1.25 },
            Status::Error(ErrorKind::Exploded),
        ];
        for status in statuses {
            let e = sample(status);
            let reply = reply_for(3, 4, 5, &e, 0.25).unwrap();
            assert_eq!(evaluation_from_reply(&reply, 2).unwrap(), e);
        }
    }

    #[test]
    fn malformed_replies_are_refused() {
        let good = reply_for(3, 4, 5, &sample(Status::Ok), 0.0).unwrap();
        let mut r = good;
        r.status = 0;
        assert_eq!(
            evaluation_from_reply(&r, 2),
            Err(ReplyError::UnknownStatus(0))
        );
        let mut r = good;
        r.status = StatusCode::Lethal as u32;
        r.reason = 99;
        assert!(matches!(
            evaluation_from_reply(&r, 2),
            Err(ReplyError::UnknownReason { .. })
        ));
        assert!(matches!(
            evaluation_from_reply(&good, 3),
            Err(ReplyError::ObjectiveCount { .. })
        ));
        let mut r = good;
        r.metrics[3] = f64::NAN;
        assert_eq!(evaluation_from_reply(&r, 2), Err(ReplyError::NonFinite));
        let r = refusal(1, 2, 3, RefusalCode::WrongTask);
        assert!(matches!(
            evaluation_from_reply(&r, 2),
            Err(ReplyError::Refused(_))
        ));
    }

    #[test]
    fn task_file_round_trips_and_checks_its_header() {
        let dir = std::env::temp_dir().join(format!("hoap-wire-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("task.bin");
        let task = b"any task encoding".to_vec();
        let copy = |b: &[u8]| Ok::<_, std::convert::Infallible>(b.to_vec());
        write_task_file(&path, &task).unwrap();
        assert_eq!(read_task_file(&path, copy).unwrap(), task);
        let refuse = |_: &[u8]| Err::<(), _>("not a task");
        assert!(matches!(
            read_task_file(&path, refuse),
            Err(TaskFileError::Decode { message, .. }) if message == "not a task"
        ));
        let mut bytes = task_bytes(&task);
        bytes[8] ^= 0xff;
        std::fs::write(&path, &bytes).unwrap();
        assert!(matches!(
            read_task_file(&path, copy),
            Err(TaskFileError::Version { .. })
        ));
        std::fs::write(&path, b"nonsense").unwrap();
        assert!(matches!(
            read_task_file(&path, copy),
            Err(TaskFileError::Magic { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
