//! The mapping between an [`Evaluation`] and a wire [`Reply`], both ways, and
//! the task file that carries the run's task to every evaluator.
//!
//! Objectives, metrics and per-robot values travel as counted prefixes of
//! fixed arrays, in the orders the task's description names; a reply whose
//! counts exceed the arrays, or disagree with the task, does not decode.
//!
//! Status: `Ok`; `Lethal` with the [`LethalReason`] code as `reason`; `Fell`
//! with `fell_at_s`; `Error` with the [`ErrorKind`] code as `reason`. A
//! lethal genome's [`LethalDetail`] rides in the `lethal_*` fields.
//!
//! The task file: the 8 bytes `HOAPTASK`, the wire version as u32
//! little-endian, then the task's own encoding (`TaskSpec::encode()`).

use std::path::Path;

use crate::{
    LETHAL_DETAIL, MAX_METRICS, MAX_OBJECTIVES, MAX_ROBOTS, MAX_VALUES_PER_ROBOT, RefusalCode,
    Reply, StatusCode, WIRE_VERSION,
};

use hoap_evaluation::{ErrorKind, Evaluation, LethalDetail, LethalReason, Status};

/// The per-robot values as (robots, values per robot, flat array), or `None`
/// past the bounds or when the robots report different counts.
fn robots_to_wire(
    robots: &[Vec<f64>],
) -> Option<(u32, u32, [f64; MAX_ROBOTS * MAX_VALUES_PER_ROBOT])> {
    let per = robots.first().map_or(0, Vec::len);
    if robots.len() > MAX_ROBOTS
        || per > MAX_VALUES_PER_ROBOT
        || robots.iter().any(|r| r.len() != per)
    {
        return None;
    }
    let mut flat = [0.0; MAX_ROBOTS * MAX_VALUES_PER_ROBOT];
    for (r, values) in robots.iter().enumerate() {
        flat[r * per..(r + 1) * per].copy_from_slice(values);
    }
    Some((robots.len() as u32, per as u32, flat))
}

/// The lethal detail as (flags, joint, robots, time, value, limit).
fn detail_to_wire(d: &Option<LethalDetail>) -> (u32, u32, [u32; 2], f64, f64, f64) {
    let Some(d) = d else {
        return (0, 0, [0, 0], 0.0, 0.0, 0.0);
    };
    let mut flags = LETHAL_DETAIL[0];
    if d.joint.is_some() {
        flags |= LETHAL_DETAIL[1];
    }
    if d.at_s.is_some() {
        flags |= LETHAL_DETAIL[2];
    }
    if d.robots.is_some() {
        flags |= LETHAL_DETAIL[3];
    }
    (
        flags,
        d.joint.unwrap_or(0),
        d.robots.unwrap_or([0, 0]),
        d.at_s.unwrap_or(0.0),
        d.value,
        d.limit,
    )
}

