//! Opening input files (scenes, meshes, materials, cameras, images, render
//! states): only regular files, and none larger than its kind's limit, so that
//! an input naming `/dev/zero`, a FIFO or a huge file fails with a message
//! instead of filling memory. [`recording`] lists the files a loader opened,
//! so that a command can refuse outputs that would overwrite them.

use std::cell::RefCell;
use std::fs::File;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

thread_local! {
    /// The files [`open`] opened on this thread while [`recording`] runs.
    static OPENED: RefCell<Option<Vec<PathBuf>>> = const { RefCell::new(None) };
}

/// Runs `f` and returns its result with every file that [`open`] (and so
/// [`read_bytes`] and [`read_text`]) opened on this thread meanwhile, in
/// order: for a scene loader, the scene and every mesh, material and camera
/// file it read.
pub fn recording<T>(f: impl FnOnce() -> T) -> (T, Vec<PathBuf>) {
    let outer = OPENED.replace(Some(Vec::new()));
    let value = f();
    let opened = OPENED.replace(outer).unwrap_or_default();
    // An enclosing recording sees these files too.
    OPENED.with_borrow_mut(|outer| {
        if let Some(outer) = outer {
            outer.extend_from_slice(&opened);
        }
    });
    (value, opened)
}

/// The largest mesh (OBJ text, PLY), image or render-state file read: 8 GiB
/// (a state of the largest film, 2^26 pixels of 104 bytes, is 6.5 GiB).
pub const MAX_LARGE_FILE_BYTES: u64 = 8 << 30;

/// The largest MTL or orbiter-camera file read: 64 MiB.
pub const MAX_SMALL_FILE_BYTES: u64 = 64 << 20;

/// Opens `path` for reading if it is a regular file of at most `max_bytes`;
/// the reader stops at `max_bytes` even if the file grows meanwhile.
pub fn open(path: &Path, max_bytes: u64) -> io::Result<io::Take<File>> {
    let file = File::open(path)?;
    let metadata = file.metadata()?;
    if !metadata.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a regular file",
        ));
    }
    if metadata.len() > max_bytes {
        return Err(io::Error::new(
            io::ErrorKind::FileTooLarge,
            format!("larger than {} MiB", max_bytes >> 20),
        ));
    }
    OPENED.with_borrow_mut(|opened| {
        if let Some(opened) = opened {
            opened.push(path.to_owned());
        }
    });
    Ok(file.take(max_bytes))
}

/// The bytes of `path`, a regular file of at most `max_bytes`.
pub fn read_bytes(path: &Path, max_bytes: u64) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open(path, max_bytes)?.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// The text of `path`, a regular UTF-8 file of at most `max_bytes`.
pub fn read_text(path: &Path, max_bytes: u64) -> io::Result<String> {
    let mut text = String::new();
    open(path, max_bytes)?.read_to_string(&mut text)?;
    Ok(text)
}

/// `text` without a leading UTF-8 byte-order mark (U+FEFF), which editors on
/// Windows write and which would otherwise be read as part of the first
/// statement.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_devices_directories_and_files_over_the_limit() {
        let message = |r: io::Result<String>| r.unwrap_err().to_string();
        assert_eq!(
            message(read_text(Path::new("/dev/zero"), 1 << 20)),
            "not a regular file"
        );
        assert!(read_text(Path::new("/"), 1 << 20).is_err());
        let path = std::env::temp_dir().join(format!("mcrender-input-{}.txt", std::process::id()));
        std::fs::write(&path, "0123456789").unwrap();
        assert_eq!(read_text(&path, 10).unwrap(), "0123456789");
        assert_eq!(read_bytes(&path, 10).unwrap(), b"0123456789");
        assert!(message(read_text(&path, 9)).contains("larger than"));
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_byte_order_mark_is_dropped() {
        assert_eq!(strip_bom("\u{feff}v 1 2 3"), "v 1 2 3");
        assert_eq!(strip_bom("v 1 2 3"), "v 1 2 3");
    }

    #[test]
    fn recording_lists_the_files_opened_inside_it() {
        let dir = std::env::temp_dir().join(format!("mcrender-recording-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a.txt"), dir.join("b.txt"));
        std::fs::write(&a, "a").unwrap();
        std::fs::write(&b, "b").unwrap();
        read_text(&a, 1).unwrap();
        let ((inner, text), outer) = recording(|| {
            let inner = recording(|| read_text(&b, 1).unwrap()).1;
            // Refused files are not listed.
            assert!(read_text(&a, 0).is_err());
            (inner, read_text(&a, 1).unwrap())
        });
        assert_eq!((inner, text), (vec![b.clone()], "a".to_owned()));
        assert_eq!(outer, [b, a]);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
