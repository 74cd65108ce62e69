//! End-to-end tests of the estimator lab: `mcrender compare`, `convergence`
//! and `diff` write the files and numbers they promise; on the Cornell box
//! (a small light) light sampling beats uniform hemisphere sampling by more
//! than 10× in relMSE at equal spp; an unbiased strategy's RMSE falls with
//! slope −1/2; `diff` of an image with itself is zero, and of two images
//! written here the numbers worked out by hand; bad input is one line.
//!
//! Films are 32² (or smaller) so the whole file runs in seconds.

mod common;

use std::path::Path;
use std::process::Output;

use common::{
    assert_success, cornell_xml, read, read_json, read_text, render_cornell, run, scratch, stderr,
};
use serde_json::Value;

// ---------------------------------------------------------------- helpers --

/// Asserts `output` failed with one `mcrender: error:` line containing every needle.
fn assert_one_line_error(output: &Output, what: &str, needles: &[&str]) {
    let err = stderr(output);
    assert!(
        !output.status.success(),
        "{what}: expected failure; stderr:\n{err}"
    );
    let lines: Vec<&str> = err.lines().filter(|l| !l.contains("warning")).collect();
    assert_eq!(lines.len(), 1, "{what}: expected one line, got:\n{err}");
    assert!(
        lines[0].starts_with("mcrender: error: "),
        "{what}: got:\n{err}"
    );
    assert!(!err.contains("panicked"), "{what}: stderr:\n{err}");
    for needle in needles {
        assert!(
            lines[0].contains(needle),
            "{what}: `{needle}` missing from:\n{err}"
        );
    }
}

fn number(value: &Value, what: &str) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("{what}: not a number: {value}"))
}

/// The row of variant `strategy` in table.json.
fn row<'a>(table: &'a Value, strategy: &str) -> &'a Value {
    table["rows"]
        .as_array()
        .expect("rows")
        .iter()
        .find(|r| r["variant"] == strategy)
        .unwrap_or_else(|| panic!("no row for {strategy}"))
}

/// The numbers of `diff`'s table rows: metric → [R, G, B, overall].
fn diff_numbers(text: &str) -> Vec<(String, [f64; 4])> {
    text.lines()
        .filter_map(|line| {
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.len() != 5 || !["RMSE", "relMSE", "MAE"].contains(&fields[0]) {
                return None;
            }
            let values = [1, 2, 3, 4].map(|i| {
                fields[i]
                    .parse::<f64>()
                    .unwrap_or_else(|e| panic!("`{}` in `{line}`: {e}", fields[i]))
            });
            Some((fields[0].to_owned(), values))
        })
        .collect()
}

// ---------------------------------------------------------------- compare --

