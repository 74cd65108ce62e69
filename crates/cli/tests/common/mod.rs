//! Helpers shared by the end-to-end tests (`cli.rs`, `lab.rs`, `flags.rs`, …):
//! scratch directories, the test scene and renders of it, running the binary
//! and reading what it wrote.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use render::image_io::{Image, read_image};

/// A fresh, empty directory for test `name`, under `<test file>-tests/`.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(concat!(env!("CARGO_CRATE_NAME"), "-tests"))
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the scratch directory");
    dir
}

/// The Cornell box of the render crate's test data (`<default>`s spp, res, max_depth).
pub fn cornell_xml() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../render/tests/data/cornell-box/scene.xml")
        .display()
        .to_string()
}

/// Renders the Cornell box at `res`² with the direct integrator's `strategy`
/// at `spp` and `seed` into `dir/name`.
pub fn render_cornell(
    dir: &Path,
    name: &str,
    res: u32,
    spp: u32,
    strategy: &str,
    seed: u64,
) -> PathBuf {
    let cornell = cornell_xml();
    let (res, spp, seed) = (format!("res={res}"), spp.to_string(), seed.to_string());
    let args = [
        "render",
        &cornell,
        "-D",
        &res,
        "--spp",
        &spp,
        "--strategy",
        strategy,
        "--seed",
        &seed,
        "-o",
        name,
    ];
    assert_success(&run(dir, &args), name);
    dir.join(name)
}

/// A command running the binary in `dir`.
pub fn command(dir: &Path, args: &[&str]) -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_mcrender"));
    command
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .env_remove("RUST_LIB_BACKTRACE");
    command
}

/// Runs the binary in `dir` to completion.
pub fn run(dir: &Path, args: &[&str]) -> Output {
    command(dir, args)
        .stdin(Stdio::null())
        .output()
        .expect("run mcrender")
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// What a successful run printed.
pub struct Printed {
    pub stdout: String,
    pub stderr: String,
}

/// Asserts `output` is a successful run (no panic on stderr); returns what it printed.
pub fn assert_success(output: &Output, what: &str) -> Printed {
    let err = stderr(output);
    assert!(
        output.status.success(),
        "{what}: expected success, got {:?}; stderr:\n{err}",
        output.status
    );
    assert!(!err.contains("panicked"), "{what}: stderr:\n{err}");
    Printed {
        stdout: stdout(output),
        stderr: err,
    }
}

pub fn read(path: &Path) -> Image {
    read_image(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()))
}

pub fn read_text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()))
}

pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&read_text(path))
        .unwrap_or_else(|e| panic!("parse {}: {e}", path.display()))
}
