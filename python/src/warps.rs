//! The warps of `sampling::warp`, by the names `mcrender warp --list` gives,
//! over arrays: `sample` maps `(n, 2)` points of the unit square to `(n, 3)`
//! directions or `(n, 2)` points of the plane, `pdf` gives the density of
//! each (solid angle or area; 0 where the warp cannot go), `invert` maps
//! them back. Parameters are keywords, with the command line's pictures'
//! values as defaults (`exponent` 20, a cone of `cos_max` 0.7, …); `envmap`
//! (the importance sampling of an environment map, `image=FILE`) is the
//! command line's own (`mcrender_cli::lab::warp::EnvmapWarp`).

use std::collections::HashMap;
use std::path::PathBuf;

use glam::{Vec2, Vec3};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sampling::warp::{self, SphericalRectangle, SphericalTriangle};

use mcrender_cli::lab::warp::EnvmapWarp;

use crate::arrays::rows;
use crate::errors::{IntoPy, error};

/// Where a warp's samples lie: the χ² domain that holds them.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Domain {
    Sphere,
    Hemisphere,
    Disk,
    Square,
}

impl Domain {
    fn name(self) -> &'static str {
        match self {
            Self::Sphere => "sphere",
            Self::Hemisphere => "hemisphere",
            Self::Disk => "disk",
            Self::Square => "square",
        }
    }

    /// Coordinates per point: 3 for directions, 2 in the plane.
    fn dimension(self) -> usize {
        match self {
            Self::Sphere | Self::Hemisphere => 3,
            Self::Disk | Self::Square => 2,
        }
    }
}

/// Each warp: its name, domain and keyword parameters. The descriptions are
/// the command line's (`mcrender_cli::lab::warp::WARPS`), in its order.
const CATALOGUE: &[(&str, Domain, &[&str])] = &[
    ("uniform-sphere", Domain::Sphere, &[]),
    ("uniform-hemisphere", Domain::Hemisphere, &[]),
    ("theta-phi", Domain::Hemisphere, &[]),
    ("cosine", Domain::Hemisphere, &[]),
    ("cosine-concentric", Domain::Hemisphere, &[]),
    ("cosine-power", Domain::Hemisphere, &["exponent"]),
    ("blinn-phong", Domain::Sphere, &["exponent", "wo"]),
    ("cone", Domain::Hemisphere, &["cos_max"]),
    ("concentric-disk", Domain::Disk, &[]),
    ("triangle-sqrt", Domain::Square, &["a", "b", "c"]),
    ("triangle-heitz", Domain::Square, &["a", "b", "c"]),
    ("parallelogram", Domain::Square, &["origin", "e1", "e2"]),
    ("spherical-triangle", Domain::Hemisphere, &["a", "b", "c"]),
    (
        "spherical-rectangle",
        Domain::Hemisphere,
        &["corner", "ex", "ey"],
    ),
    ("envmap", Domain::Sphere, &["image"]),
];

/// A warp with its parameters.
enum Warp {
    UniformSphere,
    UniformHemisphere,
    ThetaPhi,
    Cosine,
    CosineConcentric,
    CosinePower(f32),
    BlinnPhong {
        wo: Vec3,
        exponent: f32,
    },
    Cone(f32),
    ConcentricDisk,
    /// Uniform in the triangle `vertices`, by the √u map or Heitz's.
    Triangle {
        vertices: [Vec3; 3],
        heitz: bool,
    },
    Parallelogram {
        origin: Vec3,
        e1: Vec3,
        e2: Vec3,
    },
    /// Uniform by solid angle over the spherical triangle of the unit `vertices`.
    SphericalTriangle {
        tri: SphericalTriangle,
        vertices: [Vec3; 3],
    },
    /// The rectangle `corner + [0, 1] ex + [0, 1] ey` seen from the origin.
    SphericalRectangle {
        rect: SphericalRectangle,
        corner: Vec3,
        ex: Vec3,
        ey: Vec3,
    },
    /// The importance sampling of the environment map in an image file.
    Envmap(EnvmapWarp),
}

/// The keyword parameters of a warp, read one by one.
struct Params<'a, 'py> {
    name: &'a str,
    given: HashMap<String, Bound<'py, PyAny>>,
}

