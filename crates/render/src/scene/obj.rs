//! Wavefront OBJ meshes and their MTL materials (through `tobj`), as meshes
//! for other loaders or as a whole scene given on the command line.
//!
//! Faces are triangulated as fans; negative (relative) indices and per-vertex
//! normals (`vn`) are honoured; a vertex is one (v, vt, vn) combination.
//! Degenerate triangles are kept: [`super::validate::validate_and_clean`]
//! removes and counts them for every scene format alike.
//!
//! A bare OBJ scene ([`load_scene`]) maps MTL to the closed material set:
//! `Kd` → diffuse (0.5 if absent, Mitsuba's default); a non-zero `Ks` →
//! normalised Blinn-Phong with exponent `Ns` (30 if absent, Mitsuba's phong
//! default), unless `illum` is 0 or 1 (no highlight); a non-zero `Ke` → a
//! one-sided area emitter on the front (counter-clockwise) face. Exporters
//! (Blender, 3ds Max, gKit) often write Kd + Ks > 1: both are then scaled
//! down to conserve energy. What is not rendered — the mirrors and glass of
//! `illum` 3–9 (no conductor or dielectric model yet: the nearest model
//! above is used), `d`/`Tr` opacity, texture maps, `bump` — is named in one
//! warning per material (`Ka`, an ambient term, means nothing to a path
//! tracer and is dropped silently). A face without material, or with an
//! unknown `usemtl`, gets the default diffuse 0.5 (the latter with a
//! warning). Without a camera, one is placed by [`framing_camera`]; the
//! render settings are path tracing with Mitsuba's defaults, 64 spp, a
//! 512 × 512 film and a box filter.
//!
//! Leniency for files as tools write them: a UTF-8 byte-order mark is
//! dropped, faces of fewer than three vertices are skipped with a warning,
//! and an MTL file whose lines are not MTL statements is read as far as it is
//! one, with a warning naming its first such line.

use std::cell::RefCell;
use std::io::{self, BufRead, Read};
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

use super::description::{
    CameraDescription, FilmDescription, FilterDescription, FovAxis, Geometry,
    IntegratorDescription, MaterialDescription, Projection, SceneDescription, ShapeDescription,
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
    /// Where each material is declared: its MTL file and `newmtl` line.
    pub material_lines: Vec<(PathBuf, u32)>,
    /// What was accepted but not read as written (one line each, naming
    /// the file and line).
    pub warnings: Vec<String>,
}

/// Reads an OBJ file and its `mtllib` files (relative to the OBJ).
pub fn load(path: &Path) -> Result<ObjFile, LoadError> {
    read(path, true)
}

/// Reads an OBJ file as one mesh, ignoring materials, as Mitsuba's `obj`
/// shape does; with the file's warnings.
pub fn load_mesh(path: &Path) -> Result<(TriangleMesh, Vec<String>), LoadError> {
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
    let mut merged = TriangleMesh {
        normals: with_normals.then(Vec::new),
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
    }
    Ok((merged, file.warnings))
}

/// A whole scene from a bare OBJ file (see the module documentation for the
/// mapping and the defaults); `camera` replaces the automatic one.
pub fn load_scene(
    path: &Path,
    camera: Option<CameraDescription>,
) -> Result<SceneDescription, LoadError> {
    let mut file = load(path)?;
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

    let mut materials = Vec::with_capacity(file.materials.len());
    for (i, m) in file.materials.iter().enumerate() {
        let (bsdf, notes) = bsdf(m);
        if !notes.is_empty() {
            let place = file.material_lines.get(i).map_or_else(
                || path.display().to_string(),
                |(mtl, line)| format!("{}:{line}", mtl.display()),
            );
            file.warnings.push(format!(
                "{place}: material \"{}\": {}",
                m.name,
                notes.join("; ")
            ));
        }
        materials.push(MaterialDescription {
            name: m.name.clone(),
            material: Material::one_sided(bsdf),
        });
    }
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
        film: FilmDescription::new(512, 512, FilterDescription::Box),
        spp: 64,
        sampler: sampling::SamplerKind::Independent,
        integrator: IntegratorDescription::default(),
        materials,
        shapes,
        emitters: Vec::new(),
        warnings: file.warnings,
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
        projection: Projection::PINHOLE,
    }
}

