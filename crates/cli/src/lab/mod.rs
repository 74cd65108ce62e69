//! The estimator lab: `compare`, `diff` and `convergence` — which estimator
//! is better, where, by how much, and why, as measurements and pictures —
//! and `warp`, the picture of one warp.
//!
//! One module per concept: the commands (`compare`, `convergence`, `diff`,
//! `warp`); the run that `compare` and `convergence` share (`session`, the
//! `variant`s it renders, its `budget`, the `progressive` render and its
//! `progress` bar, the `reference`, the `regions` measured); the figures
//! (`curve` over seeds with its `interval`s, `tails`); and what the lab
//! draws and writes (`picture`, `colormap`, `heatmap`, `grid`, `plots`,
//! `table`, `report`, `files`).

pub mod budget;
pub mod colormap;
pub mod compare;
pub mod convergence;
pub mod curve;
pub mod diff;
pub mod files;
pub mod grid;
pub mod heatmap;
pub mod interval;
pub mod picture;
pub mod plots;
pub mod progress;
pub mod progressive;
pub mod reference;
pub mod regions;
pub mod report;
pub mod session;
pub mod table;
pub mod tails;
pub mod variant;
pub mod warp;
