//! What each fuzz target does with its bytes, shared by the libFuzzer targets
//! of fuzz/ and the regression test that replays their findings
//! (tests/fuzz_regressions.rs, data in tests/data/fuzz/<target>/).
//!
//! Each function feeds arbitrary bytes to one loader or reader and returns
//! whether it accepted them; any outcome but a panic, a hang or a runaway
//! allocation is correct.
#![allow(dead_code)]

use std::path::Path;

use render::image_io::{ImageFormat, decode_image};
use render::render_state::RenderState;
use render::scene::{LoadError, mitsuba, obj, orbiter, ply, validate};

/// A target: bytes in, whether the loader accepted them.
pub type Target = fn(&[u8]) -> bool;

/// The targets by name (the fuzz binary and the data directory).
pub const TARGETS: [(&str, Target); 7] = [
    ("mitsuba", mitsuba_xml),
    ("obj", obj_mtl),
    ("ply", ply_mesh),
    ("orbiter", orbiter_camera),
    ("exr", exr_image),
    ("pfm", pfm_image),
    ("state", render_state),
];

/// A Mitsuba scene, loaded and validated; mesh files it names do not exist.
pub fn mitsuba_xml(data: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(data) else {
        return false;
    };
    mitsuba::load_str(text, Path::new("/nonexistent"), "fuzz.xml", &[])
        .and_then(|mut scene| validate::validate_and_clean(&mut scene))
        .is_ok()
}

/// An OBJ file (the bytes before the first NUL) whose every `mtllib` has the
/// text after it.
pub fn obj_mtl(data: &[u8]) -> bool {
    let (obj_bytes, mtl_bytes) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let (Ok(obj_text), Ok(mtl_text)) = (
        std::str::from_utf8(obj_bytes),
        std::str::from_utf8(mtl_bytes),
    ) else {
        return false;
    };
    let mtl = |_: &Path| Ok::<_, LoadError>(mtl_text.to_owned());
    obj::parse(obj_text, Path::new("fuzz.obj"), Some(&mtl)).is_ok()
}

/// A PLY mesh, ASCII or binary.
pub fn ply_mesh(data: &[u8]) -> bool {
    ply::parse(data, Path::new("fuzz.ply")).is_ok()
}

/// An orbiter camera file.
pub fn orbiter_camera(data: &[u8]) -> bool {
    std::str::from_utf8(data).is_ok_and(|text| orbiter::parse(text, Path::new("fuzz.txt")).is_ok())
}

/// An OpenEXR image.
pub fn exr_image(data: &[u8]) -> bool {
    decode_image(ImageFormat::Exr, data).is_ok()
}

/// A PFM image.
pub fn pfm_image(data: &[u8]) -> bool {
    decode_image(ImageFormat::Pfm, data).is_ok()
}

/// A render state (`--checkpoint`, `--resume`, `merge`).
pub fn render_state(data: &[u8]) -> bool {
    RenderState::from_bytes(data).is_ok()
}
