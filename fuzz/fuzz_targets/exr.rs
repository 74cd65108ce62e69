//! The EXR reader on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use render::image_io::{ImageFormat, decode_image};

fuzz_target!(|data: &[u8]| {
    let _ = decode_image(ImageFormat::Exr, data);
});
