//! Our renders of Mitsuba's BSDFs against Mitsuba 3.9.1's own, scene for
//! scene: for each case of `tests/data/bsdfs/renders/` (a sphere of the BSDF
//! under test on a grey plane, a rectangular area light, a constant
//! background; 32², box filter, `path` with `max_depth` −1 — two parameter
//! sets per model, twosided with two BSDFs, a checkerboard texture, a bitmap
//! on the sphere and on an OBJ quad through its `vt` coordinates), the
//! XML file Mitsuba rendered is loaded by our loader and rendered at
//! [`SPP`] samples per pixel, and compared with Mitsuba's mean image of
//! 16 × 1024 samples, whose variance of the mean is stored beside it
//! (`tests/data/bsdfs/make_renders.py` made both).
//!
//! Acceptance, per case (Mitsuba's convention for its own render tests):
//! per-pixel-channel Z-tests `z = (ours − theirs)/σ`, σ² our variance of
//! the mean plus theirs, pass on ≥ 99.75 % of the 3·32² channels at a
//! threshold Šidák-corrected to α = 0.01 over them; the mean of z lies
//! within ±[`MAX_MEAN_Z`] (a per-pixel test alone is blind to a small bias
//! shared by every pixel); and each channel's image mean agrees within 4
//! standard errors. Pixels that see only the constant background have
//! σ = 0 in both and must agree to [`FLOOR`].
//!
//! The shape of the area light has no `<bsdf>`: Mitsuba makes it black
//! (a default diffuse of reflectance 0 for emitters, 0.5 for other
//! shapes), which this comparison found our loader did not (it gave 0.5:
//! every case was 0.5–1.5 % too bright).
//!
//! Seeds are fixed. `cargo test --release -p mcrender-render --test
//! mitsuba_renders -- --nocapture` prints every statistic.

mod common;

use std::path::{Path, PathBuf};

use glam::DVec3;
use rayon::prelude::*;
use render::image_io::{Image, read_image};
use render::integrator::Integrator;
use render::load::load_scene;
use render::world::World;

use common::{ZTest, render_with, sidak_z};

/// Our samples per pixel: our variance of the mean is then about twice
/// Mitsuba's (our per-sample variance is lower). At 1024, the skew of the
/// glass cases' pixel estimates pulled their mean z to −0.27; at 2048 all
/// lie in [−0.21, −0.03].
const SPP: u32 = 2048;
/// Family-wise α of each case's per-pixel tests.
const ALPHA: f64 = 0.01;
/// The fraction of pixel channels that must pass.
const MIN_PASS_FRACTION: f64 = 0.9975;
/// The bound on the mean of z over the channels with σ > 0.
const MAX_MEAN_Z: f64 = 0.25;
/// What zero-variance pixels (the background) may differ by: Mitsuba's RGB
/// radiances come back from its spectral upsampling 10⁻⁵ off (its
/// background (0.3, 0.35, 0.4) is (0.29999974, 0.35000357, 0.39999616)).
const FLOOR: f64 = 1e-5;

fn renders() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/bsdfs/renders")
}

/// The cases: every scene with its reference.
fn cases() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(renders())
        .expect("the renders folder")
        .filter_map(|entry| {
            let path = entry.expect("an entry").path();
            (path.extension()? == "xml").then(|| path.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    names.sort();
    names
}

/// The outcome of one case: the Z-test and the z of each channel's image mean.
struct Outcome {
    name: String,
    test: ZTest,
    mean_z: DVec3,
}

fn compare(name: &str) -> Outcome {
    let dir = renders();
    let loaded = load_scene(Some(&dir.join(format!("{name}.xml"))), &[], None)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    let scene = loaded.scene;
    let world = World::build(&scene).expect("the scene builds");
    let integrator = Integrator::new(&scene.integrator).expect("a valid integrator");
    let size = (scene.film.width, scene.film.height);
    let seed = 0x5eed ^ name.len() as u64;
    let film = render_with(&world, &integrator, size, SPP, 0, seed);
    assert_eq!(film.rejected_samples(), 0, "{name}: non-finite samples");
    let read = |file: String| -> Image {
        read_image(&dir.join(&file)).unwrap_or_else(|e| panic!("{file}: {e}"))
    };
    let (theirs, their_variance) = (read(format!("{name}.exr")), read(format!("{name}_var.exr")));
    let (ours, our_variance) = (film.mean_image(), film.variance_of_mean_image());
    // Mitsuba's mean of 16 equal values has a rounding variance (~10⁻¹⁷):
    // below FLOOR², a channel is one of zero variance.
    let variance = |i: usize, c: usize| {
        let v = f64::from(our_variance.pixels()[i][c]) + f64::from(their_variance.pixels()[i][c]);
        if v < FLOOR * FLOOR { 0.0 } else { v }
    };
    let channels = 3 * ours.pixels().len();
    let test = ZTest::new(&ours, &theirs, variance, sidak_z(ALPHA, channels), FLOOR);
    // The image means: the pixels' estimates are independent.
    let n = ours.pixels().len() as f64;
    let mut difference = DVec3::ZERO;
    let mut variance_sum = DVec3::ZERO;
    for i in 0..ours.pixels().len() {
        difference += ours.pixels()[i].as_dvec3() - theirs.pixels()[i].as_dvec3();
        variance_sum += DVec3::new(variance(i, 0), variance(i, 1), variance(i, 2));
    }
    let mean_z = (difference / n) / (variance_sum / (n * n)).max(DVec3::splat(1e-30)).powf(0.5);
    Outcome {
        name: name.to_owned(),
        test,
        mean_z,
    }
}

#[test]
fn bsdfs_render_as_mitsuba_renders_them() {
    let names = cases();
    assert!(names.len() >= 17, "cases: {names:?}");
    let outcomes: Vec<Outcome> = names.par_iter().map(|name| compare(name)).collect();
    let mut failed = Vec::new();
    for Outcome { name, test, mean_z } in &outcomes {
        println!("{name}: {test}; image mean z {mean_z:.2}");
        if test.pass_fraction() < MIN_PASS_FRACTION
            || test.mean_z.abs() > MAX_MEAN_Z
            || mean_z.abs().max_element() > 4.0
        {
            failed.push(format!("{name}: {test}; image mean z {mean_z:.2}"));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
}
