//! Every flag of `mcrender render`, `compare`, `convergence` and `merge` does
//! what its help says, shown by its effect on the images and numbers, not by
//! an exit status: one row of [`ROWS`] per flag, and a flag that has no row
//! here names the test that checks it in [`ELSEWHERE`]
//! ([`every_flag_has_a_row`] fails on a flag of a `--help` that is in
//! neither). Where a flag has a scene-file equivalent (the integrator's
//! `emitter_samples`, `bsdf_samples`, `strategy`, `max_depth`; the sampler's
//! `sample_count`), its row also checks that both give the same image, byte
//! for byte.
//!
//! Two scenes are written here. **sky**: a diffuse plane (ρ = 1/2) under a
//! constant environment (L = 1) that fills the film. Every point of the plane
//! sees the same integral, Lr = ρL = 1/2, and each estimator's per-sample
//! value X has a closed-form variance (u = cos θ):
//!
//! | estimator | X | Var X |
//! |---|---|---|
//! | light sampling (uniform on the sphere, pdf 1/4π) | 4ρ max(u, 0), u uniform on [−1, 1] | 16ρ²/6 − ρ² = 5/12 |
//! | `uniform-hemisphere`, path `--bounce uniform` | 2ρu, u uniform on [0, 1] | 4ρ²/3 − ρ² = 1/12 |
//! | `theta-phi` | ρπ sin θ cos θ, θ uniform on [0, π/2] | ρ²(π²/8 − 1) |
//! | `cosine`, `bsdf`, path `--nee off` with cosine or BSDF bounces | ρ | 0 |
//!
//! The pixel footprint adds nothing (the integrand is the same everywhere),
//! so the pixels are independent and identically distributed, and the
//! spread of their variances over the film is the standard error of its
//! mean. **lamps**: a Blinn-Phong plane lit by two rectangle lights outside
//! the view, a small bright one and a large dim one (powers ≈ 10 : 3, areas
//! ≈ 1 : 3, so the three light picks differ), for the flags that choose
//! between lights and techniques.
//!
//! Tolerances: an image mean is within 4 of its standard errors of the
//! expected value (or of another render's mean, with both errors); a film's
//! mean variance of the mean is within 4 of its standard errors of the
//! closed form. Every seed is fixed, so each check passes or fails always;
//! at 4σ a correct estimator fails one check in 16 000. The breakages they
//! catch (e.g. the per-sample variance instead of the variance of the mean:
//! 8× the closed form at 8 spp, 60 standard errors off) are listed in
//! docs/testing.md. Films are 32² at 8 spp or smaller: the file runs in a
//! few seconds.

// Not every helper of the shared module is used here.
#[allow(dead_code)]
mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use common::{assert_success, cornell_xml, read, read_json, render_cornell, run, scratch, stderr};
use render::image_io::Image;
use serde_json::Value;

// ------------------------------------------------------------------ table --

/// One row: the commands and the flag, what the row checks, and the check
/// (run in a scratch directory of its own).
struct Row {
    commands: &'static [&'static str],
    flag: &'static str,
    checks: &'static str,
    run: fn(&Path),
}

const ROWS: &[Row] = &[
    Row {
        commands: &["render"],
        flag: "--variance",
        checks: "sky, light sampling, 8 spp: the mean variance is (5/12)/8, the variance of the mean",
        run: variance,
    },
    Row {
        commands: &["render"],
        flag: "--spp",
        checks: "sky: 32 spp give a variance of (5/12)/32 and stats spp 32; = `-D spp=32` (sample_count) byte for byte under the stratified sampler",
        run: spp,
    },
    Row {
        commands: &["render"],
        flag: "--light-samples",
        checks: "sky, light sampling: 4 samples give (5/12)/(4·8), mean still 1/2; = emitter_samples 4",
        run: light_samples,
    },
    Row {
        commands: &["render"],
        flag: "--bsdf-samples",
        checks: "sky, uniform-hemisphere: 4 samples give (1/12)/(4·8), mean still 1/2; = bsdf_samples 4",
        run: bsdf_samples,
    },
    Row {
        commands: &["render"],
        flag: "--strategy",
        checks: "sky: each strategy's variance is its closed form and its mean 1/2; lamps: the 7 images all differ; = strategy in the XML",
        run: strategy,
    },
    Row {
        commands: &["render"],
        flag: "--light-allocation",
        checks: "lamps: per-light traces one shadow ray per light (3 rays a sample, total 2), another image, the same mean; total is the default",
        run: light_allocation,
    },
    Row {
        commands: &["render"],
        flag: "--light-pick",
        checks: "lamps, direct and path: uniform, power, area give three images with the same mean; power is the default",
        run: light_pick,
    },
    Row {
        commands: &["render"],
        flag: "--mis-heuristic",
        checks: "lamps, mis: balance changes the image, not its mean; power is the default",
        run: mis_heuristic,
    },
    Row {
        commands: &["render"],
        flag: "--mis-beta",
        checks: "lamps, mis: --mis-beta 3 alone = --mis-heuristic power --mis-beta 3 ≠ the default; --mis-beta 2 = the default; the same mean",
        run: mis_beta,
    },
    Row {
        commands: &["render"],
        flag: "--nee",
        checks: "sky, path: off leaves cosine bounces alone, variance 0 and mean 1/2 exactly; on (the default) has variance; lamps: off keeps the mean",
        run: nee,
    },
    Row {
        commands: &["render"],
        flag: "--bounce",
        checks: "sky, path, --nee off: uniform has variance (1/12)/8, cosine and bsdf 0; lamps: three images, the same mean; bsdf is the default",
        run: bounce,
    },
    Row {
        commands: &["render"],
        flag: "--nee-sampling",
        checks: "lamps, path: area, solid-angle, auto give three images with the same mean; auto is the default",
        run: nee_sampling,
    },
    Row {
        commands: &["render"],
        flag: "--ris-candidates",
        checks: "lamps, --strategy ris: 1, 4, 8 candidates give three images with the same mean, 4 the default, 8 less variance than 1; --nee-sampling ris likewise for 1 and 4; refused without ris",
        run: ris_candidates,
    },
    Row {
        commands: &["render"],
        flag: "--ris-source",
        checks: "lamps, --strategy ris: light and mis give two images with the same mean, light the default; refused without ris",
        run: ris_source,
    },
    Row {
        commands: &["render"],
        flag: "--ao-sampling",
        checks: "sky, ao (AO = 1): uniform-hemisphere has variance (1/3)/8, theta-phi (π²/8 − 1)/8, cosine 0 with mean 1 exactly; = strategy in the XML; cosine is the default",
        run: ao_sampling,
    },
    Row {
        commands: &["render"],
        flag: "--ao-samples",
        checks: "sky, ao, uniform-hemisphere: 4 samples give (1/3)/(4·8), mean still 1; = shading_samples 4",
        run: ao_samples,
    },
    Row {
        commands: &["render"],
        flag: "--ao-distance",
        checks: "sky, ao: any distance leaves AO = 1 exactly (cosine); Cornell box: 0.05 is brighter than 2 by > 8 SE; = ray_length in the XML",
        run: ao_distance,
    },
    Row {
        commands: &["render"],
        flag: "--exposure",
        checks: "Cornell box: the PNG at EV −1 and +1 is the sRGB code of the EXR × 2^EV, byte for byte; the EXR does not change",
        run: render_exposure,
    },
    Row {
        commands: &["render"],
        flag: "--integrator",
        checks: "Cornell box, albedo, 4 spp: every pixel is a mean of 4 of the walls' reflectances (or black); ≥ 40 % white, red at the left, green at the right",
        run: albedo,
    },
    Row {
        commands: &["render"],
        flag: "--max-depth",
        checks: "Cornell box: --max-depth 3 = -D max_depth=3 byte for byte, and brighter than depth 2 in every channel",
        run: max_depth,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--reference",
        checks: "the RMSE reported is the RMSE against the file, computed here; no reference is rendered",
        run: reference,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--threads",
        checks: "1 and 2 threads: the same images byte for byte and the same numbers",
        run: lab_threads,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--seed",
        checks: "compare's image is `render --seed S` byte for byte; another seed, other numbers",
        run: lab_seed,
    },
    Row {
        commands: &["compare"],
        flag: "--exposure",
        checks: "each PNG preview is the sRGB code of its EXR × 2^EV, byte for byte",
        run: compare_exposure,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--camera",
        checks: "an OBJ scene with an orbiter file renders at the file's window size (12×8)",
        run: lab_camera,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--res",
        checks: "an OBJ scene (no film of its own) renders at --res 10x6, over the orbiter file's 12×8",
        run: lab_res,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--variant",
        checks: "nl4='--strategy mis --light-samples 4': compare's and convergence's images = render with those flags byte for byte, the table names it; a path variant's image = render's and its reference is the path tracer's; direct and path variants together need --reference",
        run: lab_variant,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--seeds",
        checks: "--seeds 3 from seed 5: relMSE is the mean of the runs of seeds 5, 6 and 7 (each rendered alone), its interval t(0.975; 2)·s/√3 computed here; one run says so",
        run: lab_seeds,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--reference-spp",
        checks: "the reference holds that many spp; its own relMSE at 16 spp is 8–32× that at 256 (16 expected); a reference of 2× the compared spp is warned about, one of 32× is not",
        run: lab_reference_spp,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--region",
        checks: "left=0,0,4,8 on an 8² film: the block's RMSE is the RMSE of those pixels computed here, in compare and in convergence; a region past the film is refused",
        run: lab_region,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--mask",
        checks: "a PNG white on the left half: its block (named after the file) equals --region 0,0,4,8 exactly",
        run: lab_mask,
    },
    Row {
        commands: &["compare", "convergence"],
        flag: "--exclude-emitters",
        checks: "Cornell box 16²: emitters.png is white on every pixel of the lamp (reference > 2), the RMSE is that of the other pixels computed here and below the RMSE with them",
        run: lab_exclude_emitters,
    },
    Row {
        commands: &["merge"],
        flag: "--exposure",
        checks: "the merged PNG is the sRGB code of the merged EXR × 2^EV, byte for byte",
        run: merge_exposure,
    },
];