/// The BSDF of an MTL material (module documentation), and what of the
/// material it does not render, for the warning.
fn bsdf(m: &tobj::Material) -> (Bsdf, Vec<String>) {
    let mut notes = Vec::new();
    let mut diffuse = m.diffuse.map_or(Vec3::splat(0.5), Vec3::from);
    let illum = m.illumination_model;
    let specular = m
        .specular
        .map(Vec3::from)
        .filter(|&ks| ks != Vec3::ZERO && !matches!(illum, Some(0 | 1)));
    let mut specular = specular.unwrap_or(Vec3::ZERO);
    let sum = (diffuse + specular).max_element();
    if sum > 1.0 {
        diffuse /= sum;
        specular /= sum;
        notes.push(format!(
            "Kd + Ks reaches {sum}: both scaled by 1/{sum} to conserve energy"
        ));
    }
    let nearest = if specular == Vec3::ZERO {
        "diffuse"
    } else {
        "Blinn-Phong"
    };
    let ior = m
        .optical_density
        .map_or_else(String::new, |ni| format!(", Ni {ni}"));
    let tf = m
        .unknown_param
        .get("Tf")
        .map_or_else(String::new, |tf| format!(", Tf {tf}"));
    match illum {
        None | Some(0..=2) => {}
        Some(3 | 5 | 8) => notes.push(format!(
            "illum {} (a mirror) is rendered as {nearest}, the nearest supported model",
            illum.unwrap_or(3)
        )),
        Some(4 | 6 | 7 | 9) => notes.push(format!(
            "illum {} (glass{ior}{tf}) is rendered as {nearest}, the nearest supported model",
            illum.unwrap_or(4)
        )),
        Some(other) => notes.push(format!("illum {other} is not rendered")),
    }
    let opacity = m
        .dissolve
        .filter(|&d| d < 1.0)
        .map(|d| format!("d {d}"))
        .or_else(|| {
            let tr = m.unknown_param.get("Tr")?;
            (tr.trim().parse::<f32>().ok()? > 0.0).then(|| format!("Tr {tr}"))
        });
    if let Some(opacity) = opacity {
        notes.push(format!(
            "opacity ({opacity}) is not rendered: the surface is opaque"
        ));
    }
    let maps: Vec<String> = [
        ("map_Kd", &m.diffuse_texture),
        ("map_Ks", &m.specular_texture),
        ("map_Ns", &m.shininess_texture),
        ("bump", &m.normal_texture),
        ("map_d", &m.dissolve_texture),
    ]
    .into_iter()
    .filter_map(|(key, file)| file.as_ref().map(|f| format!("{key} {f}")))
    .collect();
    if !maps.is_empty() {
        notes.push(format!(
            "texture maps are not rendered: {}",
            maps.join(", ")
        ));
    }
    let mut others: Vec<&str> = m
        .unknown_param
        .keys()
        .map(String::as_str)
        .filter(|k| !["Tf", "Tr", "Ke"].contains(k))
        .collect();
    others.sort_unstable();
    if !others.is_empty() {
        notes.push(format!("not rendered: {}", others.join(", ")));
    }
    let bsdf = if specular == Vec3::ZERO {
        Bsdf::Diffuse(Diffuse::new(diffuse))
    } else {
        Bsdf::Phong(Phong::new(diffuse, specular, m.shininess.unwrap_or(30.0)))
    };
    (bsdf, notes)
}

