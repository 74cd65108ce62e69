//! Limits on the work one shading point may ask for, shared by the scene
//! loaders (Mitsuba's `emitter_samples`, `bsdf_samples`, `shading_samples`)
//! and the command line (`--light-samples`, `--bsdf-samples`), so that a
//! number in a tiny file or flag cannot ask for work without bound. Each is
//! listed, with what happens at it, in docs/robustness.md.

/// The most samples of one technique at one shading point: light samples
/// (of all lights together — N per light with `--light-allocation
/// per-light`) or direction samples. 2¹⁶: far above any estimator study,
/// and, with the direct integrator's queues bounded ([`crate::integrator`]),
/// about 3 MiB of queued rays per worker thread at most; the time a sample
/// takes grows with it.
pub const MAX_TECHNIQUE_SAMPLES: u32 = 1 << 16;
