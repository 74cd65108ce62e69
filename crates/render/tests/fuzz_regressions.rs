//! Replays every input the fuzzers found (tests/data/fuzz/<target>/) through
//! the same code as its fuzz target: each must end in a clean `Ok` or `Err`,
//! quickly — no panic, hang or runaway allocation. No fuzzer is needed.
//! Files named `limit-*` declare more than a resource limit allows
//! (docs/robustness.md), and files named `refused-*` are hostile inputs that
//! were once accepted (issue 23): both must be rejected.

mod fuzz_harness;

use std::path::Path;
use std::time::{Duration, Instant};

use fuzz_harness::TARGETS;

/// Far above any input's time here (the fuzzers flag 10 s as a hang).
const TIME_LIMIT: Duration = Duration::from_secs(2);

#[test]
fn every_fuzzer_finding_loads_or_fails_cleanly() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fuzz");
    let mut replayed = 0;
    let mut slow = Vec::new();
    let mut accepted_over_limit = Vec::new();
    for (target, run) in TARGETS {
        let Ok(entries) = std::fs::read_dir(root.join(target)) else {
            continue;
        };
        let mut files: Vec<_> = entries.map(|e| e.expect("list a finding").path()).collect();
        files.sort();
        for file in files {
            let data = std::fs::read(&file).expect("read a finding");
            // A panic fails the test; name the input first.
            eprintln!("{target}: {}", file.display());
            let start = Instant::now();
            let accepted = run(&data);
            let name = file.file_name().map(|n| n.to_string_lossy().into_owned());
            if accepted
                && name.is_some_and(|n| n.starts_with("limit-") || n.starts_with("refused-"))
            {
                accepted_over_limit.push(file.display().to_string());
            }
            if start.elapsed() > TIME_LIMIT {
                slow.push(format!("{}: {:?}", file.display(), start.elapsed()));
            }
            replayed += 1;
        }
    }
    assert!(replayed > 0, "no findings under {}", root.display());
    assert!(slow.is_empty(), "slow inputs:\n{}", slow.join("\n"));
    assert!(
        accepted_over_limit.is_empty(),
        "accepted over a limit:\n{}",
        accepted_over_limit.join("\n")
    );
}