/// Equal spp on the Cornell box, the reference rendered: every file is
/// there and parses, the numbers agree with each other, light sampling wins
/// by more than 10×, and the unbiased strategies converge at N^-1/2.
#[test]
fn compare_writes_every_file_and_ranks_light_sampling_first() {
    let dir = scratch("compare");
    let cornell = cornell_xml();
    let strategies = ["uniform-hemisphere", "cosine", "light-solid-angle"];
    let output = run(
        &dir,
        &[
            "compare",
            &cornell,
            "-D",
            "res=32",
            "--strategies",
            &strategies.join(","),
            "--spp",
            "64",
            "--out",
            "out",
        ],
    );
    let printed = assert_success(&output, "compare");
    assert!(
        printed.stderr.contains("no --reference"),
        "{}",
        printed.stderr
    );
    let out = dir.join("out");

    // Images: renders and reference at the film size, heat maps all alike.
    let mut heat_map_size = None;
    for stem in strategies.iter().copied().chain(["reference"]) {
        for extension in ["exr", "png"] {
            let image = read(&out.join(format!("{stem}.{extension}")));
            assert_eq!(
                (image.width(), image.height()),
                (32, 32),
                "{stem}.{extension}"
            );
            assert!(image.pixels().iter().all(|p| p.is_finite()));
        }
        if stem != "reference" {
            let heat = read(&out.join(format!("{stem}.error.png")));
            let size = (heat.width(), heat.height());
            assert!(size.0 > 32 && size.1 > 32, "{stem}.error.png is {size:?}");
            assert_eq!(*heat_map_size.get_or_insert(size), size);
        }
    }
    let grid = read(&out.join("grid.png"));
    assert!(grid.width() > grid.height(), "grid.png is side by side");
    let plot = read(&out.join("convergence.png"));
    assert!(plot.width() >= 800);
    let svg = read_text(&out.join("convergence.svg"));
    assert!(svg.contains("<svg") && svg.contains("light-solid-angle"));

    // table.json: every number present, consistent and ranked.
    let table = read_json(&out.join("table.json"));
    assert_eq!(table["mode"], "equal-spp");
    assert_eq!(table["width"], 32);
    assert_eq!(table["reference"]["source"], "rendered");
    assert_eq!(
        table["reference"]["options"],
        "--strategy mis --sampler independent"
    );
    assert_eq!(table["reference"]["spp"], 64 * 16);
    assert_eq!(table["rows"].as_array().unwrap().len(), strategies.len());
    for strategy in strategies {
        let r = row(&table, strategy);
        assert_eq!(r["spp"], 64, "{strategy}");
        let what = |field: &str| format!("{strategy}.{field}");
        let seconds = number(&r["seconds"], &what("seconds"));
        let rel_mse = number(&r["relmse"], &what("relmse"));
        let efficiency = number(&r["efficiency"], &what("efficiency"));
        assert!(seconds > 0.0 && rel_mse > 0.0);
        assert!(number(&r["rays"], &what("rays")) >= 64.0 * 32.0 * 32.0);
        assert!(number(&r["rmse"], &what("rmse")) > 0.0);
        assert!(number(&r["mean_variance"], &what("mean_variance")) > 0.0);
        assert!((efficiency * rel_mse * seconds - 1.0).abs() < 1e-9);
        assert!(number(&r["relmse_vs_best"], &what("relmse_vs_best")) >= 1.0);
        assert!(number(&r["efficiency_vs_best"], &what("efficiency_vs_best")) <= 1.0);
        let points = table["convergence"][strategy]["points"].as_array().unwrap();
        let spp: Vec<u64> = points.iter().map(|p| p["spp"].as_u64().unwrap()).collect();
        assert_eq!(spp, [1, 2, 4, 8, 16, 32, 64], "{strategy}");
        let last = points.last().unwrap();
        assert_eq!(number(&last["relmse"], "last relmse"), rel_mse);
    }

    // The ranking is certain: a small light.
    let uniform = number(&row(&table, "uniform-hemisphere")["relmse"], "uniform");
    let light = number(&row(&table, "light-solid-angle")["relmse"], "light");
    assert!(
        uniform >= 10.0 * light,
        "light-solid-angle relMSE {light:e} is not 10× below uniform-hemisphere's {uniform:e}"
    );
    assert_eq!(
        number(&row(&table, "light-solid-angle")["relmse_vs_best"], "best"),
        1.0
    );

    // Unbiased strategies: RMSE ∝ N^-1/2, relMSE ∝ N^-1.
    for strategy in ["cosine", "light-solid-angle"] {
        let r = row(&table, strategy);
        let rmse_slope = number(&r["rmse_slope"], "rmse_slope");
        let rel_slope = number(&r["relmse_slope"], "relmse_slope");
        assert!(
            (rmse_slope + 0.5).abs() <= 0.1,
            "{strategy}: RMSE slope {rmse_slope}"
        );
        assert!(
            (rel_slope + 1.0).abs() <= 0.2,
            "{strategy}: relMSE slope {rel_slope}"
        );
    }

    // table.csv and table.md: a header and one row per strategy, numbers that parse.
    let csv = read_text(&out.join("table.csv"));
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + strategies.len());
    assert!(lines[0].starts_with("region,variant,spp,seconds,rays,rmse,rmse_ci95,relmse"));
    for line in &lines[1..] {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), lines[0].split(',').count(), "{line}");
        assert_eq!(fields[0], "image", "{line}");
        // One run: no interval.
        assert_eq!((fields[6], fields[8]), ("", ""), "{line}");
        for field in [2, 3, 4, 5, 7, 9, 10, 12, 13].map(|i| fields[i]) {
            field
                .parse::<f64>()
                .unwrap_or_else(|e| panic!("`{field}` in `{line}`: {e}"));
        }
    }
    let markdown = read_text(&out.join("table.md"));
    // The table, a blank line and the sentence saying the figures are one run.
    assert_eq!(markdown.lines().count(), 2 + strategies.len() + 2);
    assert!(markdown.contains("One run"), "{markdown}");
    assert_eq!(printed.stdout, markdown, "stdout shows the table");
    let series = read_text(&out.join("convergence.csv"));
    assert_eq!(series.lines().count(), 1 + 7 * strategies.len());

    // index.html: self-contained.
    let html = read_text(&out.join("index.html"));
    assert!(html.contains("<table>") && html.contains("light-solid-angle"));
    assert!(html.matches("data:image/png;base64,").count() >= 2 * strategies.len() + 2);
    assert!(html.contains("data:image/svg+xml;base64,"));
    assert!(html.contains("no --reference given"));
    assert!(!html.contains("src=\"http") && !html.contains("src=\"/"));
}

