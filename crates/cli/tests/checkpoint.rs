//! End-to-end tests of "nothing lost" and "scale-out": a render killed with
//! SIGKILL resumes from its checkpoint to the uninterrupted render bit for
//! bit; renders of disjoint `--spp-range`s merge to the single render bit for
//! bit; corrupted, mismatched and overlapping states are refused with one line
//! naming the file and the field.
//!
//! Films are tiny (32² or 8²) and renders use one thread.

// Not every helper of the shared module is used here.
#[allow(dead_code)]
mod common;

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{assert_success, command, run, scratch, stderr};
use render::render_state::{RenderState, SampleSet};

/// The built-in Cornell box at `res`² with one worker thread, then `extra`.
fn render_args<'a>(res: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["render", "-D", res, "--threads", "1"];
    args.extend_from_slice(extra);
    args
}

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()))
}

fn state(path: &Path) -> RenderState {
    RenderState::from_bytes(&bytes(path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs the binary, expecting failure with one `mcrender: error:` line that
/// contains every needle.
fn assert_refused(dir: &Path, args: &[&str], needles: &[&str]) {
    let output = run(dir, args);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(1), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.starts_with("mcrender: error: "), "{args:?}: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{args:?}: no `{needle}` in {err}");
    }
}

/// Starts the binary in `dir` with `args` (output discarded) and waits,
/// a minute at most, until `file` exists.
fn start_until(dir: &Path, args: &[&str], file: &Path) -> std::process::Child {
    let child = command(dir, args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start mcrender");
    let start = Instant::now();
    while !file.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no {} after a minute",
            file.display()
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child
}

/// A render of 1500 spp (about a second on one core) checkpointing every
/// 50 ms is killed with SIGKILL as soon as its first checkpoint appears;
/// `--resume` then finishes it. The image and the state equal those of an
/// uninterrupted render byte for byte.
#[test]
fn a_render_killed_mid_way_resumes_to_the_uninterrupted_render_bit_for_bit() {
    const SPP: &str = "1500";
    let dir = scratch("kill-resume");
    let checkpoint = dir.join("ck.state");
    let mut child = start_until(
        &dir,
        &render_args(
            "res=32",
            &[
                "--spp",
                SPP,
                "-o",
                "killed.exr",
                "--checkpoint",
                "ck.state",
                "--checkpoint-every",
                "0.05",
            ],
        ),
        &checkpoint,
    );
    child.kill().expect("SIGKILL mcrender");
    child.wait().expect("reap mcrender");
    let saved = state(&checkpoint).header.samples;
    assert!(
        (1..1500).contains(&saved.len()) && saved.ranges()[0].start == 0,
        "the checkpoint should hold a start of the render, holds {saved}"
    );

    let resumed = run(
        &dir,
        &render_args(
            "res=32",
            &["--spp", SPP, "-o", "resumed.exr", "--resume", "ck.state"],
        ),
    );
    let printed = assert_success(&resumed, "resume");
    let left = 1500 - saved.len();
    assert!(
        printed.stderr.contains(&format!("{left} spp in")),
        "the resume should render the {left} spp left: {}",
        printed.stderr
    );
    let full = run(
        &dir,
        &render_args(
            "res=32",
            &["--spp", SPP, "-o", "full.exr", "--checkpoint", "full.state"],
        ),
    );
    assert_success(&full, "uninterrupted render");
    assert!(
        bytes(&dir.join("resumed.exr")) == bytes(&dir.join("full.exr")),
        "EXR differs"
    );
    assert!(
        bytes(&checkpoint) == bytes(&dir.join("full.state")),
        "state differs"
    );
    assert_eq!(
        state(&checkpoint).header.samples,
        SampleSet::from_range(0..1500)
    );
}

/// SIGTERM saves the checkpoint of the completed passes before exit 130.
#[test]
fn sigterm_saves_the_completed_passes_to_the_checkpoint() {
    let dir = scratch("sigterm-checkpoint");
    let child = command(
        &dir,
        &render_args(
            "res=32",
            &["--spp", "100000", "-o", "t.exr", "--checkpoint", "t.state"],
        ),
    )
    .stdin(Stdio::null())
    .stdout(Stdio::piped())
    .stderr(Stdio::piped())
    .spawn()
    .expect("start mcrender");
    std::thread::sleep(Duration::from_millis(500));
    let status = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .expect("run kill");
    assert!(status.success());
    let output = child.wait_with_output().expect("wait for mcrender");
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(130), "{err}");
    assert!(err.contains("t.state"), "{err}");
    let saved = state(&dir.join("t.state"));
    let held = saved.header.samples.len();
    assert!((1..100_000).contains(&held), "{}", saved.header.samples);
    assert_eq!(saved.film.total_samples(), held * 32 * 32);
    assert_eq!(saved.header.requested, 0..100_000);
}

/// Four processes render samples 0..3, 3..4, 4..9 and 9..12; merged in a
/// shuffled order, and hierarchically, they equal the single 12 spp render:
/// image, variance and state byte for byte.
#[test]
fn four_processes_on_disjoint_ranges_merge_to_the_single_render_bit_for_bit() {
    let dir = scratch("merge");
    let ranges = ["0..3", "3..4", "4..9", "9..12"];
    for (i, range) in ranges.iter().enumerate() {
        let (image, part) = (format!("p{i}.exr"), format!("p{i}.state"));
        let output = run(
            &dir,
            &render_args(
                "res=32",
                &["--spp-range", range, "-o", &image, "--checkpoint", &part],
            ),
        );
        assert_success(&output, range);
    }
    let single = run(
        &dir,
        &render_args(
            "res=32",
            &[
                "--spp",
                "12",
                "-o",
                "single.exr",
                "--variance",
                "single-var.exr",
                "--checkpoint",
                "single.state",
            ],
        ),
    );
    assert_success(&single, "single render");
    let merged = run(
        &dir,
        &[
            "merge",
            "p2.state",
            "p0.state",
            "p3.state",
            "p1.state",
            "-o",
            "merged.exr",
            "--variance",
            "merged-var.exr",
            "--state",
            "merged.state",
        ],
    );
    let printed = assert_success(&merged, "merge");
    assert!(
        printed.stderr.contains("samples 0..12 (12 spp)"),
        "{}",
        printed.stderr
    );
    assert!(!printed.stderr.contains("warning"), "{}", printed.stderr);
    for (ours, theirs) in [
        ("merged.exr", "single.exr"),
        ("merged-var.exr", "single-var.exr"),
        ("merged.state", "single.state"),
    ] {
        assert!(
            bytes(&dir.join(ours)) == bytes(&dir.join(theirs)),
            "{ours} differs from {theirs}"
        );
    }
    // Hierarchical: (p0 + p3) + (p1 + p2); the first merge has a gap, which
    // fails unless --allow-gaps accepts it.
    let gap = [
        "merge", "p0.state", "p3.state", "-o", "a.exr", "--state", "a.state",
    ];
    assert_refused(
        &dir,
        &gap,
        &[
            "cannot merge",
            "the parts hold samples 0..3, 9..12, not all of the requested 0..12",
            "--allow-gaps",
        ],
    );
    for file in ["a.exr", "a.state", ".a.state.lock"] {
        assert!(!dir.join(file).exists(), "a refused merge left {file}");
    }
    let outer = run(&dir, &[&gap[..], &["--allow-gaps"]].concat());
    let printed = assert_success(&outer, "merge with a gap");
    assert!(
        printed
            .stderr
            .contains("warning: the parts hold samples 0..3, 9..12, not all of 0..12"),
        "{}",
        printed.stderr
    );
    assert_success(
        &run(
            &dir,
            &[
                "merge", "p1.state", "p2.state", "-o", "b.exr", "--state", "b.state",
            ],
        ),
        "merge",
    );
    assert_success(
        &run(
            &dir,
            &[
                "merge", "b.state", "a.state", "-o", "ab.exr", "--state", "ab.state",
            ],
        ),
        "merge",
    );
    assert!(
        bytes(&dir.join("ab.exr")) == bytes(&dir.join("single.exr")),
        "hierarchical EXR differs"
    );
    assert!(
        bytes(&dir.join("ab.state")) == bytes(&dir.join("single.state")),
        "hierarchical state differs"
    );
}

/// While a render checkpoints to a state, a second render or merge writing
/// it is refused, naming it; the lock goes when the render ends. A later
/// start removes, and reports, the temporary files of saves a crash cut
/// short, and nothing else.
#[test]
fn a_second_writer_of_a_state_is_refused_and_stale_temporaries_are_removed() {
    let dir = scratch("lock");
    let quick = |extra: &[&str]| {
        let output = run(&dir, &render_args("res=8", extra));
        assert_success(&output, &extra.join(" "));
        output
    };
    quick(&["--spp", "1", "-o", "p.exr", "--checkpoint", "p.state"]);
    let lock = dir.join(".busy.state.lock");
    let mut child = start_until(
        &dir,
        &render_args(
            "res=32",
            &[
                "--spp",
                "100000",
                "-o",
                "busy.exr",
                "--checkpoint",
                "busy.state",
            ],
        ),
        &lock,
    );
    let busy = ["busy.state", "another mcrender is writing this state"];
    let second = ["--spp", "2", "-o", "x.exr"];
    assert_refused(
        &dir,
        &render_args(
            "res=32",
            &[&second[..], &["--checkpoint", "busy.state"]].concat(),
        ),
        &busy,
    );
    assert_refused(
        &dir,
        &render_args(
            "res=32",
            &[&second[..], &["--resume", "busy.state"]].concat(),
        ),
        &busy,
    );
    assert_refused(
        &dir,
        &["merge", "p.state", "-o", "m.exr", "--state", "busy.state"],
        &busy,
    );
    for file in ["x.exr", "m.exr"] {
        assert!(!dir.join(file).exists(), "a refused command wrote {file}");
    }
    child.kill().expect("SIGKILL mcrender");
    child.wait().expect("reap mcrender");
    // A killed holder leaves the lock file, not the lock; a finished one
    // leaves neither.
    assert!(lock.exists());
    let stale = [".busy.state.4242-0.tmp", ".busy.state.17-3.tmp"];
    let kept = [".busy.state.notes", ".busy.state.1-2.tmp.keep"];
    for name in stale.iter().chain(&kept) {
        std::fs::write(dir.join(name), b"partial").unwrap();
    }
    let next = quick(&["--spp", "1", "-o", "busy.exr", "--checkpoint", "busy.state"]);
    let err = stderr(&next);
    for name in stale {
        assert!(!dir.join(name).exists(), "{name} was not removed");
        assert!(
            err.contains(&format!(
                "warning: removed {name}, left by a save of busy.state"
            )),
            "{err}"
        );
    }
    for name in kept {
        assert!(dir.join(name).exists(), "{name} was removed");
    }
    assert!(!lock.exists(), "the lock file outlived the render");
}

/// A state whose header lists more sample ranges than a state may hold is
/// refused at once by `merge` and `--resume`, before its ranges are read.
#[test]
fn a_header_listing_too_many_ranges_is_refused() {
    let dir = scratch("ranges");
    let forged = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../render/tests/data/fuzz/state/limit-ranges-100000.state");
    std::fs::copy(&forged, dir.join("many.state")).expect("copy the forged state");
    let needles = ["many.state", "100000 sample ranges", "65536"];
    assert_refused(&dir, &["merge", "many.state", "-o", "m.exr"], &needles);
    assert_refused(
        &dir,
        &render_args(
            "res=2",
            &["--spp", "4", "-o", "r.exr", "--resume", "many.state"],
        ),
        &needles,
    );
}

/// Corrupted, truncated and mismatched states are refused by `--resume` and
/// `merge` with the file and the differing field named, and overlapping
/// parts do not merge.
#[test]
fn corrupted_mismatched_and_overlapping_states_are_refused() {
    let dir = scratch("refused");
    let part = |name: &str, extra: &[&str]| {
        let mut args = vec!["-o", "x.exr", "--checkpoint", name];
        args.extend_from_slice(extra);
        let output = run(&dir, &render_args("res=8", &args));
        assert_success(&output, name);
    };
    part("a.state", &["--spp-range", "0..4"]);
    part("b.state", &["--spp-range", "2..6"]);
    part("seed.state", &["--spp-range", "4..8", "--seed", "1"]);
    part("depth.state", &["--spp-range", "4..8", "--max-depth", "3"]);
    part("later.state", &["--spp-range", "4..8"]);
    let small = run(
        &dir,
        &render_args(
            "res=4",
            &["--spp", "4", "-o", "x.exr", "--checkpoint", "small.state"],
        ),
    );
    assert_success(&small, "small");
    let box_filter = run(
        &dir,
        &render_args(
            "res=8",
            &[
                "-D",
                "rfilter=gaussian",
                "--spp",
                "4",
                "-o",
                "x.exr",
                "--checkpoint",
                "gauss.state",
            ],
        ),
    );
    assert_success(&box_filter, "gaussian");

    let good = bytes(&dir.join("a.state"));
    let mut flipped = good.clone();
    let middle = good.len() / 2;
    flipped[middle] ^= 0x04;
    std::fs::write(dir.join("flipped.state"), flipped).unwrap();
    std::fs::write(dir.join("truncated.state"), &good[..good.len() - 100]).unwrap();
    std::fs::write(dir.join("header.state"), &good[..20]).unwrap();

    let resume = |file: &str, extra: &[&str], needles: &[&str]| {
        let mut args = vec!["--spp", "8", "-o", "r.exr", "--resume", file];
        args.extend_from_slice(extra);
        assert_refused(&dir, &render_args("res=8", &args), needles);
    };
    resume("flipped.state", &[], &["flipped.state", "corrupted"]);
    resume(
        "truncated.state",
        &[],
        &["truncated.state", "corrupted or truncated"],
    );
    resume(
        "header.state",
        &[],
        &["header.state", "corrupted or truncated"],
    );
    resume(
        "a.state",
        &["--seed", "2"],
        &[
            "a.state",
            "cannot resume",
            "different seed: 0 in the file, 2 in this command",
        ],
    );
    resume(
        "a.state",
        &["--max-depth", "3"],
        &["a.state", "different settings", "max-depth"],
    );
    resume("gauss.state", &[], &["gauss.state", "different scene"]);
    resume(
        "later.state",
        &[],
        &["later.state", "holds samples 4..8", "0..8"],
    );
    assert_refused(
        &dir,
        &render_args(
            "res=16",
            &["--spp", "8", "-o", "r.exr", "--resume", "a.state"],
        ),
        &[
            "a.state",
            "different resolution: 8×8 in the file, 16×16 in this command",
        ],
    );
    assert!(
        !dir.join("r.exr").exists(),
        "a refused resume wrote an image"
    );

    let merge = |parts: &[&str], needles: &[&str]| {
        let mut args = vec!["merge"];
        args.extend_from_slice(parts);
        args.extend_from_slice(&["-o", "m.exr"]);
        assert_refused(&dir, &args, needles);
    };
    merge(
        &["a.state", "b.state"],
        &["b.state", "cannot merge", "2..6", "overlap", "0..4"],
    );
    merge(
        &["a.state", "seed.state"],
        &[
            "seed.state",
            "different seed: 1 in seed.state, 0 in a.state",
        ],
    );
    merge(
        &["a.state", "depth.state"],
        &["depth.state", "different settings"],
    );
    merge(
        &["a.state", "small.state"],
        &["small.state", "different resolution"],
    );
    merge(
        &["a.state", "gauss.state"],
        &["gauss.state", "different scene"],
    );
    merge(
        &["a.state", "truncated.state"],
        &["truncated.state", "corrupted"],
    );
    assert!(
        !dir.join("m.exr").exists(),
        "a refused merge wrote an image"
    );
    // The good pair still merges.
    assert_success(
        &run(&dir, &["merge", "a.state", "later.state", "-o", "m.exr"]),
        "merge",
    );
}

/// `docs/cluster/slurm.sh` parses (`bash -n`), and run as four array tasks
/// (`SLURM_ARRAY_TASK_ID` faked) and its merge step, it gives the single
/// render's image byte for byte.
#[test]
fn the_slurm_script_renders_its_shares_and_merges_them_to_the_single_render() {
    let dir = scratch("slurm");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/cluster/slurm.sh");
    let bash = |args: &[&str], task: Option<usize>| {
        let mut bash = std::process::Command::new("bash");
        bash.arg(&script)
            .args(args)
            .current_dir(&dir)
            .env("SCENE", common::cornell_xml())
            .env("SPP", "10")
            .env("TASKS", "4")
            .env("MCRENDER", env!("CARGO_BIN_EXE_mcrender"))
            .env("EXTRA", "-D res=8")
            .env("SLURM_CPUS_PER_TASK", "1");
        if let Some(task) = task {
            bash.env("SLURM_ARRAY_TASK_ID", task.to_string());
        }
        let output = bash.output().expect("run bash");
        assert_success(&output, &format!("slurm.sh {args:?} task {task:?}"));
    };
    let syntax = std::process::Command::new("bash")
        .arg("-n")
        .arg(&script)
        .output()
        .expect("run bash -n");
    assert_success(&syntax, "bash -n slurm.sh");
    for task in 0..4 {
        bash(&["render"], Some(task));
    }
    bash(&["merge"], None);
    let single = run(
        &dir,
        &[
            "render",
            &common::cornell_xml(),
            "-D",
            "res=8",
            "--threads",
            "1",
            "--spp",
            "10",
            "-o",
            "single.exr",
        ],
    );
    assert_success(&single, "single render");
    assert!(
        bytes(&dir.join("render.exr")) == bytes(&dir.join("single.exr")),
        "merged image differs"
    );
    assert_eq!(
        state(&dir.join("merged.state")).header.samples,
        SampleSet::from_range(0..10)
    );
}

/// The stratified sampler lays its strata over the whole render's spp (given
/// by `--spp` beside `--spp-range`), so two halves of an 8 spp stratified
/// render merge to the single render bit for bit; a half whose `--spp`
/// differs has other strata and is refused.
#[test]
fn stratified_ranges_share_the_whole_renders_strata() {
    let dir = scratch("merge-stratified");
    let stratified = |extra: &[&'static str]| {
        let mut args = vec!["--sampler", "stratified"];
        args.extend_from_slice(extra);
        args
    };
    for (range, spp, part) in [
        ("0..4", "8", "a.state"),
        ("4..8", "8", "b.state"),
        ("4..8", "16", "other.state"),
    ] {
        let args = stratified(&["--spp", spp, "--spp-range", range, "-o", "p.exr"]);
        let mut args = render_args("res=16", &args);
        args.extend_from_slice(&["--checkpoint", part]);
        assert_success(&run(&dir, &args), part);
    }
    let args = stratified(&[
        "--spp",
        "8",
        "-o",
        "single.exr",
        "--checkpoint",
        "single.state",
    ]);
    assert_success(&run(&dir, &render_args("res=16", &args)), "single render");
    let merged = run(
        &dir,
        &[
            "merge",
            "b.state",
            "a.state",
            "-o",
            "merged.exr",
            "--state",
            "merged.state",
        ],
    );
    assert_success(&merged, "merge");
    assert!(bytes(&dir.join("merged.state")) == bytes(&dir.join("single.state")));
    assert!(bytes(&dir.join("merged.exr")) == bytes(&dir.join("single.exr")));
    let refused = run(&dir, &["merge", "a.state", "other.state", "-o", "x.exr"]);
    assert!(!refused.status.success());
    assert!(
        stderr(&refused).contains("settings"),
        "{}",
        stderr(&refused)
    );
}