impl Params<'_, '_> {
    fn number(&mut self, key: &str, default: f32) -> PyResult<f32> {
        match self.given.remove(key) {
            None => Ok(default),
            Some(value) => value.extract(),
        }
    }

    fn vector<const N: usize>(&mut self, key: &str, default: [f32; N]) -> PyResult<[f32; N]> {
        let Some(value) = self.given.remove(key) else {
            return Ok(default);
        };
        let v: Vec<f32> = value.extract()?;
        let array: [f32; N] = v.try_into().map_err(|v: Vec<f32>| {
            error(format!(
                "{}: {key} must have {N} coordinates, got {}",
                self.name,
                v.len()
            ))
        })?;
        if array.iter().any(|c| !c.is_finite()) {
            return Err(error(format!(
                "{}: {key} must be finite, got {array:?}",
                self.name
            )));
        }
        Ok(array)
    }

    fn point(&mut self, key: &str, default: [f32; 2]) -> PyResult<Vec3> {
        Ok(Vec2::from(self.vector(key, default)?).extend(0.0))
    }

    fn direction(&mut self, key: &str, default: [f32; 3]) -> PyResult<Vec3> {
        Ok(Vec3::from(self.vector(key, default)?))
    }
}

impl Warp {
    /// The warp called `name` with the keyword `params`, and its domain.
    fn new(name: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<(Self, Domain)> {
        let Some(&(_, domain, keys)) = CATALOGUE.iter().find(|w| w.0 == name) else {
            let names: Vec<&str> = CATALOGUE.iter().map(|w| w.0).collect();
            return Err(error(format!(
                "unknown warp `{name}`; the warps are: {}",
                names.join(", ")
            )));
        };
        let given: HashMap<String, Bound<'_, PyAny>> = match params {
            Some(dict) => dict.extract()?,
            None => HashMap::new(),
        };
        if let Some(key) = given.keys().find(|k| !keys.contains(&k.as_str())) {
            let accepted = if keys.is_empty() {
                "it has none".to_owned()
            } else {
                format!("it has {}", keys.join(", "))
            };
            return Err(error(format!(
                "{name}: unknown parameter `{key}` ({accepted})"
            )));
        }
        let mut p = Params { name, given };
        let degenerate = |what: &str| error(format!("{name}: the {what} is degenerate"));
        let warp = match name {
            "uniform-sphere" => Self::UniformSphere,
            "uniform-hemisphere" => Self::UniformHemisphere,
            "theta-phi" => Self::ThetaPhi,
            "cosine" => Self::Cosine,
            "cosine-concentric" => Self::CosineConcentric,
            "cosine-power" => Self::CosinePower(exponent(&mut p)?),
            "blinn-phong" => {
                let exponent = exponent(&mut p)?;
                let theta = 40f32.to_radians();
                let wo = p.direction("wo", [theta.sin(), 0.0, theta.cos()])?;
                if !(wo.length() > 0.0 && wo.z > 0.0) {
                    return Err(error(format!(
                        "{name}: wo must point above the surface (z > 0), got {wo}"
                    )));
                }
                Self::BlinnPhong {
                    wo: wo.normalize(),
                    exponent,
                }
            }
            "cone" => {
                let cos_max = p.number("cos_max", 0.7)?;
                if !(-1.0..1.0).contains(&cos_max) {
                    return Err(error(format!(
                        "{name}: cos_max must lie in [−1, 1), got {cos_max}"
                    )));
                }
                Self::Cone(cos_max)
            }
            "concentric-disk" => Self::ConcentricDisk,
            "triangle-sqrt" | "triangle-heitz" => {
                let vertices = [
                    p.point("a", [0.0, 0.0])?,
                    p.point("b", [1.0, 0.0])?,
                    p.point("c", [0.5, 0.9])?,
                ];
                let area = warp::triangle_area(vertices[0], vertices[1], vertices[2]);
                if area.is_nan() || area <= 0.0 {
                    return Err(degenerate("triangle"));
                }
                Self::Triangle {
                    vertices,
                    heitz: name == "triangle-heitz",
                }
            }
            "parallelogram" => {
                let origin = p.point("origin", [0.05, 0.05])?;
                let (e1, e2) = (p.point("e1", [0.6, 0.1])?, p.point("e2", [0.3, 0.8])?);
                let area = warp::parallelogram_area(e1, e2);
                if area.is_nan() || area <= 0.0 {
                    return Err(degenerate("parallelogram"));
                }
                Self::Parallelogram { origin, e1, e2 }
            }
            "spherical-triangle" => {
                let a = p.direction("a", [0.9, 0.1, 0.5])?;
                let b = p.direction("b", [-0.3, 0.8, 0.6])?;
                let c = p.direction("c", [-0.4, -0.6, 0.4])?;
                let vertices = [a, b, c].map(|v| v.normalize_or_zero());
                let [a, b, c] = vertices;
                let tri = SphericalTriangle::from_directions(a, b, c)
                    .ok_or_else(|| degenerate("spherical triangle"))?;
                Self::SphericalTriangle { tri, vertices }
            }
            "spherical-rectangle" => {
                let corner = p.direction("corner", [-0.8, -0.5, 0.6])?;
                let ex = p.direction("ex", [1.4, 0.0, 0.0])?;
                let ey = p.direction("ey", [0.0, 0.9, 0.0])?;
                let rect =
                    SphericalRectangle::new(Vec3::ZERO, corner, ex, ey).ok_or_else(|| {
                        degenerate("spherical rectangle (or its edges are not perpendicular)")
                    })?;
                Self::SphericalRectangle {
                    rect,
                    corner,
                    ex,
                    ey,
                }
            }
            "envmap" => {
                let Some(image) = p.given.remove("image") else {
                    return Err(error(
                        "warp envmap needs --image FILE, and only it takes one",
                    ));
                };
                Self::Envmap(EnvmapWarp::read(&image.extract::<PathBuf>()?).py()?)
            }
            _ => unreachable!("every warp of the catalogue has its arm"),
        };
        Ok((warp, domain))
    }