fn mixed_normals(path: &Path) -> LoadError {
    LoadError::file(path, "some faces have normals (vn) and some do not")
}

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
    let text = crate::input::strip_bom(text);
    let scan = scan_obj_lines(path, text)?;
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let directory = path.parent().unwrap_or(Path::new(""));
    // tobj folds a failed MTL into a bare error code: keep ours, with its line.
    let mtl_error = RefCell::new(None);
    let libraries = RefCell::new(Library::default());
    let mut reader = LineCounter::new(text.as_bytes());
    let (models, materials) = tobj::load_obj_buf(&mut reader, &options, |mtl| match mtl_source {
        None => Ok((Vec::new(), Default::default())),
        Some(source) => read_mtl(&directory.join(mtl), source, &mtl_error, &libraries),
    })
    .map_err(|e| tobj_error(path, e, reader.line()))?;
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    let materials = materials.map_err(|e| LoadError::file(path, format!("mtllib: {e}")))?;
    let Library {
        material_lines,
        warnings: mtl_warnings,
    } = libraries.into_inner();
    let mut warnings = scan.warnings;
    warnings.extend(mtl_warnings);
    if mtl_source.is_some() {
        for (name, line) in &scan.usemtl {
            if !materials.iter().any(|m| &m.name == name) {
                warnings.push(format!(
                    "{}:{line}: usemtl \"{name}\" names no material of the mtllib files: \
                     the default diffuse 0.5 is used",
                    path.display()
                ));
            }
        }
    }

    let meshes = models
        .into_iter()
        .map(|model| {
            let mesh = convert(&model.mesh).ok_or_else(|| mixed_normals(path))?;
            let material = model.mesh.material_id.filter(|&m| m < materials.len());
            Ok(ObjMesh {
                name: model.name,
                mesh,
                material,
            })
        })
        .collect::<Result<_, _>>()?;
    Ok(ObjFile {
        meshes,
        materials,
        material_lines,
        warnings,
    })
}

/// What reading the MTL files gathered beside their materials.
#[derive(Default)]
struct Library {
    /// The file and `newmtl` line of each material, in order.
    material_lines: Vec<(PathBuf, u32)>,
    warnings: Vec<String>,
}

/// tobj's mesh as ours; `None` if only some vertices have normals.
fn convert(mesh: &tobj::Mesh) -> Option<TriangleMesh> {
    let to_vec3 = |xs: &[f32]| xs.chunks_exact(3).map(Vec3::from_slice).collect::<Vec<_>>();
    let positions = to_vec3(&mesh.positions);
    let normals = match to_vec3(&mesh.normals) {
        n if n.is_empty() => None,
        n if n.len() == positions.len() => {
            Some(n.into_iter().map(Vec3::normalize_or_zero).collect())
        }
        _ => return None,
    };
    let indices = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    Some(TriangleMesh {
        positions,
        normals,
        indices,
    })
}

/// What [`scan_obj_lines`] found that is legal but worth a warning.
struct ObjScan {
    warnings: Vec<String>,
    /// Every `usemtl` name, with its first line.
    usemtl: Vec<(String, u32)>,
}

