//! Mitsuba XML: parse and validate arbitrary text (mesh files do not exist).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data)
        && let Ok(mut scene) =
            render::scene::mitsuba::load_str(text, Path::new("/nonexistent"), "fuzz.xml", &[])
    {
        let _ = render::scene::validate::validate_and_clean(&mut scene);
    }
});
