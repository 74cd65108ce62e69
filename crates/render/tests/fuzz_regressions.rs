//! Replays every input the fuzzers found (tests/data/fuzz/<target>/) through
//! the same code as its fuzz target: each must end in a clean `Ok` or `Err`,
//! quickly — no panic, hang or runaway allocation. No fuzzer is needed.
//! Files named `limit-*` declare more than a resource limit allows
//! (docs/robustness.md), and files named `refused-*` are hostile inputs that
//! were once accepted (issue 23): both must be rejected; files named `ok-*`
//! are valid inputs and must be accepted, so that every target is shown to
//! reach past its first checks. Every target must have a folder with at least
//! one `ok-*` input: a target without inputs fails the test, it is not skipped.

mod fuzz_harness;

use std::path::Path;
use std::time::{Duration, Instant};

use fuzz_harness::TARGETS;

/// Far above any input's time here (the fuzzers flag 10 s as a hang).
const TIME_LIMIT: Duration = Duration::from_secs(2);

#[test]
fn every_fuzzer_finding_loads_or_fails_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut slow = Vec::new();
    let mut accepted_over_limit = Vec::new();
    let mut valid_rejected = Vec::new();
    let mut without_valid_input = Vec::new();
    for (target, run) in TARGETS {
        let folder = root.join(target);
        let entries = std::fs::read_dir(&folder).unwrap_or_else(|e| {
            panic!("{target}: no regression inputs: {}: {e}", folder.display())
        });
        let mut files: Vec<_> = entries.map(|e| e.expect("list a finding").path()).collect();
        files.sort();
        let mut valid = 0;
        for file in files {
            let data = std::fs::read(&file).expect("read a finding");
            // A panic fails the test; name the input first.
            eprintln!("{target}: {}", file.display());
            let start = Instant::now();
            let accepted = run(&data);
            let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
            let named = |prefix: &str| name.as_ref().is_some_and(|n| n.starts_with(prefix));
            if accepted && (named("limit-") || named("refused-")) {
                accepted_over_limit.push(file.display().to_string());
            }
            if named("ok-") {
                valid += 1;
                if !accepted {
                    valid_rejected.push(file.display().to_string());
                }
            }
            if start.elapsed() > TIME_LIMIT {
                slow.push(format!("{}: {:?}", file.display(), start.elapsed()));
            }
        }
        if valid == 0 {
            without_valid_input.push(target);
        }
    }
    assert!(slow.is_empty(), "slow inputs:\n{}", slow.join("\n"));
    assert!(
        accepted_over_limit.is_empty(),
        "accepted over a limit:\n{}",
        accepted_over_limit.join("\n")
    );
    assert!(
        valid_rejected.is_empty(),
        "valid inputs rejected:\n{}",
        valid_rejected.join("\n")
    );
    assert!(
        without_valid_input.is_empty(),
        "targets without an ok-* input: {}",
        without_valid_input.join(", ")
    );
}
