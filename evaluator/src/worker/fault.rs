//! Fault injection for the pool's tests: ways an evaluator can misbehave on
//! purpose. Off unless the hidden `--fault-*` flags of `hoap-evaluator` are
//! given; never used in a real run.

use std::path::PathBuf;

/// A misbehaviour that happens once per run: the first evaluator to create
/// the marker file (atomically, `create_new`) misbehaves on the job at hand;
/// every other evaluator, and that one afterwards, behaves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// Never answer (sleep forever).
    Hang,
    /// Answer with a job id that was never sent.
    BadJobId,
    /// Answer with a malformed status code.
    BadStatus,
    /// Answer with a task hash that is not the request's.
    BadHash,
}

impl std::str::FromStr for FaultKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(match s {
            "hang" => FaultKind::Hang,
            "bad-job-id" => FaultKind::BadJobId,
            "bad-status" => FaultKind::BadStatus,
            "bad-hash" => FaultKind::BadHash,
            _ => {
                return Err(format!(
                    "unknown fault {s:?} (hang, bad-job-id, bad-status, bad-hash)"
                ));
            }
        })
    }
}

/// All fault-injection knobs of one evaluator.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    /// A once-per-run misbehaviour and its marker file.
    pub once: Option<(FaultKind, PathBuf)>,
    /// A job whose first gene equals this value kills the evaluator (SIGKILL), every time.
    pub poison_gene: Option<f64>,
    /// Announce this wire version instead of the real one.
    pub wire_version: Option<u32>,
    /// Announce this task hash instead of the task's (a forged join).
    pub task_hash: Option<u64>,
    /// Sleep this long before every evaluation (a slow host).
    pub slow: Option<std::time::Duration>,
}

impl Faults {
    /// The once-per-run fault to commit now, if this evaluator wins the marker.
    pub fn take_once(&self) -> Option<FaultKind> {
        let (kind, marker) = self.once.as_ref()?;
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(marker)
            .ok()?;
        Some(*kind)
    }

    /// The wire version this evaluator announces: the real one unless faked.
    pub fn wire_version(&self) -> u32 {
        self.wire_version.unwrap_or(hoap_protocol::WIRE_VERSION)
    }

    /// The task hash this evaluator announces for a task of hash `real`:
    /// that one unless faked.
    pub fn task_hash(&self, real: u64) -> u64 {
        self.task_hash.unwrap_or(real)
    }

    /// The hello of evaluator `id` serving a task of hash `task_hash`.
    pub fn hello(&self, id: u32, task_hash: u64) -> hoap_protocol::Hello {
        hoap_protocol::Hello {
            wire_version: self.wire_version(),
            evaluator_id: id,
            pid: std::process::id(),
            _reserved: 0,
            task_hash,
        }
    }

    /// Whether `genes` is the poison job.
    pub fn is_poison(&self, genes: &[f64]) -> bool {
        matches!((self.poison_gene, genes.first()), (Some(p), Some(g)) if p == *g)
    }
}
