//! PLY: ASCII and binary meshes from arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = render::scene::ply::parse(data, Path::new("fuzz.ply"));
});
