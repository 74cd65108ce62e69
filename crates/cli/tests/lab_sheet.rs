//! The exercise sheet `docs/lab.md` cannot rot: every command of its `sh`
//! blocks runs (at half the resolution and a quarter of the spp, the sheet's
//! stated reduction) in a scratch directory where `scenes/` is the
//! repository's, and every line of its `expect` blocks holds — a ratio or a
//! figure of `DIR/table.json`, or what `mcrender warp NAME` printed, within
//! the quoted range. The sheet's commands and checks are counted, so that a
//! block the parser does not understand fails instead of passing unseen.
//! `MCRENDER_SHEET_FULL=1` runs the sheet's own budgets instead.

// Not every helper of the shared module is used here.
#[allow(dead_code)]
mod common;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The repository's root.
fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The fenced blocks of `text` with the info string `kind`, each as its lines
/// (shell continuation lines joined).
fn blocks(text: &str, kind: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut current: Option<Vec<String>> = None;
    for line in text.lines() {
        match (&mut current, line.trim_end()) {
            (None, l) if l == format!("```{kind}") => current = Some(Vec::new()),
            (Some(_), "```") => out.push(current.take().expect("open block")),
            (Some(lines), l) => match lines.last_mut() {
                Some(last) if last.ends_with('\\') => {
                    last.pop();
                    last.push_str(l.trim_start());
                }
                _ => lines.push(l.to_owned()),
            },
            (None, _) => {}
        }
    }
    assert!(
        current.is_none(),
        "docs/lab.md: a ```{kind} block is not closed"
    );
    out
}

/// `command` at the sheet's reduced budget: `res=N` → `N/2`, `--spp N` → `N/4`.
fn reduced(command: &str) -> String {
    let mut words: Vec<String> = Vec::new();
    let mut spp_next = false;
    for word in command.split(' ') {
        let word = if spp_next {
            let n: u32 = word.parse().expect("--spp takes a number");
            (n / 4).max(1).to_string()
        } else if let Some(n) = word.strip_prefix("res=") {
            let n: u32 = n.parse().expect("res=N");
            format!("res={}", n / 2)
        } else {
            word.to_owned()
        };
        spp_next = word == "--spp";
        words.push(word);
    }
    words.join(" ")
}

/// The value of `F(A)` in the rows of `table`.
fn figure(table: &Value, term: &str, line: &str) -> f64 {
    let (field, variant) = term
        .trim()
        .strip_suffix(')')
        .and_then(|t| t.split_once('('))
        .unwrap_or_else(|| panic!("{line}: expected F(VARIANT), got {term:?}"));
    let row = table["rows"]
        .as_array()
        .expect("rows")
        .iter()
        .find(|r| r["variant"] == variant)
        .unwrap_or_else(|| panic!("{line}: no variant {variant}"));
    row[field]
        .as_f64()
        .unwrap_or_else(|| panic!("{line}: {field} of {variant} is {}", row[field]))
}

/// `[lo, hi]`.
fn range(text: &str, line: &str) -> (f64, f64) {
    let inner = text
        .trim()
        .strip_prefix('[')
        .and_then(|t| t.strip_suffix(']'))
        .unwrap_or_else(|| panic!("{line}: expected [lo, hi]"));
    let (lo, hi) = inner.split_once(',').expect("lo, hi");
    (
        lo.trim().parse().expect("lo"),
        hi.trim().parse().expect("hi"),
    )
}

/// The number printed after `the pdf integrates to` by `mcrender warp`.
fn integral(printed: &str, line: &str) -> f64 {
    let after = printed
        .split("the pdf integrates to ")
        .nth(1)
        .unwrap_or_else(|| panic!("{line}: warp printed no integral: {printed}"));
    after
        .split_whitespace()
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{line}: cannot read the integral in {printed}"))
}

#[test]
fn every_command_of_the_exercise_sheet_runs_and_its_numbers_hold() {
    let sheet = std::fs::read_to_string(repo().join("docs/lab.md")).expect("read docs/lab.md");
    let dir = common::scratch("lab-sheet");
    std::os::unix::fs::symlink(repo().join("scenes"), dir.join("scenes")).expect("link scenes");
    let binary = Path::new(env!("CARGO_BIN_EXE_mcrender"));
    let path = format!(
        "{}:{}",
        binary.parent().expect("the binary's directory").display(),
        std::env::var("PATH").unwrap_or_default()
    );

    // `MCRENDER_SHEET_FULL=1`: the sheet's own budgets (minutes, not seconds).
    let full = std::env::var("MCRENDER_SHEET_FULL").as_deref() == Ok("1");
    // Every command, in order; what each `warp NAME` printed.
    let mut printed: HashMap<String, String> = HashMap::new();
    let mut commands = 0;
    for block in blocks(&sheet, "sh") {
        for command in block.iter().filter(|l| !l.trim().is_empty()) {
            assert!(
                command.starts_with("mcrender "),
                "docs/lab.md: a command that is not mcrender's: {command}"
            );
            let command = if full {
                command.clone()
            } else {
                reduced(command)
            };
            let output = Command::new("sh")
                .arg("-c")
                .arg(&command)
                .current_dir(&dir)
                .env("PATH", &path)
                .output()
                .expect("run sh");
            assert!(
                output.status.success(),
                "docs/lab.md: `{command}` failed:\n{}",
                String::from_utf8_lossy(&output.stderr)
            );
            if let Some(name) = command.strip_prefix("mcrender warp ") {
                let name = name.split(' ').next().expect("a warp name").to_owned();
                printed.insert(name, String::from_utf8_lossy(&output.stdout).into_owned());
            }
            commands += 1;
        }
    }

    let mut checks = 0;
    for block in blocks(&sheet, "expect") {
        for line in block.iter().filter(|l| !l.trim().is_empty()) {
            let (source, claim) = line
                .split_once(": ")
                .unwrap_or_else(|| panic!("{line}: expected SOURCE: CLAIM"));
            let (expression, bounds) = claim
                .split_once(" in ")
                .unwrap_or_else(|| panic!("{line}: expected EXPRESSION in [lo, hi]"));
            let (lo, hi) = range(bounds, line);
            let value = if let Some(name) = source.strip_prefix("warp ") {
                assert_eq!(expression, "integral", "{line}");
                let text = printed
                    .get(name)
                    .unwrap_or_else(|| panic!("{line}: the sheet runs no `mcrender warp {name}`"));
                integral(text, line)
            } else {
                let table: Value = serde_json::from_str(
                    &std::fs::read_to_string(dir.join(source).join("table.json"))
                        .unwrap_or_else(|e| panic!("{line}: {source}/table.json: {e}")),
                )
                .expect("table.json");
                match expression.split_once(" / ") {
                    Some((a, b)) => figure(&table, a, line) / figure(&table, b, line),
                    None => figure(&table, expression, line),
                }
            };
            eprintln!("lab_sheet: {line}: {value:.4}");
            assert!(
                (lo..=hi).contains(&value),
                "docs/lab.md: {line}: got {value} ({} budget)",
                if full { "the sheet's" } else { "the reduced" }
            );
            checks += 1;
        }
    }
    assert_eq!(
        (commands, checks),
        (12, 19),
        "docs/lab.md's commands and checks"
    );
}
