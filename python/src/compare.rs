//! `mcrender.compare`: the lab's comparison of `mcrender compare` — every
//! variant rendered progressively with the same seed and budget (equal spp or
//! equal time), measured against one reference after each power of two, and
//! tabulated with the lab's rows (RMSE, relMSE, mean variance, efficiency,
//! ratios to the best, convergence slopes) — with variants that are any
//! render options, and the images returned as arrays instead of files.

use std::sync::atomic::AtomicBool;

use anyhow::bail;
use mcrender_cli::lab::budget::Budget;
use mcrender_cli::lab::compare::row;
use mcrender_cli::lab::convergence::series_json;
use mcrender_cli::lab::progressive::{Progressive, render_progressive};
use mcrender_cli::lab::reference::reference;
use mcrender_cli::lab::session::{LabScene, Technique};
use mcrender_cli::lab::table;
use mcrender_cli::render_options::RenderOptions;
use mcrender_cli::workers::thread_pool;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use render::image_io::Image;
use render::integrator::{Integrator, Strategy};
use render::metrics;
use render::scene::{IntegratorKind, SceneDescription};
use render::world::World;

use crate::arrays::image_array;
use crate::errors::{IntoPy, error};
use crate::images::image_argument;
use crate::interrupt::{internal_error, watched};
use crate::scene::Scene;

/// A variant: its name and options.
struct Variant {
    name: String,
    options: RenderOptions,
}

/// One variant's progressive render and its per-pixel error.
struct Measured {
    render: Progressive,
    image: Image,
    errors: Vec<f64>,
}

/// What the comparison made.
struct Comparison {
    reference: Image,
    reference_note: String,
    measured: Vec<Measured>,
}

/// The lab's scene for `description` configured by `options`: its world,
/// integrator and the technique that names it.
fn lab_scene(
    description: &SceneDescription,
    options: &RenderOptions,
    name: &str,
    threads: Option<usize>,
) -> anyhow::Result<(LabScene, Technique)> {
    let mut description = description.clone();
    options.configure(&mut description)?;
    let pool = thread_pool(threads)?;
    let world = pool.install(|| World::build(&description))?;
    let integrator = options.integrator(&description, &world)?;
    // The lab sets the strategy of a direct integrator per technique: its own.
    let strategy = match integrator {
        Integrator::Direct(settings) => settings.strategy,
        _ => Strategy::Mis,
    };
    let technique = Technique {
        strategy,
        sampler: description.sampler,
        name: name.to_owned(),
    };
    let scene = LabScene {
        source: description.source.clone(),
        world,
        integrator,
        width: description.film.width,
        height: description.film.height,
        spp: description.spp,
        pool,
    };
    Ok((scene, technique))
}

/// Renders every variant against the reference (`None`: the lab's own, `mis`
/// at 16× the budget with an independent seed).
fn run(
    description: &SceneDescription,
    variants: &[Variant],
    reference_image: Option<Image>,
    budget: Budget,
    seed: u64,
    threads: Option<usize>,
    cancel: &AtomicBool,
) -> anyhow::Result<Comparison> {
    let mut scenes = Vec::new();
    for variant in variants {
        scenes.push(lab_scene(
            description,
            &variant.options,
            &variant.name,
            threads,
        )?);
    }
    let (reference, reference_note) = match reference_image {
        Some(image) => (image, "reference: given".to_owned()),
        None => {
            if let Some((_, t)) = scenes
                .iter()
                .find(|(s, _)| !matches!(s.integrator, Integrator::Direct(_)))
            {
                bail!(
                    "{}: without a reference, compare renders one with the direct integrator's mis; \
                     give reference= to compare other integrators",
                    t.name
                );
            }
            let mut direct = description.clone();
            direct.integrator.kind = IntegratorKind::Direct;
            let (scene, _) = lab_scene(
                &direct,
                &RenderOptions::parse_tokens(&[])?,
                "reference",
                threads,
            )?;
            let rendered = reference(&scene, None, budget, seed, cancel)?;
            let note = rendered.describe();
            (rendered.image, note)
        }
    };
    let mut measured = Vec::new();
    for (scene, technique) in &scenes {
        if (reference.width(), reference.height()) != (scene.width, scene.height) {
            bail!(
                "the reference is {}×{} but {} renders {}×{}",
                reference.width(),
                reference.height(),
                scene.source,
                scene.width,
                scene.height
            );
        }
        let render = render_progressive(scene, technique, seed, budget, Some(&reference), cancel)?;
        let image = render.film.mean_image();
        let errors = metrics::rel_mse_map(&image, &reference)?;
        measured.push(Measured {
            render,
            image,
            errors,
        });
    }
    Ok(Comparison {
        reference,
        reference_note,
        measured,
    })
}