    /// The sample of `u`, a direction or a point of the plane (`z = 0`).
    fn sample(&self, u: Vec2) -> Vec3 {
        match self {
            Self::UniformSphere => warp::sample_uniform_sphere(u),
            Self::UniformHemisphere => warp::sample_uniform_hemisphere(u),
            Self::ThetaPhi => warp::sample_theta_phi(u),
            Self::Cosine => warp::sample_cosine_hemisphere(u),
            Self::CosineConcentric => warp::sample_cosine_hemisphere_concentric(u),
            Self::CosinePower(m) => warp::sample_cosine_power(u, *m),
            Self::BlinnPhong { wo, exponent } => {
                warp::sample_blinn_phong_reflection(u, *wo, *exponent)
            }
            Self::Cone(cos_max) => warp::sample_uniform_cone(u, *cos_max),
            Self::ConcentricDisk => warp::sample_concentric_disk(u).extend(0.0),
            Self::Triangle { vertices, heitz } => {
                let b = if *heitz {
                    warp::sample_uniform_triangle_heitz(u)
                } else {
                    warp::sample_uniform_triangle(u)
                };
                warp::triangle_point(vertices[0], vertices[1], vertices[2], b)
            }
            Self::Parallelogram { origin, e1, e2 } => {
                warp::sample_parallelogram(u, *origin, *e1, *e2)
            }
            Self::SphericalTriangle { tri, .. } => tri.sample(u),
            Self::SphericalRectangle { rect, .. } => rect.sample(u).normalize(),
            Self::Envmap(map) => map.sample(u),
        }
    }

