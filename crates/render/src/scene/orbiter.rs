//! Orbiter camera files of the gKit teaching framework, as a Mitsuba camera.
//!
//! Five lines, in any order, each once:
//!
//! ```text
//! c cx cy cz          centre the camera orbits
//! p px py             pan
//! r rx ry             rotation about x and y, degrees
//! s size radius       distance to the centre, radius of the scene
//! f fov width height  vertical field of view (degrees) and window size
//! ```
//!
//! gKit's view matrix is view = T(−px, −py, −size) · Rx(rx) · Ry(ry) · T(−c),
//! an OpenGL camera (looking down −z, +x right, +y up). Mitsuba's camera looks
//! down +z with +x left, so to_world = view⁻¹ · diag(−1, 1, −1, 1). The clip
//! planes are gKit's: d = |c − (px, py, size)|, near = max(0.1, d − radius),
//! far = max(1, d + radius).

use std::path::Path;

use glam::{Mat4, Vec3};

use super::description::{CameraDescription, FovAxis, Projection};
use super::error::LoadError;
use super::validate::MAX_RESOLUTION;

/// The camera of an orbiter file and the window size it was saved with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbiterCamera {
    /// The camera, `fov_axis` = y.
    pub camera: CameraDescription,
    /// Window width in pixels.
    pub width: u32,
    /// Window height in pixels.
    pub height: u32,
}

/// The line tags, the numbers each carries, and what they mean (for messages).
const LINES: [(&str, usize, &str); 5] = [
    ("c", 3, "c cx cy cz"),
    ("p", 2, "p px py"),
    ("r", 2, "r rx ry"),
    ("s", 2, "s size radius"),
    ("f", 3, "f fov width height"),
];

/// Reads an orbiter file.
pub fn load(path: &Path) -> Result<OrbiterCamera, LoadError> {
    let text = crate::input::read_text(path, crate::input::MAX_SMALL_FILE_BYTES)
        .map_err(|e| LoadError::file(path, format!("cannot read: {e}")))?;
    parse(&text, path)
}

/// Parses the text of an orbiter file; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<OrbiterCamera, LoadError> {
    // Each line's numbers, with its line number.
    let mut values: [Option<(u32, Vec<f32>)>; 5] = Default::default();
    let text = crate::input::strip_bom(text);
    for (number, line) in (1u32..).zip(text.lines()) {
        let fail = |message: String| LoadError::at_line(path, number, message);
        let mut words = line.split_whitespace();
        let Some(tag) = words.next() else { continue };
        let Some(slot) = LINES.iter().position(|(t, _, _)| *t == tag) else {
            return Err(fail(format!(
                "unknown line '{tag}' (expected one of c, p, r, s, f)"
            )));
        };
        let (_, count, form) = LINES[slot];
        let numbers = words
            .map(|w| w.parse::<f32>().ok().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f32>>>()
            .filter(|n| n.len() == count)
            .ok_or_else(|| fail(format!("expected '{form}' with {count} finite numbers")))?;
        if values[slot].replace((number, numbers)).is_some() {
            return Err(fail(format!("a second '{tag}' line")));
        }
    }
    let [
        Some((_, c)),
        Some((_, p)),
        Some((_, r)),
        Some((s_line, s)),
        Some((f_line, f)),
    ] = values
    else {
        let missing = values
            .iter()
            .position(Option::is_none)
            .map_or("", |i| LINES[i].2);
        return Err(LoadError::file(path, format!("has no line '{missing}'")));
    };
    let window_side = |x: f32| {
        ((1.0..=MAX_RESOLUTION as f32).contains(&x) && x.fract() == 0.0)
            .then_some(x as u32)
            .ok_or_else(|| {
                LoadError::at_line(
                    path,
                    f_line,
                    format!("window size {x} is not a whole number of pixels"),
                )
            })
    };

    let center = Vec3::new(c[0], c[1], c[2]);
    let (size, radius) = (s[0], s[1]);
    if radius <= 0.0 {
        return Err(LoadError::at_line(
            path,
            s_line,
            format!("the scene radius {radius} must be positive (s size radius)"),
        ));
    }
    let view = Mat4::from_translation(Vec3::new(-p[0], -p[1], -size))
        * Mat4::from_rotation_x(r[0].to_radians())
        * Mat4::from_rotation_y(r[1].to_radians())
        * Mat4::from_translation(-center);
    let d = center.distance(Vec3::new(p[0], p[1], size));
    Ok(OrbiterCamera {
        camera: CameraDescription {
            to_world: view.inverse() * Mat4::from_scale(Vec3::new(-1.0, 1.0, -1.0)),
            fov_degrees: f[0],
            fov_axis: FovAxis::Y,
            near_clip: (d - radius).max(0.1),
            far_clip: (d + radius).max(1.0),
            projection: Projection::PINHOLE,
        },
        width: window_side(f[1])?,
        height: window_side(f[2])?,
    })
}
