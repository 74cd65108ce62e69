//! Wavefront OBJ meshes and their MTL materials (through `tobj`), as meshes
//! for other loaders or as a whole scene given on the command line.
//!
//! Faces are triangulated as fans; negative (relative) indices, per-vertex
//! normals (`vn`) and texture coordinates (`vt`, v flipped to 1 − v as
//! Mitsuba does) are honoured; a vertex is one (v, vt, vn) combination.
//! Degenerate triangles are kept: [`super::validate::validate_and_clean`]
//! removes and counts them for every scene format alike.
//!
//! A bare OBJ scene ([`load_scene`]) maps MTL to the closed material set:
//! `Kd` → diffuse (0.5 if absent, Mitsuba's default); a non-zero `Ks` →
//! normalised Blinn-Phong with exponent `Ns` (30 if absent, Mitsuba's phong
//! default); a non-zero `Ke` → a one-sided area emitter on the front
//! (counter-clockwise) face. Textures, `illum`, `d` and other keys are ignored.
//! A face without material gets the default diffuse 0.5. Without a camera, one
//! is placed by [`framing_camera`]; the render settings are path tracing with
//! Mitsuba's defaults, 64 spp, a 512 × 512 film and a box filter.

use std::cell::RefCell;
use std::io::{self, BufRead, Read};
use std::path::Path;

use glam::{Mat4, Vec2, Vec3};

use super::description::{
    CameraDescription, FilmDescription, FilterDescription, FovAxis, Geometry,
    IntegratorDescription, MaterialDescription, SceneDescription, ShapeDescription,
};
use super::error::LoadError;
use super::mitsuba;
use crate::bsdf::{Bsdf, Diffuse, Material, Phong};
use crate::input;
use crate::shape::TriangleMesh;

/// One object or group of an OBJ file with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjMesh {
    /// The `o`/`g` name (may be empty).
    pub name: String,
    /// Its triangles, in the file's coordinates.
    pub mesh: TriangleMesh,
    /// Index into [`ObjFile::materials`], if the faces have a known `usemtl`.
    pub material: Option<usize>,
}

/// An OBJ file with the materials of its MTL libraries.
#[derive(Clone, Debug)]
pub struct ObjFile {
    /// The meshes, in file order.
    pub meshes: Vec<ObjMesh>,
    /// The materials of all `mtllib` files.
    pub materials: Vec<tobj::Material>,
}

/// Reads an OBJ file and its `mtllib` files (relative to the OBJ).
pub fn load(path: &Path) -> Result<ObjFile, LoadError> {
    read(path, true)
}

/// Reads an OBJ file as one mesh, ignoring materials, as Mitsuba's `obj`
/// shape does.
pub fn load_mesh(path: &Path) -> Result<TriangleMesh, LoadError> {
    let file = read(path, false)?;
    let with_normals = file
        .meshes
        .first()
        .is_some_and(|m| m.mesh.normals.is_some());
    if file
        .meshes
        .iter()
        .any(|m| m.mesh.normals.is_some() != with_normals)
    {
        return Err(mixed_normals(path));
    }
    let with_uvs = file.meshes.first().is_some_and(|m| m.mesh.uvs.is_some());
    if file.meshes.iter().any(|m| m.mesh.uvs.is_some() != with_uvs) {
        return Err(LoadError::file(path, MIXED_UVS));
    }
    let mut merged = TriangleMesh {
        normals: with_normals.then(Vec::new),
        uvs: with_uvs.then(Vec::new),
        ..Default::default()
    };
    for part in file.meshes {
        let offset = merged.positions.len() as u32;
        merged
            .indices
            .extend(part.mesh.indices.iter().map(|t| t.map(|i| i + offset)));
        merged.positions.extend(part.mesh.positions);
        if let (Some(all), Some(normals)) = (&mut merged.normals, part.mesh.normals) {
            all.extend(normals);
        }
        if let (Some(all), Some(uvs)) = (&mut merged.uvs, part.mesh.uvs) {
            all.extend(uvs);
        }
    }
    Ok(merged)
}

