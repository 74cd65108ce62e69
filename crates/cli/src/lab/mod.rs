//! The estimator lab: `compare`, `diff` and `convergence` — which estimator
//! is better, where, by how much, and why, as measurements and pictures —
//! and `warp`, the picture of one warp.
//!
//! One module per concept: the commands (`compare`, `convergence`, `diff`,
//! `warp`); the run that `compare` and `convergence` share (`session`, its
//! `budget`, the `progressive` render, the `reference`); and what the lab
//! draws and writes (`picture`, `colormap`, `heatmap`, `grid`, `plots`,
//! `table`, `report`, `files`).

pub mod budget;
pub mod colormap;
pub mod compare;
pub mod convergence;
pub mod diff;
pub mod files;
pub mod grid;
pub mod heatmap;
pub mod picture;
pub mod plots;
pub mod progressive;
pub mod reference;
pub mod report;
pub mod session;
pub mod table;
pub mod warp;
