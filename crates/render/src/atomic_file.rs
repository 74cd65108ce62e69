//! Atomic file replacement: a crash, power cut or `kill -9` at any moment
//! leaves either the old file or the new one at the path, never a torn one
//! (and, from a write it interrupted, a temporary file beside it, which
//! [`remove_stale_temporaries`] clears).

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `bytes` to a fresh temporary file beside `path`
/// (`.NAME.PID-N.tmp`), flushes it to disk (fsync), renames it over `path`,
/// then fsyncs the directory so that the rename itself is durable; the
/// temporary file is removed on failure.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> io::Result<()> {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let (prefix, _) = temporary_prefix(path)?;
    let temporary = path.with_file_name(format!(
        "{prefix}{}-{}{TEMPORARY_SUFFIX}",
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    ));
    let result = File::create_new(&temporary)
        .and_then(|mut file| {
            file.write_all(bytes)?;
            file.sync_all()
        })
        .and_then(|()| fs::rename(&temporary, path));
    if result.is_err() {
        // Best effort: the temporary file may not exist.
        let _ = fs::remove_file(&temporary);
    }
    result?;
    File::open(directory(path))?.sync_all()
}

/// Removes the temporary files that interrupted writes of `path` left
/// beside it (`.NAME.PID-N.tmp`, nothing else), and returns them. Only for a
/// caller that alone writes `path` (holding a lock on it): another writer's
/// temporary file is not stale.
pub fn remove_stale_temporaries(path: &Path) -> io::Result<Vec<PathBuf>> {
    let (prefix, directory) = temporary_prefix(path)?;
    let mut removed = Vec::new();
    for entry in fs::read_dir(directory)? {
        let entry = entry?;
        let name = entry.file_name();
        let is_temporary = name
            .to_str()
            .and_then(|n| n.strip_prefix(&prefix)?.strip_suffix(TEMPORARY_SUFFIX))
            .and_then(|middle| middle.split_once('-'))
            .is_some_and(|(pid, n)| [pid, n].iter().all(|d| is_number(d)));
        if is_temporary {
            let temporary = path.with_file_name(name);
            fs::remove_file(&temporary)?;
            removed.push(temporary);
        }
    }
    removed.sort();
    Ok(removed)
}

const TEMPORARY_SUFFIX: &str = ".tmp";

/// The start of the names of `path`'s temporary files, `.NAME.`, and the
/// directory they are in.
fn temporary_prefix(path: &Path) -> io::Result<(String, &Path)> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path names no file"))?;
    Ok((format!(".{}.", name.to_string_lossy()), directory(path)))
}

/// The directory `path` is in (`.` for a bare name).
fn directory(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

fn is_number(text: &str) -> bool {
    !text.is_empty() && text.bytes().all(|b| b.is_ascii_digit())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stale_temporaries_of_the_path_are_removed_and_nothing_else() {
        let dir = std::env::temp_dir().join(format!("mcrender-atomic-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.state");
        write_atomically(&path, b"old").unwrap();
        let stale = [".a.state.123-0.tmp", ".a.state.7-12.tmp"];
        let kept = [
            ".a.state.123-x.tmp",
            ".a.state.lock",
            ".b.state.1-0.tmp",
            "a.state.1-0.tmp",
            ".a.state.1-0.tmp.keep",
        ];
        for name in stale.iter().chain(&kept) {
            fs::write(dir.join(name), b"").unwrap();
        }
        let removed = remove_stale_temporaries(&path).unwrap();
        assert_eq!(removed, stale.map(|n| dir.join(n)));
        let mut left: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        let mut expected: Vec<String> = kept.iter().map(|n| n.to_string()).collect();
        expected.push("a.state".into());
        expected.sort();
        assert_eq!(left, expected);
        assert_eq!(fs::read(&path).unwrap(), b"old");
        fs::remove_dir_all(&dir).unwrap();
    }
}
