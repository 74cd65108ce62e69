//! Stanford PLY meshes (ASCII, binary little and big endian) through `ply-rs-bw`.
//!
//! Reads the `vertex` element's `x y z` and, if present, `nx ny nz` and the
//! texture coordinates `u v` (or `s t`, `texture_u texture_v`, `texture_s
//! texture_t`, as Mitsuba; v flipped to 1 − v, as Mitsuba does), and the
//! `face` element's `vertex_indices` (or `vertex_index`) lists; polygons are
//! triangulated as fans around their first vertex. Other properties and
//! elements are ignored. Degenerate triangles are kept for
//! [`super::validate::validate_and_clean`] to count.

use std::io::{BufRead, BufReader};
use std::path::Path;

use glam::{Vec2, Vec3};
use ply_rs_bw::parser::{ParseError, Parser, Reader};
use ply_rs_bw::ply::{Property, PropertyAccess, PropertyAccessResult};

use super::error::LoadError;
use crate::shape::TriangleMesh;

/// The most vertices a mesh may declare: indices are `u32`.
pub const MAX_VERTICES: usize = u32::MAX as usize;

/// The vertex properties read: position, normal, texture coordinates.
const VERTEX_KEYS: [&str; 8] = ["x", "y", "z", "nx", "ny", "nz", "u", "v"];

/// The other names of the texture coordinates `u` and `v`.
const UV_ALIASES: [(&str, usize); 6] = [
    ("s", 6),
    ("t", 7),
    ("texture_u", 6),
    ("texture_v", 7),
    ("texture_s", 6),
    ("texture_t", 7),
];

/// What a mesh needs of one PLY element (a vertex or a face); the parser
/// drops every other property instead of storing it.
#[derive(Default)]
struct Element {
    /// [`VERTEX_KEYS`] as numbers; `None` if absent or a list.
    values: [Option<f32>; 8],
    /// `vertex_indices` (or `vertex_index`); `None` inside if not a list of
    /// non-negative integers.
    indices: Option<Option<Vec<u32>>>,
}

impl PropertyAccess for Element {
    fn new() -> Self {
        Self::default()
    }

    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        let key = VERTEX_KEYS.iter().position(|&key| key == name).or_else(|| {
            UV_ALIASES
                .iter()
                .find(|(alias, _)| *alias == name)
                .map(|&(_, k)| k)
        });
        if let Some(k) = key {
            self.values[k] = property.to_f32_lossy();
        } else if name == "vertex_indices" || name == "vertex_index" {
            self.indices = Some(property.to_u32_list());
        } else {
            return PropertyAccessResult::Ignored;
        }
        PropertyAccessResult::Set
    }
}

/// Reads a PLY file as a triangle mesh in the file's coordinates.
pub fn load(path: &Path) -> Result<TriangleMesh, LoadError> {
    let file = crate::input::open(path, crate::input::MAX_LARGE_FILE_BYTES)
        .map_err(|e| LoadError::file(path, format!("cannot read: {e}")))?;
    parse(BufReader::new(file), path)
}

