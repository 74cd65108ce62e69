//! The lab's progress bars: one per render (each variant and seed, and the
//! reference), naming it, with its spp or its seconds against the budget;
//! drawn on stderr when it is a terminal, hidden otherwise (indicatif's
//! stderr target), so that logs and tests see none.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::budget::{Budget, UNBOUNDED};

/// A bar for one render of `label` within `budget`: spp done of the budget's,
/// or milliseconds of its time when time bounds it.
pub fn bar(label: &str, budget: Budget) -> ProgressBar {
    let (length, template) = match budget.time {
        Some(t) => (
            t.as_millis() as u64,
            "{msg:>24} {bar:40} {elapsed} of the time budget",
        ),
        None => (
            u64::from(budget.spp.min(UNBOUNDED)),
            "{msg:>24} {bar:40} {pos}/{len} spp (ETA {eta})",
        ),
    };
    let bar = ProgressBar::with_draw_target(Some(length), ProgressDrawTarget::stderr());
    bar.set_style(ProgressStyle::with_template(template).expect("the template is valid"));
    bar.set_message(label.to_owned());
    bar
}