fn detail_from_wire(r: &Reply) -> Option<LethalDetail> {
    (r.lethal_flags & LETHAL_DETAIL[0] != 0).then(|| LethalDetail {
        joint: (r.lethal_flags & LETHAL_DETAIL[1] != 0).then_some(r.lethal_joint),
        at_s: (r.lethal_flags & LETHAL_DETAIL[2] != 0).then_some(r.lethal_at_s),
        value: r.lethal_value,
        limit: r.lethal_limit,
        robots: (r.lethal_flags & LETHAL_DETAIL[3] != 0).then_some(r.lethal_robots),
    })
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
/// more objectives, metrics or robots' values than the reply holds (a task bug).
pub fn reply_for(
    job_id: u64,
    task_hash: u64,
    evaluator_id: u32,
    evaluation: &Evaluation,
    eval_time_s: f64,
) -> Option<Reply> {
    if evaluation.objectives.len() > MAX_OBJECTIVES || evaluation.metrics.len() > MAX_METRICS {
        return None;
    }
    let (robot_count, values_per_robot, robot_values) = robots_to_wire(&evaluation.robots)?;
    let (status, reason, fell_at_s) = status_to_wire(&evaluation.status);
    let (lethal_flags, lethal_joint, lethal_robots, lethal_at_s, lethal_value, lethal_limit) =
        detail_to_wire(&evaluation.lethal);
    let mut objectives = [0.0; MAX_OBJECTIVES];
    objectives[..evaluation.objectives.len()].copy_from_slice(&evaluation.objectives);
    let mut metrics = [0.0; MAX_METRICS];
    metrics[..evaluation.metrics.len()].copy_from_slice(&evaluation.metrics);
    Some(Reply {
        job_id,
        task_hash,
        evaluator_id,
        status: status as u32,
        reason,
        objective_count: evaluation.objectives.len() as u32,
        metric_count: evaluation.metrics.len() as u32,
        robot_count,
        values_per_robot,
        lethal_flags,
        lethal_joint,
        lethal_robots,
        fell_at_s,
        lethal_at_s,
        lethal_value,
        lethal_limit,
        objectives,
        metrics,
        robot_values,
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
        metric_count: 0,
        robot_count: 0,
        values_per_robot: 0,
        lethal_flags: 0,
        lethal_joint: 0,
        lethal_robots: [0, 0],
        fell_at_s: 0.0,
        lethal_at_s: 0.0,
        lethal_value: 0.0,
        lethal_limit: 0.0,
        objectives: [0.0; MAX_OBJECTIVES],
        metrics: [0.0; MAX_METRICS],
        robot_values: [0.0; MAX_ROBOTS * MAX_VALUES_PER_ROBOT],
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
    #[error("{what}: {got} where at most {max} fit")]
    TooMany {
        what: &'static str,
        got: u32,
        max: usize,
    },
    #[error("a non-finite number in the fall time, objectives, metrics or robots' values")]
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
    let too_many = |what, got: u32, max| ReplyError::TooMany { what, got, max };
    if objective_count > MAX_OBJECTIVES {
        return Err(too_many(
            "objectives",
            objective_count as u32,
            MAX_OBJECTIVES,
        ));
    }
    let metric_count = reply.metric_count as usize;
    if metric_count > MAX_METRICS {
        return Err(too_many("metrics", reply.metric_count, MAX_METRICS));
    }
    let (robots, per) = (reply.robot_count as usize, reply.values_per_robot as usize);
    if robots > MAX_ROBOTS {
        return Err(too_many("robots", reply.robot_count, MAX_ROBOTS));
    }
    if per > MAX_VALUES_PER_ROBOT {
        return Err(too_many(
            "values per robot",
            reply.values_per_robot,
            MAX_VALUES_PER_ROBOT,
        ));
    }
    let objectives = reply.objectives[..objective_count].to_vec();
    let metrics = reply.metrics[..metric_count].to_vec();
    let robot_values: Vec<Vec<f64>> = (0..robots)
        .map(|r| reply.robot_values[r * per..(r + 1) * per].to_vec())
        .collect();
    let lethal = detail_from_wire(reply);
    let finite = reply.fell_at_s.is_finite()
        && objectives.iter().all(|v| v.is_finite())
        && metrics.iter().all(|v| v.is_finite())
        && robot_values.iter().flatten().all(|v| v.is_finite())
        && lethal.is_none_or(|d| {
            d.value.is_finite() && d.limit.is_finite() && d.at_s.is_none_or(f64::is_finite)
        });
    if !finite {
        return Err(ReplyError::NonFinite);
    }
    Ok(Evaluation {
        status,
        lethal,
        objectives,
        metrics,
        robots: robot_values,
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
        let lethal = matches!(status, Status::Lethal(_)).then_some(LethalDetail {
            joint: Some(7),
            at_s: Some(1.64),
            value: 20.6,
            limit: 5.0,
            robots: Some([0, 2]),
        });
        Evaluation {
            status,
            lethal,
            objectives: vec![1.5, -2.0],
            metrics: (1..=11).map(f64::from).collect(),
            robots: vec![
                vec![0.5, 1.0, 2.0],
                vec![0.25, 3.0, 4.0],
                vec![1.0, 5.0, 6.0],
            ],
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
    fn the_bounds_hold_at_their_limits_and_refuse_past_them() {
        let mut e = sample(Status::Ok);
        e.objectives = vec![0.5; MAX_OBJECTIVES];
        e.metrics = (0..MAX_METRICS).map(|i| i as f64).collect();
        e.robots = (0..MAX_ROBOTS)
            .map(|r| {
                (0..MAX_VALUES_PER_ROBOT)
                    .map(|v| (r * 100 + v) as f64)
                    .collect()
            })
            .collect();
        let reply = reply_for(1, 2, 3, &e, 0.0).unwrap();
        assert_eq!(evaluation_from_reply(&reply, MAX_OBJECTIVES).unwrap(), e);
        let mut over = e.clone();
        over.metrics.push(1.0);
        assert!(reply_for(1, 2, 3, &over, 0.0).is_none());
        let mut over = e.clone();
        over.robots.push(vec![0.0; MAX_VALUES_PER_ROBOT]);
        assert!(reply_for(1, 2, 3, &over, 0.0).is_none());
        let mut ragged = e.clone();
        ragged.robots[1].pop();
        assert!(reply_for(1, 2, 3, &ragged, 0.0).is_none());
        let mut r = reply;
        r.metric_count = MAX_METRICS as u32 + 1;
        assert!(matches!(
            evaluation_from_reply(&r, MAX_OBJECTIVES),
            Err(ReplyError::TooMany {
                what: "metrics",
                ..
            })
        ));
        let mut r = reply;
        r.robot_count = u32::MAX;
        assert!(evaluation_from_reply(&r, MAX_OBJECTIVES).is_err());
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
        let mut r = good;
        r.robot_values[1] = f64::INFINITY;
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