/// `compare(scene, variants, spp=None, time=None, reference=None, seed=0,
/// threads=None)`: see `mcrender.compare`.
#[pyfunction]
#[pyo3(signature = (scene, variants, spp = None, time = None, reference = None, seed = 0, threads = None))]
#[allow(clippy::too_many_arguments)]
pub fn compare<'py>(
    py: Python<'py>,
    scene: &Scene,
    variants: &Bound<'py, PyDict>,
    spp: Option<u32>,
    time: Option<f64>,
    reference: Option<&Bound<'py, PyAny>>,
    seed: u64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    if variants.is_empty() {
        return Err(error("compare needs at least one variant"));
    }
    let mut parsed = Vec::new();
    for (name, options) in variants.iter() {
        let name: String = name.extract()?;
        let options = options.cast::<PyDict>().map_err(|_| {
            error(format!(
                "variant {name}: its options must be a dict of keywords"
            ))
        })?;
        let options = crate::options::parse(options)
            .map_err(|e| error(format!("variant {name}: {}", e.value(py))))?;
        parsed.push(Variant { name, options });
    }
    let budget = Budget::from_options(spp, time, scene.description.spp).py()?;
    let reference_image = reference
        .map(|r| image_argument(r, "reference").map(|(image, _)| image))
        .transpose()?;
    let cancel = AtomicBool::new(false);
    let description = &scene.description;
    let (joined, interrupted) = watched(py, &cancel, || {
        run(
            description,
            &parsed,
            reference_image,
            budget,
            seed,
            threads,
            &cancel,
        )
    });
    let comparison = match joined {
        Ok(Ok(comparison)) => comparison,
        Ok(Err(e)) if interrupted => {
            return Err(PyKeyboardInterrupt::new_err(mcrender_cli::one_line(&e)));
        }
        Ok(Err(e)) => return Err(crate::errors::to_py(e)),
        Err(panic) => return Err(error(internal_error(&panic))),
    };
    let mut rows: Vec<table::Row> = parsed
        .iter()
        .zip(&comparison.measured)
        .map(|(v, m)| row(&v.name, &m.render))
        .collect();
    table::rank(&mut rows);
    let json = py.import("json")?;
    let loads = |value: serde_json::Value| json.call_method1("loads", (value.to_string(),));
    let result = PyDict::new(py);
    result.set_item("table", loads(table::json(&rows))?)?;
    result.set_item("markdown", table::markdown(&rows))?;
    result.set_item("budget", budget.describe())?;
    result.set_item("reference", image_array(py, &comparison.reference)?)?;
    result.set_item("reference_note", comparison.reference_note)?;
    let (images, errors, convergence) = (PyDict::new(py), PyDict::new(py), PyDict::new(py));
    let (width, height) = (comparison.reference.width(), comparison.reference.height());
    for (variant, m) in parsed.iter().zip(comparison.measured) {
        images.set_item(&variant.name, image_array(py, &m.image)?)?;
        let map = PyArray1::from_vec(py, m.errors).reshape([height as usize, width as usize])?;
        errors.set_item(&variant.name, map)?;
        convergence.set_item(&variant.name, loads(series_json(&m.render.snapshots))?)?;
    }
    result.set_item("images", images)?;
    result.set_item("errors", errors)?;
    result.set_item("convergence", convergence)?;
    Ok(result)
}
