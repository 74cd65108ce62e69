//! End-to-end tests of the `mcrender` command line: every bad input ends in
//! one line on stderr and a non-zero status, renders write the images and
//! statistics they promise, and SIGINT/SIGTERM still leave a valid image.
//!
//! Each test works in its own scratch directory under `CARGO_TARGET_TMPDIR`,
//! runs the binary there, and keeps films tiny so the file runs in seconds.

// Not every helper of the shared module is used here.
#[allow(dead_code)]
mod common;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{assert_success, command, cornell_xml, read, read_json, run, scratch, stderr, stdout};
use render::image_io::Image;

// ---------------------------------------------------------------- helpers --

/// Writes `files` (name, contents) into `dir`; a name ending in `/` is a directory.
fn write_files(dir: &Path, files: &[(&str, &str)]) {
    for (name, contents) in files {
        if name.ends_with('/') {
            std::fs::create_dir_all(dir.join(name)).expect("create a test directory");
        } else {
            std::fs::write(dir.join(name), contents).expect("write a test file");
        }
    }
}

/// A Mitsuba scene with a 16-pixel square film (`<default name="res">`) on
/// line 5 and `body` on line 7, so errors in `body` are at `:7`.
fn scene_xml(body: &str) -> String {
    format!(
        r#"<scene version="3.0.0">
<default name="res" value="16"/>
<sensor type="perspective">
<transform name="to_world"><lookat origin="0, 0, 4" target="0, 0, 0" up="0, 1, 0"/></transform>
<film type="hdrfilm"><integer name="width" value="$res"/><integer name="height" value="$res"/><rfilter type="box"/></film>
</sensor>
{body}
</scene>
"#
    )
}

/// A rectangle area light facing the camera (+z).
const LIGHT: &str = r#"<shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1, 1, 1"/></emitter></shape>"#;

/// A valid orbiter camera file: 32×24 window.
const ORBITER: &str = "c 0 1 0\np 0 0\nr 20 0\ns 6 3\nf 45 32 24\n";

/// An OBJ scene: a one-triangle lamp (`Ke`) over a floor quad, and its MTL.
const LAMP_OBJ: &str = "mtllib lamp.mtl\n\
v -1 2 -1\nv 1 2 -1\nv 0 2 1\n\
v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n\
usemtl lamp\nf 1 2 3\n\
usemtl floor\nf 4 6 5\nf 4 7 6\n";
const LAMP_MTL: &str = "newmtl lamp\nKd 0 0 0\nKe 10 10 10\nnewmtl floor\nKd 0.5 0.5 0.5\n";

fn assert_finite(image: &Image, what: &str) {
    assert!(
        image.pixels().iter().all(|p| p.is_finite()),
        "{what}: a pixel is not finite"
    );
}

/// Asserts a rendered `image` is `size`, finite, and not black: its mean's
/// brightest channel is above `brighter_than`.
fn assert_rendered(image: &Image, size: (u32, u32), brighter_than: f64, what: &str) {
    assert_eq!((image.width(), image.height()), size, "{what}: size");
    assert_finite(image, what);
    let brightest = image.mean().max_element();
    assert!(
        brightest > brighter_than,
        "{what}: black image ({brightest})"
    );
}

