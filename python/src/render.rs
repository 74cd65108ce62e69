//! `Scene.render`: the command line's render — the same scene, options,
//! world, integrator, sampler and render loop, so the same seed gives the
//! same image bit for bit — with the film returned as numpy arrays instead
//! of written to files.
//!
//! The render runs with the GIL released ([`crate::interrupt::watched`]);
//! Ctrl-C (a notebook's "interrupt") sets its cancel flag, so it stops at
//! the next pass boundary and returns the completed passes.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use mcrender_cli::render_command::{estimator_samples, warn_about_rejected};
use mcrender_cli::render_options::RenderOptions;
use mcrender_cli::settings_json;
use mcrender_cli::workers::{UNBOUNDED_SPP, thread_pool, time_budget};
use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use render::accel::AccelKind;
use render::film::PixelStats;
use render::renderer::{self, RenderOutcome, RenderSettings};
use render::scene::FilterDescription;
use render::world::World;
use sampling::Sampler;

use crate::arrays::film_array;
use crate::errors::{IntoPy, error};
use crate::interrupt::{internal_error, watched};
use crate::scene::Scene;

/// What `Scene.render` was asked for beyond the scene.
pub struct Request {
    /// `--spp` (default: the scene's).
    pub spp: Option<u32>,
    /// `--seed`.
    pub seed: u64,
    /// `--time` in seconds.
    pub time: Option<f64>,
    /// `--threads` (default: all cores).
    pub threads: Option<usize>,
    /// Everything that chooses what is computed.
    pub options: RenderOptions,
}

/// A finished render: the image, its variance, and what it took.
#[pyclass(module = "mcrender", name = "RenderResult", frozen)]
pub struct RenderResult {
    image: Py<PyAny>,
    variance: Py<PyAny>,
    spp: u32,
    stats: Py<PyDict>,
    cancelled: bool,
}

#[pymethods]
impl RenderResult {
    /// Each pixel's mean, linear RGB: float32 `H × W × 3` (row 0 at the top),
    /// the values `mcrender render -o image.exr` writes.
    #[getter]
    pub fn image(&self, py: Python<'_>) -> Py<PyAny> {
        self.image.clone_ref(py)
    }

    /// Each pixel's variance of the mean (what `--variance` writes).
    #[getter]
    fn variance(&self, py: Python<'_>) -> Py<PyAny> {
        self.variance.clone_ref(py)
    }

    /// Samples per pixel the image holds.
    #[getter]
    fn spp(&self) -> u32 {
        self.spp
    }

    /// What `--stats` writes: times, rays, throughput, threads, settings.
    #[getter]
    fn stats(&self, py: Python<'_>) -> Py<PyDict> {
        self.stats.clone_ref(py)
    }

    /// Whether Ctrl-C stopped the render before its last pass.
    #[getter]
    fn cancelled(&self) -> bool {
        self.cancelled
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let stats = self.stats.bind(py);
        let item = |key: &str| -> PyResult<String> {
            Ok(match stats.get_item(key)? {
                Some(v) => v.str()?.extract()?,
                None => String::new(),
            })
        };
        let seconds: f64 = stats
            .get_item("seconds")?
            .map(|s| s.get_item("render")?.extract())
            .transpose()?
            .unwrap_or(0.0);
        Ok(format!(
            "RenderResult({}×{}, {} spp in {seconds:.2} s{})",
            item("width")?,
            item("height")?,
            self.spp,
            if self.cancelled { ", cancelled" } else { "" }
        ))
    }
}

/// What the render thread hands back.
struct Rendered {
    outcome: RenderOutcome,
    build_seconds: f64,
    primitives: usize,
    integrator: serde_json::Value,
    estimator_samples: Option<u64>,
}

