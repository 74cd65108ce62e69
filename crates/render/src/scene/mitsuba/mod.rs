//! Mitsuba XML scene files (versions 0.4 to 3.x): the subset of DESIGN.md §5
//! and the format as Mitsuba 3 reads it, with Mitsuba's defaults and its
//! strictness (`docs/scenes.md` has the table of elements).
//!
//! Supported (anything else is an error naming the file, line and element):
//!
//! - `<scene version>`: 3.x and 2.x as they are; 0.4–0.6 upgraded as Mitsuba
//!   3 does (camelCase names to snake_case, `<lookAt>`, `ldrfilm`, `uoffset`…
//!   to `to_uv`), with one warning. `<include filename>` (a `<scene>`'s
//!   children spliced in, another root element nested), `<path value>` (the
//!   search path of includes, meshes and spectra), `<alias id as>`, and
//!   `<ref id>` (with an optional `name`) to any top-level bsdf, emitter,
//!   sampler or film, declared before or after it.
//! - `<default name value>` and `$name` in any
//!   attribute value; overrides (`-D name=value`) win over defaults. As in
//!   Mitsuba, an override need not be declared but must then be used.
//!   Defaults are collected first, so a `$name` may precede its `<default>`.
//! - Colours: `<rgb>`, `<srgb>` (`#rrggbb` or numbers, sRGB-decoded), `<float>`,
//!   `<spectrum value="λ:v, …">`, `<spectrum filename>` (.spd), one-number
//!   spectra, black bodies; spectra become RGB as Mitsuba's RGB variants
//!   convert them (`spectrum`).
//! - `<integrator>`: `path` (`max_depth` −1, `rr_depth` 5), `direct`
//!   (`shading_samples` 1, `emitter_samples` and `bsdf_samples` defaulting to
//!   it), the debug `albedo` and `normals`; all take `hide_emitters` (false)
//!   and mcrender's `<string name="strategy">`. None given: `path`.
//! - `<sensor type="perspective">`: `fov` with `fov_axis` (x), or
//!   `focal_length` (50 mm on the film diagonal, Mitsuba's default),
//!   `focus_distance` (no effect for a pinhole), `near_clip` (0.01),
//!   `far_clip` (10⁴), `to_world`;
//!   a nested `<sampler>` (`sample_count`, 4) whose type maps to ours:
//!   independent → independent, stratified and multijitter → stratified,
//!   ldsampler → sobol (orthogonal and others are an error) and `<film
//!   type="hdrfilm">` (`width` 768, `height` 576, `crop_offset_x/y`,
//!   `crop_width/height`, `sample_border`; output options such as
//!   `file_format`, `pixel_format` or `banner` accepted with one warning;
//!   `<rfilter>` box, tent, gaussian — the default —, mitchell, catmullrom,
//!   lanczos with Mitsuba's parameters, by importance sampling:
//!   `film::filter`). No sensor: that camera at the origin looking down +z.
//! - `<bsdf>`: `diffuse` (`reflectance` 0.5), `phong` (ours:
//!   `diffuse_reflectance` 0.5, `specular_reflectance` 0.2, `exponent` 30),
//!   `twosided` around one bsdf; colours as `<rgb>` (one or three numbers),
//!   `<float>` or a constant `<spectrum>`. Top level with an `id`, referenced
//!   by `<ref id>` after their declaration, or nested in a shape.
//! - `<shape>`: `obj`, `ply` (`filename` relative to the scene file,
//!   `face_normals`), `rectangle`, `disk`, `cube` (`face_normals`), `sphere`
//!   (`center` 0, `radius` 1); all take `to_world` and `flip_normals`. A
//!   shape without bsdf gets diffuse 0.5. Meshes without normals get
//!   Mitsuba's smooth vertex normals unless `face_normals` is true. A nested
//!   `<emitter type="area">` (`radiance` 1) makes it a light.
//! - Top-level `<emitter>`: `point` (`intensity` 1, `position` or
//!   `to_world`), `constant` (`radiance` 1).
//! - `<transform>`: `matrix` (16 numbers row-major, or 9 for the linear
//!   part), `lookat` (origin, target, optional up), `translate`, `scale`,
//!   `rotate` (degrees); in file order, each applied after the ones before
//!   (M = T_last · … · T_first). It must be affine and invertible.
//!
//! The format's mechanics (defaults, substitution, values, transforms,
//! positions for messages) are in `xml`; the plugins, with their parameters
//! and what each builds, in the table of `plugins`.
//!
//! Every number must be finite; a parameter a plugin does not take, a second
//! value of one parameter, an element that does not belong, a file larger than
//! [`MAX_FILE_BYTES`], more than [`MAX_XML_NODES`] nodes, plugins nested
//! deeper than [`MAX_NESTING`] or `$name` substitutions inserting more than
//! [`MAX_SUBSTITUTED_BYTES`] are errors.

mod plugins;
mod spectrum;
mod xml;

use std::path::Path;

pub(crate) use plugins::default_bsdf;

use super::description::SceneDescription;
use super::error::LoadError;

/// The largest scene file read (meshes live in their own files).
pub const MAX_FILE_BYTES: usize = 16 << 20;
/// The most XML nodes (elements, texts, comments) a scene may have.
pub const MAX_XML_NODES: u32 = 1 << 20;
/// The deepest nesting of plugins (`<scene>` is level 0).
pub const MAX_NESTING: usize = 16;
/// The deepest nesting of `<include>`s (Mitsuba's limit).
pub const MAX_INCLUDE_DEPTH: usize = 15;
/// The most bytes `$name` substitution may insert into a scene's attributes
/// in all, so that a long `<default>` used many times cannot fill memory.
pub const MAX_SUBSTITUTED_BYTES: usize = MAX_FILE_BYTES;

fn too_large() -> String {
    format!("is larger than {} MiB", MAX_FILE_BYTES >> 20)
}

/// Loads a Mitsuba 3 scene file with `-D name=value` overrides.
pub fn load(path: &Path, overrides: &[(String, String)]) -> Result<SceneDescription, LoadError> {
    let bytes = crate::input::read_bytes(path, MAX_FILE_BYTES as u64)
        .map_err(|e| LoadError::file(path, format!("cannot read: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|_| LoadError::file(path, "is not UTF-8 text"))?;
    let base_dir = path.parent().unwrap_or(Path::new(""));
    load_str(&text, base_dir, &path.display().to_string(), overrides)
}

/// Loads a Mitsuba 3 scene from `text`; mesh file names are relative to
/// `base_dir` and errors name `source_name`.
pub fn load_str(
    text: &str,
    base_dir: &Path,
    source_name: &str,
    overrides: &[(String, String)],
) -> Result<SceneDescription, LoadError> {
    let document = xml::read(text, source_name, base_dir, overrides)?;
    plugins::build(&document, source_name)
}