/// The pixels as bits, for exact comparisons.
fn bits(image: &Image) -> Vec<[u32; 3]> {
    image
        .pixels()
        .iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

// -------------------------------------------------------------- bad input --

/// One bad input: files to create, the command line, and what the one line
/// of stderr must contain (the file, line or element, and what is wrong).
struct BadInput {
    name: &'static str,
    files: Vec<(&'static str, String)>,
    args: Vec<String>,
    needles: &'static [&'static str],
}

fn case(
    name: &'static str,
    files: &[(&'static str, String)],
    args: &[&str],
    needles: &'static [&'static str],
) -> BadInput {
    BadInput {
        name,
        files: files.to_vec(),
        args: args.iter().map(|&a| a.to_owned()).collect(),
        needles,
    }
}

/// `ok.xml`: a valid scene, for the cases whose fault is on the command line.
fn ok() -> (&'static str, String) {
    ("ok.xml", scene_xml(LIGHT))
}

/// The case `mcrender render ok.xml FLAGS…`, with [`ok`] written.
fn render_ok(name: &'static str, flags: &[&str], needles: &'static [&'static str]) -> BadInput {
    let args: Vec<&str> = ["render", "ok.xml"].iter().chain(flags).copied().collect();
    case(name, &[ok()], &args, needles)
}

fn bad_inputs() -> Vec<BadInput> {
    let xml = |body: &str| scene_xml(body);
    let with_light = |shape: &str| scene_xml(&format!("{LIGHT}{shape}"));
    let cornell = cornell_xml();
    let mut cases = vec![
        case(
            "missing scene file",
            &[],
            &["render", "missing.xml"],
            &["missing.xml", "No such file"],
        ),
        case(
            "missing scene file (info)",
            &[],
            &["info", "missing.xml"],
            &["missing.xml", "No such file"],
        ),
        case(
            "unknown scene extension",
            &[("scene.txt", "hello\n".into())],
            &["render", "scene.txt"],
            &["scene.txt", "unknown scene format"],
        ),
        case(
            "malformed XML (unclosed tag)",
            &[(
                "unclosed.xml",
                "<scene version=\"3.0.0\">\n<shape type=\"rectangle\">\n</scene>\n".into(),
            )],
            &["render", "unclosed.xml"],
            &["unclosed.xml:", "invalid XML", "shape"],
        ),
        case(
            "unknown plugin type",
            &[("teapot.xml", with_light(r#"<shape type="teapot"/>"#))],
            &["render", "teapot.xml"],
            &["teapot.xml:7", "teapot"],
        ),
        case(
            "unknown parameter",
            &[(
                "param.xml",
                xml(
                    r#"<shape type="rectangle"><float name="bogus" value="1"/><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>"#,
                ),
            )],
            &["render", "param.xml"],
            &["param.xml:7", "bogus"],
        ),
        case(
            "bad number",
            &[(
                "badnum.xml",
                with_light(r#"<shape type="sphere"><float name="radius" value="1.0x"/></shape>"#),
            )],
            &["render", "badnum.xml"],
            &["badnum.xml:7", "radius", "1.0x"],
        ),
        case(
            "NaN in a colour",
            &[(
                "nan.xml",
                xml(
                    r#"<shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1, nan, 1"/></emitter></shape>"#,
                ),
            )],
            &["render", "nan.xml"],
            &["nan.xml:7", "radiance", "finite"],
        ),
        case(
            "NaN in an OBJ vertex",
            &[("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n".into())],
            &["render", "nan.obj"],
            &["nan.obj:3", "NaN"],
        ),
        case(
            "missing OBJ referenced from XML",
            &[(
                "missobj.xml",
                with_light(
                    r#"<shape type="obj"><string name="filename" value="nope.obj"/></shape>"#,
                ),
            )],
            &["render", "missobj.xml"],
            &["missobj.xml:7", "nope.obj", "No such file"],
        ),
        case(
            "malformed PLY",
            &[
                (
                    "badply.xml",
                    with_light(
                        r#"<shape type="ply"><string name="filename" value="bad.ply"/></shape>"#,
                    ),
                ),
                (
                    "bad.ply",
                    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1 2\n"
                        .into(),
                ),
            ],
            &["render", "badply.xml"],
            &["badply.xml:7", "bad.ply", "PLY"],
        ),
        case(
            "empty scene",
            &[("empty.xml", xml(""))],
            &["render", "empty.xml"],
            &["empty.xml", "no shapes"],
        ),
        case(
            "no lights",
            &[("dark.xml", xml(r#"<shape type="rectangle"/>"#))],
            &["render", "dark.xml"],
            &["dark.xml", "no emitter"],
        ),
        render_ok(
            "resolution 0",
            &["-D", "res=0"],
            &["ok.xml:5", "width 0 is not in 1..=65536"],
        ),
        render_ok(
            "resolution 70000",
            &["-D", "res=70000"],
            &["ok.xml:5", "70000"],
        ),
        case(
            "non-numeric -D value",
            &[],
            &["render", &cornell, "-D", "res=abc"],
            &["scene.xml:", "abc"],
        ),
        case(
            "-D of an undeclared parameter",
            &[],
            &["render", &cornell, "-D", "nosuch=1"],
            &["scene.xml", "nosuch"],
        ),
        case(
            "-D on an OBJ scene",
            &[("lamp.obj", LAMP_OBJ.into()), ("lamp.mtl", LAMP_MTL.into())],
            &["render", "lamp.obj", "-D", "res=8"],
            &["lamp.obj", "-D res"],
        ),
        render_ok("--spp 0", &["--spp", "0"], &["--spp"]),
        render_ok(
            "--sampler halton",
            &["--sampler", "halton"],
            &["halton", "independent, stratified, sobol"],
        ),
        render_ok(
            "--strategy cosnie (a typo)",
            &["--strategy", "cosnie"],
            &["cosnie", "did you mean `cosine`?"],
        ),
        render_ok(
            "--sampler sobl (a typo)",
            &["--sampler", "sobl"],
            &["did you mean `sobol`?"],
        ),
        case(
            "warp theta_phi (a typo)",
            &[],
            &["warp", "theta_phi"],
            &["unknown warp `theta_phi`", "did you mean `theta-phi`?"],
        ),
        render_ok("--spp -5", &["--spp", "-5"], &["--spp", "-5"]),
        render_ok("-D without =", &["-D", "res"], &["-D", "NAME=VALUE", "res"]),
        render_ok("-D without a name", &["-D", "=5"], &["-D", "NAME=VALUE"]),
        render_ok("--time -1", &["--time", "-1"], &["--time", "-1"]),
        render_ok("--time 0", &["--time", "0"], &["--time", "0"]),
        render_ok("--time 1e20", &["--time", "1e20"], &["--time"]),
        render_ok("--threads 0", &["--threads", "0"], &["--threads", "0"]),
        render_ok(
            "--threads 100000",
            &["--threads", "100000"],
            &["--threads", "100000"],
        ),
        render_ok(
            "--max-depth -7",
            &["--max-depth", "-7"],
            &["--max-depth", "-7"],
        ),
        render_ok(
            "unknown --integrator",
            &["--integrator", "photon"],
            &["--integrator", "photon"],
        ),
        render_ok("--exposure nan", &["--exposure", "nan"], &["--exposure"]),
        render_ok(
            "--mis-beta with the balance heuristic",
            &[
                "--strategy",
                "mis",
                "--mis-heuristic",
                "balance",
                "--mis-beta",
                "3",
            ],
            &["--mis-beta", "balance"],
        ),
        render_ok(
            "--mis-beta 0",
            &["--strategy", "mis", "--mis-beta", "0"],
            &["--mis-beta", "β > 0"],
        ),
        render_ok(
            "--mis-beta with the path tracer",
            &["--integrator", "path", "--mis-beta", "3"],
            &["--integrator direct"],
        ),
        // Options their integrator or strategy would ignore.
        render_ok(
            "--light-pick with the albedo integrator",
            &["--integrator", "albedo", "--light-pick", "power"],
            &["--integrator direct or path"],
        ),
        render_ok(
            "--light-pick with per-light allocation",
            &[
                "--strategy",
                "mis",
                "--light-allocation",
                "per-light",
                "--light-pick",
                "area",
            ],
            &["--light-pick", "per-light"],
        ),
        render_ok(
            "--mis-heuristic without mis",
            &["--strategy", "light-area", "--mis-heuristic", "balance"],
            &["--mis-heuristic", "light-area"],
        ),
        render_ok(
            "--mis-beta without mis",
            &["--strategy", "bsdf", "--mis-beta", "3"],
            &["--mis-beta", "bsdf"],
        ),
        render_ok(
            "--light-samples with a direction strategy",
            &["--strategy", "cosine", "--light-samples", "4"],
            &["--light-samples", "cosine", "no light"],
        ),
        render_ok(
            "--light-pick with a direction strategy",
            &[
                "--strategy",
                "uniform-hemisphere",
                "--light-pick",
                "uniform",
            ],
            &["--light-pick", "uniform-hemisphere"],
        ),
        render_ok(
            "--bsdf-samples with a light strategy",
            &["--strategy", "light-solid-angle", "--bsdf-samples", "4"],
            &["--bsdf-samples", "light-solid-angle", "no direction"],
        ),
        render_ok(
            "--nee-sampling with --nee off",
            &[
                "--integrator",
                "path",
                "--nee",
                "off",
                "--nee-sampling",
                "area",
            ],
            &["--nee-sampling", "--nee off"],
        ),
        case("unknown subcommand", &[], &["frobnicate"], &["frobnicate"]),
        render_ok(
            "output in a missing directory",
            &["-o", "no-such-dir/out.exr"],
            &["no-such-dir/out.exr", "does not exist"],
        ),
        case(
            "output is a directory",
            &[ok(), ("sub.exr/", String::new())],
            &["render", "ok.xml", "-o", "sub.exr"],
            &["sub.exr", "is a directory"],
        ),
        render_ok(
            "unknown output extension",
            &["-o", "out.bmp"],
            &["out.bmp", "unknown image format", "bmp"],
        ),
        render_ok(
            "output without an extension",
            &["-o", "out"],
            &["out", "unknown image format"],
        ),
        render_ok(
            "unknown --variance extension",
            &["-o", "ok.exr", "--variance", "var.txt"],
            &["var.txt", "unknown image format"],
        ),
        render_ok(
            "empty --spp-range",
            &["--spp-range", "5..5"],
            &["--spp-range", "5..5", "A < B"],
        ),
        render_ok(
            "malformed --spp-range",
            &["--spp-range", "4-8"],
            &["--spp-range", "4-8", "A..B"],
        ),
        render_ok(
            "--checkpoint-every without --checkpoint",
            &["--checkpoint-every", "5"],
            &["--checkpoint-every", "--checkpoint FILE"],
        ),
        render_ok(
            "negative --checkpoint-every",
            &["--checkpoint", "c.state", "--checkpoint-every", "-1"],
            &["--checkpoint-every", "-1"],
        ),
        render_ok(
            "missing --resume file",
            &["--resume", "none.state"],
            &["none.state", "No such file"],
        ),
        case(
            "--resume of a text file, not a state",
            &[ok(), ("text.state", "hello\n".into())],
            &["render", "ok.xml", "--resume", "text.state"],
            &["text.state", "not an mcrender state file"],
        ),
        case(
            "merge of a missing part",
            &[],
            &["merge", "none.state", "-o", "m.exr"],
            &["none.state", "No such file"],
        ),
        case(
            "merge to an unknown image format",
            &[],
            &["merge", "a.state", "-o", "m.bmp"],
            &["m.bmp", "unknown image format"],
        ),
        render_ok(
            "--stats in a missing directory",
            &["-o", "ok.exr", "--stats", "no-such-dir/s.json"],
            &["no-such-dir/s.json"],
        ),
        case(
            "orbiter camera file with a bad line",
            &[
                ok(),
                (
                    "cam.txt",
                    "c 0 0 0\np 0 zero\nr 0 0\ns 4 2\nf 45 32 24\n".into(),
                ),
            ],
            &["render", "ok.xml", "--camera", "cam.txt"],
            &["cam.txt:2", "p px py"],
        ),
        case(
            "orbiter camera file with an unknown line",
            &[ok(), ("cam.txt", format!("{ORBITER}x 1 2\n"))],
            &["render", "ok.xml", "--camera", "cam.txt"],
            &["cam.txt:6", "'x'"],
        ),
        case(
            "an orbiter scene of radius 0",
            &[
                ok(),
                (
                    "cam.txt",
                    "c 0 0 0\np 0 0\nr 0 0\ns 0 0\nf 45 32 24\n".into(),
                ),
            ],
            &["render", "ok.xml", "--camera", "cam.txt"],
            &["cam.txt:4", "radius 0 must be positive"],
        ),
        case(
            "an OBJ 'v' line of a million numbers",
            &[(
                "huge.obj",
                format!("v{}\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", " 1".repeat(1_000_000)),
            )],
            &["render", "huge.obj"],
            &["huge.obj:1", "'v' line with 1000000 numbers"],
        ),
        case(
            "a twosided bsdf in a twosided bsdf",
            &[(
                "twice.xml",
                with_light(
                    r#"<bsdf type="twosided"><bsdf type="twosided"><bsdf type="diffuse"/></bsdf></bsdf>"#,
                ),
            )],
            &["render", "twice.xml"],
            &["twice.xml:7", "cannot hold another two-sided"],
        ),
        case(
            "an element of another XML namespace",
            &[(
                "ns.xml",
                with_light(r#"<x:shape xmlns:x="urn:x" type="sphere"/>"#),
            )],
            &["render", "ns.xml"],
            &["ns.xml:7", "XML namespace"],
        ),
        case(
            "truncated XML",
            &[(
                "cut.xml",
                format!(
                    "{}<shape type=\"sph",
                    with_light("").trim_end_matches("</scene>\n")
                ),
            )],
            &["render", "cut.xml"],
            &["cut.xml:8", "invalid XML"],
        ),
        case(
            "missing orbiter camera file",
            &[ok()],
            &["info", "ok.xml", "--camera", "nocam.txt"],
            &["nocam.txt", "No such file"],
        ),
    ];
    cases.extend(resource_limit_cases());
    if cfg!(target_os = "linux") {
        // A directory that exists but takes no new files, even for root.
        cases.push(render_ok(
            "unwritable output directory",
            &["-o", "/proc/mcrender-test.exr"],
            &["/proc/mcrender-test.exr", "cannot write"],
        ));
    }
    cases
}

/// Inputs that declare more than memory holds: each fails at once, by a
/// limit of docs/robustness.md, instead of allocating.
fn resource_limit_cases() -> Vec<BadInput> {
    let ply_scene = |file: &str| {
        scene_xml(&format!(
            r#"{LIGHT}<shape type="ply"><string name="filename" value="{file}"/></shape>"#
        ))
    };
    let huge_ply = "ply\nformat ascii 1.0\nelement vertex 10000000000\n\
        property float x\nproperty float y\nproperty float z\n\
        element face 1\nproperty list uchar int vertex_indices\nend_header\n\
        0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    // No bytes per item: a reader trusting the count would loop 10^12 times.
    let empty_items = "ply\nformat binary_little_endian 1.0\nelement nothing 1000000000000\n\
        element vertex 0\nproperty float x\nend_header\n";
    let nested = format!(
        "<scene version=\"3.0.0\">{}{}</scene>",
        r#"<shape type="sphere">"#.repeat(100_000),
        "</shape>".repeat(100_000)
    );
    // 20 000 uses of a 1000-byte value: 20 MB of attribute text.
    let expansion = format!(
        r#"<scene version="3.0.0"><default name="x" value="{}"/><integrator type="{}"/></scene>"#,
        "y".repeat(1000),
        "$x".repeat(20_000)
    );
    let obj_scene = |file: &str| {
        scene_xml(&format!(
            r#"{LIGHT}<shape type="obj"><string name="filename" value="{file}"/></shape>"#
        ))
    };
    vec![
        render_ok(
            "--light-samples beyond the limit",
            &["--strategy", "mis", "--light-samples", "4294967295"],
            &["--light-samples", "4294967295", "65536"],
        ),
        render_ok(
            "--bsdf-samples beyond the limit",
            &["--strategy", "bsdf", "--bsdf-samples", "100000"],
            &["--bsdf-samples", "100000", "65536"],
        ),
        case(
            "per-light samples whose product is beyond the limit",
            &[("two.xml", scene_xml(&LIGHT.repeat(2)))],
            &[
                "render",
                "two.xml",
                "--strategy",
                "light-area",
                "--light-allocation",
                "per-light",
                "--light-samples",
                "40000",
            ],
            &["--light-samples", "80000", "2 lights", "65536"],
        ),
        case(
            "warp --n beyond the limit",
            &[],
            &["warp", "cosine", "--n", "4294967295"],
            &["--n", "4294967295", "16777216"],
        ),
        case(
            "a mesh that is an endless device",
            &[("zero.xml", obj_scene("/dev/zero"))],
            &["info", "zero.xml"],
            &["/dev/zero", "not a regular file"],
        ),
        case(
            "a PLY mesh that is a directory",
            &[("dir.xml", ply_scene("/"))],
            &["info", "dir.xml"],
            &["not a regular file"],
        ),
        case(
            "PLY declaring 10^10 vertices",
            &[
                ("huge.xml", ply_scene("huge.ply")),
                ("huge.ply", huge_ply.into()),
            ],
            &["render", "huge.xml"],
            &["huge.ply", "10000000000 vertices"],
        ),
        case(
            "PLY element of 10^12 items without properties",
            &[
                ("empty.xml", ply_scene("empty.ply")),
                ("empty.ply", empty_items.into()),
            ],
            &["info", "empty.xml"],
            &["empty.ply", "'nothing'", "no properties"],
        ),
        render_ok(
            "a 10^6 × 10^6 film",
            &["-D", "res=1000000"],
            &["ok.xml", "film", "1000000"],
        ),
        render_ok(
            "a 65536 × 65536 film (each side allowed, not the area)",
            &["-D", "res=65536"],
            &["ok.xml", "film", "4294967296 pixels"],
        ),
        case(
            "a 65536 × 65536 orbiter window",
            &[ok(), ("cam.txt", ORBITER.replace("32 24", "65536 65536"))],
            &["render", "ok.xml", "--camera", "cam.txt"],
            &["ok.xml", "film", "4294967296 pixels"],
        ),
        case(
            "plugins nested 100 000 deep",
            &[("deep.xml", nested)],
            &["render", "deep.xml"],
            &["deep.xml:1", "nested more than 16"],
        ),
        case(
            "a $default expanded to 20 MB",
            &[("expand.xml", expansion)],
            &["render", "expand.xml"],
            &["expand.xml:1", "substitution", "16 MiB"],
        ),
    ]
}

/// What is wrong with `output` as the refusal of a bad input: it must fail
/// (not be killed), print nothing on stdout and one line on stderr
/// (`mcrender: error: …`, no panic or backtrace) containing every needle —
/// the place and the fault.
fn refusal_problems(output: &Output, needles: &[&str]) -> Vec<String> {
    let err = stderr(output);
    let lines: Vec<&str> = err.lines().collect();
    let mut problems = Vec::new();
    if output.status.success() {
        problems.push("exited with status 0".to_owned());
    }
    if output.status.code().is_none() {
        problems.push(format!("killed: {:?}", output.status));
    }
    if lines.len() != 1 {
        problems.push(format!("{} stderr lines, not 1", lines.len()));
    }
    if !err.starts_with("mcrender: error: ") {
        problems.push("stderr does not start with `mcrender: error: `".into());
    }
    for bad in ["panicked", "backtrace", "internal error", "Usage:"] {
        if err.contains(bad) {
            problems.push(format!("stderr contains {bad:?}"));
        }
    }
    if err.matches("(os error").count() > 1 {
        problems.push("the OS error is repeated".into());
    }
    for needle in needles {
        if !err.contains(needle) {
            problems.push(format!("stderr lacks {needle:?}"));
        }
    }
    if !output.stdout.is_empty() {
        problems.push(format!("stdout is not empty: {:?}", stdout(output)));
    }
    problems
}

/// The entries of `dir` and below, each with its contents (a symbolic
/// link: its target), sorted: what a refused command must leave as it was.
fn listing(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut entries = Vec::new();
    let mut pending = vec![dir.to_owned()];
    while let Some(d) = pending.pop() {
        for entry in std::fs::read_dir(&d).expect("list a test directory") {
            let path = entry.expect("list a test directory").path();
            let kind = std::fs::symlink_metadata(&path).expect("stat a test file");
            let contents = if kind.is_symlink() {
                std::fs::read_link(&path)
                    .expect("read a link")
                    .into_os_string()
                    .into_encoded_bytes()
            } else if kind.is_dir() {
                pending.push(path.clone());
                Vec::new()
            } else {
                std::fs::read(&path).expect("read a test file")
            };
            let name = path
                .strip_prefix(dir)
                .expect("below dir")
                .display()
                .to_string();
            entries.push((name, contents));
        }
    }
    entries.sort();
    entries
}

/// Every bad input: non-zero status, nothing on stdout, one line on stderr
/// naming the place and the fault ([`refusal_problems`]), and no file
/// written.
#[test]
fn bad_input_is_one_line_on_stderr_and_a_failure() {
    let dir = scratch("bad-input");
    let mut failures = Vec::new();
    for (i, case) in bad_inputs().into_iter().enumerate() {
        let case_dir = dir.join(format!("{i:02}"));
        std::fs::create_dir_all(&case_dir).expect("create the case directory");
        let files: Vec<(&str, &str)> = case.files.iter().map(|(n, c)| (*n, c.as_str())).collect();
        write_files(&case_dir, &files);
        let before = listing(&case_dir);
        let args: Vec<&str> = case.args.iter().map(String::as_str).collect();
        let start = Instant::now();
        let output = run(&case_dir, &args);
        let elapsed = start.elapsed();
        let mut problems = refusal_problems(&output, case.needles);
        // Bad input is caught before any rendering.
        if elapsed > Duration::from_secs(5) {
            problems.push(format!("took {elapsed:?}"));
        }
        if listing(&case_dir) != before {
            problems.push("left files behind or changed one".into());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{} (`mcrender {}`): {}\n    stderr: {:?}",
                case.name,
                args.join(" "),
                problems.join("; "),
                stderr(&output)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} bad inputs handled wrongly:\n  {}",
        failures.len(),
        failures.join("\n  ")
    );
}

/// Outputs that are one file, or that would overwrite an input — by the
/// same name, through `..`, a symbolic link (dangling too) or a hard link —
/// are refused: one line naming the flag and the other file, and every file
/// left as it was.
#[test]
fn outputs_that_alias_inputs_or_each_other_are_refused() {
    let dir = scratch("aliases");
    let mesh_scene = scene_xml(&format!(
        r#"{LIGHT}<shape type="obj"><string name="filename" value="mesh.obj"/></shape>"#
    ));
    write_files(
        &dir,
        &[
            ("scene.xml", &mesh_scene),
            ("mesh.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            ("lamp.obj", LAMP_OBJ),
            ("lamp.mtl", LAMP_MTL),
            ("cam.txt", ORBITER),
            ("sub/", ""),
        ],
    );
    let render = |args: &[&str]| {
        let mut all = vec!["render", "-D", "res=8", "--spp", "1"];
        all.extend_from_slice(args);
        assert_success(&run(&dir, &all), &args.join(" "));
    };
    render(&[
        "-o",
        "out.exr",
        "--checkpoint",
        "a.state",
        "--spp-range",
        "0..1",
    ]);
    render(&[
        "-o",
        "out.png",
        "--checkpoint",
        "b.state",
        "--spp-range",
        "1..2",
    ]);
    render(&["-o", "ref.png"]);
    std::os::unix::fs::symlink("out.exr", dir.join("link.exr")).expect("symlink");
    std::os::unix::fs::symlink("sub/new.exr", dir.join("dangling.exr")).expect("symlink");
    std::fs::hard_link(dir.join("scene.xml"), dir.join("hard.json")).expect("hard link");
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["render", "scene.xml", "--checkpoint", "scene.xml"],
            &[
                "--checkpoint scene.xml",
                "the same file as the input scene.xml",
            ],
        ),
        (
            &["render", "scene.xml", "-o", "x.exr", "--stats", "mesh.obj"],
            &["--stats mesh.obj", "input", "mesh.obj"],
        ),
        (
            &[
                "render",
                "lamp.obj",
                "-o",
                "x.exr",
                "--checkpoint",
                "lamp.mtl",
            ],
            &["--checkpoint lamp.mtl", "input", "lamp.mtl"],
        ),
        (
            &[
                "render",
                "lamp.obj",
                "--camera",
                "cam.txt",
                "-o",
                "x.exr",
                "--stats",
                "sub/../cam.txt",
            ],
            &["--stats sub/../cam.txt", "input cam.txt"],
        ),
        (
            &["render", "scene.xml", "-o", "x.exr", "--stats", "hard.json"],
            &["--stats hard.json", "input scene.xml"],
        ),
        (
            &["render", "-o", "out.exr", "--variance", "out.exr"],
            &["--variance out.exr", "the same file as -o out.exr"],
        ),
        (
            &["render", "-o", "out.exr", "--checkpoint", "link.exr"],
            &["--checkpoint link.exr", "-o out.exr"],
        ),
        (
            &["render", "-o", "sub/new.exr", "--variance", "dangling.exr"],
            &["--variance dangling.exr", "-o sub/new.exr"],
        ),
        (
            &["render", "-o", "x.exr", "--stats", "./sub/../x.exr"],
            &["--stats ./sub/../x.exr", "-o x.exr"],
        ),
        (
            &[
                "render",
                "-o",
                "x.exr",
                "--stats",
                "c.state",
                "--checkpoint",
                "c.state",
            ],
            &["--checkpoint c.state", "--stats c.state"],
        ),
        (
            &[
                "render", "-o", "x.exr", "--resume", "a.state", "--stats", "a.state",
            ],
            &["--stats a.state", "input a.state"],
        ),
        (
            &[
                "render",
                "scene.xml",
                "-o",
                "x.exr",
                "--resume",
                "scene.xml",
            ],
            &["--resume scene.xml", "input scene.xml"],
        ),
        (
            &[
                "merge", "a.state", "b.state", "-o", "m.exr", "--state", "a.state",
            ],
            &["--state a.state", "input a.state"],
        ),
        (
            &[
                "merge", "a.state", "b.state", "-o", "m.exr", "--state", "m.exr",
            ],
            &["--state m.exr", "-o m.exr"],
        ),
        (
            &[
                "merge",
                "a.state",
                "b.state",
                "-o",
                "m.exr",
                "--variance",
                "link.exr",
                "--state",
                "sub/../link.exr",
            ],
            &["--state sub/../link.exr", "--variance link.exr"],
        ),
        (
            &["diff", "out.png", "ref.png", "--heatmap", "out.png"],
            &["--heatmap out.png", "input out.png"],
        ),
    ];
    let before = listing(&dir);
    let mut failures = Vec::new();
    for (args, needles) in cases {
        let output = run(&dir, args);
        let mut problems = refusal_problems(&output, needles);
        if listing(&dir) != before {
            problems.push("left files behind or changed one".into());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "`mcrender {}`: {}\n    stderr: {:?}",
                args.join(" "),
                problems.join("; "),
                stderr(&output)
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A bad output path is caught before the render, not after it.
#[test]
fn bad_output_fails_before_rendering() {
    let dir = scratch("bad-output-early");
    let cornell = cornell_xml();
    for output in ["out.bmp", "missing-dir/out.exr"] {
        let start = Instant::now();
        let result = run(
            &dir,
            &[
                "render", &cornell, "-D", "res=64", "--spp", "20000", "-o", output,
            ],
        );
        assert!(!result.status.success(), "{output}");
        assert!(
            start.elapsed() < Duration::from_secs(3),
            "{output}: the error came after {:?} of rendering",
            start.elapsed()
        );
    }
}

/// `--help` and `--version` still print normally and succeed.
#[test]
fn help_and_version_succeed() {
    let dir = scratch("help");
    for args in [
        &["--help"][..],
        &["--version"],
        &["render", "--help"],
        &["info", "--help"],
    ] {
        let output = run(&dir, args);
        assert_success(&output, &args.join(" "));
        assert!(!output.stdout.is_empty(), "{args:?} printed nothing");
    }
    let version = stdout(&run(&dir, &["--version"]));
    assert!(version.starts_with("mcrender "), "{version}");
    let help = stdout(&run(&dir, &["render", "--help"]));
    for option in [
        "--output",
        "--spp",
        "--time",
        "--seed",
        "--threads",
        "--integrator",
        "--accel",
        "--max-depth",
        "--variance",
        "--stats",
        "--camera",
        "--exposure",
        "-D",
    ] {
        assert!(help.contains(option), "render --help lacks {option}");
    }
}

// ---------------------------------------------------------------- accel --

/// `--accel`: both backends render the same image, bit for bit; in a build
/// without Embree, `--accel embree` is a one-line error naming the feature.
#[test]
fn accel_backends_render_the_same_image() {
    let dir = scratch("accel");
    let render = |accel: &str| {
        let output = format!("{accel}.pfm");
        run(
            &dir,
            &[
                "render",
                "--spp",
                "2",
                "--threads",
                "2",
                "--accel",
                accel,
                "-o",
                &output,
            ],
        )
    };
    assert_success(&render("bvh8"), "--accel bvh8");
    let embree = render("embree");
    if render::accel::AccelKind::Embree.is_available() {
        assert_success(&embree, "--accel embree");
        let (a, b) = (read(&dir.join("bvh8.pfm")), read(&dir.join("embree.pfm")));
        assert!(a.pixels() == b.pixels(), "the backends' images differ");
    } else {
        let err = stderr(&embree);
        assert!(!embree.status.success(), "--accel embree succeeded");
        assert!(
            err.contains("--features embree") && err.lines().count() == 1,
            "{err}"
        );
    }
}

// ----------------------------------------------------------- degenerate --

/// Degenerate triangles are skipped and counted, with a warning, and the
/// render still succeeds.
#[test]
fn degenerate_triangles_are_skipped_with_a_warning() {
    let dir = scratch("degenerate");
    // A floor quad plus two zero-area triangles (a repeated index, collinear points).
    let mesh = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nv 2 2 0\n\
                f 1 2 3\nf 1 3 4\nf 1 2 2\nf 1 3 5\n";
    let scene = scene_xml(&format!(
        r#"{LIGHT}<shape type="obj"><string name="filename" value="degenerate.obj"/><transform name="to_world"><translate z="-1"/></transform></shape>"#
    ));
    write_files(&dir, &[("degenerate.obj", mesh), ("scene.xml", &scene)]);

    let output = run(
        &dir,
        &[
            "render",
            "scene.xml",
            "--spp",
            "2",
            "-o",
            "out.exr",
            "--stats",
            "s.json",
        ],
    );
    let err = assert_success(&output, "render").stderr;
    let warnings: Vec<&str> = err.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(warnings.len(), 1, "stderr:\n{err}");
    assert!(
        warnings[0].contains("scene.xml") && warnings[0].contains("2 degenerate triangles"),
        "{}",
        warnings[0]
    );
    assert_finite(&read(&dir.join("out.exr")), "out.exr");
    let stats = read_json(&dir.join("s.json"));
    assert_eq!(stats["degenerate_triangles_skipped"], 2, "{stats}");

    let info = run(&dir, &["info", "scene.xml"]);
    let printed = assert_success(&info, "info");
    let (out, err) = (printed.stdout, printed.stderr);
    assert!(err.contains("2 degenerate triangles"), "stderr:\n{err}");
    assert!(out.contains("2 triangles"), "{out}");
}

// -------------------------------------------------------------- renders --

/// The README's command: no scene renders the built-in Cornell box, 256×256,
/// to PNG with `-o`, and to `cornell-box.exr` without it.
#[test]
fn default_render_is_the_cornell_box_at_256() {
    let dir = scratch("default-render");
    let output = run(&dir, &["render", "-o", "cornell.png", "--spp", "1"]);
    let err = assert_success(&output, "render -o cornell.png").stderr;
    assert!(err.contains("cornell.png"), "stderr:\n{err}");
    assert_rendered(&read(&dir.join("cornell.png")), (256, 256), 0.01, "PNG");

    let output = run(&dir, &["render", "--spp", "1"]);
    assert_success(&output, "render");
    assert_rendered(
        &read(&dir.join("cornell-box.exr")),
        (256, 256),
        0.01,
        "cornell-box.exr",
    );
}

/// `--stats` writes the promised fields; `--variance` writes a variance image.
#[test]
fn stats_and_variance_files() {
    let dir = scratch("stats");
    let cornell = cornell_xml();
    let output = run(
        &dir,
        &[
            "render",
            &cornell,
            "-D",
            "res=16",
            "--spp",
            "3",
            "-o",
            "out.exr",
            "--variance",
            "var.pfm",
            "--stats",
            "stats.json",
        ],
    );
    assert_success(&output, "render");
    let stats = read_json(&dir.join("stats.json"));
    for key in ["load", "bvh_build", "render"] {
        let seconds = stats["seconds"][key].as_f64();
        assert!(
            seconds.is_some_and(|s| s.is_finite() && s >= 0.0),
            "seconds.{key}: {stats}"
        );
    }
    assert_eq!(stats["spp"], 3, "{stats}");
    assert!(
        stats["rays"].as_u64().is_some_and(|r| r >= 3 * 16 * 16),
        "{stats}"
    );
    for key in ["mrays_per_second", "msamples_per_second"] {
        let rate = stats[key].as_f64();
        assert!(
            rate.is_some_and(|r| r.is_finite() && r > 0.0),
            "{key}: {stats}"
        );
    }
    assert!(stats["threads"].as_u64().is_some_and(|t| t >= 1), "{stats}");
    assert_eq!(stats["rejected_samples"], 0, "{stats}");

    let mean = read(&dir.join("out.exr"));
    let variance = read(&dir.join("var.pfm"));
    assert_eq!((variance.width(), variance.height()), (16, 16));
    assert_eq!((mean.width(), mean.height()), (16, 16));
    assert_finite(&variance, "var.pfm");
    assert!(variance.pixels().iter().all(|p| p.min_element() >= 0.0));
    assert!(
        variance.pixels().iter().any(|p| p.max_element() > 0.0),
        "the variance image is all zero"
    );

    // As a PNG it is the log-scaled heat map with a title and a colour bar,
    // not near-black linear values.
    let args = [
        "render",
        &cornell,
        "-D",
        "res=16",
        "--spp",
        "3",
        "-o",
        "out.exr",
        "--variance",
        "var.png",
    ];
    assert_success(&run(&dir, &args), "render --variance var.png");
    let map = read(&dir.join("var.png"));
    assert!(
        map.width() > 16 * 4 && map.height() > 16 * 4,
        "{}×{}: no colour bar or title",
        map.width(),
        map.height()
    );
    let colourful = map
        .pixels()
        .iter()
        .filter(|p| p.max_element() - p.min_element() > 0.2)
        .count();
    assert!(
        colourful > 16 * 16,
        "{colourful} coloured pixels: not a heat map"
    );
}

/// The image does not depend on the thread count, and does on the seed.
#[test]
fn threads_do_not_change_the_image_but_the_seed_does() {
    let dir = scratch("determinism");
    let cornell = cornell_xml();
    let render = |name: &str, extra: &[&str]| {
        let mut args = vec![
            "render",
            &cornell,
            "-D",
            "res=32",
            "-D",
            "max_depth=-1",
            "--spp",
            "4",
            "-o",
            name,
        ];
        args.extend_from_slice(extra);
        assert_success(&run(&dir, &args), name);
        read(&dir.join(name))
    };
    let one = render("one.exr", &["--threads", "1"]);
    let two = render("two.exr", &["--threads", "2"]);
    let seeded = render("seeded.exr", &["--threads", "2", "--seed", "7"]);
    assert_finite(&one, "one.exr");
    assert!(bits(&one) == bits(&two), "--threads 1 and 2 differ");
    assert!(
        bits(&one) != bits(&seeded),
        "--seed 7 gives the image of seed 0"
    );
}

/// Every sampler renders a finite image that does not depend on the thread
/// count; the samplers differ from each other; the stats name the sampler.
#[test]
fn samplers_are_deterministic_and_distinct() {
    let dir = scratch("samplers");
    let cornell = cornell_xml();
    let render = |sampler: &str, threads: &str| {
        let name = format!("{sampler}-{threads}.exr");
        let stats = format!("{sampler}-{threads}.json");
        let args = [
            "render",
            &cornell,
            "-D",
            "res=16",
            "-D",
            "max_depth=-1",
            "--spp",
            "8",
            "--sampler",
            sampler,
            "--threads",
            threads,
            "-o",
            &name,
            "--stats",
            &stats,
        ];
        assert_success(&run(&dir, &args), &name);
        assert_eq!(read_json(&dir.join(&stats))["sampler"], sampler);
        read(&dir.join(&name))
    };
    let mut images = Vec::new();
    for sampler in ["independent", "stratified", "sobol"] {
        let one = render(sampler, "1");
        assert_finite(&one, sampler);
        assert!(
            bits(&one) == bits(&render(sampler, "2")),
            "{sampler}: threads 1 and 2 differ"
        );
        images.push(bits(&one));
    }
    assert!(images[0] != images[1] && images[1] != images[2] && images[0] != images[2]);
}

/// `--time` stops at a pass boundary: at least one pass, fewer than asked.
#[test]
fn time_limit_stops_early() {
    let dir = scratch("time-limit");
    let cornell = cornell_xml();
    let start = Instant::now();
    let output = run(
        &dir,
        &[
            "render",
            &cornell,
            "-D",
            "res=32",
            "--spp",
            "1000000",
            "--time",
            "0.2",
            "-o",
            "out.exr",
            "--stats",
            "stats.json",
        ],
    );
    assert_success(&output, "render --time 0.2");
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "took {:?}",
        start.elapsed()
    );
    let stats = read_json(&dir.join("stats.json"));
    let spp = stats["spp"].as_u64().expect("spp");
    assert!((1..1_000_000).contains(&spp), "{stats}");
    assert_eq!(stats["spp_requested"], 1_000_000, "{stats}");
    assert_eq!(stats["cancelled"], false, "{stats}");
    assert_finite(&read(&dir.join("out.exr")), "out.exr");
}

/// `--time` alone renders until the time is up, past the scene's spp (64
/// in the Cornell box), and the EXR says how many spp it holds; `--spp`
/// caps it; without `--time` the file has no `spp` attribute (the images of
/// `bench/image_check.sh` stay byte-identical).
#[test]
fn time_alone_ignores_the_scene_spp_and_the_file_says_its_spp() {
    let dir = scratch("time-alone");
    let cornell = cornell_xml();
    let base = ["render", &cornell, "-D", "res=4", "--stats", "stats.json"];
    let spp_of = |name: &str| render::image_io::exr_spp(&dir.join(name));

    let output = run(
        &dir,
        &[&base[..], &["--time", "0.5", "-o", "t.exr"]].concat(),
    );
    assert_success(&output, "render --time 0.5");
    let stats = read_json(&dir.join("stats.json"));
    let spp = stats["spp"].as_u64().expect("spp");
    assert!(spp > 64, "stopped at the scene's spp: {stats}");
    assert_eq!(stats["spp_requested"], serde_json::Value::Null, "{stats}");
    assert_eq!(stats["time_limit_seconds"], 0.5, "{stats}");
    assert_eq!(spp_of("t.exr"), Some(spp as u32));

    let capped = [&base[..], &["--time", "30", "--spp", "8", "-o", "c.exr"]].concat();
    assert_success(&run(&dir, &capped), "render --time 30 --spp 8");
    assert_eq!(read_json(&dir.join("stats.json"))["spp"], 8);
    assert_eq!(spp_of("c.exr"), Some(8));

    assert_success(
        &run(&dir, &[&base[..], &["-o", "s.exr"]].concat()),
        "render",
    );
    assert_eq!(read_json(&dir.join("stats.json"))["spp"], 64);
    assert_eq!(spp_of("s.exr"), None);
}

/// `--stats` names the integrator's settings as fields and counts the light
/// and direction samples one pixel sample of the direct integrator draws
/// (every light's under per-light allocation, every candidate and BSDF sample of `ris`), so that per-light renders
/// report their real throughput; the last line says it when it is not 1.
#[test]
fn stats_name_the_settings_and_count_estimator_samples() {
    let dir = scratch("estimator-samples");
    let cornell = cornell_xml();
    let four_lights = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../render/tests/data/emitters-everywhere/scene.xml")
        .display()
        .to_string();
    let cases: [(&str, &[&str], Option<u64>); 6] = [
        (
            &cornell,
            &["--strategy", "ris", "--ris-candidates", "3"],
            Some(4),
        ),
        (
            &cornell,
            &[
                "--strategy",
                "mis",
                "--light-samples",
                "3",
                "--bsdf-samples",
                "2",
            ],
            Some(5),
        ),
        (
            &cornell,
            &["--strategy", "light-area", "--light-samples", "4"],
            Some(4),
        ),
        (&cornell, &["--strategy", "bsdf"], Some(1)),
        (
            &four_lights,
            &[
                "--strategy",
                "light-area",
                "--light-allocation",
                "per-light",
                "--light-samples",
                "2",
            ],
            Some(8),
        ),
        (&cornell, &["--integrator", "path"], None),
    ];
    for (scene, flags, expected) in cases {
        let size: &[&str] = if scene == cornell {
            &["-D", "res=4"]
        } else {
            &[]
        };
        let args = [&["render", scene, "--spp", "2"][..], size, flags]
            .concat()
            .into_iter()
            .chain(["-o", "out.exr", "--stats", "stats.json"])
            .collect::<Vec<_>>();
        let output = run(&dir, &args);
        assert_success(&output, &format!("{flags:?}"));
        let stats = read_json(&dir.join("stats.json"));
        assert_eq!(
            stats["estimator_samples_per_sample"].as_u64(),
            expected,
            "{flags:?}: {stats}"
        );
        let kind = if expected.is_some() { "direct" } else { "path" };
        assert_eq!(stats["integrator"]["kind"], kind, "{stats}");
        let line = stderr(&output);
        match expected {
            Some(n) if n > 1 => {
                assert!(line.contains(&format!(", {n} per pixel sample)")), "{line}");
                assert_eq!(stats["integrator"]["strategy"], flags[1], "{stats}");
                let rate = stats["mestimator_samples_per_second"]
                    .as_f64()
                    .expect("rate");
                let samples = stats["msamples_per_second"].as_f64().expect("rate");
                assert!((rate / samples - n as f64).abs() < 1e-9, "{stats}");
            }
            _ => assert!(!line.contains("per pixel sample"), "{line}"),
        }
    }
}

/// `-D` overrides a scene's `<default>`s: spp and resolution.
#[test]
fn define_overrides_scene_defaults() {
    let dir = scratch("define");
    let cornell = cornell_xml();
    let output = run(
        &dir,
        &[
            "render",
            &cornell,
            "-D",
            "spp=2",
            "-D",
            "res=32",
            "-o",
            "out.exr",
            "--stats",
            "stats.json",
        ],
    );
    assert_success(&output, "render -D spp=2");
    let stats = read_json(&dir.join("stats.json"));
    assert_eq!(stats["spp"], 2, "{stats}");
    assert_eq!(
        (stats["width"].clone(), stats["height"].clone()),
        (32.into(), 32.into())
    );
    let image = read(&dir.join("out.exr"));
    assert_eq!((image.width(), image.height()), (32, 32));
}

/// `--integrator` and `--max-depth` change what is rendered.
#[test]
fn integrator_and_depth_overrides() {
    let dir = scratch("integrator");
    let cornell = cornell_xml();
    let render = |name: &str, extra: &[&str]| {
        let mut args = vec!["render", &cornell, "-D", "res=16", "--spp", "2", "-o", name];
        args.extend_from_slice(extra);
        assert_success(&run(&dir, &args), name);
        read(&dir.join(name))
    };
    let path = render("path.exr", &[]);
    let normals = render("normals.exr", &["--integrator", "normals"]);
    let emitter_only = render("emitters.exr", &["--max-depth", "1"]);
    assert!(bits(&path) != bits(&normals));
    assert!(bits(&path) != bits(&emitter_only));
    // Only the light is visible with max_depth 1: most pixels are black.
    let black = emitter_only
        .pixels()
        .iter()
        .filter(|p| p.max_element() == 0.0)
        .count();
    assert!(black > 16 * 16 / 2, "{black} black pixels");
}

/// A bare OBJ scene with an orbiter camera takes the window size of the file;
/// an older file without one leaves the scene's film.
#[test]
fn obj_scene_with_orbiter_camera() {
    let dir = scratch("orbiter");
    write_files(
        &dir,
        &[
            ("lamp.obj", LAMP_OBJ),
            ("lamp.mtl", LAMP_MTL),
            ("cam.txt", ORBITER),
        ],
    );
    let output = run(
        &dir,
        &[
            "render", "lamp.obj", "--camera", "cam.txt", "--spp", "2", "-o", "out.exr",
        ],
    );
    assert_success(&output, "render lamp.obj");
    assert_rendered(&read(&dir.join("out.exr")), (32, 24), 0.0, "out.exr");

    // An older gKit file (`s size` alone, no `f` line) keeps the scene's film.
    write_files(&dir, &[("old.txt", "c 0 1 0\np 0 0\nr 20 0\ns 6\n")]);
    let cornell = cornell_xml();
    let args = [
        "render", &cornell, "-D", "res=16", "--camera", "old.txt", "--spp", "2", "-o", "old.exr",
    ];
    assert_success(&run(&dir, &args), "render --camera old.txt");
    assert_eq!(read(&dir.join("old.exr")).width(), 16);
}

/// `--res WxH` sets the film size of every scene format: an OBJ scene (no
/// `<default>`s), the built-in Cornell box and a Mitsuba file.
#[test]
fn res_sets_the_film_of_every_format() {
    let dir = scratch("res");
    write_files(&dir, &[("lamp.obj", LAMP_OBJ), ("lamp.mtl", LAMP_MTL)]);
    let cornell = cornell_xml();
    for scene in [Some("lamp.obj"), None, Some(cornell.as_str())] {
        let mut args = vec!["render", "--res", "20x12", "--spp", "1", "-o", "out.exr"];
        args.extend(scene);
        let output = run(&dir, &args);
        assert_success(&output, &args.join(" "));
        let image = read(&dir.join("out.exr"));
        assert_eq!((image.width(), image.height()), (20, 12), "{scene:?}");
    }
    let output = run(&dir, &["render", "lamp.obj", "--res", "20 by 12"]);
    assert!(!output.status.success(), "a malformed --res is refused");
}

/// `info` describes the Cornell box: geometry, lights with power, materials,
/// camera, film and integrator.
#[test]
fn info_describes_the_cornell_box() {
    let dir = scratch("info");
    let cornell = cornell_xml();
    for args in [&["info"][..], &["info", &cornell, "-D", "res=32"]] {
        let output = run(&dir, args);
        let text = assert_success(&output, &args.join(" ")).stdout;
        let line = |prefix: &str| {
            text.lines()
                .find(|l| l.starts_with(prefix))
                .unwrap_or_else(|| {
                    panic!("`{}` prints no {prefix:?} line:\n{text}", args.join(" "))
                })
                .to_owned()
        };
        assert!(line("geometry").contains("triangles"), "{text}");
        assert!(line("lights").contains('1'), "{text}");
        let power = text
            .lines()
            .find(|l| l.contains("power"))
            .unwrap_or_else(|| panic!("no light power:\n{text}"));
        assert!(power.trim_end().ends_with('W'), "{power}");
        assert!(line("materials").contains('3'), "{text}");
        for material in ["white", "green", "red"] {
            assert!(text.contains(material), "no material {material}:\n{text}");
        }
        assert!(line("camera").contains("fov"), "{text}");
        assert!(line("integrator").contains("max_depth"), "{text}");
        let film = line("film");
        let side = if args.len() == 1 {
            "256×256"
        } else {
            "32×32"
        };
        assert!(film.contains(side), "{film}");
        assert!(film.contains("independent sampler"), "{film}");
    }
}

// -------------------------------------------------------------- signals --

/// SIGTERM and SIGINT stop a long render at a pass boundary: a non-zero
/// status, a message with the passes kept, and a valid image of them.
#[test]
fn interrupted_render_writes_the_completed_passes() {
    let dir = scratch("signals");
    let cornell = cornell_xml();
    // Both renders at once: each takes a second to start being interrupted.
    let children: Vec<_> = ["TERM", "INT"]
        .into_iter()
        .map(|signal| {
            let name = format!("{signal}.exr");
            let stats = format!("{signal}.json");
            let child = command(
                &dir,
                &[
                    "render", &cornell, "-D", "res=64", "--spp", "100000", "-o", &name, "--stats",
                    &stats,
                ],
            )
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start mcrender");
            (signal, name, stats, child)
        })
        .collect();
    std::thread::sleep(Duration::from_millis(1000));
    for (signal, _, _, child) in &children {
        let status = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .expect("run kill");
        assert!(status.success(), "kill -{signal} failed");
    }
    for (signal, name, stats, child) in children {
        let output = child.wait_with_output().expect("wait for mcrender");
        let err = stderr(&output);
        assert!(
            output.status.code().is_some_and(|c| c != 0),
            "SIG{signal}: status {:?}, stderr:\n{err}",
            output.status
        );
        assert!(!err.contains("panicked"), "SIG{signal}: {err}");
        let line = err
            .lines()
            .find(|l| l.contains("interrupted"))
            .unwrap_or_else(|| panic!("SIG{signal}: no `interrupted` line:\n{err}"));
        // "… wrote the N completed spp of 100000 to FILE"
        let spp: u64 = line
            .split_whitespace()
            .zip(line.split_whitespace().skip(1))
            .find(|(_, next)| *next == "completed")
            .and_then(|(n, _)| n.parse().ok())
            .unwrap_or_else(|| panic!("SIG{signal}: no spp count in {line:?}"));
        assert!((1..100_000).contains(&spp), "SIG{signal}: {line}");
        assert!(line.contains(&name), "SIG{signal}: {line}");
        let what = format!("SIG{signal}: {name}");
        assert_rendered(&read(&dir.join(&name)), (64, 64), 0.01, &what);
        let stats = read_json(&dir.join(&stats));
        assert_eq!(stats["cancelled"], true, "SIG{signal}: {stats}");
        assert_eq!(stats["spp"], spp, "SIG{signal}: {stats}");
    }
}

/// The hazard scene (crates/render/tests/data/hazards): the two zero-area
/// triangles are reported as skipped and the stats count no rejected sample.
#[test]
fn hazard_scene_reports_skipped_triangles_and_no_rejected_samples() {
    let dir = scratch("hazards");
    let scene =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../render/tests/data/hazards/scene.xml");
    let scene = scene.to_str().expect("a UTF-8 path");
    let args = [
        "render",
        scene,
        "-D",
        "res=16",
        "--spp",
        "2",
        "-o",
        "out.exr",
        "--stats",
        "stats.json",
    ];
    let output = run(&dir, &args);
    assert_success(&output, "render the hazard scene");
    assert!(
        stderr(&output).contains("skipped 2 degenerate triangles"),
        "{}",
        stderr(&output)
    );
    let stats = read_json(&dir.join("stats.json"));
    assert_eq!(stats["rejected_samples"], 0, "{stats}");
    assert_finite(&read(&dir.join("out.exr")), "out.exr");
}

/// Images and render states that are endless devices are refused before any
/// byte is read (a plain read of `/dev/zero` never ends).
#[test]
fn device_images_and_states_are_refused() {
    let dir = scratch("devices");
    for name in ["zero.exr", "zero.state"] {
        let link = dir.join(name);
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/dev/zero", &link).expect("symlink");
    }
    for args in [
        &["diff", "zero.exr", "zero.exr"][..],
        &["merge", "zero.state", "-o", "out.exr"][..],
    ] {
        let output = run(&dir, args);
        let err = stderr(&output);
        assert!(!output.status.success(), "{args:?}: {err}");
        assert!(
            err.contains("zero.") && err.contains("not a regular file"),
            "{args:?}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    }
}
