//! Fuzzes the render-state reader: see crates/render/tests/fuzz_harness.
#![no_main]

#[path = "../../crates/render/tests/fuzz_harness/mod.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    harness::render_state(data);
});