/// `--samplers`: every strategy with every sampler, named `strategy+sampler`;
/// on the light-sampled Cornell box (8², 1 to 256 spp, against a 65536-spp
/// reference of the independent sampler and another seed, so that a bias of
/// Sobol's own would show as an error, not hide in the reference) Sobol
/// beats independent sampling:
/// measured relMSE at 256 spp 5.3e-4 → 5.8e-5 and fitted RMSE slope −0.54 →
/// −0.94 (the reference's own error, 2·10⁻⁶ in relMSE, flattens Sobol's
/// slope at 256 spp); the test asks for a 3× lower relMSE and a slope below −0.75
/// (independent sampling's is −0.5).
#[test]
fn compare_ranks_samplers_as_techniques() {
    let dir = scratch("compare-samplers");
    let cornell = cornell_xml();
    // The reference: independent sampling at 256× the budget, another seed.
    let flags = ["-D", "res=8", "--strategy", "light-solid-angle"];
    let mut args = vec![
        "render",
        &cornell,
        "--sampler",
        "independent",
        "--seed",
        "9",
    ];
    args.extend(flags);
    args.extend(["--spp", "65536", "-o", "reference.exr"]);
    assert_success(&run(&dir, &args), "reference");
    let reference = dir.join("reference.exr");
    let output = run(
        &dir,
        &[
            "compare",
            &cornell,
            "-D",
            "res=8",
            "--strategies",
            "light-solid-angle",
            "--samplers",
            "independent,sobol",
            "--spp",
            "256",
            "--reference",
            reference.to_str().unwrap(),
            "--out",
            "out",
        ],
    );
    assert_success(&output, "compare --samplers");
    let out = dir.join("out");
    for name in ["light-solid-angle+independent", "light-solid-angle+sobol"] {
        assert!(out.join(format!("{name}.exr")).is_file(), "{name}.exr");
    }
    let table = read_json(&out.join("table.json"));
    let independent = row(&table, "light-solid-angle+independent");
    let sobol = row(&table, "light-solid-angle+sobol");
    let (rel_i, rel_s) = (
        number(&independent["relmse"], "relMSE"),
        number(&sobol["relmse"], "relMSE"),
    );
    assert!(
        rel_s * 3.0 < rel_i,
        "relMSE: sobol {rel_s:.3e}, independent {rel_i:.3e}"
    );
    let (slope_i, slope_s) = (
        number(&independent["rmse_slope"], "slope"),
        number(&sobol["rmse_slope"], "slope"),
    );
    eprintln!("relMSE {rel_i:.3e} → {rel_s:.3e}, RMSE slope {slope_i:+.3} → {slope_s:+.3}");
    assert!(
        slope_s < -0.75 && slope_i > -0.7,
        "RMSE slopes: sobol {slope_s}, independent {slope_i}"
    );
}

