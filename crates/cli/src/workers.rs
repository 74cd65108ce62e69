//! What every rendering command sets up: the worker threads, the flag that
//! SIGINT/SIGTERM set, and the `--time` budget (with its spp cap).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use anyhow::{Context, Result, bail};

/// The spp "cap" of a render bounded by time alone (`--time` without `--spp`).
pub const UNBOUNDED_SPP: u32 = u32::MAX / 2;

/// More worker threads than this is a typo, not a machine.
const MAX_THREADS: usize = 1024;

/// The pool of `--threads` workers (one per core when `None`); fails outside
/// 1 to [`MAX_THREADS`].
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let threads = match threads {
        None => 0, // rayon's default: one per core
        Some(n @ 1..=MAX_THREADS) => n,
        Some(n) => bail!("--threads must be between 1 and {MAX_THREADS}, got {n}"),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")
}

/// Installs the SIGINT/SIGTERM handler that sets the returned flag.
pub fn cancel_flag() -> Result<Arc<AtomicBool>> {
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed))
        .context("cannot install the SIGINT/SIGTERM handler")?;
    Ok(cancel)
}

/// The `--time` budget: a positive number of seconds below 10⁹ (about 30
/// years; beyond, `Duration` cannot hold it).
pub fn time_budget(seconds: Option<f64>) -> Result<Option<Duration>> {
    seconds
        .map(|s| {
            if s.is_finite() && s > 0.0 && s < 1e9 {
                Ok(Duration::from_secs_f64(s))
            } else {
                Err(anyhow::anyhow!(
                    "--time must be a positive number of seconds, got {s}"
                ))
            }
        })
        .transpose()
}
