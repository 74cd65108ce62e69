//! The image every lab error is measured against (`Reference`): read from
//! `--reference`, or rendered by the lab with an independent seed at
//! [`REFERENCE_FACTOR`] times the budget (or `--reference-spp`) with the
//! reference technique of what the variants estimate (`mis` for direct
//! lighting, the path tracer's defaults for path tracing, cosine sampling
//! for ambient occlusion) — and its own error.
//!
//! A rendered reference's noise adds to every error measured against it:
//! E[(x − r̂)²] = E[(x − r)²] + Var r̂. Its own relMSE, the mean over pixels
//! and channels of Var r̂ / (r̂² + ε) from the film's variance of the mean,
//! is reported, and a warning is given when it is not well below (10 % of)
//! the smallest relMSE compared.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use anyhow::{Result, bail};
use render::film::Film;
use render::image_io::{Image, exr_spp, read_image};
use render::integrator::Integrator;
use render::metrics::REL_MSE_EPSILON;
use serde_json::json;

use super::budget::Budget;
use super::progress;
use super::progressive::render_progressive;
use super::regions::Regions;
use super::session::{LabScene, Prepared};
use super::variant::Variant;
use crate::render_options::RenderOptions;

/// The reference is rendered with this many times the compared budget.
pub const REFERENCE_FACTOR: u32 = 16;

/// The reference's own relMSE may be this fraction of the smallest compared
/// relMSE before the lab warns that it is not negligible.
pub const NEGLIGIBLE: f64 = 0.1;

/// Added to the seed for a rendered reference, so its noise is independent of
/// the compared renders (the same samples would hide the error of `mis`).
const REFERENCE_SEED_OFFSET: u64 = 0x9E37_79B9_7F4A_7C15;

/// A reference given to the lab rather than rendered by it.
pub enum Given<'a> {
    /// An image file (`--reference`).
    File(&'a Path),
    /// An image in memory (the Python package's array or render).
    Image(Image),
}

/// Where the reference came from.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceSource {
    /// Given in memory.
    Image,
    /// Read from this file.
    File {
        /// The file.
        path: PathBuf,
        /// The samples per pixel it says it holds (an EXR of `render
        /// --time`), if it says so.
        spp: Option<u32>,
    },
    /// Rendered by the lab.
    Rendered {
        /// The render options it was rendered with.
        options: String,
        /// Samples per pixel.
        spp: u32,
        /// Render-loop seconds.
        seconds: f64,
        /// Its seed.
        seed: u64,
    },
}

/// A reference's own error, from its film's variance of the mean, per region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OwnError {
    /// √(mean variance of the mean).
    pub rmse: f64,
    /// Mean of the variance of the mean / (r² + ε).
    pub rel_mse: f64,
}

/// The image every error is measured against.
pub struct Reference {
    /// The image.
    pub image: Image,
    /// Where it came from.
    pub source: ReferenceSource,
    /// Its own error in every region, when it was rendered here.
    pub own: Option<Vec<OwnError>>,
}

impl Reference {
    /// One sentence for reports.
    pub fn describe(&self) -> String {
        match &self.source {
            ReferenceSource::Image => {
                "reference: given (its own error is unknown: not included in any figure)".into()
            }
            ReferenceSource::File { path, spp } => format!(
                "reference: {}{} (its own error is unknown: not included in any figure)",
                path.display(),
                spp.map_or_else(String::new, |n| format!(", {n} spp"))
            ),
            ReferenceSource::Rendered {
                options,
                spp,
                seconds,
                seed,
            } => {
                let own = self.own.as_ref().map_or_else(String::new, |own| {
                    format!(
                        "; its own noise, estimated from its variance, adds relMSE {:.3e} \
                         (RMSE {:.3e}) to every error",
                        own[0].rel_mse, own[0].rmse
                    )
                });
                format!(
                    "no --reference given: the reference was rendered by this run with `{options}` \
                     at {spp} spp ({seconds:.2} s, independent seed {seed}){own}"
                )
            }
        }
    }

    /// A warning when the reference's own relMSE is not ≪ `smallest` (the
    /// smallest relMSE compared, in the whole image).
    pub fn noise_warning(&self, smallest: f64) -> Option<String> {
        let own = self.own.as_ref()?[0].rel_mse;
        (own > NEGLIGIBLE * smallest).then(|| {
            format!(
                "the reference's own noise (relMSE {own:.3e}) is {:.0} % of the smallest relMSE \
                 compared ({smallest:.3e}): the errors measure the reference too; render it \
                 longer (--reference-spp) or give one (--reference)",
                100.0 * own / smallest
            )
        })
    }

    /// Where it came from and its own error, as JSON.
    pub fn json(&self, regions: &Regions) -> serde_json::Value {
        let own = self.own.as_ref().map(|own| {
            regions
                .list
                .iter()
                .zip(own)
                .map(|(r, e)| json!({"region": r.name, "rmse": e.rmse, "relmse": e.rel_mse}))
                .collect::<Vec<_>>()
        });
        match &self.source {
            ReferenceSource::Image => json!({"source": "image"}),
            ReferenceSource::File { path, spp } => json!({
                "source": "file",
                "path": path.display().to_string(),
                "spp": spp,
            }),
            ReferenceSource::Rendered {
                options,
                spp,
                seconds,
                seed,
            } => json!({
                "source": "rendered",
                "options": options,
                "spp": spp,
                "seconds": seconds,
                "seed": seed,
                "own_error": own,
            }),
        }
    }
}