/// Equal time: every strategy renders about the same wall time against a
/// given reference, and the report names that file.
#[test]
fn compare_at_equal_time_against_a_reference_file() {
    let dir = scratch("equal-time");
    let reference = render_cornell(&dir, "ref.exr", 16, 256, "mis", 0);
    let cornell = cornell_xml();
    let output = run(
        &dir,
        &[
            "compare",
            &cornell,
            "-D",
            "res=16",
            "--strategies",
            "cosine,light-area",
            "--time",
            "0.2",
            "--reference",
            reference.to_str().unwrap(),
            "--out",
            "out",
        ],
    );
    assert_success(&output, "compare --time");
    let table = read_json(&dir.join("out/table.json"));
    assert_eq!(table["mode"], "equal-time");
    assert_eq!(table["reference"]["source"], "file");
    for strategy in ["cosine", "light-area"] {
        let seconds = number(&row(&table, strategy)["seconds"], "seconds");
        assert!(
            (0.2..5.0).contains(&seconds),
            "{strategy}: {seconds} s for a 0.2 s budget"
        );
    }
    assert!(
        !dir.join("out/reference.exr").exists(),
        "the reference was given"
    );
    assert!(read_text(&dir.join("out/index.html")).contains("ref.exr"));
}

// ------------------------------------------------------------ convergence --

#[test]
fn convergence_of_an_unbiased_strategy_has_slope_minus_one_half() {
    let dir = scratch("convergence");
    let cornell = cornell_xml();
    let output = run(
        &dir,
        &[
            "convergence",
            &cornell,
            "-D",
            "res=32",
            "--strategy",
            "light-solid-angle",
            "--max-spp",
            "64",
            "--out",
            "out",
        ],
    );
    let printed = assert_success(&output, "convergence").stdout;
    let out = dir.join("out");
    let csv = read_text(&out.join("convergence.csv"));
    assert_eq!(printed, csv);
    let spp: Vec<u32> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(spp, [1, 2, 4, 8, 16, 32, 64]);
    let document = read_json(&out.join("convergence.json"));
    let slope = number(&document["series"][0]["rmse_slope"], "rmse_slope");
    assert!((slope + 0.5).abs() <= 0.1, "RMSE slope {slope}");
    // Error falls: the last point is well below the first.
    let points = document["series"][0]["points"].as_array().unwrap();
    let first = number(&points[0]["rmse"], "rmse");
    let last = number(&points[6]["rmse"], "rmse");
    assert!(last < first / 4.0, "RMSE {first} → {last}");
    assert!(read(&out.join("convergence.png")).width() >= 800);
    assert!(read_text(&out.join("convergence.svg")).contains("<svg"));
    assert_eq!(read(&out.join("light-solid-angle.exr")).width(), 32);
    assert_eq!(read(&out.join("reference.exr")).width(), 32);
    assert_eq!(document["series"][0]["sampler"], "independent");
}

