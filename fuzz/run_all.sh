#!/bin/sh
# Runs every fuzz target for $1 seconds (default 600), one after another, at
# low priority; logs to fuzz/logs/<target>.log, crashes to fuzz/artifacts/<target>/.
# Usage: fuzz/run_all.sh [seconds] [targets...]  (after `cargo +nightly fuzz build`)
cd "$(dirname "$0")" || exit 1
seconds=${1:-600}
[ $# -gt 0 ] && shift
targets=${*:-mitsuba ply obj exr pfm orbiter state}
mkdir -p logs
for t in $targets; do
    mkdir -p "corpus/$t" "artifacts/$t"
    nice -n 15 "target/x86_64-unknown-linux-gnu/release/$t" "corpus/$t" \
        -artifact_prefix="artifacts/$t/" -max_total_time="$seconds" \
        -rss_limit_mb=2048 -timeout=10 -max_len=65536 \
        -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
        > "logs/$t.log" 2>&1
done