/// Reads the PLY bytes of `reader` as a triangle mesh; `path` names them in errors.
pub fn parse(reader: impl BufRead, path: &Path) -> Result<TriangleMesh, LoadError> {
    let invalid = |e: ParseError| match e.line() {
        Some(line) => LoadError::at_line(path, line as u32, format!("invalid PLY: {e}")),
        None => LoadError::file(path, format!("invalid PLY: {e}")),
    };
    let fail = |message: String| LoadError::file(path, message);
    let parser = Parser::<Element>::new();
    let mut reader = Reader::new(reader);
    let header = parser.read_header(&mut reader).map_err(invalid)?;
    // The counts are checked before any element is read: a binary element
    // without properties takes no bytes, so a forged count would otherwise
    // fill memory, and 32-bit indices cannot reach past u32::MAX vertices.
    for (name, element) in &header.elements {
        if element.properties.is_empty() && element.count > 0 {
            return Err(fail(format!(
                "element '{name}' declares {} items but has no properties",
                element.count
            )));
        }
    }
    if let Some(vertex) = header.elements.get("vertex")
        && vertex.count > MAX_VERTICES
    {
        return Err(fail(format!(
            "declares {} vertices, more than the {MAX_VERTICES} that 32-bit indices reach",
            vertex.count
        )));
    }
    let payload = parser.read_payload(&mut reader, &header).map_err(invalid)?;
    let element = |name: &str| {
        payload
            .get(name)
            .ok_or_else(|| fail(format!("has no '{name}' element")))
    };

    let vertices = element("vertex")?;
    let has = |key: &str| {
        header
            .elements
            .get("vertex")
            .is_some_and(|e| e.properties.contains_key(key))
    };
    let with_normals = match VERTEX_KEYS[3..6].iter().filter(|k| has(k)).count() {
        0 => false,
        3 => true,
        _ => return Err(fail("vertex normals need all of nx, ny and nz".into())),
    };
    // Vertex `i`'s values `first..first + 3` as a finite vector.
    let vec3 = |i: usize, v: &Element, first: usize| {
        let mut p = [0.0; 3];
        for (k, slot) in (first..).zip(&mut p) {
            *slot = v.values[k]
                .ok_or_else(|| fail(format!("vertex {i} has no number '{}'", VERTEX_KEYS[k])))?;
        }
        let p = Vec3::from(p);
        if p.is_finite() {
            Ok(p)
        } else {
            Err(fail(format!(
                "vertex {i}: {} {p} is not finite",
                if first == 0 { "position" } else { "normal" }
            )))
        }
    };
    let positions = (0..)
        .zip(vertices)
        .map(|(i, v)| vec3(i, v, 0))
        .collect::<Result<Vec<_>, _>>()?;
    let normals = if with_normals {
        let normals = (0..).zip(vertices).map(|(i, v)| vec3(i, v, 3));
        Some(
            normals
                .map(|n| n.map(Vec3::normalize_or_zero))
                .collect::<Result<_, _>>()?,
        )
    } else {
        None
    };

    let uv_names = |k: usize| {
        std::iter::once(VERTEX_KEYS[k])
            .chain(UV_ALIASES.iter().filter(|a| a.1 == k).map(|a| a.0))
            .any(has)
    };
    let uvs = match (uv_names(6), uv_names(7)) {
        (false, false) => None,
        (true, true) => Some(
            (0..)
                .zip(vertices)
                .map(|(i, v)| match (v.values[6], v.values[7]) {
                    (Some(u), Some(w)) if u.is_finite() && w.is_finite() => {
                        Ok(Vec2::new(u, 1.0 - w))
                    }
                    _ => Err(fail(format!(
                        "vertex {i}: its texture coordinates are not two finite numbers"
                    ))),
                })
                .collect::<Result<Vec<_>, _>>()?,
        ),
        _ => return Err(fail("texture coordinates need both u and v".into())),
    };

    let mut indices = Vec::new();
    for (f, face) in element("face")?.iter().enumerate() {
        let list = face
            .indices
            .as_ref()
            .ok_or_else(|| fail(format!("face {f} has no vertex_indices list")))?
            .as_ref()
            .ok_or_else(|| {
                fail(format!(
                    "face {f}: vertex_indices is not a list of non-negative integers"
                ))
            })?;
        if list.len() < 3 {
            return Err(fail(format!(
                "face {f} has {} vertices (at least 3 needed)",
                list.len()
            )));
        }
        if let Some(&i) = list.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(fail(format!(
                "face {f} refers to vertex {i} but there are {} vertices",
                positions.len()
            )));
        }
        indices.extend(list[1..].windows(2).map(|w| [list[0], w[0], w[1]]));
    }
    Ok(TriangleMesh {
        positions,
        normals,
        uvs,
        indices,
    })
}