/// `convergence --sampler`: the series is named `strategy+sampler` and the
/// JSON says which sampler it was.
#[test]
fn convergence_names_its_sampler() {
    let dir = scratch("convergence-sampler");
    let cornell = cornell_xml();
    let args = [
        "convergence",
        &cornell,
        "-D",
        "res=8",
        "--strategy",
        "mis",
        "--sampler",
        "sobol",
        "--max-spp",
        "4",
        "--out",
        "out",
    ];
    let printed = assert_success(&run(&dir, &args), "convergence --sampler").stdout;
    assert!(printed.contains("mis+sobol,4,"), "{printed}");
    let document = read_json(&dir.join("out/convergence.json"));
    let series = &document["series"][0];
    assert_eq!(
        (&series["name"], &series["options"], &series["sampler"]),
        (
            &"mis+sobol".into(),
            &"--strategy mis --sampler sobol".into(),
            &"sobol".into()
        )
    );
    assert_eq!(read(&dir.join("out/mis+sobol.exr")).width(), 8);
}

// ------------------------------------------------------------------- diff --

#[test]
fn diff_of_an_image_with_itself_is_zero() {
    let dir = scratch("diff");
    let a = render_cornell(&dir, "a.exr", 16, 4, "cosine", 0);
    let a_text = a.to_str().unwrap();
    let output = run(&dir, &["diff", a_text, a_text, "--heatmap", "same.png"]);
    let rows = diff_numbers(&assert_success(&output, "diff a a").stdout);
    assert_eq!(rows.len(), 3, "RMSE, relMSE, MAE rows");
    for (metric, values) in &rows {
        assert_eq!(values, &[0.0; 4], "{metric}");
    }
    assert!(read(&dir.join("same.png")).width() > 16);
}

/// Writes a little-endian PFM of `pixels` (RGB, one row: PFM's rows run
/// bottom to top, and the metrics do not depend on the order), by hand.
fn write_pfm(path: &Path, pixels: &[[f32; 3]]) {
    let mut bytes = format!("PF\n{} 1\n-1.0\n", pixels.len()).into_bytes();
    for value in pixels.iter().flatten() {
        bytes.extend_from_slice(&value.to_le_bytes());
    }
    std::fs::write(path, bytes).expect("write a PFM");
}

/// `diff` of two 4-pixel images written here against numbers worked out by
/// hand (not by `render::metrics`): x − r is (0.5, 0, 0), (0, −1, 0.25),
/// (−0.25, 0, 0.5), (0, 0.5, 0), so per channel Σ(x − r)² = 0.3125, 1.25,
/// 0.3125 and Σ|x − r| = 0.75, 1.5, 0.75; overall means are over all 12
/// values (overall RMSE is not the mean of the channels' RMSEs); relMSE
/// divides each (x − r)² by r² + ε with Mitsuba's ε = 10⁻².
#[test]
fn diff_matches_numbers_worked_out_by_hand() {
    let dir = scratch("diff-by-hand");
    let reference = [
        [1.0, 0.0, 0.5],
        [0.0, 2.0, 1.0],
        [0.5, 0.5, 0.0],
        [2.0, 0.0, 1.0],
    ];
    let image = [
        [1.5, 0.0, 0.5],
        [0.0, 1.0, 1.25],
        [0.25, 0.5, 0.5],
        [2.0, 0.5, 1.0],
    ];
    write_pfm(&dir.join("x.pfm"), &image);
    write_pfm(&dir.join("r.pfm"), &reference);
    let e = 1e-2;
    let relative = [
        0.25 / (1.0 + e) + 0.0625 / (0.25 + e),
        1.0 / (4.0 + e) + 0.25 / e,
        0.0625 / (1.0 + e) + 0.25 / e,
    ];
    let expected: [(&str, [f64; 4]); 3] = [
        (
            "RMSE",
            [
                (0.3125f64 / 4.0).sqrt(),
                (1.25f64 / 4.0).sqrt(),
                (0.3125f64 / 4.0).sqrt(),
                (1.875f64 / 12.0).sqrt(),
            ],
        ),
        (
            "relMSE",
            [
                relative[0] / 4.0,
                relative[1] / 4.0,
                relative[2] / 4.0,
                relative.iter().sum::<f64>() / 12.0,
            ],
        ),
        ("MAE", [0.75 / 4.0, 1.5 / 4.0, 0.75 / 4.0, 3.0 / 12.0]),
    ];
    let output = run(&dir, &["diff", "x.pfm", "r.pfm", "--heatmap", "map.png"]);
    let rows = diff_numbers(&assert_success(&output, "diff x r").stdout);
    assert!(read(&dir.join("map.png")).width() > 4, "the heat map");
    assert_eq!(rows.len(), 3, "RMSE, relMSE, MAE rows");
    for ((metric, got), (name, want)) in rows.iter().zip(expected) {
        assert_eq!(metric, name);
        for (g, w) in got.iter().zip(want) {
            // `diff` prints 7 significant digits.
            assert!(
                (g - w).abs() <= 1e-6 * w,
                "{metric}: {got:?}, expected {want:?}"
            );
        }
    }
}

