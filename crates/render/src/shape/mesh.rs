//! Triangle meshes: shared vertices with optional per-vertex shading
//! normals and texture coordinates, as loaders read them (OBJ, PLY, a
//! tessellated cube). At render time a mesh is its list of [`Triangle`]s,
//! the normals and uvs kept beside them.

use glam::{Vec2, Vec3};

use super::Triangle;

/// A triangle mesh in world space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals, if the file has them (same length as positions).
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex texture coordinates, if the file has them (same length as
    /// positions), with v flipped to 1 − v as Mitsuba flips OBJ's and PLY's
    /// (`flip_tex_coords`, default on): image row 0, at v = 0, is the top.
    pub uvs: Option<Vec<Vec2>>,
    /// Vertex indices, counter-clockwise = front.
    pub indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// The triangle of face `face` (its indices must be in range).
    #[inline]
    pub fn triangle(&self, face: usize) -> Triangle {
        let [p0, p1, p2] = self.indices[face].map(|i| self.positions[i as usize]);
        Triangle::new(p0, p1, p2)
    }

    /// The shading normals of face `face`'s vertices, if the mesh has them.
    #[inline]
    pub fn vertex_normals(&self, face: usize) -> Option<[Vec3; 3]> {
        let normals = self.normals.as_ref()?;
        Some(self.indices[face].map(|i| normals[i as usize]))
    }

    /// The texture coordinates of face `face`'s vertices, if the mesh has them.
    #[inline]
    pub fn vertex_uvs(&self, face: usize) -> Option<[Vec2; 3]> {
        let uvs = self.uvs.as_ref()?;
        Some(self.indices[face].map(|i| uvs[i as usize]))
    }
}
