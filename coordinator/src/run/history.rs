//! `history.bin`: the run record's per-generation history (the rows of
//! generations.csv, the archive's hypervolume and each host's part in the
//! batch), appended a generation at a
//! time so that a checkpoint stays the same size however long the run.
//!
//! Layout (little-endian): magic `HOAPHIST` (8 bytes), format version (u32),
//! then one frame per generation: payload length (u32), FNV-1a of the payload
//! (u64), payload (bincode 2, standard configuration: the generation's
//! [`GenerationHistory`]).
//!
//! As with `evaluations.csv`, a generation's frame is appended and synced
//! *before* the checkpoint that records the file's length, and a resumed run
//! cuts the file back to that length: frames written after the checkpoint (a
//! crash between the two) are dropped, and the frames before it are read
//! back and verified. The previous checkpoint's length is a prefix of the
//! current one's, so falling back to it works the same way.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::evaluations::LogPosition;
use super::record::{GenerationRow, HostRow};

/// The file's name in the run directory.
pub(crate) const FILE_NAME: &str = "history.bin";
const MAGIC: &[u8; 8] = b"HOAPHIST";
const FORMAT_VERSION: u32 = 2;
const HEADER_LEN: u64 = 8 + 4;
const FRAME_HEADER_LEN: usize = 4 + 8;

/// What one generation adds to the run's history.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct GenerationHistory {
    /// The generation's row of every island.
    pub rows: Vec<GenerationRow>,
    /// The whole run's archive hypervolume after the generation.
    pub archive_hypervolume: Option<f64>,
    /// Each host's part in the generation's batch.
    pub hosts: Vec<HostRow>,
}

/// Why the history could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum HistoryError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a hoap-evo run history (bad magic)")]
    BadMagic { path: PathBuf },
    #[error("{path}: history format version {found}, this build reads version {FORMAT_VERSION}")]
    Version { path: PathBuf, found: u32 },
    #[error(
        "{path}: {found} bytes, shorter than the {expected} its checkpoint recorded: generations were lost"
    )]
    Truncated {
        path: PathBuf,
        found: u64,
        expected: u64,
    },
    #[error("{path}: generation {generation}'s frame (at byte {offset}) {problem}")]
    Frame {
        path: PathBuf,
        generation: u64,
        offset: u64,
        problem: String,
    },
    #[error("{path}: {found} generations up to byte {bytes}, its checkpoint recorded {expected}")]
    Count {
        path: PathBuf,
        bytes: u64,
        found: u64,
        expected: u64,
    },
}

/// The appending writer of a run's `history.bin`.
pub(crate) struct HistoryLog {
    path: PathBuf,
    file: File,
    frame: Vec<u8>,
}

impl HistoryLog {
    /// Creates `dir/history.bin` for a fresh run.
    pub(crate) fn create(dir: &Path) -> Result<(HistoryLog, LogPosition), HistoryError> {
        let path = dir.join(FILE_NAME);
        let io = |source| HistoryError::Io {
            path: path.clone(),
            source,
        };
        let mut file = File::create(&path).map_err(io)?;
        file.write_all(MAGIC).map_err(io)?;
        file.write_all(&FORMAT_VERSION.to_le_bytes()).map_err(io)?;
        file.sync_data().map_err(io)?;
        let position = LogPosition {
            bytes: HEADER_LEN,
            rows: 0,
        };
        let log = HistoryLog {
            path,
            file,
            frame: Vec::new(),
        };
        Ok((log, position))
    }

