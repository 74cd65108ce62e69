//! What the lab writes besides pictures: an image as an EXR and its PNG
//! preview, text files, and base64 for the report's data URIs.

use std::path::Path;

use anyhow::{Context, Result};
use render::image_io::{Image, WriteOptions, write_image};

/// Writes `image` as `stem.exr` and `stem.png` in `dir`.
pub fn write_exr_and_png(dir: &Path, stem: &str, image: &Image, exposure: f32) -> Result<()> {
    let options = WriteOptions {
        exposure_stops: exposure,
        ..WriteOptions::default()
    };
    write_image(&dir.join(format!("{stem}.exr")), image, &options)?;
    write_image(&dir.join(format!("{stem}.png")), image, &options)?;
    Ok(())
}

/// Writes `text` to `path`, naming the file on failure.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("{}: cannot write", path.display()))
}

/// Standard base64 (RFC 4648, with padding) of `bytes`, for data URIs.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> shift) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648() {
        for (input, output) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), output);
        }
    }
}