/// A whole scene from a bare OBJ file (see the module documentation for the
/// mapping and the defaults); `camera` replaces the automatic one.
pub fn load_scene(
    path: &Path,
    camera: Option<CameraDescription>,
) -> Result<SceneDescription, LoadError> {
    let file = load(path)?;
    let (min, max) = file
        .meshes
        .iter()
        .flat_map(|m| &m.mesh.positions)
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    if file.meshes.iter().all(|m| m.mesh.indices.is_empty()) {
        return Err(LoadError::file(path, "has no faces"));
    }

    let mut materials: Vec<MaterialDescription> = file
        .materials
        .iter()
        .map(|m| MaterialDescription {
            name: m.name.clone(),
            material: Material::one_sided(bsdf(m)),
        })
        .collect();
    let mut default_material = None;
    let shapes = file
        .meshes
        .into_iter()
        .enumerate()
        .map(|(i, part)| {
            let material = part.material.unwrap_or_else(|| {
                *default_material.get_or_insert_with(|| {
                    materials.push(mitsuba::default_bsdf());
                    materials.len() - 1
                })
            });
            let emission = part
                .material
                .and_then(|m| file.materials[m].emissive)
                .map(Vec3::from)
                .filter(|&ke| ke != Vec3::ZERO);
            ShapeDescription {
                name: if part.name.is_empty() {
                    format!("mesh {i}")
                } else {
                    part.name
                },
                geometry: Geometry::Mesh(part.mesh),
                material,
                emission,
                flip_normals: false,
            }
        })
        .collect();

    Ok(SceneDescription {
        source: path.display().to_string(),
        camera: camera.unwrap_or_else(|| framing_camera(min, max)),
        film: FilmDescription {
            width: 512,
            height: 512,
            filter: FilterDescription::Box,
        },
        spp: 64,
        sampler: sampling::SamplerKind::Independent,
        integrator: IntegratorDescription::default(),
        materials,
        shapes,
        emitters: Vec::new(),
    })
}

/// A camera in front of the box [`min`, `max`] (on its +z side) looking down
/// −z with +y up, at the distance where the box's bounding sphere just fits a
/// 45° field of view on the smaller image side.
pub fn framing_camera(min: Vec3, max: Vec3) -> CameraDescription {
    const FOV_DEGREES: f32 = 45.0;
    let center = 0.5 * (min + max);
    let radius = 0.5 * (max - min).length();
    let radius = if radius > 0.0 && radius.is_finite() {
        radius
    } else {
        1.0
    };
    let distance = radius / (0.5 * FOV_DEGREES).to_radians().sin();
    // Mitsuba's look-at columns (left, up, forward, origin) for forward −z, up +y.
    let to_world = Mat4::from_cols(
        Vec3::NEG_X.extend(0.0),
        Vec3::Y.extend(0.0),
        Vec3::NEG_Z.extend(0.0),
        (center + distance * Vec3::Z).extend(1.0),
    );
    CameraDescription {
        to_world,
        fov_degrees: FOV_DEGREES,
        fov_axis: FovAxis::Smaller,
        near_clip: 0.5 * (distance - radius),
        far_clip: 2.0 * (distance + radius),
    }
}

/// The BSDF of an MTL material (module documentation).
fn bsdf(m: &tobj::Material) -> Bsdf {
    let diffuse = m.diffuse.map_or(Vec3::splat(0.5), Vec3::from);
    match m.specular.map(Vec3::from) {
        Some(specular) if specular != Vec3::ZERO => {
            Bsdf::Phong(Phong::new(diffuse, specular, m.shininess.unwrap_or(30.0)))
        }
        _ => Bsdf::Diffuse(Diffuse::new(diffuse)),
    }
}

fn mixed_normals(path: &Path) -> LoadError {
    LoadError::file(path, MIXED_NORMALS)
}

const MIXED_NORMALS: &str = "some faces have normals (vn) and some do not";
const MIXED_UVS: &str = "some faces have texture coordinates (vt) and some do not";

/// Reads an OBJ file, with its MTL files if `with_materials`.
fn read(path: &Path, with_materials: bool) -> Result<ObjFile, LoadError> {
    let text = input::read_text(path, input::MAX_LARGE_FILE_BYTES)
        .map_err(|e| LoadError::file(path, format!("cannot read: {e}")))?;
    let read_file = |mtl: &Path| {
        input::read_text(mtl, input::MAX_SMALL_FILE_BYTES)
            .map_err(|e| LoadError::file(mtl, format!("cannot read material library: {e}")))
    };
    parse(&text, path, with_materials.then_some(&read_file))
}

