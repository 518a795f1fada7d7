//! The design directory: `design.json` (the whole design: every generation's
//! candidates and ratings, the kept poses, the landing points, the RNG
//! state), replaced atomically after every action (written to a temporary
//! file, synced, renamed over the old one, the directory synced), so a kill
//! at any instant leaves either the previous or the new design, never a torn
//! one; and `motion.toml`, the designed motion, written (the same way) on save.

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, anyhow};

use super::session::Design;

/// The design's state in its directory.
pub(crate) const DESIGN_FILE: &str = "design.json";
/// The designed motion, written by "save".
pub(crate) const MOTION_FILE: &str = "motion.toml";

/// Writes `bytes` to `dir/name` atomically (temp + fsync + rename + dir fsync).
pub(super) fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<PathBuf> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp"));
    let mut f =
        fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    f.write_all(bytes)
        .and_then(|()| f.sync_all())
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    drop(f);
    fs::rename(&tmp, &path)
        .with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))?;
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(path)
}

/// Saves the design.
pub(super) fn save(dir: &Path, design: &Design) -> anyhow::Result<()> {
    let text = serde_json::to_string_pretty(design).context("cannot serialise the design")?;
    write_atomic(dir, DESIGN_FILE, text.as_bytes()).map(|_| ())
}

/// Reads a design directory's `design.json`.
pub(super) fn load(dir: &Path) -> anyhow::Result<Design> {
    let path = dir.join(DESIGN_FILE);
    let text = fs::read_to_string(&path).map_err(|e| {
        anyhow!(
            "{}: cannot read: {e} (is {} a design directory?)",
            path.display(),
            dir.display()
        )
    })?;
    serde_json::from_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))
}
