//! Wire types and service names shared by the coordinator and its evaluators.
//!
//! Everything that crosses a process boundary lives here and nothing else:
//! `#[repr(C)]`, fixed-size, `ZeroCopySend` request and result types, the wire
//! version checked when an evaluator joins a run, and the iceoryx2 service
//! names (and iceoryx2 configuration) of a run, and ([`wire`]) the mapping of
//! an [`hoap_evaluation::Evaluation`] onto a [`Reply`] and back, used by both
//! sides. No physics, no search.
//!
//! # The service set of a run
//!
//! Every run has a run id (see [`validate_run_id`]); all of its iceoryx2
//! resources carry the prefix [`iceoryx2_prefix`] and live under a root
//! directory private to the run ([`run_config`]), so two runs on one machine
//! never meet. Its services (names, payloads, limits, and the ends each side
//! holds) are defined once, in [`services`].
//!
//! The coordinator's node is named [`COORDINATOR_NODE_NAME`]; an evaluator
//! that no longer finds it alive exits.
//!
//! # Over the network
//!
//! Remote evaluators (zenoh) use the same [`Request`], [`Reply`] and
//! [`Hello`], byte-encoded and framed with the wire version, under a run's
//! own key prefix and token: [`net`].

pub mod net;
pub mod services;
pub mod wire;

use iceoryx2::prelude::*;

/// Version of everything in this crate as it appears on the wire. Bump it on
/// any change of a wire type's layout or meaning, and the `vN` suffix of the
/// type names with it.
pub const WIRE_VERSION: u32 = 6;

/// Most genes a [`Request`] carries: a kick has 41, ZDT 30, a dance of three
/// robots about 90; 128 leaves room for a group of four.
pub const MAX_GENES: usize = 128;

/// Most objectives a [`Reply`] carries (DTLZ2 has 3).
pub const MAX_OBJECTIVES: usize = 8;

/// Most metrics a [`Reply`] carries; the task's description names them.
pub const MAX_METRICS: usize = 32;

/// Most robots of one scene whose values a [`Reply`] carries (a dance of
/// three, a robust evaluation on K = 8 individuals, with room).
pub const MAX_ROBOTS: usize = 16;

/// Most values per robot a [`Reply`] carries; the task's description names them.
pub const MAX_VALUES_PER_ROBOT: usize = 8;

/// Name of the coordinator's iceoryx2 node in every run.
pub const COORDINATOR_NODE_NAME: &str = "hoap-coordinator";

/// One evaluation job, coordinator to evaluator.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("hoap_evo.Request.v6")]
#[repr(C)]
pub struct Request {
    /// Unique within a run; a re-sent job gets a new id.
    pub job_id: u64,
    /// `TaskSpec::hash` of the task the genes belong to.
    pub task_hash: u64,
    /// Number of valid entries of `genes`.
    pub gene_count: u32,
    pub _reserved: u32,
    /// The genome; entries past `gene_count` are 0.
    pub genes: [f64; MAX_GENES],
}

impl Request {
    /// A request for `genes`, or `None` when there are more than [`MAX_GENES`].
    pub fn new(job_id: u64, task_hash: u64, genes: &[f64]) -> Option<Self> {
        if genes.len() > MAX_GENES {
            return None;
        }
        let mut all = [0.0; MAX_GENES];
        all[..genes.len()].copy_from_slice(genes);
        Some(Request {
            job_id,
            task_hash,
            gene_count: genes.len() as u32,
            _reserved: 0,
            genes: all,
        })
    }

    /// The valid genes, or `None` when `gene_count` is out of range.
    pub fn genes(&self) -> Option<&[f64]> {
        self.genes.get(..self.gene_count as usize)
    }
}

/// What the `status` field of a [`Reply`] says. 0 is never sent, so an
/// all-zero (uninitialised) reply is malformed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum StatusCode {
    /// Simulated to the end without falling.
    Ok = 1,
    /// Infeasible before simulation; `reason` is the evaluator's lethal-reason code.
    Lethal = 2,
    /// Fell; `fell_at_s` says when.
    Fell = 3,
    /// The evaluation failed; `reason` is the evaluator's error-kind code.
    Error = 4,
    /// The evaluator refused the request; `reason` is a [`RefusalCode`].
    Refused = 5,
}

impl StatusCode {
    pub fn from_u32(code: u32) -> Option<Self> {
        Some(match code {
            1 => StatusCode::Ok,
            2 => StatusCode::Lethal,
            3 => StatusCode::Fell,
            4 => StatusCode::Error,
            5 => StatusCode::Refused,
            _ => return None,
        })
    }
}