/// What an integrator estimates: variants that estimate different things
/// cannot share a rendered reference.
fn estimand(integrator: &Integrator) -> String {
    match integrator {
        Integrator::Direct(_) => "direct lighting".into(),
        Integrator::Path(s) => format!("path tracing to depth {}", s.max_depth),
        Integrator::Ao(s) => format!("ambient occlusion within {}", s.distance),
        Integrator::Albedo => "albedo".into(),
        Integrator::Normals => "normals".into(),
    }
}

/// The options of the reference of `variants` (all estimating the same
/// thing): `mis`, the path tracer's defaults, cosine-sampled ambient
/// occlusion or the debug view itself, with the independent sampler.
fn reference_options(variants: &[Prepared]) -> Result<String> {
    let Some(first) = variants.first() else {
        bail!("nothing to compare");
    };
    let target = estimand(&first.integrator);
    if let Some(other) = variants.iter().find(|v| estimand(&v.integrator) != target) {
        bail!(
            "variants {} ({target}) and {} ({}) estimate different images: the lab cannot \
             render one reference for both; give --reference FILE",
            first.name,
            other.name,
            estimand(&other.integrator)
        );
    }
    Ok(match first.integrator {
        Integrator::Direct(_) => "--strategy mis".into(),
        Integrator::Path(s) => format!("--integrator path --max-depth {}", s.max_depth),
        Integrator::Ao(s) => format!(
            "--integrator ao --ao-sampling cosine --ao-distance {}",
            s.distance
        ),
        Integrator::Albedo => "--integrator albedo".into(),
        Integrator::Normals => "--integrator normals".into(),
    } + " --sampler independent")
}

/// The reference: the `given` one checked against the film size, or
/// (without one) the reference options of `variants` rendered within
/// `budget` with an independent seed, its own error measured in `regions`.
pub fn reference(
    scene: &LabScene,
    given: Option<Given>,
    variants: &[Prepared],
    budget: Budget,
    seed: u64,
    regions: &Regions,
    cancel: &AtomicBool,
) -> Result<Reference> {
    match given {
        Some(Given::File(path)) => {
            let source = ReferenceSource::File {
                path: path.to_owned(),
                spp: exr_spp(path),
            };
            return checked(
                scene,
                read_image(path)?,
                source,
                &path.display().to_string(),
            );
        }
        Some(Given::Image(image)) => {
            return checked(scene, image, ReferenceSource::Image, "the reference image");
        }
        None => {}
    }
    let options = reference_options(variants)?;
    let variant = Variant {
        name: "reference".into(),
        options: RenderOptions::parse_tokens(&options.split_whitespace().collect::<Vec<_>>())?,
        spec: options.clone(),
    };
    let prepared = scene.prepare(&variant)?;
    let seed = seed.wrapping_add(REFERENCE_SEED_OFFSET);
    eprintln!(
        "mcrender: no --reference: rendering one with `{options}` ({})",
        budget.describe_reference()
    );
    let bar = progress::bar(&format!("reference ({options})"), budget);
    let render = render_progressive(scene, &prepared, seed, budget, None, cancel, &bar);
    bar.finish_and_clear();
    let render = render?;
    let image = render.film.mean_image();
    let own = own_error(&render.film, &image, regions);
    Ok(Reference {
        image,
        source: ReferenceSource::Rendered {
            options,
            spp: render.spp,
            seconds: render.seconds,
            seed,
        },
        own: Some(own),
    })
}

/// `image` from `source` (named `name` in errors), checked against the film
/// size and for finite pixels.
fn checked(
    scene: &LabScene,
    image: Image,
    source: ReferenceSource,
    name: &str,
) -> Result<Reference> {
    if (image.width(), image.height()) != (scene.width, scene.height) {
        bail!(
            "{name}: the reference is {}×{} but {} renders {}×{}",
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
            "{name}: reference pixel ({}, {}) is not finite",
            i % width,
            i / width
        );
    }
    Ok(Reference {
        image,
        source,
        own: None,
    })
}

/// The reference's own error in every region: its variance of the mean,
/// averaged over the region's pixels and channels (relative: each divided by
/// r² + ε, as relMSE).
fn own_error(film: &Film, image: &Image, regions: &Regions) -> Vec<OwnError> {
    let variance = film.variance_of_mean_image();
    regions
        .list
        .iter()
        .map(|region| {
            let (mut absolute, mut relative) = (0.0f64, 0.0f64);
            for (i, (v, r)) in variance.pixels().iter().zip(image.pixels()).enumerate() {
                if !region.contains(i) {
                    continue;
                }
                for c in 0..3 {
                    let (v, r) = (f64::from(v[c]), f64::from(r[c]));
                    absolute += v;
                    relative += v / (r * r + REL_MSE_EPSILON);
                }
            }
            let n = 3.0 * region.pixels as f64;
            OwnError {
                rmse: (absolute / n).sqrt(),
                rel_mse: relative / n,
            }
        })
        .collect()
}