/// The flags checked by another test: commands, flag, `file::test`.
const ELSEWHERE: &[(&[&str], &str, &str)] = &[
    (&["render"], "-D", "cli.rs::define_overrides_scene_defaults"),
    (
        &["render"],
        "--camera",
        "cli.rs::obj_scene_with_orbiter_camera",
    ),
    (
        &["render"],
        "--output",
        "cli.rs::default_render_is_the_cornell_box_at_256",
    ),
    (
        &["render"],
        "--spp-range",
        "checkpoint.rs::four_processes_on_disjoint_ranges_merge_to_the_single_render_bit_for_bit",
    ),
    (
        &["render"],
        "--checkpoint",
        "checkpoint.rs::a_render_killed_mid_way_resumes_to_the_uninterrupted_render_bit_for_bit",
    ),
    (
        &["render"],
        "--checkpoint-every",
        "checkpoint.rs::a_render_killed_mid_way_resumes_to_the_uninterrupted_render_bit_for_bit",
    ),
    (
        &["render"],
        "--resume",
        "checkpoint.rs::a_render_killed_mid_way_resumes_to_the_uninterrupted_render_bit_for_bit",
    ),
    (&["render"], "--time", "cli.rs::time_limit_stops_early"),
    (
        &["render"],
        "--res",
        "cli.rs::res_sets_the_film_of_every_format",
    ),
    (
        &["render"],
        "--seed",
        "cli.rs::threads_do_not_change_the_image_but_the_seed_does",
    ),
    (
        &["render"],
        "--threads",
        "cli.rs::threads_do_not_change_the_image_but_the_seed_does",
    ),
    (
        &["render"],
        "--sampler",
        "cli.rs::samplers_are_deterministic_and_distinct",
    ),
    (
        &["render"],
        "--accel",
        "cli.rs::accel_backends_render_the_same_image",
    ),
    (&["render"], "--stats", "cli.rs::stats_and_variance_files"),
    (
        &["compare"],
        "-D",
        "lab.rs::compare_writes_every_file_and_ranks_light_sampling_first",
    ),
    (
        &["compare"],
        "--strategies",
        "lab.rs::compare_writes_every_file_and_ranks_light_sampling_first",
    ),
    (
        &["compare"],
        "--spp",
        "lab.rs::compare_writes_every_file_and_ranks_light_sampling_first",
    ),
    (
        &["compare"],
        "--out",
        "lab.rs::compare_writes_every_file_and_ranks_light_sampling_first",
    ),
    (
        &["compare"],
        "--samplers",
        "lab.rs::compare_ranks_samplers_as_techniques",
    ),
    (
        &["compare"],
        "--time",
        "lab.rs::compare_at_equal_time_against_a_reference_file",
    ),
    (
        &["convergence"],
        "-D",
        "lab.rs::convergence_of_an_unbiased_strategy_has_slope_minus_one_half",
    ),
    (
        &["convergence"],
        "--strategy",
        "lab.rs::convergence_of_an_unbiased_strategy_has_slope_minus_one_half",
    ),
    (
        &["convergence"],
        "--max-spp",
        "lab.rs::convergence_of_an_unbiased_strategy_has_slope_minus_one_half",
    ),
    (
        &["convergence"],
        "--out",
        "lab.rs::convergence_of_an_unbiased_strategy_has_slope_minus_one_half",
    ),
    (
        &["convergence"],
        "--sampler",
        "lab.rs::convergence_names_its_sampler",
    ),
    (
        &["merge"],
        "--output",
        "checkpoint.rs::four_processes_on_disjoint_ranges_merge_to_the_single_render_bit_for_bit",
    ),
    (
        &["merge"],
        "--variance",
        "checkpoint.rs::four_processes_on_disjoint_ranges_merge_to_the_single_render_bit_for_bit",
    ),
    (
        &["merge"],
        "--state",
        "checkpoint.rs::four_processes_on_disjoint_ranges_merge_to_the_single_render_bit_for_bit",
    ),
    (
        &["merge"],
        "--allow-gaps",
        "checkpoint.rs::four_processes_on_disjoint_ranges_merge_to_the_single_render_bit_for_bit",
    ),
];

/// Runs every row, each in its own directory, and reports the rows that
/// failed by flag.
#[test]
fn every_flag_has_the_effect_it_promises() {
    let dir = scratch("rows");
    let mut failed = Vec::new();
    for row in ROWS {
        let name = format!("{}{}", row.commands.join("+"), row.flag);
        let row_dir = dir.join(&name);
        std::fs::create_dir_all(&row_dir).expect("create the row's directory");
        if catch_unwind(AssertUnwindSafe(|| (row.run)(&row_dir))).is_err() {
            failed.push(format!("{name}: {}", row.checks));
        }
    }
    assert!(
        failed.is_empty(),
        "{} rows failed (their messages are above):\n  {}",
        failed.len(),
        failed.join("\n  ")
    );
}

