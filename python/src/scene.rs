//! `mcrender.load` and the `Scene` it returns: a scene file (Mitsuba XML,
//! Wavefront OBJ) or the built-in Cornell box, read by the command line's
//! loader with `-D` parameters given as keywords, and rendered by
//! [`crate::render`].

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyString};
use render::scene::SceneDescription;

use mcrender_cli::scene_args::SceneArgs;

use crate::errors::IntoPy;
use crate::render::{RenderResult, Request, render};

/// A loaded scene: what `mcrender render SCENE -D …` renders.
#[pyclass(module = "mcrender", name = "Scene", frozen)]
pub struct Scene {
    /// The validated description.
    pub description: SceneDescription,
    /// The file it was read from (`None`: the built-in Cornell box).
    path: Option<PathBuf>,
    /// The `-D` parameters, as the command line would spell them.
    params: Vec<(String, String)>,
    /// Degenerate triangles the loader skipped.
    pub degenerate_triangles: usize,
}

/// A keyword's value as `-D NAME=VALUE` text: `True`/`False` as Mitsuba's
/// `true`/`false`, numbers and strings as Python writes them.
fn define_value(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if value.is_instance_of::<PyBool>() {
        Ok(if value.is_truthy()? { "true" } else { "false" }.to_owned())
    } else if value.is_instance_of::<PyString>() {
        value.extract()
    } else {
        value.str()?.extract()
    }
}

/// `load(path=None, camera=None, **params)`: the scene at `path` (`None`:
/// the built-in Cornell box) with its `<default>` parameters set by
/// keyword, e.g. `load("scene.xml", spp=16, res=128)`, and an orbiter
/// `camera` file for OBJ scenes.
#[pyfunction]
#[pyo3(signature = (path = None, camera = None, **params))]
pub fn load(
    path: Option<PathBuf>,
    camera: Option<PathBuf>,
    params: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scene> {
    let mut define = Vec::new();
    if let Some(params) = params {
        for (name, value) in params.iter() {
            define.push((name.extract::<String>()?, define_value(&value)?));
        }
    }
    let args = SceneArgs {
        scene: path.clone(),
        define: define.clone(),
        camera,
        // The scene's film; `params` sets it where the scene has a `res` default.
        res: None,
    };
    let loaded = args.load().py()?;
    Ok(Scene {
        description: loaded.scene,
        path,
        params: define,
        degenerate_triangles: loaded.degenerate_triangles,
    })
}

#[pymethods]
impl Scene {
    /// `render(spp=None, integrator=None, strategy=None, sampler=None,
    /// seed=0, time=None, threads=None, **options)`: see `mcrender.Scene.render`.
    #[pyo3(signature = (spp = None, integrator = None, strategy = None, sampler = None, seed = 0, time = None, threads = None, **options))]
    #[allow(clippy::too_many_arguments)]
    fn render(
        &self,
        py: Python<'_>,
        spp: Option<u32>,
        integrator: Option<String>,
        strategy: Option<String>,
        sampler: Option<String>,
        seed: u64,
        time: Option<f64>,
        threads: Option<usize>,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<RenderResult> {
        let all = PyDict::new(py);
        all.set_item("integrator", integrator)?;
        all.set_item("strategy", strategy)?;
        all.set_item("sampler", sampler)?;
        if let Some(options) = options {
            all.update(options.as_mapping())?;
        }
        let request = Request {
            spp,
            seed,
            time,
            threads,
            options: crate::options::parse(&all)?,
        };
        render(py, self, &request)
    }

    /// Where the scene came from: its file, or the built-in Cornell box.
    #[getter]
    fn source(&self) -> &str {
        &self.description.source
    }

    /// The scene file, `None` for the built-in Cornell box.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// The `-D` parameters it was loaded with, as text.
    #[getter]
    fn params(&self) -> Vec<(String, String)> {
        self.params.clone()
    }

    /// Film width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.description.film.width
    }

    /// Film height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.description.film.height
    }

    /// The scene's samples per pixel (what `render()` renders without `spp`).
    #[getter]
    fn spp(&self) -> u32 {
        self.description.spp
    }

    /// The scene's integrator, by its command-line name.
    #[getter]
    fn integrator(&self) -> &'static str {
        self.description.integrator.kind.name()
    }

    /// The scene's sampler, by its command-line name.
    #[getter]
    fn sampler(&self) -> &'static str {
        self.description.sampler.name()
    }

    /// Number of shapes (a mesh is one).
    #[getter]
    fn shapes(&self) -> usize {
        self.description.shapes.len()
    }

    fn __repr__(&self) -> String {
        let d = &self.description;
        let params: String = self
            .params
            .iter()
            .map(|(k, v)| format!(", {k}={v}"))
            .collect();
        format!(
            "Scene({}{params}: {}×{}, {} spp, {} integrator (max_depth {}), {} sampler, {} shapes)",
            d.source,
            d.film.width,
            d.film.height,
            d.spp,
            d.integrator.kind.name(),
            d.integrator.max_depth,
            d.sampler.name(),
            d.shapes.len()
        )
    }
}
