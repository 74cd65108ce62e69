//! The image every lab error is measured against (`Reference`): read from
//! `--reference`, or rendered by the lab with an independent seed at
//! [`REFERENCE_FACTOR`] times the budget.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use anyhow::{Result, bail};
use render::image_io::{Image, read_image};
use render::integrator::Strategy;
use sampling::SamplerKind;
use serde_json::json;

use super::budget::Budget;
use super::progressive::render_progressive;
use super::session::{LabScene, Technique};

/// The reference is rendered with this many times the compared budget.
pub const REFERENCE_FACTOR: u32 = 16;

/// The strategy a reference is rendered with when none is given.
pub const REFERENCE_STRATEGY: Strategy = Strategy::Mis;

/// Added to the seed for a rendered reference, so its noise is independent of
/// the compared renders (the same samples would hide the error of `mis`).
const REFERENCE_SEED_OFFSET: u64 = 0x9E37_79B9_7F4A_7C15;

/// Where the reference came from.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceSource {
    /// Read from this file.
    File(PathBuf),
    /// Rendered by the lab.
    Rendered {
        /// The strategy.
        strategy: Strategy,
        /// Samples per pixel.
        spp: u32,
        /// Render-loop seconds.
        seconds: f64,
        /// Its seed.
        seed: u64,
    },
}

/// The image every error is measured against.
pub struct Reference {
    /// The image.
    pub image: Image,
    /// Where it came from.
    pub source: ReferenceSource,
}

impl Reference {
    /// One sentence for reports.
    pub fn describe(&self) -> String {
        match &self.source {
            ReferenceSource::File(path) => format!("reference: {}", path.display()),
            ReferenceSource::Rendered {
                strategy,
                spp,
                seconds,
                seed,
            } => format!(
                "no --reference given: the reference was rendered by this run with {} at {spp} spp \
                 ({REFERENCE_FACTOR}× the budget, {seconds:.2} s, independent seed {seed}); \
                 its own noise is included in every error",
                strategy.name()
            ),
        }
    }

    /// Where it came from, as JSON.
    pub fn json(&self) -> serde_json::Value {
        match &self.source {
            ReferenceSource::File(path) => json!({
                "source": "file",
                "path": path.display().to_string(),
            }),
            ReferenceSource::Rendered {
                strategy,
                spp,
                seconds,
                seed,
            } => json!({
                "source": "rendered",
                "strategy": strategy.name(),
                "spp": spp,
                "seconds": seconds,
                "seed": seed,
            }),
        }
    }
}

/// The reference: `path` read and checked against the film size, or (without
/// one) [`REFERENCE_STRATEGY`] rendered with [`Budget::reference`].
pub fn reference(
    scene: &LabScene,
    path: Option<&Path>,
    budget: Budget,
    seed: u64,
    cancel: &AtomicBool,
) -> Result<Reference> {
    if let Some(path) = path {
        let image = read_image(path)?;
        if (image.width(), image.height()) != (scene.width, scene.height) {
            bail!(
                "{}: the reference is {}×{} but {} renders {}×{}",
                path.display(),
                image.width(),
                image.height(),
                scene.source,
                scene.width,
                scene.height
            );
        }
        if let Some(i) = image.pixels().iter().position(|p| !p.is_finite()) {
            let width = image.width() as usize;
            bail!(
                "{}: reference pixel ({}, {}) is not finite",
                path.display(),
                i % width,
                i / width
            );
        }
        return Ok(Reference {
            image,
            source: ReferenceSource::File(path.to_owned()),
        });
    }
    let seed = seed.wrapping_add(REFERENCE_SEED_OFFSET);
    let budget = budget.reference();
    eprintln!(
        "mcrender: no --reference: rendering one with {} ({}× the budget)",
        REFERENCE_STRATEGY.name(),
        REFERENCE_FACTOR
    );
    let technique = Technique::new(REFERENCE_STRATEGY, SamplerKind::Independent, false);
    let render = render_progressive(scene, &technique, seed, budget, None, cancel)?;
    Ok(Reference {
        image: render.film.mean_image(),
        source: ReferenceSource::Rendered {
            strategy: REFERENCE_STRATEGY,
            spp: render.spp,
            seconds: render.seconds,
            seed,
        },
    })
}
