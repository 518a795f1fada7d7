//! The claim on a run directory: `run.lock`, exclusively locked (`flock`)
//! for the whole life of the process that runs or resumes the run, holding
//! that process's pid and host. A second run or resume on the same directory
//! fails to take the lock, whatever the timing, and is refused naming the
//! directory and the holder. The lock goes with the process (a crash or
//! SIGKILL releases it); the file stays, so that every claimant locks the
//! same file (deleting it would let two processes lock two different files).

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// The lock file's name inside a run directory.
pub const LOCK_FILE: &str = "run.lock";

/// A held claim on a run directory; released when dropped.
#[derive(Debug)]
pub(crate) struct RunLock {
    _file: File,
}

/// Why a directory could not be claimed.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error(
        "{dir}: in use by another run ({holder}; lock {lock}); wait for it to end or choose another --out"
    )]
    Busy {
        dir: PathBuf,
        lock: PathBuf,
        holder: String,
    },
    #[error("{path}: cannot create the run's lock file: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// This machine's host name.
fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: gethostname writes at most `buf.len()` bytes into `buf`.
    let r = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    if r != 0 {
        return "unknown host".into();
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..end]).into_owned()
}

/// Claims `dir` (which must exist) for this process.
pub(crate) fn claim(dir: &Path) -> Result<RunLock, LockError> {
    let path = dir.join(LOCK_FILE);
    let io = |source| LockError::Io {
        path: path.clone(),
        source,
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => {
            let mut text = String::new();
            let _ = (&file).take(4096).read_to_string(&mut text);
            let holder = text.split_whitespace().collect::<Vec<_>>().join(" ");
            return Err(LockError::Busy {
                dir: dir.to_path_buf(),
                lock: path.clone(),
                holder: if holder.is_empty() {
                    "a process that is just starting".into()
                } else {
                    holder
                },
            });
        }
        Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
    }
    let holder = format!("pid {} on host {}\n", std::process::id(), host_name());
    file.set_len(0).map_err(io)?;
    file.rewind().map_err(io)?;
    file.write_all(holder.as_bytes()).map_err(io)?;
    file.sync_all().map_err(io)?;
    Ok(RunLock { _file: file })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_claim_is_refused_naming_the_directory_and_holder() {
        let dir = std::env::temp_dir().join(format!("hoap-lock-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = claim(&dir).unwrap();
        let e = claim(&dir).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: in use", dir.display())), "{e}");
        assert!(e.contains(&format!("pid {}", std::process::id())), "{e}");
        drop(first);
        let again = claim(&dir);
        assert!(again.is_ok(), "released with its holder: {again:?}");
        drop(again);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
