//! Opening the files a scene reads (scene, meshes, materials, cameras): only
//! regular files, and none larger than its format's limit, so that a scene
//! naming `/dev/zero`, a FIFO or a huge file fails with a message instead of
//! filling memory.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use super::LoadError;

/// The largest mesh file (OBJ text, PLY) read: 4 GiB.
pub const MAX_MESH_BYTES: u64 = 4 << 30;

/// The largest MTL or orbiter-camera file read: 64 MiB.
pub const MAX_SMALL_FILE_BYTES: u64 = 64 << 20;

/// Opens `path` for reading if it is a regular file of at most `max_bytes`;
/// the reader stops at `max_bytes` even if the file grows meanwhile.
pub fn open(path: &Path, max_bytes: u64) -> Result<std::io::Take<File>, LoadError> {
    let unreadable = |e: std::io::Error| LoadError::file(path, format!("cannot read: {e}"));
    let file = File::open(path).map_err(unreadable)?;
    let metadata = file.metadata().map_err(unreadable)?;
    if !metadata.is_file() {
        return Err(LoadError::file(path, "is not a regular file"));
    }
    if metadata.len() > max_bytes {
        return Err(LoadError::file(
            path,
            format!("is larger than {} MiB", max_bytes >> 20),
        ));
    }
    Ok(file.take(max_bytes))
}

/// The text of `path`, a regular UTF-8 file of at most `max_bytes`.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, LoadError> {
    let mut text = String::new();
    open(path, max_bytes)?
        .read_to_string(&mut text)
        .map_err(|e| LoadError::file(path, format!("cannot read: {e}")))?;
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_devices_directories_and_files_over_the_limit() {
        let message = |r: Result<String, LoadError>| r.unwrap_err().to_string();
        assert!(message(read_text(Path::new("/dev/zero"), 1 << 20)).contains("not a regular file"));
        assert!(message(read_text(Path::new("/"), 1 << 20)).contains("/"));
        let path = std::env::temp_dir().join(format!("mcrender-input-{}.txt", std::process::id()));
        std::fs::write(&path, "0123456789").unwrap();
        assert_eq!(read_text(&path, 10).unwrap(), "0123456789");
        assert!(message(read_text(&path, 9)).contains("is larger than"));
        std::fs::remove_file(&path).unwrap();
    }
}
