//! The pool's runtime directory (not the user's run directory, which is
//! `run::outputs::RunDirectory`): the private files of one pool run, and the
//! cleanup of crashed pool runs.
//!
//! Every pool gets a fresh run id and a directory `<base>/<run id>/` holding
//! `owner` (the coordinator's pid), `task.bin` (the task file every evaluator
//! reads) and `iox/` (iceoryx2's root directory for the run's node and
//! service files). Its shared memory lives in /dev/shm under the run's prefix
//! (`hoap_protocol::iceoryx2_prefix`). Removing a run removes both.
//!
//! At start, runs under the same base whose owner process is gone (a crashed
//! or SIGKILLed coordinator) are removed the same way. (A recycled pid keeps a
//! dead run's files until that process exits; nothing worse.)

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// Where iceoryx2 puts shared memory on Linux.
pub(crate) const SHM_DIR: &str = "/dev/shm";

/// The default base directory of pool runtime directories.
pub(crate) fn default_base() -> PathBuf {
    std::env::temp_dir().join("hoap-evo-pool")
}

/// A fresh run id, short because it ends up in socket paths: pid, a few bits
/// of the clock and a per-process counter, in hex. Uniqueness on the machine
/// comes from creating its directory (see [`PoolRuntimeDir::create`]).
pub(crate) fn fresh_run_id() -> String {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let millis = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_millis() as u64)
        .unwrap_or(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    format!("{:x}x{:x}x{n:x}", std::process::id(), millis & 0xfffff)
}

/// One pool run's runtime directory; [`PoolRuntimeDir::remove`] deletes it
/// with the run's shared memory.
#[derive(Debug)]
pub(crate) struct PoolRuntimeDir {
    run_id: String,
    dir: PathBuf,
}

impl PoolRuntimeDir {
    /// Creates `<base>/<run id>/` for a fresh run id, with its owner file.
    pub(crate) fn create(base: &Path) -> std::io::Result<PoolRuntimeDir> {
        std::fs::create_dir_all(base)?;
        let mut attempts = 0;
        let (run_id, dir) = loop {
            let run_id = fresh_run_id();
            let dir = base.join(&run_id);
            match std::fs::create_dir(&dir) {
                Ok(()) => break (run_id, dir),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempts < 100 => {
                    attempts += 1
                }
                Err(e) => return Err(e),
            }
        };
        std::fs::write(dir.join("owner"), std::process::id().to_string())?;
        std::fs::create_dir(dir.join("iox"))?;
        Ok(PoolRuntimeDir { run_id, dir })
    }

    /// The run id (the run's iceoryx2 prefix is derived from it).
    pub(crate) fn run_id(&self) -> &str {
        &self.run_id
    }

    /// The directory itself.
    pub(crate) fn path(&self) -> &Path {
        &self.dir
    }

    pub(crate) fn task_file(&self) -> PathBuf {
        self.dir.join("task.bin")
    }

    pub(crate) fn iceoryx2_root(&self) -> PathBuf {
        self.dir.join("iox")
    }

    /// Removes the run's directory and its shared-memory files.
    pub(crate) fn remove(&self) {
        remove_run(&self.dir, &self.run_id);
    }
}

/// The shared-memory files of a run (by prefix).
pub fn shm_files(run_id: &str) -> Vec<PathBuf> {
    let prefix = hoap_protocol::iceoryx2_prefix(run_id);
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .collect()
}

fn remove_run(dir: &Path, run_id: &str) {
    for file in shm_files(run_id) {
        if let Err(e) = std::fs::remove_file(&file) {
            tracing::warn!("pool: could not remove {}: {e}", file.display());
        }
    }
    if dir.exists()
        && let Err(e) = std::fs::remove_dir_all(dir)
    {
        tracing::warn!("pool: could not remove {}: {e}", dir.display());
    }
}

fn process_alive(pid: i32) -> bool {
    // SAFETY: kill with signal 0 only checks for existence and permission.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Removes the runs under `base` whose owner process is gone; returns their ids.
pub(crate) fn clean_stale_runs(base: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(base) else {
        return Vec::new();
    };
    let mut cleaned = Vec::new();
    for entry in entries.flatten() {
        let run_id = entry.file_name().to_string_lossy().into_owned();
        if hoap_protocol::validate_run_id(&run_id).is_err() || !entry.path().is_dir() {
            continue;
        }
        let owner = std::fs::read_to_string(entry.path().join("owner"))
            .ok()
            .and_then(|s| s.trim().parse::<i32>().ok());
        let stale = match owner {
            Some(pid) => !process_alive(pid),
            // No owner file: a run that crashed while being created, if it is not brand new.
            None => entry
                .metadata()
                .and_then(|m| m.modified())
                .ok()
                .and_then(|t| t.elapsed().ok())
                .is_some_and(|age| age.as_secs() > 60),
        };
        if stale {
            remove_run(&entry.path(), &run_id);
            cleaned.push(run_id);
        }
    }
    cleaned
}
