//! `mcrender.compare`: the lab's comparison of `mcrender compare`, run by the
//! lab's own session (`mcrender_cli::lab::session::Session`) — every variant
//! (any render options) rendered progressively with the same seeds and
//! budget (equal spp or equal time), `seeds` times, measured against one
//! reference (given, or rendered by the lab's reference technique of what
//! the variants estimate) in every region, and tabulated with the lab's rows
//! (RMSE, relMSE and efficiency with their 95 % intervals, mean variance,
//! ratios to the best, convergence slopes, heavy tails) — with the images
//! returned as arrays instead of files.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use anyhow::Context;
use mcrender_cli::lab::budget::Budget;
use mcrender_cli::lab::compare::{markdown, measure, warnings};
use mcrender_cli::lab::convergence::curves_json;
use mcrender_cli::lab::curve::Curve;
use mcrender_cli::lab::reference::Given;
use mcrender_cli::lab::regions::{RegionArg, Regions};
use mcrender_cli::lab::session::{LabScene, Runs, Session};
use mcrender_cli::lab::table::{self, Block};
use mcrender_cli::lab::variant::Variant;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use render::image_io::Image;
use render::metrics;
use render::scene::SceneDescription;

use crate::arrays::image_array;
use crate::errors::{IntoPy, error};
use crate::images::image_argument;
use crate::interrupt::{internal_error, watched};
use crate::scene::Scene;

/// What the comparison needs besides the scene and the variants.
struct Plan {
    budget: Budget,
    reference: Option<Image>,
    reference_spp: Option<u32>,
    seed: u64,
    seeds: u32,
    regions: Vec<RegionArg>,
    exclude_emitters: bool,
    threads: Option<usize>,
}

/// What the comparison made.
struct Comparison {
    session: Session,
    runs: Vec<Runs>,
    blocks: Vec<Block>,
    curves: Vec<Vec<Curve>>,
}

/// Builds the scene, starts the lab's session and renders every variant.
fn run(
    description: &SceneDescription,
    variants: &[Variant],
    plan: Plan,
    cancel: Arc<AtomicBool>,
) -> anyhow::Result<Comparison> {
    let scene = LabScene::build(description.clone(), plan.threads)?;
    let regions = Regions::build(
        &plan.regions,
        None,
        plan.exclude_emitters,
        &scene.world,
        (scene.width, scene.height),
    )?;
    let (session, prepared) = Session::start(
        scene,
        variants,
        plan.budget,
        plan.reference.map(Given::Image),
        plan.reference_spp,
        plan.seed,
        plan.seeds,
        regions,
        cancel,
    )?;
    let runs = prepared
        .iter()
        .map(|variant| session.render(variant))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (blocks, curves) = measure(&session, &runs.iter().collect::<Vec<_>>());
    Ok(Comparison {
        session,
        runs,
        blocks,
        curves,
    })
}

/// The variants of the dict `variants` (name → dict of render keywords).
fn variants_of(py: Python<'_>, variants: &Bound<'_, PyDict>) -> PyResult<Vec<Variant>> {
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
        let spec = crate::options::tokens(options)?.join(" ");
        let options = crate::options::parse(options)
            .map_err(|e| error(format!("variant {name}: {}", e.value(py))))?;
        parsed.push(Variant {
            name,
            options,
            spec,
        });
    }
    Ok(parsed)
}