/// Finds, with its line, what tobj accepts or mishandles: NaN or infinite
/// numbers in `v`/`vn` lines, `v` lines of another count than x y z [w] or
/// x y z r g b (tobj would call the rest a colour), and face indices outside
/// the vertices (an out-of-range relative index overflows inside tobj); and
/// warns about faces of fewer than three vertices, which tobj drops.
fn scan_obj_lines(path: &Path, text: &str) -> Result<ObjScan, LoadError> {
    const KINDS: [&str; 3] = ["v", "vt", "vn"];
    // Elements defined so far, and the largest absolute index with its line.
    let mut counts = [0usize; 3];
    let mut largest = [(0usize, 0u32); 3];
    let mut scan = ObjScan {
        warnings: Vec::new(),
        usemtl: Vec::new(),
    };
    let mut short_faces = Vec::new();
    for (number, line) in (1u32..).zip(text.lines()) {
        let fail = |message: String| LoadError::at_line(path, number, message);
        let mut words = line.split_whitespace();
        match words.next() {
            Some(kind @ ("v" | "vt" | "vn")) => {
                let values: Vec<&str> = words.collect();
                if kind != "vt"
                    && values
                        .iter()
                        .any(|w| w.parse::<f32>().is_ok_and(|x| !x.is_finite()))
                {
                    return Err(fail(format!("a NaN or infinite number in a '{kind}' line")));
                }
                if kind == "v" && ![3, 4, 6].contains(&values.len()) {
                    return Err(fail(format!(
                        "a 'v' line with {} numbers (x y z, x y z w or x y z r g b)",
                        values.len()
                    )));
                }
                counts[KINDS.iter().position(|k| *k == kind).unwrap_or(0)] += 1;
            }
            Some(kind @ ("f" | "l" | "p")) => {
                let vertices: Vec<&str> = words.collect();
                if kind == "f" && vertices.len() < 3 {
                    short_faces.push(number);
                }
                for vertex in vertices {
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
            Some("usemtl") => {
                let name = line.trim_start()["usemtl".len()..].trim().to_owned();
                if !scan.usemtl.iter().any(|(n, _)| *n == name) {
                    scan.usemtl.push((name, number));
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
    if let Some(first) = short_faces.first() {
        scan.warnings.push(format!(
            "{}:{first}: skipped {} face{} of fewer than 3 vertices",
            path.display(),
            short_faces.len(),
            if short_faces.len() == 1 { "" } else { "s" }
        ));
    }
    Ok(scan)
}

/// The statements of MTL files (Wavefront's and the common extensions).
const MTL_KEYS: [&str; 38] = [
    "newmtl",
    "Ka",
    "Kd",
    "Ks",
    "Ke",
    "Kt",
    "Ns",
    "Ni",
    "d",
    "Tr",
    "Tf",
    "illum",
    "sharpness",
    "map_Ka",
    "map_Kd",
    "map_Ks",
    "map_Ke",
    "map_Ns",
    "map_d",
    "map_Tr",
    "map_bump",
    "map_Bump",
    "bump",
    "disp",
    "decal",
    "refl",
    "norm",
    "Pr",
    "Pm",
    "Ps",
    "Pc",
    "Pcr",
    "aniso",
    "anisor",
    "map_Pr",
    "map_Pm",
    "map_Ps",
    "map_refl",
];

/// The MTL text tobj can read, or the line it would fail on: a colour with a
/// single number means grey (MTL's rule) but makes tobj panic, so it is
/// written out as three; none or two numbers, or a NaN or infinite number,
/// is an error. A line that is no MTL statement is left out, and the first
/// is named in a warning (added to `library`, with each `newmtl`'s line).
fn prepare_mtl(path: &Path, text: &str, library: &mut Library) -> Result<String, LoadError> {
    let text = crate::input::strip_bom(text);
    let mut out = String::with_capacity(text.len());
    let mut foreign: Vec<u32> = Vec::new();
    for (number, line) in (1u32..).zip(text.lines()) {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first() {
            None => {}
            Some(key) if key.starts_with('#') => {}
            Some(key) if !MTL_KEYS.contains(key) => {
                foreign.push(number);
                out.push('\n');
                continue;
            }
            Some(&"newmtl") => library.material_lines.push((path.to_owned(), number)),
            Some(_) => {}
        }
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
    if let Some(first) = foreign.first() {
        library.warnings.push(format!(
            "{}:{first}: {} line{} that {} no MTL statement{}, skipped",
            path.display(),
            foreign.len(),
            if foreign.len() == 1 { "" } else { "s" },
            if foreign.len() == 1 { "is" } else { "are" },
            if foreign.len() == 1 { "" } else { "s" },
        ));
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

/// Reads an MTL file from `source`; on failure, `error` gets the first error
/// in full; `library` gets its materials' lines and its warnings.
fn read_mtl(
    path: &Path,
    source: MtlSource,
    error: &RefCell<Option<LoadError>>,
    library: &RefCell<Library>,
) -> tobj::MTLLoadResult {
    let stash = |e: LoadError| {
        error.borrow_mut().get_or_insert(e);
        tobj::LoadError::MaterialParseError
    };
    let text = source(path)
        .and_then(|text| prepare_mtl(path, &text, &mut library.borrow_mut()))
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