    /// Reopens `dir/history.bin` at `position` (a resumed run): verifies every
    /// frame up to it, cuts off what was written after it, and returns the
    /// generations it holds.
    pub(crate) fn resume(
        dir: &Path,
        position: LogPosition,
    ) -> Result<(HistoryLog, Vec<GenerationHistory>), HistoryError> {
        let path = dir.join(FILE_NAME);
        let io = |source| HistoryError::Io {
            path: path.clone(),
            source,
        };
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&path)
            .map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        if len < position.bytes.max(HEADER_LEN) {
            return Err(HistoryError::Truncated {
                path,
                found: len,
                expected: position.bytes.max(HEADER_LEN),
            });
        }
        let mut bytes = vec![0; position.bytes as usize];
        file.read_exact(&mut bytes).map_err(io)?;
        let generations = decode(&bytes, &path, position.rows)?;
        file.set_len(position.bytes).map_err(io)?;
        file.seek(SeekFrom::Start(position.bytes)).map_err(io)?;
        let log = HistoryLog {
            path,
            file,
            frame: Vec::new(),
        };
        Ok((log, generations))
    }

    /// Appends one generation and syncs the file; the new position.
    pub(crate) fn append(
        &mut self,
        generation: &GenerationHistory,
        position: LogPosition,
    ) -> Result<LogPosition, HistoryError> {
        let payload = bincode::serde::encode_to_vec(generation, bincode::config::standard())
            .expect("a generation's history is always encodable");
        let len = u32::try_from(payload.len()).expect("a generation's rows fit in 4 GiB");
        self.frame.clear();
        self.frame.extend_from_slice(&len.to_le_bytes());
        self.frame
            .extend_from_slice(&hoap_tasks::fnv1a(&payload).to_le_bytes());
        self.frame.extend_from_slice(&payload);
        let io = |source| HistoryError::Io {
            path: self.path.clone(),
            source,
        };
        self.file.write_all(&self.frame).map_err(io)?;
        self.file.sync_data().map_err(io)?;
        Ok(LogPosition {
            bytes: position.bytes + self.frame.len() as u64,
            rows: position.rows + 1,
        })
    }
}

