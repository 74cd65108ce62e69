//! Triangle meshes: shared vertices with optional per-vertex shading
//! normals, as loaders read them (OBJ, PLY, a tessellated cube). At render
//! time a mesh is its list of [`Triangle`]s, the normals kept beside them.

use glam::Vec3;

use super::{Parallelogram, Triangle};

/// A triangle mesh in world space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex shading normals, if the file has them (same length as positions).
    pub normals: Option<Vec<Vec3>>,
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

    /// The parallelogram a mesh of two triangles covers exactly, if it does:
    /// a quad exported as two triangles (OBJ, PLY), so that a lamp made of
    /// one is sampled as one light — by the spherical rectangle under solid
    /// angle sampling, with no seam along its diagonal. The two faces must
    /// share one edge (by position), face the same way, and have their other
    /// two vertices opposite across it (c + d = a + b, to 10⁻⁵ of the size).
    pub fn as_parallelogram(&self) -> Option<Parallelogram> {
        if self.indices.len() != 2 {
            return None;
        }
        let [first, second] = [self.triangle(0), self.triangle(1)];
        let shared: Vec<Vec3> = first
            .vertices
            .into_iter()
            .filter(|v| second.vertices.contains(v))
            .collect();
        let [a, b] = shared[..] else {
            return None;
        };
        let lone = |t: &Triangle| t.vertices.into_iter().find(|v| *v != a && *v != b);
        let (c, d) = (lone(&first)?, lone(&second)?);
        let normal =
            (first.vertices[1] - first.vertices[0]).cross(first.vertices[2] - first.vertices[0]);
        let other = (second.vertices[1] - second.vertices[0])
            .cross(second.vertices[2] - second.vertices[0]);
        let size = (a - b).length().max((c - d).length());
        if normal.dot(other) <= 0.0 || (c + d - a - b).length() > 1e-5 * size {
            return None;
        }
        // Corners a, c, b, d in turn: a + (c − a) + (d − a) = b.
        let (u, v) = (c - a, d - a);
        let (edge_u, edge_v) = if u.cross(v).dot(normal) > 0.0 {
            (u, v)
        } else {
            (v, u)
        };
        Some(Parallelogram {
            corner: a,
            edge_u,
            edge_v,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(positions: &[[f32; 3]], indices: &[[u32; 3]]) -> TriangleMesh {
        TriangleMesh {
            positions: positions.iter().map(|&p| Vec3::from(p)).collect(),
            normals: None,
            indices: indices.to_vec(),
        }
    }

    const SQUARE: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];

    #[test]
    fn a_quad_of_two_triangles_is_its_parallelogram_facing_as_they_do() {
        for (indices, z) in [
            ([[0, 1, 2], [0, 2, 3]], 1.0),
            ([[0, 2, 1], [0, 3, 2]], -1.0),
        ] {
            let quad = mesh(&SQUARE, &indices)
                .as_parallelogram()
                .expect("a parallelogram");
            assert_eq!(quad.normal(), Vec3::new(0.0, 0.0, z));
            assert_eq!(quad.edge_u.cross(quad.edge_v).length(), 2.0);
            let far = quad.corner + quad.edge_u + quad.edge_v;
            let mut corners = [
                quad.corner,
                quad.corner + quad.edge_u,
                far,
                quad.corner + quad.edge_v,
            ];
            corners.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
            let mut square = SQUARE.map(Vec3::from);
            square.sort_by(|a, b| a.to_array().partial_cmp(&b.to_array()).unwrap());
            assert_eq!(corners, square);
        }
        // Each face with its own copies of the vertices, as exporters write them.
        let split = [
            SQUARE[0], SQUARE[1], SQUARE[2], SQUARE[0], SQUARE[2], SQUARE[3],
        ];
        assert!(
            mesh(&split, &[[0, 1, 2], [3, 4, 5]])
                .as_parallelogram()
                .is_some()
        );
    }

    #[test]
    fn other_pairs_of_triangles_are_not_parallelograms() {
        let kite = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [0.0, 3.0, 0.0],
        ];
        let folded = [
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [0.0, 1.0, 0.5],
        ];
        let cases = [
            mesh(&kite, &[[0, 1, 2], [0, 2, 3]]),
            mesh(&folded, &[[0, 1, 2], [0, 2, 3]]),
            // Facing opposite ways.
            mesh(&SQUARE, &[[0, 1, 2], [0, 3, 2]]),
            // Overlapping, on one side of their shared edge.
            mesh(&SQUARE, &[[0, 1, 2], [0, 1, 3]]),
            // No shared edge.
            mesh(
                &[
                    SQUARE[0],
                    SQUARE[1],
                    SQUARE[2],
                    [5.0, 0.0, 0.0],
                    [6.0, 0.0, 0.0],
                    [6.0, 1.0, 0.0],
                ],
                &[[0, 1, 2], [3, 4, 5]],
            ),
            mesh(&SQUARE, &[[0, 1, 2]]),
            mesh(&SQUARE, &[[0, 1, 2], [0, 2, 3], [1, 2, 3]]),
        ];
        for (i, case) in cases.iter().enumerate() {
            assert_eq!(case.as_parallelogram(), None, "case {i}");
        }
    }
}