/// Why an evaluator refused a request (`reason` of a [`StatusCode::Refused`] reply).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum RefusalCode {
    /// The request's task hash is not the hash of the task the evaluator holds.
    WrongTask = 1,
    /// `gene_count` exceeds [`MAX_GENES`].
    BadGeneCount = 2,
}

impl RefusalCode {
    pub fn from_u32(code: u32) -> Option<Self> {
        Some(match code {
            1 => RefusalCode::WrongTask,
            2 => RefusalCode::BadGeneCount,
            _ => return None,
        })
    }
}

/// The answer to one [`Request`], evaluator to coordinator.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("hoap_evo.Reply.v6")]
#[repr(C)]
pub struct Reply {
    /// The `job_id` of the request answered.
    pub job_id: u64,
    /// The `task_hash` of the request answered, echoed.
    pub task_hash: u64,
    /// Who answered.
    pub evaluator_id: u32,
    /// A [`StatusCode`] as u32.
    pub status: u32,
    /// Lethal reason, error kind or refusal code; 0 when the status has none.
    pub reason: u32,
    /// Number of valid entries of `objectives`.
    pub objective_count: u32,
    /// Number of valid entries of `metrics`.
    pub metric_count: u32,
    /// Robots whose values `robot_values` carries.
    pub robot_count: u32,
    /// Values per robot in `robot_values`.
    pub values_per_robot: u32,
    /// Which parts of a lethal genome's detail are present: bit 0 the
    /// detail, bit 1 its joint, bit 2 its time, bit 3 its robots (see
    /// [`LETHAL_DETAIL`]).
    pub lethal_flags: u32,
    /// The joint of the lethal detail.
    pub lethal_joint: u32,
    /// The two robots of the lethal detail. New in wire version 6.
    pub lethal_robots: [u32; 2],
    /// Time of the fall [s] for [`StatusCode::Fell`], else 0.
    pub fell_at_s: f64,
    /// The lethal detail's time [s], value and limit.
    pub lethal_at_s: f64,
    pub lethal_value: f64,
    pub lethal_limit: f64,
    pub objectives: [f64; MAX_OBJECTIVES],
    /// The evaluation's metrics, in the order the task's description names them.
    pub metrics: [f64; MAX_METRICS],
    /// Robot r's values at `r * values_per_robot ..`, in the order the
    /// task's description names them.
    pub robot_values: [f64; MAX_ROBOTS * MAX_VALUES_PER_ROBOT],
    pub sim_steps: u64,
    /// Wall time the evaluator spent on the evaluation [s] (a cost, not a
    /// result; the pool's job timeout follows it).
    pub eval_time_s: f64,
    /// The evaluation's `cpu_s` [s]: the CPU time of the evaluating thread
    /// as the task measures it, 0 for a task that does not (a cost, not a
    /// result), the same number as in process. New in wire version 2.
    pub eval_cpu_s: f64,
}

/// The bits of [`Reply::lethal_flags`]: a detail, its joint, its time, its robots.
pub const LETHAL_DETAIL: [u32; 4] = [1, 2, 4, 8];

/// An evaluator's announcement that it joined the run and is ready for work.
/// Its type name carries no version on purpose: a mismatched evaluator can
/// still say hello and be refused with a clear message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[type_name("hoap_evo.Hello")]
#[repr(C)]
pub struct Hello {
    /// The evaluator's [`WIRE_VERSION`].
    pub wire_version: u32,
    pub evaluator_id: u32,
    /// The evaluator's process id.
    pub pid: u32,
    pub _reserved: u32,
    /// Hash of the task the evaluator loaded.
    pub task_hash: u64,
}

/// Why a run id is not usable.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadRunId(pub String);

impl std::fmt::Display for BadRunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "bad run id {:?}: expected 1 to {MAX_RUN_ID_LEN} characters of [A-Za-z0-9]",
            self.0
        )
    }
}

impl std::error::Error for BadRunId {}

/// Longest root directory plus prefix: iceoryx2 puts event sockets at
/// `<root><prefix><id up to 39 digits><suffix>`, and a Unix socket path has at
/// most 107 bytes (measured: 72 works with a 30-digit id, 73 fails).
pub const MAX_ROOT_AND_PREFIX_LEN: usize = 62;

/// Longest run id: it becomes part of shared-memory file names.
pub const MAX_RUN_ID_LEN: usize = 24;