/// Decodes a whole history file's bytes, which must hold exactly `expected`
/// generations (`path` only names it in errors).
fn decode(
    bytes: &[u8],
    path: &Path,
    expected: u64,
) -> Result<Vec<GenerationHistory>, HistoryError> {
    let path = path.to_path_buf();
    if bytes.len() < HEADER_LEN as usize || &bytes[..8] != MAGIC {
        return Err(HistoryError::BadMagic { path });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(HistoryError::Version {
            path,
            found: version,
        });
    }
    let mut generations = Vec::new();
    let mut at = HEADER_LEN as usize;
    while at < bytes.len() {
        let frame_error = |problem: &str| HistoryError::Frame {
            path: path.clone(),
            generation: generations.len() as u64,
            offset: at as u64,
            problem: problem.to_string(),
        };
        let Some(header) = bytes.get(at..at + FRAME_HEADER_LEN) else {
            return Err(frame_error("is cut short in its header"));
        };
        let len = u32::from_le_bytes(header[..4].try_into().expect("4 bytes")) as usize;
        let checksum = u64::from_le_bytes(header[4..].try_into().expect("8 bytes"));
        let start = at + FRAME_HEADER_LEN;
        let Some(payload) = bytes.get(start..start + len) else {
            return Err(frame_error("is cut short"));
        };
        if hoap_tasks::fnv1a(payload) != checksum {
            return Err(frame_error("is corrupt (checksum mismatch)"));
        }
        let decoded: Result<(GenerationHistory, usize), _> =
            bincode::serde::decode_from_slice(payload, bincode::config::standard());
        match decoded {
            Ok((generation, used)) if used == len => generations.push(generation),
            Ok(_) => return Err(frame_error("has trailing bytes")),
            Err(e) => return Err(frame_error(&format!("cannot be decoded: {e}"))),
        }
        at = start + len;
    }
    if generations.len() as u64 != expected {
        return Err(HistoryError::Count {
            path,
            bytes: bytes.len() as u64,
            found: generations.len() as u64,
            expected,
        });
    }
    Ok(generations)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generation(g: usize) -> GenerationHistory {
        GenerationHistory {
            rows: (0..2)
                .map(|island| GenerationRow {
                    generation: g,
                    island,
                    evaluations: 10 * g,
                    best_fitness: Some(g as f64 / 3.0),
                    headlines: vec![Some(0.5), None],
                    hypervolume: None,
                    feasible: 7,
                    lethal: 1,
                    fallen: 1,
                    errors: 0,
                    evaluations_per_s: 2.5,
                    evaluators: Some(3),
                    best_so_far_fitness: Some(1.0),
                    best_so_far: vec![Some(0.25)],
                    objective_mean: vec![Some(0.1)],
                    objective_sd: vec![None],
                    lethal_by_reason: vec![1, 0, 0],
                })
                .collect(),
            archive_hypervolume: Some(g as f64),
            hosts: vec![HostRow {
                host: "local".into(),
                connected: 3,
                used: 3,
                evaluations: 10 * g,
                evaluations_per_s: 2.5,
            }],
        }
    }

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("hoap-history-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// Writes generations 0..n; the position after each.
    fn written(dir: &Path, n: usize) -> Vec<LogPosition> {
        let (mut log, mut position) = HistoryLog::create(dir).unwrap();
        let mut positions = vec![position];
        for g in 0..n {
            position = log.append(&generation(g), position).unwrap();
            positions.push(position);
        }
        positions
    }

    #[test]
    fn resuming_reads_back_the_generations_and_cuts_off_later_ones() {
        let dir = temp_dir("resume");
        let positions = written(&dir, 4);
        // Resume at the checkpoint after generation 1: generations 2 and 3
        // were written after it and are cut off.
        let (mut log, back) = HistoryLog::resume(&dir, positions[2]).unwrap();
        assert_eq!(back, vec![generation(0), generation(1)]);
        let file = dir.join(FILE_NAME);
        assert_eq!(std::fs::metadata(&file).unwrap().len(), positions[2].bytes);
        // Appending goes on from there, and gives the bytes of a straight run.
        let p = log.append(&generation(2), positions[2]).unwrap();
        assert_eq!(p, positions[3]);
        let (_, back) = HistoryLog::resume(&dir, p).unwrap();
        assert_eq!(back.len(), 3);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn damage_before_the_checkpointed_length_is_refused_naming_the_generation() {
        let dir = temp_dir("damage");
        let positions = written(&dir, 3);
        let file = dir.join(FILE_NAME);
        let good = std::fs::read(&file).unwrap();
        // A flipped byte in generation 1's payload.
        let mut bad = good.clone();
        bad[positions[1].bytes as usize + FRAME_HEADER_LEN + 2] ^= 1;
        std::fs::write(&file, &bad).unwrap();
        let e = HistoryLog::resume(&dir, positions[3]).err().unwrap();
        assert!(
            matches!(e, HistoryError::Frame { generation: 1, .. }),
            "{e}"
        );
        assert!(e.to_string().contains("history.bin") && e.to_string().contains("checksum"));
        // Shorter than the checkpoint says.
        std::fs::write(&file, &good[..positions[3].bytes as usize - 1]).unwrap();
        let e = HistoryLog::resume(&dir, positions[3]).err().unwrap();
        assert!(matches!(e, HistoryError::Truncated { .. }), "{e}");
        // A length that is not at a frame's end.
        std::fs::write(&file, &good).unwrap();
        let cut = LogPosition {
            bytes: positions[2].bytes - 3,
            rows: 2,
        };
        let e = HistoryLog::resume(&dir, cut).err().unwrap();
        assert!(matches!(e, HistoryError::Frame { .. }), "{e}");
        // Another file.
        std::fs::write(&file, "generation,island\n0,0\n".repeat(20)).unwrap();
        let e = HistoryLog::resume(&dir, positions[1]).err().unwrap();
        assert!(matches!(e, HistoryError::BadMagic { .. }), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_frame_count_other_than_the_checkpoints_is_refused() {
        let dir = temp_dir("count");
        let positions = written(&dir, 2);
        let wrong = LogPosition {
            bytes: positions[2].bytes,
            rows: 3,
        };
        let e = HistoryLog::resume(&dir, wrong).err().unwrap();
        assert!(
            matches!(
                e,
                HistoryError::Count {
                    found: 2,
                    expected: 3,
                    ..
                }
            ),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