#[test]
fn diff_of_images_of_different_sizes_is_an_error() {
    let dir = scratch("diff-sizes");
    let a = render_cornell(&dir, "a16.exr", 16, 1, "mis", 0);
    let b = render_cornell(&dir, "b8.png", 8, 1, "mis", 0);
    let output = run(&dir, &["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_one_line_error(
        &output,
        "diff sizes",
        &["a16.exr", "b8.png", "16×16", "8×8"],
    );
}

// -------------------------------------------------------------- bad input --

#[test]
fn bad_lab_input_is_one_line() {
    let dir = scratch("bad-input");
    let cornell = cornell_xml();
    let small = render_cornell(&dir, "small.exr", 8, 1, "mis", 0);
    std::fs::write(dir.join("file"), "not a directory").unwrap();
    let small = small.to_str().unwrap();
    let cases: Vec<(&str, Vec<&str>, Vec<&str>)> = vec![
        (
            "unknown strategy",
            vec!["compare", "--strategies", "mis,nope", "--out", "o"],
            vec!["nope", "unknown strategy"],
        ),
        (
            "duplicate strategy",
            vec!["compare", "--strategies", "mis,mis", "--out", "o"],
            vec!["mis", "twice"],
        ),
        (
            "unknown sampler",
            vec!["compare", "--samplers", "sobol,halton", "--out", "o"],
            vec!["halton", "unknown sampler"],
        ),
        (
            "duplicate sampler",
            vec![
                "compare",
                &cornell,
                "-D",
                "res=8",
                "--samplers",
                "sobol,sobol",
                "--out",
                "o",
            ],
            vec!["sobol", "twice"],
        ),
        (
            "missing reference",
            vec![
                "compare",
                &cornell,
                "-D",
                "res=8",
                "--reference",
                "missing.exr",
                "--out",
                "o",
            ],
            vec!["missing.exr"],
        ),
        (
            "reference of the wrong size",
            vec![
                "compare",
                &cornell,
                "-D",
                "res=16",
                "--reference",
                small,
                "--out",
                "o",
            ],
            vec!["small.exr", "8×8", "16×16"],
        ),
        (
            "output is a file",
            vec!["compare", "--out", "file"],
            vec!["file", "not a directory"],
        ),
        (
            "zero spp",
            vec!["compare", "--spp", "0", "--out", "o"],
            vec!["--spp"],
        ),
        (
            "negative time",
            vec!["compare", "--time", "-1", "--out", "o"],
            vec!["--time"],
        ),
        (
            "zero max spp",
            vec![
                "convergence",
                "--strategy",
                "mis",
                "--max-spp",
                "0",
                "--out",
                "o",
            ],
            vec!["--max-spp"],
        ),
        (
            "missing diff input",
            vec!["diff", "missing.exr", small],
            vec!["missing.exr"],
        ),
        (
            "heat map not a PNG",
            vec!["diff", small, small, "--heatmap", "map.jpg"],
            vec!["map.jpg", ".png"],
        ),
    ];
    for (what, args, needles) in cases {
        let output = run(&dir, &args);
        assert_one_line_error(&output, what, &needles);
    }
}
