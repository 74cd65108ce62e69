//! Render state files (`--checkpoint`, `--resume`, `merge`): read with errors
//! naming the file, written atomically ([`render::atomic_file`]) so that a
//! crash or `kill -9` at any moment leaves the previous state or the new one,
//! and by one process at a time ([`StateLock`]).

use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use render::atomic_file::{remove_stale_temporaries, write_atomically};
use render::film::Film;
use render::render_state::{RenderState, StateHeader};

use crate::output::FileKey;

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

/// An advisory lock (`flock`) on a state file, held by the one command that
/// writes it, so that a second one checkpointing to (or merging into) the
/// same file is refused rather than interleaving its saves. The lock is on
/// `.NAME.lock` beside the state, which every save replaces by a new file;
/// the lock file is removed on release (a `kill -9` leaves it, unlocked and
/// harmless).
pub struct StateLock {
    path: PathBuf,
    // Holds the lock until dropped, after the lock file is removed.
    _file: File,
}

impl StateLock {
    /// Takes the lock of the state file `state` — failing at once if another
    /// process holds it — and removes the temporary files that saves of
    /// `state` interrupted by a crash or `kill -9` left, with a warning.
    pub fn acquire(state: &Path) -> Result<Self> {
        let name = state.file_name().map(|n| n.to_string_lossy().into_owned());
        let path = state.with_file_name(format!(".{}.lock", name.unwrap_or_default()));
        let lock = loop {
            let file = OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .with_context(|| {
                    format!(
                        "{}: cannot create the lock {}",
                        state.display(),
                        path.display()
                    )
                })?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => bail!(
                    "{}: another mcrender is writing this state (it holds {}); \
                     give each process its own state file",
                    state.display(),
                    path.display()
                ),
                Err(TryLockError::Error(error)) => {
                    return Err(error).with_context(|| {
                        format!("{}: cannot lock {}", state.display(), path.display())
                    });
                }
            }
            // The previous holder may have removed the lock file between our
            // open and our lock: only a lock on the file still at `path` counts.
            let current = std::fs::metadata(&path)
                .ok()
                .map(|m| FileKey::of_metadata(&m));
            let ours = file.metadata().map(|m| FileKey::of_metadata(&m)).ok();
            if current.is_some() && current == ours {
                break Self { path, _file: file };
            }
        };
        let stale = remove_stale_temporaries(state).with_context(|| {
            format!(
                "{}: cannot remove the temporary files of interrupted saves",
                state.display()
            )
        })?;
        for file in stale {
            eprintln!(
                "mcrender: warning: removed {}, left by a save of {} that was interrupted",
                file.display(),
                state.display()
            );
        }
        Ok(lock)
    }
}

impl Drop for StateLock {
    fn drop(&mut self) {
        // Best effort, before the lock goes with the file handle: a process
        // waiting on this file then finds it gone and takes a fresh one.
        let _ = std::fs::remove_file(&self.path);
    }
}