/// Renders `scene` as `mcrender render` would with `request`.
pub fn render(py: Python<'_>, scene: &Scene, request: &Request) -> PyResult<RenderResult> {
    let mut description = scene.description.clone();
    if let Some(spp) = request.spp {
        description.spp = spp;
    } else if request.time.is_some() {
        // `time` alone: the time decides, not the scene's spp (as `--time`).
        description.spp = UNBOUNDED_SPP;
    }
    let unbounded = description.spp == UNBOUNDED_SPP;
    if description.spp == 0 {
        return Err(error("--spp must be at least 1"));
    }
    request.options.configure(&mut description).py()?;
    let time_limit = time_budget(request.time).py()?;
    if matches!(description.film.filter, FilterDescription::Gaussian { .. }) {
        eprintln!(
            "mcrender: warning: {}: the gaussian reconstruction filter is not supported; \
             rendering with a box filter",
            description.source
        );
    }
    let pool = thread_pool(request.threads).py()?;
    let accel = AccelKind::default();
    let (width, height) = (description.film.width, description.film.height);
    let cancel = AtomicBool::new(false);
    let work = || -> anyhow::Result<Rendered> {
        let build_start = Instant::now();
        let world = World::build_with(&description, accel)?;
        let build_seconds = build_start.elapsed().as_secs_f64();
        let integrator = request.options.integrator(&description, &world)?;
        let settings = RenderSettings {
            spp: description.spp,
            first_sample: 0,
            seed: request.seed,
            sampler: Sampler::new(description.sampler, description.spp),
            time_limit,
        };
        let outcome = renderer::render(
            &world,
            &integrator,
            width,
            height,
            &settings,
            &cancel,
            |_| {},
        );
        Ok(Rendered {
            outcome,
            build_seconds,
            primitives: world.primitive_count(),
            integrator: settings_json::integrator(&integrator),
            estimator_samples: estimator_samples(&integrator, &world),
        })
    };
    let (joined, interrupted) = watched(py, &cancel, || pool.install(work));
    let rendered = match joined {
        Ok(result) => result.py()?,
        Err(panic) => return Err(error(internal_error(&panic))),
    };
    let outcome = &rendered.outcome;
    if outcome.spp_done == 0 && interrupted {
        let of = if unbounded {
            String::new()
        } else {
            format!(" of {}", description.spp)
        };
        return Err(PyKeyboardInterrupt::new_err(format!(
            "interrupted before the first pass completed (0 spp{of})"
        )));
    }
    warn_about_rejected(&outcome.film);
    let render_seconds = outcome.elapsed.as_secs_f64();
    let samples = u64::from(outcome.spp_done) * u64::from(width) * u64::from(height);
    let stats = PyDict::new(py);
    stats.set_item("scene", &description.source)?;
    stats.set_item("width", width)?;
    stats.set_item("height", height)?;
    stats.set_item("spp", outcome.spp_done)?;
    stats.set_item("spp_requested", (!unbounded).then_some(description.spp))?;
    stats.set_item("time_limit_seconds", request.time)?;
    stats.set_item("seed", request.seed)?;
    stats.set_item("sampler", description.sampler.name())?;
    stats.set_item("threads", pool.current_num_threads())?;
    let json = py.import("json")?;
    let integrator = json.call_method1("loads", (rendered.integrator.to_string(),))?;
    stats.set_item("integrator", integrator)?;
    stats.set_item("accel", accel.name())?;
    let seconds = PyDict::new(py);
    seconds.set_item("bvh_build", rendered.build_seconds)?;
    seconds.set_item("render", render_seconds)?;
    stats.set_item("seconds", seconds)?;
    stats.set_item("primitives", rendered.primitives)?;
    stats.set_item("degenerate_triangles_skipped", scene.degenerate_triangles)?;
    stats.set_item("rays", outcome.rays)?;
    stats.set_item(
        "mrays_per_second",
        outcome.rays as f64 / render_seconds / 1e6,
    )?;
    stats.set_item("samples", samples)?;
    stats.set_item("msamples_per_second", samples as f64 / render_seconds / 1e6)?;
    stats.set_item("estimator_samples_per_sample", rendered.estimator_samples)?;
    stats.set_item(
        "mestimator_samples_per_second",
        rendered
            .estimator_samples
            .map(|n| n as f64 * samples as f64 / render_seconds / 1e6),
    )?;
    stats.set_item("rejected_samples", outcome.film.rejected_samples())?;
    stats.set_item("cancelled", outcome.cancelled)?;
    Ok(RenderResult {
        image: film_array(py, &outcome.film, PixelStats::mean)?.unbind(),
        variance: film_array(py, &outcome.film, PixelStats::variance_of_mean)?.unbind(),
        spp: outcome.spp_done,
        stats: stats.unbind(),
        cancelled: outcome.cancelled,
    })
}