/// Where [`parse`] gets the text of an MTL file from, given its path.
pub type MtlSource<'a> = &'a dyn Fn(&Path) -> Result<String, LoadError>;

/// Parses the text of an OBJ file; `path` names it in errors and locates its
/// `mtllib` files, whose text `mtl_source` gives (`None`: materials ignored).
pub fn parse(text: &str, path: &Path, mtl_source: Option<MtlSource>) -> Result<ObjFile, LoadError> {
    check_obj_lines(path, text)?;
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let directory = path.parent().unwrap_or(Path::new(""));
    // tobj folds a failed MTL into a bare error code: keep ours, with its line.
    let mtl_error = RefCell::new(None);
    let mut reader = LineCounter::new(text.as_bytes());
    let (models, materials) = tobj::load_obj_buf(&mut reader, &options, |mtl| match mtl_source {
        None => Ok((Vec::new(), Default::default())),
        Some(source) => read_mtl(&directory.join(mtl), source, &mtl_error),
    })
    .map_err(|e| tobj_error(path, e, reader.line()))?;
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let materials = materials.map_err(|e| LoadError::file(path, format!("mtllib: {e}")))?;

    let meshes = models
        .into_iter()
        .map(|model| {
            let mesh = convert(&model.mesh).map_err(|m| LoadError::file(path, m))?;
            let material = model.mesh.material_id.filter(|&m| m < materials.len());
            Ok(ObjMesh {
                name: model.name,
                mesh,
                material,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(ObjFile { meshes, materials })
}

/// tobj's mesh as ours; an error if only some vertices have normals or
/// texture coordinates.
fn convert(mesh: &tobj::Mesh) -> Result<TriangleMesh, &'static str> {
    let to_vec3 = |xs: &[f32]| xs.chunks_exact(3).map(Vec3::from_slice).collect::<Vec<_>>();
    let positions = to_vec3(&mesh.positions);
    let normals = match to_vec3(&mesh.normals) {
        n if n.is_empty() => None,
        n if n.len() == positions.len() => {
            Some(n.into_iter().map(Vec3::normalize_or_zero).collect())
        }
        _ => return Err(MIXED_NORMALS),
    };
    // v flipped, as Mitsuba's OBJ loader does.
    let uvs = match mesh.texcoords.len() / 2 {
        0 => None,
        n if n == positions.len() => Some(
            mesh.texcoords
                .chunks_exact(2)
                .map(|t| Vec2::new(t[0], 1.0 - t[1]))
                .collect(),
        ),
        _ => return Err(MIXED_UVS),
    };
    let indices = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    Ok(TriangleMesh {
        positions,
        normals,
        uvs,
        indices,
    })
}

/// Finds, with its line, what tobj accepts or mishandles: NaN or infinite
/// numbers in `v`/`vn` lines, and face indices outside the vertices (an
/// out-of-range relative index overflows inside tobj).
fn check_obj_lines(path: &Path, text: &str) -> Result<(), LoadError> {
    const KINDS: [&str; 3] = ["v", "vt", "vn"];
    // Elements defined so far, and the largest absolute index with its line.
    let mut counts = [0usize; 3];
    let mut largest = [(0usize, 0u32); 3];
    for (number, line) in (1u32..).zip(text.lines()) {
        let fail = |message: String| LoadError::at_line(path, number, message);
        let mut words = line.split_whitespace();
        match words.next() {
            Some(kind @ ("v" | "vt" | "vn")) => {
                if kind != "vt" && words.any(|w| w.parse::<f32>().is_ok_and(|x| !x.is_finite())) {
                    return Err(fail(format!("a NaN or infinite number in a '{kind}' line")));
                }
                counts[KINDS.iter().position(|k| *k == kind).unwrap_or(0)] += 1;
            }
            Some("f" | "l" | "p") => {
                for vertex in words {
                    for (k, index) in vertex.split('/').take(3).enumerate() {
                        // Unparsable indices are tobj's to report.
                        let Ok(i) = index.parse::<i64>() else {
                            continue;
                        };
                        let kind = KINDS[k];
                        if i == 0 {
                            return Err(fail(format!("{kind} index 0 (OBJ counts from 1)")));
                        } else if i < 0 && i.unsigned_abs() as usize > counts[k] {
                            return Err(fail(format!(
                                "relative {kind} index {i} reaches before the first \
                                 of the {} so far",
                                counts[k]
                            )));
                        } else if i > 0 && i as usize > largest[k].0 {
                            largest[k] = (i as usize, number);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    for ((kind, (index, line)), count) in KINDS.iter().zip(largest).zip(counts) {
        if index > count {
            return Err(LoadError::at_line(
                path,
                line,
                format!("refers to {kind} {index} but the file has {count}"),
            ));
        }
    }
    Ok(())
}

/// The MTL text tobj can read, or the line it would fail on: a colour with a
/// single number means grey (MTL's rule) but makes tobj panic, so it is
/// written out as three; none or two numbers, or a NaN or infinite number,
/// is an error.
fn prepare_mtl(path: &Path, text: &str) -> Result<String, LoadError> {
    let mut out = String::with_capacity(text.len());
    for (number, line) in (1u32..).zip(text.lines()) {
        let words: Vec<&str> = line.split_whitespace().collect();
        if let [key, values @ ..] = &words[..]
            && ["Ka", "Kd", "Ks", "Ke", "Ns"].contains(key)
        {
            let fail = |message: String| LoadError::at_line(path, number, message);
            let numbers: Vec<f32> = values.iter().filter_map(|w| w.parse().ok()).collect();
            if numbers.iter().any(|x| !x.is_finite()) {
                return Err(fail(format!("a NaN or infinite number in '{key}'")));
            }
            match (*key, values) {
                ("Ns", _) => {}
                (_, [grey]) => {
                    out += &format!("{key} {grey} {grey} {grey}\n");
                    continue;
                }
                (_, [] | [_, _]) => {
                    return Err(fail(format!("'{key}' needs 1 or 3 numbers")));
                }
                _ => {}
            }
        }
        out += line;
        out.push('\n');
    }
    Ok(out)
}

/// Our error for tobj's; `line` is the last line tobj read.
fn tobj_error(path: &Path, error: tobj::LoadError, line: u32) -> LoadError {
    use tobj::LoadError as E;
    match error {
        // Found when a group is finished, lines after the face: no line to name.
        E::FaceVertexOutOfBounds
        | E::FaceNormalOutOfBounds
        | E::FaceTexCoordOutOfBounds
        | E::FaceColorOutOfBounds => LoadError::file(
            path,
            format!("a face refers to an element that does not exist ({error})"),
        ),
        _ => LoadError::at_line(path, line, error.to_string()),
    }
}

/// Reads an MTL file from `source`; on failure, `error` gets the first error in full.
fn read_mtl(
    path: &Path,
    source: MtlSource,
    error: &RefCell<Option<LoadError>>,
) -> tobj::MTLLoadResult {
    let stash = |e: LoadError| {
        error.borrow_mut().get_or_insert(e);
        tobj::LoadError::MaterialParseError
    };
    let text = source(path)
        .and_then(|text| prepare_mtl(path, &text))
        .map_err(stash)?;
    let mut reader = LineCounter::new(text.as_bytes());
    tobj::load_mtl_buf(&mut reader).map_err(|e| stash(tobj_error(path, e, reader.line())))
}

/// Text handed to tobj line by line, remembering the line it reached: tobj
/// stops at the line that fails to parse but does not say which.
struct LineCounter<'a> {
    rest: &'a [u8],
    newlines: u32,
    ended_line: bool,
}

impl<'a> LineCounter<'a> {
    fn new(text: &'a [u8]) -> Self {
        Self {
            rest: text,
            newlines: 0,
            ended_line: true,
        }
    }

    /// The 1-based line of the last byte read.
    fn line(&self) -> u32 {
        self.newlines + u32::from(!self.ended_line)
    }
}

impl Read for LineCounter<'_> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = buf.len().min(self.rest.len());
        buf[..n].copy_from_slice(&self.rest[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for LineCounter<'_> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        Ok(self.rest)
    }

    fn consume(&mut self, amount: usize) {
        let (read, rest) = self.rest.split_at(amount);
        self.newlines += read.iter().filter(|&&b| b == b'\n').count() as u32;
        if let Some(&last) = read.last() {
            self.ended_line = last == b'\n';
        }
        self.rest = rest;
    }
}