/// The regions of the dict `regions` (name → (x0, y0, x1, y1)).
fn regions_of(regions: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<RegionArg>> {
    let Some(regions) = regions else {
        return Ok(Vec::new());
    };
    let mut parsed = Vec::new();
    for (name, bounds) in regions.iter() {
        let name: String = name.extract()?;
        let bounds: [u32; 4] = bounds.extract().map_err(|_| {
            error(format!(
                "region {name}: expected (x0, y0, x1, y1), four whole numbers"
            ))
        })?;
        let text = format!(
            "{name}={},{},{},{}",
            bounds[0], bounds[1], bounds[2], bounds[3]
        );
        parsed.push(RegionArg::parse(&text).map_err(error)?);
    }
    Ok(parsed)
}

/// `compare(scene, variants, spp=None, time=None, reference=None, seed=0,
/// threads=None, seeds=1, reference_spp=None, regions=None,
/// exclude_emitters=False)`: see `mcrender.compare`.
#[pyfunction]
#[pyo3(signature = (
    scene, variants, spp = None, time = None, reference = None, seed = 0, threads = None,
    seeds = 1, reference_spp = None, regions = None, exclude_emitters = false
))]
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
    seeds: u32,
    reference_spp: Option<u32>,
    regions: Option<&Bound<'py, PyDict>>,
    exclude_emitters: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let parsed = variants_of(py, variants)?;
    if !(1..=1000).contains(&seeds) {
        return Err(error(format!("seeds must be 1 to 1000, got {seeds}")));
    }
    if reference_spp == Some(0) {
        return Err(error("reference_spp must be at least 1"));
    }
    if reference.is_some() && reference_spp.is_some() {
        return Err(error(
            "reference_spp is for a reference the lab renders: give one of reference and reference_spp",
        ));
    }
    let plan = Plan {
        budget: Budget::from_options(spp, time, scene.description.spp).py()?,
        reference: reference
            .map(|r| image_argument(r, "reference").map(|(image, _)| image))
            .transpose()?,
        reference_spp,
        seed,
        seeds,
        regions: regions_of(regions)?,
        exclude_emitters,
        threads,
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let description = &scene.description;
    let (joined, interrupted) = watched(py, &cancel, || {
        run(description, &parsed, plan, Arc::clone(&cancel))
    });
    let comparison = match joined {
        Ok(Ok(comparison)) => comparison,
        Ok(Err(e)) if interrupted => {
            return Err(PyKeyboardInterrupt::new_err(mcrender_cli::one_line(&e)));
        }
        Ok(Err(e)) => return Err(crate::errors::to_py(e)),
        Err(panic) => return Err(error(internal_error(&panic))),
    };
    let Comparison {
        session,
        runs,
        blocks,
        curves,
    } = comparison;
    let json = py.import("json")?;
    let loads = |value: serde_json::Value| json.call_method1("loads", (value.to_string(),));
    let result = PyDict::new(py);
    let tables = table::json(&blocks);
    result.set_item("table", loads(tables[0]["rows"].clone())?)?;
    result.set_item("regions", loads(tables)?)?;
    result.set_item("markdown", markdown(&session, &blocks))?;
    result.set_item("warnings", warnings(&session, &blocks))?;
    result.set_item("budget", session.budget.describe())?;
    let reference = &session.reference;
    result.set_item("reference", image_array(py, &reference.image)?)?;
    result.set_item("reference_note", reference.describe())?;
    result.set_item("reference_info", loads(reference.json(&session.regions))?)?;
    result.set_item("convergence", loads(curves_json(&curves[0]))?)?;
    let (images, errors, variances) = (PyDict::new(py), PyDict::new(py), PyDict::new(py));
    let shape = [session.scene.height as usize, session.scene.width as usize];
    for runs in &runs {
        let first = &runs.runs[0];
        let image = first.film.mean_image();
        let map = metrics::rel_mse_map(&image, &reference.image)
            .context("internal error: cannot compare with the reference")
            .py()?;
        let name = &runs.variant.name;
        images.set_item(name, image_array(py, &image)?)?;
        errors.set_item(name, PyArray1::from_vec(py, map).reshape(shape)?)?;
        variances.set_item(name, image_array(py, &first.film.variance_of_mean_image())?)?;
    }
    result.set_item("images", images)?;
    result.set_item("errors", errors)?;
    result.set_item("variances", variances)?;
    Ok(result)
}
