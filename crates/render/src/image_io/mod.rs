//! Image files: [`Image`]s read and written as OpenEXR, PFM, Radiance HDR or
//! PNG, the format chosen by the file's extension.
//!
//! EXR (float32 R, G, B), PFM and HDR hold linear values and are written as
//! they are; PNG is an 8-bit sRGB preview of the image times 2^exposure.
//! Readers find EXR channels by name (R, G, B, or Y as grey), read PFM in
//! either byte order, and decode PNG from sRGB to linear. Writes are atomic:
//! the bytes go to a temporary file in the target's directory, which is then
//! renamed over the target, so an interrupted write never leaves a truncated
//! image behind.

mod hdr;
mod openexr;
mod pfm;
mod png;
mod rgb_image;

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};

use crate::atomic_file::write_atomically;
use crate::input;

pub use png::{linear_to_srgb, srgb_to_linear};
pub use rgb_image::Image;

/// The image file formats, one per extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageFormat {
    /// OpenEXR (`.exr`), linear float32.
    Exr,
    /// Portable float map (`.pfm`), linear float32.
    Pfm,
    /// Radiance RGBE (`.hdr`), linear with an 8-bit mantissa.
    Hdr,
    /// PNG (`.png`), 8-bit sRGB.
    Png,
}

/// The extensions [`ImageFormat::from_path`] accepts, for messages.
const SUPPORTED: &str = ".exr, .pfm, .hdr, .png";

impl ImageFormat {
    /// The format named by `path`'s extension, case-insensitively.
    pub fn from_path(path: &Path) -> Option<Self> {
        let extension = path.extension()?.to_str()?.to_ascii_lowercase();
        match extension.as_str() {
            "exr" => Some(Self::Exr),
            "pfm" => Some(Self::Pfm),
            "hdr" => Some(Self::Hdr),
            "png" => Some(Self::Png),
            _ => None,
        }
    }
}

impl fmt::Display for ImageFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Exr => "OpenEXR",
            Self::Pfm => "PFM",
            Self::Hdr => "Radiance HDR",
            Self::Png => "PNG",
        })
    }
}

/// How [`write_image`] renders values that the format cannot hold linearly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WriteOptions {
    /// PNG only: the image is multiplied by 2^`exposure_stops` before sRGB
    /// encoding. Linear formats ignore it.
    pub exposure_stops: f32,
    /// EXR only: the samples per pixel the image holds, written as the
    /// header's integer attribute `spp` (other formats have no place for it).
    pub spp: Option<u32>,
}

/// Why an image file could not be read or written. Each names the file.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The extension names no supported format.
    #[error("{path}: unknown image format {extension:?}; supported extensions: {SUPPORTED}")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// Its extension, empty if it has none.
        extension: String,
    },
    /// The file system refused to read or write.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error (shown in the message, so not also
        /// chained as the error's source).
        error: io::Error,
    },
    /// The file is not a valid file of its format (garbage, truncated, unsupported variant).
    #[error("{path}: invalid {format} file: {reason}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// The format its extension names.
        format: ImageFormat,
        /// What is wrong.
        reason: String,
    },
    /// The image cannot be encoded in this format (for instance, it has no pixels).
    #[error("{path}: cannot write this image as {format}: {reason}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// The format its extension names.
        format: ImageFormat,
        /// What is wrong.
        reason: String,
    },
}

/// Reads the image at `path`, in the format its extension names.
pub fn read_image(path: &Path) -> Result<Image, ImageError> {
    let format = format_of(path)?;
    let bytes =
        input::read_bytes(path, input::MAX_LARGE_FILE_BYTES).map_err(|error| ImageError::Io {
            path: path.to_owned(),
            error,
        })?;
    decode_image(format, &bytes).map_err(|reason| ImageError::Malformed {
        path: path.to_owned(),
        format,
        reason,
    })
}

/// Decodes the bytes of an image file of `format`; the error says what is
/// wrong with them. [`read_image`] is this on a file's contents.
pub fn decode_image(format: ImageFormat, bytes: &[u8]) -> Result<Image, String> {
    match format {
        ImageFormat::Exr => openexr::decode(bytes),
        ImageFormat::Pfm => pfm::decode(bytes),
        ImageFormat::Hdr => hdr::decode(bytes),
        ImageFormat::Png => png::decode(bytes),
    }
}

/// The samples per pixel an EXR file says it holds (its `spp` attribute,
/// written by `render --time`), if it says so.
pub fn exr_spp(path: &Path) -> Option<u32> {
    openexr::spp_attribute(input::open(path, input::MAX_LARGE_FILE_BYTES).ok()?)
}

/// Writes `image` to `path` atomically, in the format its extension names:
/// `.exr`, `.pfm` and `.hdr` linear, `.png` sRGB after `options.exposure_stops`.
pub fn write_image(path: &Path, image: &Image, options: &WriteOptions) -> Result<(), ImageError> {
    let format = format_of(path)?;
    let encoded = if image.pixels().is_empty() {
        Err("the image has no pixels".to_owned())
    } else {
        match format {
            ImageFormat::Exr => openexr::encode(image, options.spp),
            ImageFormat::Pfm => Ok(pfm::encode(image)),
            ImageFormat::Hdr => hdr::encode(image),
            ImageFormat::Png => png::encode(image, options.exposure_stops),
        }
    };
    let bytes = encoded.map_err(|reason| ImageError::Encode {
        path: path.to_owned(),
        format,
        reason,
    })?;
    write_atomically(path, &bytes).map_err(|error| ImageError::Io {
        path: path.to_owned(),
        error,
    })
}

fn format_of(path: &Path) -> Result<ImageFormat, ImageError> {
    ImageFormat::from_path(path).ok_or_else(|| ImageError::UnknownFormat {
        path: path.to_owned(),
        extension: path
            .extension()
            .map(|e| e.to_string_lossy().into_owned())
            .unwrap_or_default(),
    })
}