    /// The density at `p`: solid angle for directions, area in the plane.
    fn pdf(&self, p: Vec3) -> f64 {
        f64::from(match self {
            Self::UniformSphere => warp::uniform_sphere_pdf().value(),
            Self::UniformHemisphere => warp::uniform_hemisphere_pdf(p).value(),
            Self::ThetaPhi => warp::theta_phi_pdf(p).value(),
            Self::Cosine | Self::CosineConcentric => warp::cosine_hemisphere_pdf(p).value(),
            Self::CosinePower(m) => warp::cosine_power_pdf(p, *m).value(),
            Self::BlinnPhong { wo, exponent } => {
                warp::blinn_phong_reflection_pdf(*wo, p, *exponent).value()
            }
            Self::Cone(cos_max) => warp::uniform_cone_pdf(p, *cos_max).value(),
            Self::ConcentricDisk => warp::concentric_disk_pdf(p.truncate()).value(),
            Self::Triangle { vertices, .. } => {
                let [a, b, c] = *vertices;
                let inside = barycentrics(p, a, b, c).iter().all(|&w| w >= 0.0);
                if inside {
                    warp::uniform_triangle_pdf(a, b, c).value()
                } else {
                    0.0
                }
            }
            Self::Parallelogram { origin, e1, e2 } => {
                let u = warp::invert_parallelogram(p, *origin, *e1, *e2);
                if in_unit_square(u) {
                    warp::parallelogram_pdf(*e1, *e2).value()
                } else {
                    0.0
                }
            }
            Self::SphericalTriangle { tri, vertices } => {
                let [a, b, c] = *vertices;
                // Inside: on the inner side of the three great circles.
                let orientation = a.dot(b.cross(c)).signum();
                let inside = [a.cross(b), b.cross(c), c.cross(a)]
                    .iter()
                    .all(|n| p.dot(*n) * orientation >= 0.0);
                if inside { tri.pdf().value() } else { 0.0 }
            }
            Self::SphericalRectangle {
                rect,
                corner,
                ex,
                ey,
            } => match rectangle_coordinates(p, *corner, *ex, *ey) {
                Some(st) if in_unit_square(st) => rect.pdf().value(),
                _ => 0.0,
            },
            Self::Envmap(map) => return map.pdf(p),
        })
    }

    /// The `u` whose sample is `p`; `None` for a warp without an inverse.
    fn invert(&self, p: Vec3) -> Option<Vec2> {
        Some(match self {
            Self::UniformSphere => warp::invert_uniform_sphere(p),
            Self::UniformHemisphere => warp::invert_uniform_hemisphere(p),
            Self::ThetaPhi => warp::invert_theta_phi(p),
            Self::Cosine => warp::invert_cosine_hemisphere(p),
            Self::CosineConcentric => warp::invert_cosine_hemisphere_concentric(p),
            Self::CosinePower(m) => warp::invert_cosine_power(p, *m),
            Self::BlinnPhong { .. } | Self::Envmap(_) => return None,
            Self::Cone(cos_max) => warp::invert_uniform_cone(p, *cos_max),
            Self::ConcentricDisk => warp::invert_concentric_disk(p.truncate()),
            Self::Triangle { vertices, heitz } => {
                let [a, b, c] = *vertices;
                let bary = barycentrics(p, a, b, c);
                if *heitz {
                    warp::invert_uniform_triangle_heitz(bary)
                } else {
                    warp::invert_uniform_triangle(bary)
                }
            }
            Self::Parallelogram { origin, e1, e2 } => {
                warp::invert_parallelogram(p, *origin, *e1, *e2)
            }
            Self::SphericalTriangle { tri, .. } => tri.invert(p),
            Self::SphericalRectangle {
                rect,
                corner,
                ex,
                ey,
            } => {
                let n = ex.cross(*ey);
                let t = corner.dot(n) / p.dot(n);
                if !(t.is_finite() && t > 0.0) {
                    return Some(Vec2::NAN);
                }
                rect.invert(t * p)
            }
        })
    }
}

/// The cosine-power and Blinn–Phong exponent: finite and ≥ 0, 20 by default.
fn exponent(p: &mut Params<'_, '_>) -> PyResult<f32> {
    let exponent = p.number("exponent", 20.0)?;
    if !(exponent.is_finite() && exponent >= 0.0) {
        return Err(error(format!(
            "--exponent must be a finite number ≥ 0, got {exponent}"
        )));
    }
    Ok(exponent)
}