/// Every flag of the four commands' `--help` has a row here or names the
/// test (one that exists) that checks it elsewhere.
#[test]
fn every_flag_has_a_row() {
    let dir = scratch("help");
    let tests = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    for (_, _, place) in ELSEWHERE {
        let (file, test) = place.split_once("::").expect("file::test");
        let source = std::fs::read_to_string(tests.join(file)).expect("read the test file");
        assert!(source.contains(&format!("fn {test}()")), "no test {place}");
    }
    let mut missing = Vec::new();
    for command in ["render", "compare", "convergence", "merge"] {
        let help = assert_success(&run(&dir, &[command, "--help"]), command).stdout;
        for flag in help_flags(&help) {
            let covered = |commands: &[&str], f: &str| commands.contains(&command) && f == flag;
            if !ROWS.iter().any(|r| covered(r.commands, r.flag))
                && !ELSEWHERE.iter().any(|(c, f, _)| covered(c, f))
            {
                missing.push(format!("{command} {flag}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "flags with no row and no test elsewhere: {}",
        missing.join(", ")
    );
}

/// The flags of a `--help` text: `--long` names, or `-X` where there is no
/// long one (not `--help`).
fn help_flags(help: &str) -> Vec<String> {
    help.lines()
        .map(str::trim_start)
        .filter(|line| line.starts_with('-') && !line.starts_with("- "))
        .filter_map(|line| {
            let names: Vec<&str> = line
                .split([' ', ','])
                .filter(|word| !word.is_empty())
                .take_while(|word| word.starts_with('-'))
                .collect();
            let long = names.iter().find(|n| n.starts_with("--"));
            long.or(names.first()).map(|n| (*n).to_owned())
        })
        .filter(|flag| flag != "--help")
        .collect()
}

// ----------------------------------------------------------------- scenes --

/// A Mitsuba scene: `integrator`, a `$res`² film (default 32) at `$spp`
/// (default 8) samples per pixel, seen from (0, 0, 4) down −z with a 40°
/// field of view (the plane z = 0 is seen over |x|, |y| < 1.46), and `body`.
fn scene(integrator: &str, body: &str) -> String {
    format!(
        r#"<scene version="3.0.0">
<default name="res" value="32"/>
<default name="spp" value="8"/>
{integrator}
<sensor type="perspective">
<float name="fov" value="40"/>
<transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
<sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>
<film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/><rfilter type="box"/></film>
</sensor>
{body}
</scene>
"#
    )
}

/// The 20 × 20 plane z = 0 with `bsdf`.
fn plane(bsdf: &str) -> String {
    format!(
        r#"<shape type="rectangle"><transform name="to_world"><scale value="10"/></transform>{bsdf}</shape>"#
    )
}

/// A diffuse plane, ρ = 1/2, under a constant environment, L = 1.
fn sky_body() -> String {
    let ground = plane(r#"<bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>"#);
    format!(r#"<emitter type="constant"><rgb name="radiance" value="1"/></emitter>{ground}"#)
}

/// A Blinn-Phong plane; a 0.8² lamp of radiance 16 at (2.4, 0, 1.2) and a
/// 1.4² lamp of radiance 1.5 at (−2.6, 0, 1.5), both facing the origin.
fn lamps_body() -> String {
    let ground = plane(
        r#"<bsdf type="phong"><rgb name="diffuse_reflectance" value="0.4"/><rgb name="specular_reflectance" value="0.3"/><float name="exponent" value="20"/></bsdf>"#,
    );
    let lamp = |half: f32, origin: &str, radiance: f32| {
        format!(
            r#"<shape type="rectangle"><transform name="to_world"><scale value="{half}"/><lookat origin="{origin}" target="0, 0, 0" up="0, 0, 1"/></transform><emitter type="area"><rgb name="radiance" value="{radiance}"/></emitter></shape>"#
        )
    };
    format!(
        "{ground}{}{}",
        lamp(0.4, "2.4, 0, 1.2", 16.0),
        lamp(0.7, "-2.6, 0, 1.5", 1.5)
    )
}

/// Writes `name` (a scene) into `dir`; returns its name, the argument.
fn write<'a>(dir: &Path, name: &'a str, contents: &str) -> &'a str {
    std::fs::write(dir.join(name), contents).expect("write the scene");
    name
}

/// `sky.xml` with the direct integrator.
fn sky(dir: &Path) -> &'static str {
    write(
        dir,
        "sky.xml",
        &scene(r#"<integrator type="direct"/>"#, &sky_body()),
    )
}

/// `sky-path.xml`: the sky with the path tracer.
fn sky_path(dir: &Path) -> &'static str {
    write(
        dir,
        "sky-path.xml",
        &scene(r#"<integrator type="path"/>"#, &sky_body()),
    )
}

/// `lamps.xml` with the direct integrator (`mis`).
fn lamps(dir: &Path) -> &'static str {
    write(
        dir,
        "lamps.xml",
        &lamps_xml(r#"<integrator type="direct"/>"#),
    )
}

/// `lamps-path.xml`: the lamps with the path tracer.
fn lamps_path(dir: &Path) -> &'static str {
    write(
        dir,
        "lamps-path.xml",
        &lamps_xml(r#"<integrator type="path"/>"#),
    )
}

fn lamps_xml(integrator: &str) -> String {
    scene(integrator, &lamps_body())
}

// ---------------------------------------------------------------- renders --

/// What one `mcrender render` wrote: the image, its variance of the mean,
/// the statistics, and the bytes of the image file.
struct Render {
    image: Image,
    variance: Image,
    stats: Value,
    bytes: Vec<u8>,
}

/// `mcrender render ARGS -o NAME.pfm --variance NAME.var.pfm --stats NAME.json` in `dir`.
fn render(dir: &Path, name: &str, args: &[&str]) -> Render {
    let (image, variance, stats) = (
        format!("{name}.pfm"),
        format!("{name}.var.pfm"),
        format!("{name}.json"),
    );
    let mut all = vec!["render"];
    all.extend_from_slice(args);
    all.extend(["-o", &image, "--variance", &variance, "--stats", &stats]);
    assert_success(&run(dir, &all), name);
    Render {
        image: read(&dir.join(&image)),
        variance: read(&dir.join(&variance)),
        stats: read_json(&dir.join(&stats)),
        bytes: std::fs::read(dir.join(&image)).expect("read the image file"),
    }
}

/// The mean of `values` and its standard error (sample deviation / √n).
fn mean_and_se(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count() as f64;
    let mean = values.clone().sum::<f64>() / n;
    let s2 = values.map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    (mean, (s2 / n).sqrt())
}

impl Render {
    /// The image mean of channel `c` and its standard error, √(Σ var) / P
    /// over the P pixels (whose estimates are independent).
    fn mean(&self, c: usize) -> (f64, f64) {
        let pixels = self.image.pixels().len() as f64;
        let sum = |image: &Image| image.pixels().iter().map(|p| f64::from(p[c])).sum::<f64>();
        (
            sum(&self.image) / pixels,
            sum(&self.variance).sqrt() / pixels,
        )
    }

    /// The mean over the pixels of their variance of the mean (red; the sky
    /// is grey) and its standard error from its spread over the pixels.
    fn pooled_variance(&self) -> (f64, f64) {
        mean_and_se(self.variance.pixels().iter().map(|p| f64::from(p.x)))
    }
}

/// Every channel's image mean is within 4 standard errors of `expected`
/// (and 10⁻⁹, the film's fixed point, where the variance is 0).
fn assert_mean_is(r: &Render, expected: f64, what: &str) {
    for c in 0..3 {
        let (mean, se) = r.mean(c);
        assert!(
            (mean - expected).abs() <= 4.0 * se + 1e-9,
            "{what}: channel {c}: mean {mean} ± {se}, expected {expected}"
        );
    }
}

/// Every channel's image means agree within 4 standard errors of their difference.
fn assert_same_mean(a: &Render, b: &Render, what: &str) {
    for c in 0..3 {
        let ((ma, sa), (mb, sb)) = (a.mean(c), b.mean(c));
        let se = sa.hypot(sb);
        assert!(
            (ma - mb).abs() <= 4.0 * se,
            "{what}: channel {c}: means {ma} and {mb} differ by more than 4 × {se}"
        );
    }
}

/// The film's mean variance of the mean is `per_sample / samples` within 4
/// standard errors (and below 10⁻¹² where the closed form is 0).
fn assert_variance_is(r: &Render, per_sample: f64, samples: f64, what: &str) {
    let (pooled, se) = r.pooled_variance();
    let expected = per_sample / samples;
    if expected == 0.0 {
        assert!(pooled < 1e-12, "{what}: variance {pooled}, expected 0");
    } else {
        assert!(
            (pooled - expected).abs() <= 4.0 * se,
            "{what}: mean variance of the mean {pooled:.5e} ± {se:.1e}, expected {expected:.5e} \
             ({per_sample} / {samples}); ratio {:.3}",
            pooled / expected
        );
    }
}

fn assert_identical(a: &Render, b: &Render, what: &str) {
    assert!(a.bytes == b.bytes, "{what}: the images differ");
}

/// The renders' images differ pairwise.
fn assert_all_differ(renders: &[(&str, &Render)], what: &str) {
    for (i, (name_a, a)) in renders.iter().enumerate() {
        for (name_b, b) in &renders[i + 1..] {
            assert!(
                a.bytes != b.bytes,
                "{what}: {name_a} and {name_b} give the same image"
            );
        }
    }
}

// -------------------------------------------------- the sampling knobs --

/// Var X of light sampling in the sky (module table).
const LIGHT_VARIANCE: f64 = 5.0 / 12.0;
/// Var X of uniform hemisphere directions in the sky.
const UNIFORM_VARIANCE: f64 = 1.0 / 12.0;
/// The sky's Lr = ρL.
const SKY: f64 = 0.5;

fn variance(dir: &Path) {
    let sky = sky(dir);
    let r = render(dir, "light", &[sky, "--strategy", "light-solid-angle"]);
    assert_variance_is(&r, LIGHT_VARIANCE, 8.0, "light-solid-angle at 8 spp");
    assert_mean_is(&r, SKY, "light-solid-angle");
}

fn spp(dir: &Path) {
    let sky = sky(dir);
    let r = render(
        dir,
        "spp32",
        &[sky, "--strategy", "light-solid-angle", "--spp", "32"],
    );
    assert_variance_is(&r, LIGHT_VARIANCE, 32.0, "--spp 32");
    assert_eq!(r.stats["spp"], 32);
    let stratified = ["--strategy", "light-solid-angle", "--sampler", "stratified"];
    let flag = render(
        dir,
        "flag",
        &[&[sky, "--spp", "32"][..], &stratified].concat(),
    );
    let define = render(
        dir,
        "define",
        &[&[sky, "-D", "spp=32"][..], &stratified].concat(),
    );
    assert_identical(&flag, &define, "--spp 32 against -D spp=32");
}

/// `flag 4` with `strategy` on the sky: the variance of the mean is
/// `per_sample` / (4 × 8 spp) and the mean still ρL; and on the lamps, `flag
/// 4` is the direct integrator's `parameter` 4 in the XML, byte for byte.
fn four_samples(dir: &Path, flag: &str, strategy: &str, per_sample: f64, parameter: &str) {
    let sky = sky(dir);
    let r = render(dir, "four", &[sky, "--strategy", strategy, flag, "4"]);
    assert_variance_is(&r, per_sample, 4.0 * 8.0, &format!("{flag} 4"));
    assert_mean_is(&r, SKY, &format!("{flag} 4"));
    let xml = format!(
        r#"<integrator type="direct"><integer name="{parameter}" value="4"/></integrator>"#
    );
    let from_xml = render(dir, "xml", &[write(dir, "xml.xml", &lamps_xml(&xml))]);
    let from_flag = render(dir, "flag", &[lamps(dir), flag, "4"]);
    assert_identical(
        &from_xml,
        &from_flag,
        &format!("{parameter} 4 against {flag} 4"),
    );
}

fn light_samples(dir: &Path) {
    four_samples(
        dir,
        "--light-samples",
        "light-solid-angle",
        LIGHT_VARIANCE,
        "emitter_samples",
    );
}

fn bsdf_samples(dir: &Path) {
    four_samples(
        dir,
        "--bsdf-samples",
        "uniform-hemisphere",
        UNIFORM_VARIANCE,
        "bsdf_samples",
    );
}

fn strategy(dir: &Path) {
    let sky = sky(dir);
    let theta_phi = 0.25 * (std::f64::consts::PI.powi(2) / 8.0 - 1.0);
    for (name, per_sample) in [
        ("uniform-hemisphere", Some(UNIFORM_VARIANCE)),
        ("theta-phi", Some(theta_phi)),
        ("cosine", Some(0.0)),
        ("bsdf", Some(0.0)),
        ("light-solid-angle", Some(LIGHT_VARIANCE)),
        ("mis", None),
    ] {
        let r = render(dir, name, &[sky, "--strategy", name]);
        if let Some(per_sample) = per_sample {
            assert_variance_is(&r, per_sample, 8.0, name);
        }
        assert_mean_is(&r, SKY, name);
    }
    // The sky is at infinity and has no area to sample: refused, saying so.
    let refused = run(
        dir,
        &[
            "render",
            sky,
            "--strategy",
            "light-area",
            "-o",
            "refused.exr",
        ],
    );
    let message = stderr(&refused);
    assert!(
        !refused.status.success()
            && message.contains("at infinity")
            && message.lines().count() == 1,
        "light-area under the sky: {message}"
    );
    let lamps = lamps(dir);
    let names = [
        "uniform-hemisphere",
        "theta-phi",
        "cosine",
        "bsdf",
        "light-area",
        "light-solid-angle",
        "mis",
    ];
    let renders: Vec<Render> = names
        .iter()
        .map(|name| render(dir, &format!("lamps-{name}"), &[lamps, "--strategy", name]))
        .collect();
    let named: Vec<(&str, &Render)> = names.iter().copied().zip(&renders).collect();
    assert_all_differ(&named, "lamps, --strategy");
    let xml =
        r#"<integrator type="direct"><string name="strategy" value="light-area"/></integrator>"#;
    let from_xml = render(dir, "xml", &[write(dir, "xml.xml", &lamps_xml(xml))]);
    assert_identical(
        &from_xml,
        &renders[4],
        "strategy light-area against --strategy",
    );
}

/// The lamps rendered with `flags` (after `lamps.xml` or `lamps-path.xml`),
/// named by them.
fn lamps_with(dir: &Path, scene: &str, flags: &[&str]) -> Render {
    let name = format!("{scene}{}", flags.join("")).replace(['-', '.'], "");
    render(dir, &name, &[&[scene][..], flags].concat())
}

/// The lamps (`scene`, after the flags `base`) with `flag` set to each of
/// `values`: the images differ pairwise, that of `values[default]` is the
/// image without the flag byte for byte, and every mean is that one's within
/// noise. The renders, in the order of `values`.
fn each_value(
    dir: &Path,
    scene: &str,
    base: &[&str],
    flag: &str,
    values: &[&str],
    default: usize,
) -> Vec<Render> {
    let plain = lamps_with(dir, scene, base);
    let renders: Vec<Render> = values
        .iter()
        .map(|value| lamps_with(dir, scene, &[base, &[flag, value]].concat()))
        .collect();
    let what = format!("{scene} {} {flag}", base.join(" "));
    let named: Vec<(&str, &Render)> = values.iter().copied().zip(&renders).collect();
    assert_all_differ(&named, &what);
    let is_default = format!("{what} {} is the default", values[default]);
    assert_identical(&renders[default], &plain, &is_default);
    for (value, r) in &named {
        assert_same_mean(r, &plain, &format!("{what} {value}"));
    }
    renders
}

fn light_allocation(dir: &Path) {
    let light = ["--strategy", "light-solid-angle"];
    let values = ["total", "per-light"];
    let r = each_value(dir, lamps(dir), &light, "--light-allocation", &values, 0);
    // Every camera ray meets the plane; every light sample faces a lamp.
    let samples = 32 * 32 * 8;
    assert_eq!(
        r[0].stats["rays"],
        2 * samples,
        "total: camera + 1 shadow ray"
    );
    assert_eq!(
        r[1].stats["rays"],
        3 * samples,
        "per-light: camera + 2 shadow rays"
    );
}

fn light_pick(dir: &Path) {
    let picks = ["uniform", "power", "area", "bvh"];
    let light = ["--strategy", "light-solid-angle"];
    each_value(dir, lamps(dir), &light, "--light-pick", &picks, 1);
    each_value(dir, lamps_path(dir), &[], "--light-pick", &picks, 1);
}

fn mis_heuristic(dir: &Path) {
    let heuristics = ["power", "balance"];
    each_value(
        dir,
        lamps(dir),
        &["--strategy", "mis"],
        "--mis-heuristic",
        &heuristics,
        0,
    );
}

fn mis_beta(dir: &Path) {
    let lamps = lamps(dir);
    let mis = ["--strategy", "mis"];
    let r = each_value(dir, lamps, &mis, "--mis-beta", &["2", "3"], 0);
    let with_power = lamps_with(
        dir,
        lamps,
        &[&mis[..], &["--mis-heuristic", "power", "--mis-beta", "3"]].concat(),
    );
    assert_identical(
        &r[1],
        &with_power,
        "--mis-beta 3 alone is the power heuristic's β",
    );
}

fn nee(dir: &Path) {
    let sky = sky_path(dir);
    let off = render(dir, "sky-off", &[sky, "--nee", "off"]);
    assert_variance_is(
        &off,
        0.0,
        8.0,
        "--nee off: BSDF (cosine) bounces into the sky",
    );
    for c in 0..3 {
        let (mean, _) = off.mean(c);
        assert!((mean - SKY).abs() < 1e-6, "--nee off: mean {mean}");
    }
    let on = render(dir, "sky-on", &[sky, "--nee", "on"]);
    let (pooled, _) = on.pooled_variance();
    assert!(
        pooled > 1e-4,
        "--nee on: variance {pooled}: is light sampling on?"
    );
    assert_mean_is(&on, SKY, "--nee on");
    each_value(dir, lamps_path(dir), &[], "--nee", &["on", "off"], 0);
}

fn bounce(dir: &Path) {
    let sky = sky_path(dir);
    for (name, per_sample) in [
        ("uniform", UNIFORM_VARIANCE),
        ("cosine", 0.0),
        ("bsdf", 0.0),
    ] {
        let r = render(dir, name, &[sky, "--nee", "off", "--bounce", name]);
        assert_variance_is(&r, per_sample, 8.0, &format!("--nee off --bounce {name}"));
        assert_mean_is(&r, SKY, name);
    }
    let bounces = ["uniform", "cosine", "bsdf"];
    each_value(dir, lamps_path(dir), &[], "--bounce", &bounces, 2);
}

fn nee_sampling(dir: &Path) {
    let ways = ["area", "solid-angle", "auto", "ris"];
    each_value(dir, lamps_path(dir), &[], "--nee-sampling", &ways, 2);
}

fn ris_candidates(dir: &Path) {
    let direct = ["--strategy", "ris"];
    let counts = ["1", "4", "8"];
    let renders = each_value(dir, lamps(dir), &direct, "--ris-candidates", &counts, 1);
    let mean_variance = |r: &Render| {
        r.variance
            .pixels()
            .iter()
            .map(|v| f64::from(v.y))
            .sum::<f64>()
    };
    assert!(
        mean_variance(&renders[2]) < mean_variance(&renders[0]),
        "8 candidates must have less variance than 1"
    );
    let path = ["--nee-sampling", "ris"];
    each_value(
        dir,
        lamps_path(dir),
        &path,
        "--ris-candidates",
        &["1", "4"],
        1,
    );
    refused_without_ris(dir, &["--ris-candidates", "4"]);
}

fn ris_source(dir: &Path) {
    let direct = ["--strategy", "ris"];
    each_value(
        dir,
        lamps(dir),
        &direct,
        "--ris-source",
        &["light", "mis"],
        0,
    );
    refused_without_ris(dir, &["--ris-source", "light"]);
}

/// `flags` without `--strategy ris` or `--nee-sampling ris`: one error line.
fn refused_without_ris(dir: &Path, flags: &[&str]) {
    for scene in [lamps(dir), lamps_path(dir)] {
        let out = run(
            dir,
            &[&["render", scene, "-o", "refused.exr"], flags].concat(),
        );
        let message = stderr(&out);
        assert!(
            !out.status.success() && message.contains("ris") && message.lines().count() == 1,
            "{flags:?} without ris: {message}"
        );
    }
}

// ------------------------------------------------------ ambient occlusion --

/// Var X of ambient occlusion's uniform directions on an open plane: X = 2 cos θ.
const AO_UNIFORM_VARIANCE: f64 = 1.0 / 3.0;

/// `sky.xml` with `<integrator type="ao">` and `params`.
fn sky_ao(dir: &Path, name: &'static str, params: &str) -> &'static str {
    let integrator = format!(r#"<integrator type="ao">{params}</integrator>"#);
    write(dir, name, &scene(&integrator, &sky_body()))
}

fn ao_sampling(dir: &Path) {
    let sky = sky_ao(dir, "sky-ao.xml", "");
    let theta_phi = std::f64::consts::PI.powi(2) / 8.0 - 1.0;
    let mut renders = Vec::new();
    for (name, per_sample) in [
        ("uniform-hemisphere", AO_UNIFORM_VARIANCE),
        ("theta-phi", theta_phi),
        ("cosine", 0.0),
    ] {
        let r = render(dir, name, &[sky, "--ao-sampling", name]);
        assert_variance_is(&r, per_sample, 8.0, name);
        assert_mean_is(&r, 1.0, name);
        renders.push(r);
    }
    let plain = render(dir, "plain", &[sky]);
    assert_identical(&plain, &renders[2], "cosine is the default");
    let params = r#"<string name="strategy" value="theta-phi"/>"#;
    let xml = render(dir, "xml", &[sky_ao(dir, "xml.xml", params)]);
    assert_identical(
        &xml,
        &renders[1],
        "strategy theta-phi against --ao-sampling",
    );
}

fn ao_samples(dir: &Path) {
    let sky = sky_ao(dir, "sky-ao.xml", "");
    let uniform = ["--ao-sampling", "uniform-hemisphere"];
    let r = render(
        dir,
        "four",
        &[&[sky, "--ao-samples", "4"][..], &uniform].concat(),
    );
    assert_variance_is(&r, AO_UNIFORM_VARIANCE, 32.0, "--ao-samples 4");
    assert_mean_is(&r, 1.0, "--ao-samples 4");
    let params = r#"<integer name="shading_samples" value="4"/>"#;
    let xml = render(
        dir,
        "xml",
        &[&[sky_ao(dir, "xml.xml", params)][..], &uniform].concat(),
    );
    assert_identical(&xml, &r, "shading_samples 4 against --ao-samples 4");
}

fn ao_distance(dir: &Path) {
    let sky = sky_ao(dir, "sky-ao.xml", "");
    let near = render(dir, "sky-near", &[sky, "--ao-distance", "0.01"]);
    assert_variance_is(&near, 0.0, 8.0, "sky, --ao-distance 0.01");
    assert_mean_is(&near, 1.0, "sky, --ao-distance 0.01");
    let cornell = cornell_xml();
    let box_with = |name: &str, distance: &str| {
        let flags = [
            "-D",
            "res=16",
            "--integrator",
            "ao",
            "--ao-distance",
            distance,
        ];
        render(dir, name, &[&[cornell.as_str()][..], &flags].concat())
    };
    let (short, long) = (box_with("short", "0.05"), box_with("long", "2"));
    let ((ms, ss), (ml, sl)) = (short.mean(0), long.mean(0));
    assert!(
        ms - ml > 8.0 * ss.hypot(sl),
        "Cornell box: AO within 0.05 ({ms} ± {ss}) is not above AO within 2 ({ml} ± {sl})"
    );
    let params = r#"<float name="ray_length" value="0.01"/>"#;
    let xml = render(dir, "xml", &[sky_ao(dir, "xml.xml", params)]);
    assert_identical(&xml, &near, "ray_length 0.01 against --ao-distance 0.01");
}

// ------------------------------------------------------------- exposure --

/// The 8-bit sRGB code of a linear value (IEC 61966-2-1: 12.92 v up to
/// 0.0031308, 1.055 v^(1/2.4) − 0.055 above), clamped to [0, 1] and rounded
/// to nearest: written here from the standard.
fn srgb_code(v: f64) -> u8 {
    let v = v.clamp(0.0, 1.0);
    let encoded = if v <= 0.0031308 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (encoded * 255.0).round() as u8
}

/// The PNG `png` holds the sRGB codes of `linear` × 2^`ev`, byte for byte.
fn assert_png_is_exposed(png: &Path, linear: &Image, ev: i32) {
    let decoded = image::open(png)
        .unwrap_or_else(|e| panic!("decode {}: {e}", png.display()))
        .to_rgb8();
    assert_eq!(
        (decoded.width(), decoded.height()),
        (linear.width(), linear.height())
    );
    let gain = 2f64.powi(ev);
    let expected: Vec<u8> = linear
        .pixels()
        .iter()
        .flat_map(|p| p.to_array().map(|v| srgb_code(f64::from(v) * gain)))
        .collect();
    let wrong = decoded
        .as_raw()
        .iter()
        .zip(&expected)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        wrong,
        0,
        "{}: {wrong} codes are not the EXR's × 2^{ev}",
        png.display()
    );
}

fn render_exposure(dir: &Path) {
    let cornell = cornell_xml();
    let base = [cornell.as_str(), "-D", "res=16", "--spp", "4"];
    let exr = |name: &str, extra: &[&str]| {
        assert_success(
            &run(
                dir,
                &[&["render"][..], &base, extra, &["-o", name]].concat(),
            ),
            name,
        );
        std::fs::read(dir.join(name)).expect("read the EXR")
    };
    let plain = exr("plain.exr", &[]);
    assert!(
        plain == exr("exposed.exr", &["--exposure", "1"]),
        "--exposure changed the EXR"
    );
    let linear = read(&dir.join("plain.exr"));
    for ev in [-1, 1] {
        let name = format!("ev{ev}.png");
        let ev_text = ev.to_string();
        exr(&name, &["--exposure", &ev_text]);
        assert_png_is_exposed(&dir.join(&name), &linear, ev);
    }
}

fn compare_exposure(dir: &Path) {
    let cornell = cornell_xml();
    let args = [
        "compare",
        &cornell,
        "-D",
        "res=8",
        "--strategies",
        "cosine,mis",
        "--spp",
        "4",
        "--exposure=-1",
        "--out",
        "out",
    ];
    assert_success(&run(dir, &args), "compare --exposure -1");
    for name in ["cosine", "mis"] {
        let linear = read(&dir.join(format!("out/{name}.exr")));
        assert_png_is_exposed(&dir.join(format!("out/{name}.png")), &linear, -1);
    }
}

fn merge_exposure(dir: &Path) {
    let cornell = cornell_xml();
    for (range, state) in [("0..2", "a.state"), ("2..4", "b.state")] {
        let args = [
            "render",
            &cornell,
            "-D",
            "res=8",
            "--spp",
            "4",
            "--spp-range",
            range,
            "--checkpoint",
            state,
            "-o",
            "part.exr",
        ];
        assert_success(&run(dir, &args), range);
    }
    for (output, exposure) in [("m.exr", "0"), ("m.png", "1")] {
        let args = [
            "merge",
            "a.state",
            "b.state",
            "-o",
            output,
            "--exposure",
            exposure,
        ];
        assert_success(&run(dir, &args), output);
    }
    assert_png_is_exposed(&dir.join("m.png"), &read(&dir.join("m.exr")), 1);
}

// ------------------------------------------------- integrator and depth --

/// The Cornell box's reflectances (its scene.xml): white, red, green.
const WALLS: [[f32; 3]; 3] = [
    [0.885809, 0.698859, 0.666422],
    [0.570068, 0.0430135, 0.0443706],
    [0.105421, 0.37798, 0.076425],
];

fn albedo(dir: &Path) {
    let cornell = cornell_xml();
    let args = [
        cornell.as_str(),
        "-D",
        "res=16",
        "--spp",
        "4",
        "--integrator",
        "albedo",
    ];
    let r = render(dir, "albedo", &args);
    let (width, pixels) = (r.image.width() as usize, r.image.pixels());
    // Each pixel: k_white·white + k_red·red + k_green·green, each k a
    // multiple of 1/4 (4 samples, each on one wall or missing the box).
    let walls = glam::DMat3::from_cols_array_2d(&WALLS.map(|w| w.map(f64::from)));
    let mut exactly = [0usize; 3];
    for (i, p) in pixels.iter().enumerate() {
        let k = walls.inverse() * p.as_dvec3();
        let quarters = k * 4.0;
        assert!(
            (quarters - quarters.round()).abs().max_element() < 1e-4
                && quarters.min_element() > -1e-4
                && quarters.element_sum() < 4.0 + 1e-4,
            "pixel {i} {p} is not a mean of 4 albedos: weights {k}"
        );
        for (wall, count) in WALLS.iter().zip(&mut exactly) {
            if p.to_array() == *wall {
                *count += 1;
                let side = if *wall == WALLS[1] {
                    i % width < 4
                } else {
                    i % width >= 12
                };
                assert!(
                    *wall == WALLS[0] || side,
                    "pixel {i} has {wall:?} on the wrong side"
                );
            }
        }
    }
    assert!(
        exactly[0] * 10 >= pixels.len() * 4,
        "white pixels: {exactly:?}"
    );
    assert!(
        exactly[1] >= 8 && exactly[2] >= 8,
        "red, green pixels: {exactly:?}"
    );
}

fn max_depth(dir: &Path) {
    let cornell = cornell_xml();
    let base = [cornell.as_str(), "-D", "res=16", "--spp", "4"];
    let flag = render(dir, "flag", &[&base[..], &["--max-depth", "3"]].concat());
    let define = render(dir, "define", &[&base[..], &["-D", "max_depth=3"]].concat());
    let two = render(dir, "two", &base);
    assert_identical(&flag, &define, "--max-depth 3 against -D max_depth=3");
    for c in 0..3 {
        let ((deeper, _), (direct, _)) = (flag.mean(c), two.mean(c));
        assert!(
            deeper > direct * 1.05,
            "channel {c}: depth 3 {deeper}, depth 2 {direct}"
        );
    }
}

// -------------------------------------------------------------- the lab --

/// RMSE over every pixel and channel, computed here (not by `render::metrics`),
/// in f64 like the lab (an f32 difference would be off by up to 4·10⁻⁸).
fn rmse(a: &Image, b: &Image) -> f64 {
    rmse_where(a, b, |_| true)
}

/// [`rmse`] over the pixels of row-major index `keep` accepts.
fn rmse_where(a: &Image, b: &Image, keep: impl Fn(usize) -> bool) -> f64 {
    let (mut squares, mut n) = (0.0f64, 0usize);
    for (i, (x, y)) in a.pixels().iter().zip(b.pixels()).enumerate() {
        if keep(i) {
            squares += (x.as_dvec3() - y.as_dvec3()).length_squared();
            n += 3;
        }
    }
    (squares / n as f64).sqrt()
}

/// `compare` of the 8² Cornell box at 8 spp into `out` with `flags`; its table.
fn compare_json(dir: &Path, out: &str, flags: &[&str]) -> (Value, String) {
    let cornell = cornell_xml();
    let base = [cornell.as_str(), "-D", "res=8", "--spp", "8", "--out", out];
    let printed = assert_success(&run(dir, &[&["compare"][..], &base, flags].concat()), out);
    (read_json(&dir.join(out).join("table.json")), printed.stderr)
}

/// `convergence` of the 8² Cornell box to 8 spp into `out` with `flags`; its document.
fn convergence_json(dir: &Path, out: &str, flags: &[&str]) -> Value {
    let cornell = cornell_xml();
    let base = [
        cornell.as_str(),
        "-D",
        "res=8",
        "--max-spp",
        "8",
        "--out",
        out,
    ];
    assert_success(
        &run(dir, &[&["convergence"][..], &base, flags].concat()),
        out,
    );
    read_json(&dir.join(out).join("convergence.json"))
}

/// `render` of the 8² Cornell box at 8 spp with `flags` to `name`; the file's bytes.
fn render_bytes(dir: &Path, name: &str, flags: &[&str]) -> Vec<u8> {
    let cornell = cornell_xml();
    let base = [cornell.as_str(), "-D", "res=8", "--spp", "8", "-o", name];
    assert_success(&run(dir, &[&["render"][..], &base, flags].concat()), name);
    std::fs::read(dir.join(name)).expect("read the render")
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()))
}

fn lab_variant(dir: &Path) {
    let spec = "--strategy mis --light-samples 4";
    let variant = format!("nl4={spec}");
    let (table, _) = compare_json(dir, "c", &["--variant", &variant, "--strategies", "cosine"]);
    let rendered = render_bytes(dir, "nl4.exr", &spec.split(' ').collect::<Vec<_>>());
    assert!(
        bytes(&dir.join("c/nl4.exr")) == rendered,
        "compare --variant ≠ render"
    );
    let names: Vec<&Value> = table["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| &r["variant"])
        .collect();
    assert_eq!(names, ["cosine", "nl4"]);
    assert_eq!(table["variants"][1]["options"], spec);
    assert_eq!(table["variants"][1]["integrator"]["light_samples"], 4);
    convergence_json(dir, "v", &["--variant", &variant]);
    assert!(
        bytes(&dir.join("v/nl4.exr")) == rendered,
        "convergence --variant ≠ render"
    );
    // Path tracing: its own reference.
    let path = "--integrator path --nee off --max-depth 3";
    let (table, _) = compare_json(
        dir,
        "p",
        &[
            "--variant",
            &format!("nee-off={path}"),
            "--variant",
            "cos=--integrator path --max-depth 3 --bounce cosine",
        ],
    );
    let rendered = render_bytes(dir, "nee-off.exr", &path.split(' ').collect::<Vec<_>>());
    assert!(
        bytes(&dir.join("p/nee-off.exr")) == rendered,
        "a path variant ≠ render"
    );
    assert_eq!(
        table["reference"]["options"],
        "--integrator path --max-depth 3 --sampler independent"
    );
    let cornell = cornell_xml();
    let mixed = [
        "compare",
        &cornell,
        "-D",
        "res=8",
        "--strategies",
        "mis",
        "--variant",
        "p=--integrator path",
        "--out",
        "m",
    ];
    let output = run(dir, &mixed);
    let err = common::stderr(&output);
    assert!(
        !output.status.success() && err.lines().count() == 1,
        "{err}"
    );
    assert!(
        err.contains("mis") && err.contains("p (path") && err.contains("--reference"),
        "{err}"
    );
}

/// Student's t(0.975; 2).
const T_975_2: f64 = 4.302_652_729_911_275;

fn lab_seeds(dir: &Path) {
    let reference = render_cornell(dir, "ref.exr", 8, 64, "mis", 11);
    let reference = reference.to_str().unwrap();
    let flags = ["--strategies", "cosine", "--reference", reference];
    let values: Vec<f64> = ["5", "6", "7"]
        .iter()
        .map(|seed| {
            let (table, _) = compare_json(
                dir,
                &format!("s{seed}"),
                &[&flags[..], &["--seed", seed]].concat(),
            );
            assert!(
                table["rows"][0]["relmse_ci95"].is_null(),
                "one run has no interval"
            );
            assert!(table["runs_note"].as_str().unwrap().starts_with("One run"));
            table["rows"][0]["relmse"].as_f64().unwrap()
        })
        .collect();
    let mean = values.iter().sum::<f64>() / 3.0;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let half = T_975_2 * sd / 3f64.sqrt();
    let (table, _) = compare_json(
        dir,
        "k3",
        &[&flags[..], &["--seed", "5", "--seeds", "3"]].concat(),
    );
    let row = &table["rows"][0];
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs();
    assert_eq!(table["seeds"], serde_json::json!([5, 6, 7]));
    assert!(
        close(row["relmse"].as_f64().unwrap(), mean),
        "{row} against {mean}"
    );
    assert!(
        close(row["relmse_ci95"].as_f64().unwrap(), half),
        "{row} against ± {half}"
    );
    let document = convergence_json(
        dir,
        "v3",
        &[
            "--strategy",
            "cosine",
            "--reference",
            reference,
            "--seed",
            "5",
            "--seeds",
            "3",
        ],
    );
    let last = document["series"][0]["points"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    assert!(close(last["relmse"].as_f64().unwrap(), mean), "{last}");
    assert!(close(last["relmse_ci95"].as_f64().unwrap(), half), "{last}");
}

fn lab_reference_spp(dir: &Path) {
    let own = |table: &Value| {
        table["reference"]["own_error"][0]["relmse"]
            .as_f64()
            .unwrap()
    };
    let flags = ["--strategies", "mis"];
    let (low, warned) = compare_json(dir, "a", &[&flags[..], &["--reference-spp", "16"]].concat());
    let (high, quiet) = compare_json(
        dir,
        "b",
        &[&flags[..], &["--reference-spp", "256"]].concat(),
    );
    assert_eq!(
        (&low["reference"]["spp"], &high["reference"]["spp"]),
        (&16.into(), &256.into())
    );
    let ratio = own(&low) / own(&high);
    assert!(
        (8.0..32.0).contains(&ratio),
        "own relMSE ratio {ratio}, expected about 16"
    );
    assert!(warned.contains("reference's own noise"), "{warned}");
    assert!(!quiet.contains("reference's own noise"), "{quiet}");
    let document = convergence_json(dir, "v", &["--strategy", "mis", "--reference-spp", "16"]);
    assert_eq!(document["reference"]["spp"], 16);
}

/// `ref.exr` (8², 64 spp of mis) and the flags that compare cosine against it.
fn cosine_against_reference(dir: &Path) -> (Image, [String; 4]) {
    let path = render_cornell(dir, "ref.exr", 8, 64, "mis", 11);
    let flags = [
        "--strategies",
        "cosine",
        "--reference",
        path.to_str().unwrap(),
    ]
    .map(String::from);
    (read(&path), flags)
}

/// The RMSE of block `k` of a compare table.
fn block_rmse(table: &Value, k: usize) -> f64 {
    table["regions"][k]["rows"][0]["rmse"].as_f64().unwrap()
}

fn lab_region(dir: &Path) {
    let (reference, flags) = cosine_against_reference(dir);
    let flags: Vec<&str> = flags.iter().map(String::as_str).collect();
    let region = ["--region", "left=0, 0, 4, 8"];
    let (table, _) = compare_json(dir, "c", &[&flags[..], &region].concat());
    assert_eq!(table["regions"][1]["region"], "left");
    let expected = rmse_where(&read(&dir.join("c/cosine.exr")), &reference, |i| i % 8 < 4);
    let reported = block_rmse(&table, 1);
    assert!(
        (reported - expected).abs() <= 1e-9 * expected,
        "{reported} against {expected}"
    );
    let convergence: Vec<&str> = [
        "--strategy",
        "cosine",
        flags[2],
        flags[3],
        region[0],
        region[1],
    ]
    .into();
    let document = convergence_json(dir, "v", &convergence);
    let points = document["series"][0]["regions"]["left"]["points"]
        .as_array()
        .unwrap();
    let last = points.last().unwrap()["rmse"].as_f64().unwrap();
    assert!(
        (last - expected).abs() <= 1e-9 * expected,
        "convergence: {last} against {expected}"
    );
    let cornell = cornell_xml();
    let output = run(
        dir,
        &[
            "compare", &cornell, "-D", "res=8", "--region", "0,0,9,1", "--out", "x",
        ],
    );
    let err = common::stderr(&output);
    assert!(
        !output.status.success() && err.contains("past the 8×8 film"),
        "{err}"
    );
}

fn lab_mask(dir: &Path) {
    let (_, flags) = cosine_against_reference(dir);
    let flags: Vec<&str> = flags.iter().map(String::as_str).collect();
    let mask = Image::from_fn(8, 8, |x, _| {
        glam::Vec3::splat(if x < 4 { 1.0 } else { 0.0 })
    });
    let options = render::image_io::WriteOptions::default();
    render::image_io::write_image(&dir.join("half.png"), &mask, &options).expect("write the mask");
    let (masked, _) = compare_json(dir, "m", &[&flags[..], &["--mask", "half.png"]].concat());
    let (region, _) = compare_json(dir, "r", &[&flags[..], &["--region", "0,0,4,8"]].concat());
    assert_eq!(masked["regions"][1]["region"], "half");
    assert_eq!(block_rmse(&masked, 1), block_rmse(&region, 1));
    let document = convergence_json(
        dir,
        "v",
        &[
            "--strategy",
            "cosine",
            flags[2],
            flags[3],
            "--mask",
            "half.png",
        ],
    );
    assert!(document["series"][0]["regions"]["half"]["points"].is_array());
}

fn lab_exclude_emitters(dir: &Path) {
    let reference = render_cornell(dir, "ref.exr", 16, 64, "mis", 11);
    let cornell = cornell_xml();
    let base = [
        "compare",
        &cornell,
        "-D",
        "res=16",
        "--spp",
        "8",
        "--strategies",
        "light-solid-angle",
        "--reference",
        reference.to_str().unwrap(),
    ];
    assert_success(&run(dir, &[&base[..], &["--out", "all"]].concat()), "all");
    assert_success(
        &run(
            dir,
            &[&base[..], &["--out", "ex", "--exclude-emitters"]].concat(),
        ),
        "ex",
    );
    let table = read_json(&dir.join("ex/table.json"));
    let excluded = read(&dir.join("ex/emitters.png"));
    let reference = read(&reference);
    let white: Vec<bool> = excluded.pixels().iter().map(|p| p.x > 0.5).collect();
    let count = white.iter().filter(|&&w| w).count();
    assert!(count > 0);
    assert_eq!(table["regions_measured"]["emitter_pixels_excluded"], count);
    for (i, p) in reference.pixels().iter().enumerate() {
        assert!(
            p.max_element() <= 2.0 || white[i],
            "pixel {i} ({p}) sees the lamp but is kept"
        );
    }
    let image = read(&dir.join("ex/light-solid-angle.exr"));
    let expected = rmse_where(&image, &reference, |i| !white[i]);
    let reported = block_rmse(&table, 0);
    assert!(
        (reported - expected).abs() <= 1e-9 * expected,
        "{reported} against {expected}"
    );
    let with_lamp = block_rmse(&read_json(&dir.join("all/table.json")), 0);
    assert!(
        reported < with_lamp,
        "RMSE {reported} without the lamp, {with_lamp} with it"
    );
    let document = read_json(&{
        let convergence = [
            "convergence",
            &cornell,
            "-D",
            "res=16",
            "--max-spp",
            "8",
            "--strategy",
            "light-solid-angle",
            "--exclude-emitters",
            "--out",
            "v",
        ];
        assert_success(&run(dir, &convergence), "convergence");
        dir.join("v/convergence.json")
    });
    assert_eq!(document["regions"]["emitter_pixels_excluded"], count);
}

fn reference(dir: &Path) {
    let reference = read(&render_cornell(dir, "ref.exr", 8, 64, "mis", 5));
    let cornell = cornell_xml();
    let scene = [cornell.as_str(), "-D", "res=8", "--reference", "ref.exr"];
    // The command's options, its output directory and where its JSON holds
    // the RMSE of cosine at 4 spp.
    for (command, options, out, pointer) in [
        (
            "compare",
            ["--strategies", "cosine", "--spp"],
            "c",
            "/rows/0/rmse",
        ),
        (
            "convergence",
            ["--strategy", "cosine", "--max-spp"],
            "v",
            "/series/0/points/2/rmse",
        ),
    ] {
        let args = [&[command][..], &scene, &options, &["4", "--out", out]].concat();
        assert_success(&run(dir, &args), command);
        let out = dir.join(out);
        let json = if command == "compare" {
            "table.json"
        } else {
            "convergence.json"
        };
        let document = read_json(&out.join(json));
        assert_eq!(document["reference"]["source"], "file", "{command}");
        let reported = document
            .pointer(pointer)
            .and_then(Value::as_f64)
            .expect("the RMSE");
        let computed = rmse(&read(&out.join("cosine.exr")), &reference);
        assert!(
            (reported - computed).abs() <= 1e-9 * computed,
            "{command}: RMSE {reported}, against the reference {computed}"
        );
        assert!(
            !out.join("reference.exr").exists(),
            "{command}: rendered a reference"
        );
    }
}

/// The numbers of a lab JSON without its timings (`seconds`, `efficiency…`,
/// and `reference_note`, which quotes the reference's seconds).
fn without_timings(value: &Value) -> Value {
    let timing = |key: &str| {
        key.contains("seconds") || key.contains("efficiency") || key == "reference_note"
    };
    match value {
        Value::Object(map) => Value::Object(
            map.iter()
                .filter(|(k, _)| !timing(k))
                .map(|(k, v)| (k.clone(), without_timings(v)))
                .collect(),
        ),
        Value::Array(items) => Value::Array(items.iter().map(without_timings).collect()),
        other => other.clone(),
    }
}

/// Runs `compare` (to `out-NAME/table.json`) and `convergence` (to
/// `out-NAME/v/convergence.json`) of the 8² Cornell box with `flags`;
/// returns both documents without their timings, and compare's cosine image.
fn lab_run(dir: &Path, name: &str, flags: &[&str]) -> (Value, Value, Vec<u8>) {
    let cornell = cornell_xml();
    let out = format!("out-{name}");
    let scene = [cornell.as_str(), "-D", "res=8"];
    let compare = [
        &["compare"][..],
        &scene,
        &["--strategies", "cosine,mis", "--spp", "8", "--out", &out],
        flags,
    ];
    assert_success(&run(dir, &compare.concat()), &out);
    let series = format!("{out}/v");
    let convergence = [
        &["convergence"][..],
        &scene,
        &["--strategy", "mis", "--max-spp", "8", "--out", &series],
        flags,
    ];
    assert_success(&run(dir, &convergence.concat()), &series);
    let table = without_timings(&read_json(&dir.join(&out).join("table.json")));
    let document = without_timings(&read_json(&dir.join(&series).join("convergence.json")));
    let image = std::fs::read(dir.join(&out).join("cosine.exr")).expect("read cosine.exr");
    (table, document, image)
}

fn lab_threads(dir: &Path) {
    let one = lab_run(dir, "one", &["--threads", "1"]);
    let two = lab_run(dir, "two", &["--threads", "2"]);
    assert!(one.2 == two.2, "the images differ");
    assert_eq!(one.0, two.0, "compare's numbers differ");
    assert_eq!(one.1, two.1, "convergence's numbers differ");
}

fn lab_seed(dir: &Path) {
    let three = lab_run(dir, "three", &["--seed", "3"]);
    let four = lab_run(dir, "four", &["--seed", "4"]);
    assert!(three.2 != four.2, "--seed 3 and 4: the same image");
    assert_ne!(three.0["rows"], four.0["rows"], "compare: the same numbers");
    assert_ne!(
        three.1["series"], four.1["series"],
        "convergence: the same numbers"
    );
    let rendered = render_cornell(dir, "render.exr", 8, 8, "cosine", 3);
    let rendered = std::fs::read(rendered).expect("read render.exr");
    assert!(
        rendered == three.2,
        "compare --seed 3 is not render --seed 3"
    );
}

fn lab_res(dir: &Path) {
    let obj = Path::new(env!("CARGO_MANIFEST_DIR")).join("../render/tests/data/obj/lit.obj");
    let obj = obj.to_str().expect("a UTF-8 path");
    write(
        dir,
        "cam.txt",
        "c 0 0 0\np 0 0\nr -60 0\ns 5 3\nf 45 12 8\n",
    );
    let common = [obj, "--camera", "cam.txt", "--res", "10x6"];
    let compare = [
        &["compare"][..],
        &common,
        &["--strategies", "mis", "--spp", "2", "--out", "c"],
    ]
    .concat();
    assert_success(&run(dir, &compare), "compare --res");
    let table = read_json(&dir.join("c/table.json"));
    assert_eq!((&table["width"], &table["height"]), (&10.into(), &6.into()));
    let convergence = [
        &["convergence"][..],
        &common,
        &["--strategy", "mis", "--max-spp", "2", "--out", "v"],
    ]
    .concat();
    assert_success(&run(dir, &convergence), "convergence --res");
    let document = read_json(&dir.join("v/convergence.json"));
    assert_eq!(
        (&document["width"], &document["height"]),
        (&10.into(), &6.into())
    );
}

fn lab_camera(dir: &Path) {
    let obj = Path::new(env!("CARGO_MANIFEST_DIR")).join("../render/tests/data/obj/lit.obj");
    let obj = obj.to_str().expect("a UTF-8 path");
    write(
        dir,
        "cam.txt",
        "c 0 0 0\np 0 0\nr -60 0\ns 5 3\nf 45 12 8\n",
    );
    let compare = [
        "compare",
        obj,
        "--camera",
        "cam.txt",
        "--strategies",
        "mis",
        "--spp",
        "2",
        "--out",
        "c",
    ];
    assert_success(&run(dir, &compare), "compare --camera");
    let table = read_json(&dir.join("c/table.json"));
    assert_eq!((&table["width"], &table["height"]), (&12.into(), &8.into()));
    let convergence = [
        "convergence",
        obj,
        "--camera",
        "cam.txt",
        "--strategy",
        "mis",
        "--max-spp",
        "2",
        "--out",
        "v",
    ];
    assert_success(&run(dir, &convergence), "convergence --camera");
    let document = read_json(&dir.join("v/convergence.json"));
    assert_eq!(
        (&document["width"], &document["height"]),
        (&12.into(), &8.into())
    );
}
