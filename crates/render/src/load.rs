//! One entry point for every scene input: picks the loader by file extension
//! (or the built-in Cornell box when there is no file), applies an orbiter
//! camera, and validates the result.

use std::path::Path;

use crate::scene::validate::{ValidationReport, validate_and_clean};
use crate::scene::{
    FilterDescription, LoadError, SceneDescription, cornell, mitsuba, obj, orbiter,
};

/// A validated scene and what validation removed from it.
#[derive(Clone, Debug)]
pub struct LoadedScene {
    /// The scene, ready for [`crate::world::World::build`].
    pub scene: SceneDescription,
    /// Degenerate triangles skipped.
    pub degenerate_triangles: usize,
}

/// Load `path` (Mitsuba `.xml` or Wavefront `.obj`; `None`: the built-in Cornell
/// box) with `-D` `defines`, and an orbiter `camera` file if given.
pub fn load_scene(
    path: Option<&Path>,
    defines: &[(String, String)],
    camera: Option<&Path>,
) -> Result<LoadedScene, LoadError> {
    let orbiter = camera.map(orbiter::load).transpose()?;
    let mut scene = match path {
        None => {
            let mut scene = cornell::cornell_box();
            apply_builtin_defines(&mut scene, defines)?;
            scene
        }
        Some(path) => {
            let extension = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default();
            match extension.as_str() {
                "xml" => mitsuba::load(path, defines)?,
                "obj" if !defines.is_empty() => {
                    return Err(LoadError::file(
                        path,
                        format!(
                            "-D {}=…: only Mitsuba XML scenes and the built-in scene have parameters",
                            defines[0].0
                        ),
                    ));
                }
                "obj" => obj::load_scene(path, orbiter.map(|o| o.camera))?,
                _ => {
                    return Err(LoadError::file(
                        path,
                        "unknown scene format (expected .xml or .obj)",
                    ));
                }
            }
        }
    };
    if let Some(orbiter) = orbiter {
        scene.camera = orbiter.camera;
        if let Some((width, height)) = orbiter.window {
            scene.film.width = width;
            scene.film.height = height;
        }
    }
    let ValidationReport {
        degenerate_triangles_removed,
    } = validate_and_clean(&mut scene)?;
    Ok(LoadedScene {
        scene,
        degenerate_triangles: degenerate_triangles_removed,
    })
}

/// The built-in Cornell box takes the `<default>` parameters of
/// `refs/cornell-box/scene.xml`: `spp`, `res` (square film), `max_depth` and
/// `rfilter` (box or gaussian).
fn apply_builtin_defines(
    scene: &mut SceneDescription,
    defines: &[(String, String)],
) -> Result<(), LoadError> {
    for (name, value) in defines {
        let fail =
            |message: String| LoadError::element(cornell::SOURCE, &format!("-D {name}"), message);
        let number = |value: &str| {
            value
                .trim()
                .parse::<i64>()
                .map_err(|_| fail(format!("`{value}` is not an integer")))
        };
        match name.as_str() {
            "spp" => {
                scene.spp = u32::try_from(number(value)?)
                    .map_err(|_| fail(format!("`{value}` is not a sample count")))?
            }
            "res" => {
                let res = u32::try_from(number(value)?)
                    .map_err(|_| fail(format!("`{value}` is not a resolution")))?;
                scene.film.width = res;
                scene.film.height = res;
            }
            "max_depth" => {
                scene.integrator.max_depth = i32::try_from(number(value)?)
                    .map_err(|_| fail(format!("`{value}` is out of range")))?
            }
            "rfilter" => {
                scene.film.filter = match value.trim() {
                    "box" => FilterDescription::Box,
                    "gaussian" => FilterDescription::Gaussian { stddev: 0.5 },
                    other => return Err(fail(format!("`{other}` is not box or gaussian"))),
                }
            }
            _ => {
                return Err(fail(
                    "the built-in scene's parameters are spp, res, max_depth and rfilter".into(),
                ));
            }
        }
    }
    Ok(())
}
