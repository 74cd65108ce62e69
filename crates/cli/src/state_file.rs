//! Render state files (`--checkpoint`, `--resume`, `merge`): read with errors
//! naming the file, written atomically ([`render::atomic_file`]) so that a
//! crash or `kill -9` at any moment leaves the previous state or the new one.

use std::path::Path;

use anyhow::{Context, Result};
use render::atomic_file::write_atomically;
use render::film::Film;
use render::render_state::{RenderState, StateHeader};

/// The state in `path`; a missing, truncated, corrupted or foreign file is an
/// error naming it.
pub fn read_state(path: &Path) -> Result<RenderState> {
    let bytes = render::input::read_bytes(path, render::input::MAX_LARGE_FILE_BYTES)
        .with_context(|| format!("cannot read {}", path.display()))?;
    RenderState::from_bytes(&bytes)
        .with_context(|| format!("{}: not a usable state file", path.display()))
}

/// Writes `header` and `film` to `path` atomically.
pub fn write_state(path: &Path, header: &StateHeader, film: &Film) -> Result<()> {
    write_atomically(path, &header.to_bytes(film))
        .with_context(|| format!("cannot write {}", path.display()))
}