/// Checks that `run_id` is 1 to [`MAX_RUN_ID_LEN`] ASCII letters and digits.
pub fn validate_run_id(run_id: &str) -> Result<(), BadRunId> {
    let ok = !run_id.is_empty()
        && run_id.len() <= MAX_RUN_ID_LEN
        && run_id.bytes().all(|b| b.is_ascii_alphanumeric());
    if ok {
        Ok(())
    } else {
        Err(BadRunId(run_id.to_string()))
    }
}

/// The prefix of every iceoryx2 file (shared memory in /dev/shm included) of a run.
pub fn iceoryx2_prefix(run_id: &str) -> String {
    format!("hoap_{run_id}_")
}

/// The iceoryx2 configuration of a run: the default configuration (no config
/// file is read) with the run's prefix and `root` as the root directory for
/// iceoryx2's node and service files.
pub fn run_config(run_id: &str, root: &std::path::Path) -> Result<Config, RunConfigError> {
    validate_run_id(run_id).map_err(RunConfigError::RunId)?;
    let mut config = Config::default();
    config.global.prefix = FileName::new(iceoryx2_prefix(run_id).as_bytes())
        .map_err(|e| RunConfigError::Prefix(format!("{e:?}")))?;
    let mut root_text = root.to_string_lossy().into_owned();
    if !root_text.ends_with('/') {
        root_text.push('/');
    }
    let prefix_len = iceoryx2_prefix(run_id).len();
    if root_text.len() + prefix_len > MAX_ROOT_AND_PREFIX_LEN {
        return Err(RunConfigError::Root(
            root_text,
            format!(
                "too long: the root directory and the prefix ({prefix_len} characters) may have \
                 {MAX_ROOT_AND_PREFIX_LEN} characters together (iceoryx2's event sockets \
                 live there and a socket path has at most 107)"
            ),
        ));
    }
    let root_path = Path::new(root_text.as_bytes())
        .map_err(|e| RunConfigError::Root(root_text.clone(), format!("{e:?}")))?;
    config.global.set_root_path(&root_path);
    Ok(config)
}

/// Why [`run_config`] failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RunConfigError {
    RunId(BadRunId),
    Prefix(String),
    Root(String, String),
}

impl std::fmt::Display for RunConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunConfigError::RunId(e) => write!(f, "{e}"),
            RunConfigError::Prefix(e) => write!(f, "bad iceoryx2 prefix: {e}"),
            RunConfigError::Root(p, e) => write!(f, "bad iceoryx2 root directory {p:?}: {e}"),
        }
    }
}

impl std::error::Error for RunConfigError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names_carry_the_wire_version() {
        let suffix = format!(".v{WIRE_VERSION}");
        unsafe {
            assert!(Request::type_name().ends_with(&suffix));
            assert!(Reply::type_name().ends_with(&suffix));
        }
    }

    #[test]
    fn request_round_trips_genes_and_rejects_too_many() {
        let genes = [0.25, 0.5, 1.0];
        let r = Request::new(7, 9, &genes).unwrap();
        assert_eq!(r.genes().unwrap(), &genes);
        assert!(Request::new(1, 1, &[0.0; MAX_GENES + 1]).is_none());
        let mut bad = r;
        bad.gene_count = MAX_GENES as u32 + 1;
        assert!(bad.genes().is_none());
    }

    #[test]
    fn run_ids_are_checked() {
        assert!(validate_run_id("a1B2").is_ok());
        assert!(validate_run_id("").is_err());
        assert!(validate_run_id("a/b").is_err());
        assert!(validate_run_id(&"x".repeat(MAX_RUN_ID_LEN + 1)).is_err());
        let config = run_config("abc", std::path::Path::new("/tmp/x")).unwrap();
        assert_eq!(config.global.prefix.as_bytes(), b"hoap_abc_");
        assert!(run_config("abc", std::path::Path::new(&"/x".repeat(40))).is_err());
    }

    #[test]
    fn status_codes_decode_and_zero_is_malformed() {
        assert_eq!(StatusCode::from_u32(0), None);
        for code in [
            StatusCode::Ok,
            StatusCode::Lethal,
            StatusCode::Fell,
            StatusCode::Error,
            StatusCode::Refused,
        ] {
            assert_eq!(StatusCode::from_u32(code as u32), Some(code));
        }
        assert_eq!(RefusalCode::from_u32(1), Some(RefusalCode::WrongTask));
        assert_eq!(RefusalCode::from_u32(9), None);
    }
}