/// The barycentric coordinates of `p` in the triangle `a b c` (of the plane
/// `z = 0`): `p = b₀ a + b₁ b + b₂ c`.
fn barycentrics(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> [f32; 3] {
    let (p, a, b, c) = (p.truncate(), a.truncate(), b.truncate(), c.truncate());
    let area = (b - a).perp_dot(c - a);
    let b1 = (p - a).perp_dot(c - a) / area;
    let b2 = (b - a).perp_dot(p - a) / area;
    [1.0 - b1 - b2, b1, b2]
}

/// `(s, t)` of the point where the ray from the origin along `w` meets the
/// plane of `corner + s ex + t ey`; `None` when it does not (in front).
fn rectangle_coordinates(w: Vec3, corner: Vec3, ex: Vec3, ey: Vec3) -> Option<Vec2> {
    let n = ex.cross(ey);
    let t = corner.dot(n) / w.dot(n);
    if !(t.is_finite() && t > 0.0) {
        return None;
    }
    let q = t * w - corner;
    Some(Vec2::new(
        q.dot(ex) / ex.length_squared(),
        q.dot(ey) / ey.length_squared(),
    ))
}

fn in_unit_square(u: Vec2) -> bool {
    (0.0..=1.0).contains(&u.x) && (0.0..=1.0).contains(&u.y)
}

/// Every warp: `(name, description, domain, parameters)`.
#[pyfunction]
pub fn warp_list() -> Vec<(&'static str, &'static str, &'static str, Vec<&'static str>)> {
    CATALOGUE
        .iter()
        .map(|&(name, domain, params)| {
            let description = mcrender_cli::lab::warp::WARPS
                .iter()
                .find(|w| w.0 == name)
                .map_or("", |w| w.1);
            (name, description, domain.name(), params.to_vec())
        })
        .collect()
}

/// The points of the array of the warp's domain: `(n, 3)` directions or `(n, 2)` points.
fn domain_points(points: &Bound<'_, PyAny>, domain: Domain) -> PyResult<Vec<Vec3>> {
    Ok(if domain.dimension() == 3 {
        rows::<3>(points, "points")?
            .into_iter()
            .map(Vec3::from)
            .collect()
    } else {
        rows::<2>(points, "points")?
            .into_iter()
            .map(|p| Vec2::from(p).extend(0.0))
            .collect()
    })
}

/// `sample(name, u, **params)`: the warp of each row of the `(n, 2)` array
/// `u`, as an `(n, 3)` (directions) or `(n, 2)` (plane) float32 array.
#[pyfunction]
#[pyo3(signature = (name, u, params = None))]
pub fn warp_sample<'py>(
    py: Python<'py>,
    name: &str,
    u: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let (warp, domain) = Warp::new(name, params)?;
    let dimension = domain.dimension();
    let u = rows::<2>(u, "u")?;
    let n = u.len();
    let flat: Vec<f32> = u
        .into_iter()
        .flat_map(|u| {
            let p = warp.sample(Vec2::from(u)).to_array();
            p.into_iter().take(dimension)
        })
        .collect();
    let array = PyArray1::from_vec(py, flat);
    Ok(array.reshape([n, dimension])?.into_any())
}

/// `pdf(name, points, **params)`: the density of each point, float64.
#[pyfunction]
#[pyo3(signature = (name, points, params = None))]
pub fn warp_pdf<'py>(
    py: Python<'py>,
    name: &str,
    points: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (warp, domain) = Warp::new(name, params)?;
    let points = domain_points(points, domain)?;
    let densities: Vec<f64> = points.iter().map(|&p| warp.pdf(p)).collect();
    Ok(PyArray1::from_vec(py, densities))
}

/// `invert(name, points, **params)`: the `(n, 2)` points of the unit
/// square whose samples the points are.
#[pyfunction]
#[pyo3(signature = (name, points, params = None))]
pub fn warp_invert<'py>(
    py: Python<'py>,
    name: &str,
    points: &Bound<'py, PyAny>,
    params: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let (warp, domain) = Warp::new(name, params)?;
    if warp.invert(Vec3::Z).is_none() {
        return Err(error(format!("{name}: the warp has no inverse")));
    }
    let points = domain_points(points, domain)?;
    let n = points.len();
    let flat: Vec<f32> = points
        .into_iter()
        .flat_map(|p| warp.invert(p).unwrap_or(Vec2::NAN).to_array())
        .collect();
    PyArray1::from_vec(py, flat).reshape([n, 2])
}
