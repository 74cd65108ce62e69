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
//! Older gKit versions wrote `s size` alone (the radius was the size) and no
//! `f` line: their files are read with radius = size, gKit's default field of
//! view (45°) and the scene's own film size.
//!
//! gKit's view matrix is view = T(−px, −py, −size) · Rx(rx) · Ry(ry) · T(−c),
//! an OpenGL camera (looking down −z, +x right, +y up). Mitsuba's camera looks
//! down +z with +x left, so to_world = view⁻¹ · diag(−1, 1, −1, 1). The clip
//! planes are gKit's: d = |c − (px, py, size)|, near = max(0.1, d − radius),
//! far = max(1, d + radius). The inverse is taken of the affine view
//! (`Affine3A`), so that to_world's last row is exactly 0 0 0 1.

use std::path::Path;

use glam::{Affine3A, Mat4, Vec3};

use super::description::{CameraDescription, FovAxis, Projection};
use super::error::LoadError;
use super::validate::MAX_RESOLUTION;

/// The camera of an orbiter file and the window size it was saved with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbiterCamera {
    /// The camera, `fov_axis` = y.
    pub camera: CameraDescription,
    /// Window width and height in pixels; `None` for an older file without
    /// an `f` line (the scene's film then stays).
    pub window: Option<(u32, u32)>,
}

/// gKit's field of view (degrees) when the file has no `f` line.
const DEFAULT_FOV: f32 = 45.0;

/// The line tags, the counts of numbers each may carry, and what they mean
/// (for messages).
const LINES: [(&str, &[usize], &str); 5] = [
    ("c", &[3], "c cx cy cz"),
    ("p", &[2], "p px py"),
    ("r", &[2], "r rx ry"),
    ("s", &[2, 1], "s size radius"),
    ("f", &[3], "f fov width height"),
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
        let (_, counts, form) = LINES[slot];
        let numbers = words
            .map(|w| w.parse::<f32>().ok().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f32>>>()
            .filter(|n| counts.contains(&n.len()))
            .ok_or_else(|| {
                let count = match counts {
                    [n] => n.to_string(),
                    _ => format!("{} (or {})", counts[0], counts[1]),
                };
                fail(format!("expected '{form}' with {count} finite numbers"))
            })?;
        if values[slot].replace((number, numbers)).is_some() {
            return Err(fail(format!("a second '{tag}' line")));
        }
    }
    let [
        Some((_, c)),
        Some((_, p)),
        Some((_, r)),
        Some((s_line, s)),
        f,
    ] = values
    else {
        let missing = values[..4]
            .iter()
            .position(Option::is_none)
            .map_or("", |i| LINES[i].2);
        return Err(LoadError::file(path, format!("has no line '{missing}'")));
    };
    let window_side = |x: f32, f_line: u32| {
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
    // An older file's `s size`: the radius was the size.
    let (size, radius) = (s[0], *s.get(1).unwrap_or(&s[0]));
    if radius <= 0.0 {
        return Err(LoadError::at_line(
            path,
            s_line,
            format!("the scene radius {radius} must be positive (s size radius)"),
        ));
    }
    let view = Affine3A::from_translation(Vec3::new(-p[0], -p[1], -size))
        * Affine3A::from_rotation_x(r[0].to_radians())
        * Affine3A::from_rotation_y(r[1].to_radians())
        * Affine3A::from_translation(-center);
    let d = center.distance(Vec3::new(p[0], p[1], size));
    let (fov, window) = match f {
        Some((line, f)) => (
            f[0],
            Some((window_side(f[1], line)?, window_side(f[2], line)?)),
        ),
        None => (DEFAULT_FOV, None),
    };
    Ok(OrbiterCamera {
        camera: CameraDescription {
            to_world: Mat4::from(view.inverse()) * Mat4::from_scale(Vec3::new(-1.0, 1.0, -1.0)),
            fov_degrees: fov,
            fov_axis: FovAxis::Y,
            near_clip: (d - radius).max(0.1),
            far_clip: (d + radius).max(1.0),
            projection: Projection::PINHOLE,
        },
        window,
    })
}
