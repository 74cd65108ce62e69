//! OBJ and MTL: the bytes before the first NUL are the OBJ text, those after
//! it the text of every `mtllib` file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use render::scene::{LoadError, obj};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let (obj_bytes, mtl_bytes) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let (Ok(obj_text), Ok(mtl_text)) = (std::str::from_utf8(obj_bytes), std::str::from_utf8(mtl_bytes))
    else {
        return;
    };
    let mtl = |_: &Path| Ok::<_, LoadError>(mtl_text.to_owned());
    let _ = obj::parse(obj_text, Path::new("fuzz.obj"), Some(&mtl));
});
