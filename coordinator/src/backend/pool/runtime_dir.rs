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
//! The base is private to the user: `$XDG_RUNTIME_DIR/hoap-evo-pool` when
//! that is set (a directory of this user's, mode 0700), else
//! `$TMPDIR/hoap-evo-pool-<uid>`; it is created 0700 and refused, naming
//! it, when another user owns it or others may write to it. Each run's own
//! directory below it is 0700. Every file of a run lies there, except the run's shared memory in /dev/shm, which is made
//! 0600 once created (iceoryx2 creates its 16-byte `global_mgmt` file 0666).
//!
//! At start, runs under the same base whose owner process is gone (a crashed
//! or SIGKILLed coordinator) are removed the same way. (A recycled pid keeps a
//! dead run's files until that process exits; nothing worse.)

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

/// Where iceoryx2 puts shared memory on Linux.
pub(crate) const SHM_DIR: &str = "/dev/shm";

use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};

use super::PoolError;

/// This process's effective user id.
fn uid() -> u32 {
    // SAFETY: geteuid has no preconditions and cannot fail.
    unsafe { libc::geteuid() }
}

/// The default base directory of pool runtime directories, private to the user.
pub(crate) fn default_base() -> PathBuf {
    if let Some(xdg) = std::env::var_os("XDG_RUNTIME_DIR").map(PathBuf::from)
        && xdg.is_absolute()
        && std::fs::metadata(&xdg)
            .is_ok_and(|m| m.is_dir() && m.uid() == uid() && m.mode() & 0o077 == 0)
    {
        return xdg.join("hoap-evo-pool");
    }
    std::env::temp_dir().join(format!("hoap-evo-pool-{}", uid()))
}

fn dir_error(path: &Path, message: impl std::fmt::Display) -> PoolError {
    PoolError::RuntimeDir {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Creates `base` (mode 0700) if needed and checks that it is this user's
/// and that no one else may write to it.
pub(crate) fn ensure_private(base: &Path) -> Result<(), PoolError> {
    if let Some(parent) = base.parent() {
        std::fs::create_dir_all(parent).map_err(|e| dir_error(base, e))?;
    }
    match std::fs::DirBuilder::new().mode(0o700).create(base) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(dir_error(base, format!("cannot create it: {e}"))),
    }
    let meta = std::fs::symlink_metadata(base).map_err(|e| dir_error(base, e))?;
    if !meta.is_dir() {
        return Err(dir_error(base, "is not a directory"));
    }
    if meta.uid() != uid() {
        return Err(dir_error(
            base,
            format!(
                "belongs to uid {}, not to this user (uid {}); set another runtime directory",
                meta.uid(),
                uid()
            ),
        ));
    }
    if meta.mode() & 0o022 != 0 {
        return Err(dir_error(
            base,
            format!(
                "has mode {:o}, writable by other users; make it 0700 (chmod 700 it)",
                meta.mode() & 0o777
            ),
        ));
    }
    Ok(())
}

/// Makes the run's shared-memory files readable and writable by this user only.
pub(crate) fn restrict_shm(run_id: &str) {
    for file in shm_files(run_id) {
        let Ok(meta) = std::fs::metadata(&file) else {
            continue;
        };
        if meta.mode() & 0o077 != 0
            && let Err(e) = std::fs::set_permissions(&file, std::fs::Permissions::from_mode(0o600))
        {
            tracing::warn!("pool: cannot make {} private: {e}", file.display());
        }
    }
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
    /// Creates `<base>/<run id>/` (0700) for a fresh run id, with its owner
    /// file; `base` must be private to the user (see [`ensure_private`]).
    pub(crate) fn create(base: &Path) -> Result<PoolRuntimeDir, PoolError> {
        ensure_private(base)?;
        let mut attempts = 0;
        let (run_id, dir) = loop {
            let run_id = fresh_run_id();
            let dir = base.join(&run_id);
            match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
                Ok(()) => break (run_id, dir),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempts < 100 => {
                    attempts += 1
                }
                Err(e) => return Err(dir_error(&dir, format!("cannot create it: {e}"))),
            }
        };
        let owner = dir.join("owner");
        std::fs::write(&owner, std::process::id().to_string()).map_err(|e| dir_error(&owner, e))?;
        let iox = dir.join("iox");
        std::fs::DirBuilder::new()
            .mode(0o700)
            .create(&iox)
            .map_err(|e| dir_error(&iox, e))?;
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
