//! Mitsuba's `serialized` meshes: a file of one or more zlib-compressed
//! triangle meshes (format versions 3 and 4), as Mitsuba 3.9.1 reads them.
//!
//! Little-endian throughout: the header `u16 0x041C`, `u16 version`, then a
//! zlib stream holding `u32 flags` (normals 0x1, texture coordinates 0x2,
//! colours 0x8, double precision 0x2000), in version 4 a NUL-terminated name,
//! `u64` vertex and face counts, the positions, normals, uvs and colours
//! (f32 or f64, each per vertex), and `u32` vertex indices per face. Several
//! meshes are concatenated, each with its header, and the file ends with the
//! offset of each (`u64`, `u32` in version 3) and their count (`u32`); mesh 0
//! starts the file. Colours are skipped; texture coordinates are read and
//! checked but not kept (no texture is sampled yet). The counts are checked
//! against the bytes the stream holds as it is read, so that a forged count
//! cannot fill memory.

use std::io::Read;
use std::path::Path;

use flate2::read::ZlibDecoder;
use glam::{Vec2, Vec3};

use super::error::LoadError;
use crate::shape::TriangleMesh;

/// The first two bytes of every mesh.
const MAGIC: u16 = 0x041c;
const HAS_NORMALS: u32 = 0x0001;
const HAS_TEXCOORDS: u32 = 0x0002;
const HAS_COLORS: u32 = 0x0008;
const DOUBLE_PRECISION: u32 = 0x2000;
/// Values read per chunk: memory grows with the data actually present.
const CHUNK: usize = 1 << 16;

/// Reads mesh `shape_index` of the serialized file `path`.
pub fn load(path: &Path, shape_index: u32) -> Result<TriangleMesh, LoadError> {
    let bytes = crate::input::read_bytes(path, crate::input::MAX_LARGE_FILE_BYTES)
        .map_err(|e| LoadError::file(path, format!("cannot read: {e}")))?;
    parse(&bytes, shape_index, path)
}

/// Reads mesh `shape_index` of the serialized bytes `bytes`; `path` names
/// them in errors.
pub fn parse(bytes: &[u8], shape_index: u32, path: &Path) -> Result<TriangleMesh, LoadError> {
    let fail = |message: String| LoadError::file(path, message);
    let u16_at = |at: usize| {
        bytes
            .get(at..at + 2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
    };
    let u32_at = |at: usize| {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")))
    };
    let (Some(MAGIC), Some(version)) = (u16_at(0), u16_at(2)) else {
        return Err(fail(
            "is not a Mitsuba serialized mesh (no 0x041C header)".into(),
        ));
    };
    if version != 3 && version != 4 {
        return Err(fail(format!(
            "serialized format version {version} is not supported (3 or 4)"
        )));
    }
    let start = if shape_index == 0 {
        0
    } else {
        let count = bytes
            .len()
            .checked_sub(4)
            .and_then(u32_at)
            .ok_or_else(|| fail("has no table of meshes at its end".into()))?;
        if shape_index >= count {
            return Err(fail(format!(
                "shape_index {shape_index} is out of range: the file holds {count} meshes"
            )));
        }
        let back = u64::from(count - shape_index);
        let entry = if version == 4 {
            back * 8 + 4
        } else {
            (back + 1) * 4
        };
        let at = (bytes.len() as u64)
            .checked_sub(entry)
            .ok_or_else(|| fail("its table of meshes is truncated".into()))?
            as usize;
        let offset = if version == 4 {
            bytes
                .get(at..at + 8)
                .map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes")))
        } else {
            u32_at(at).map(u64::from)
        };
        match offset {
            Some(offset) if offset.saturating_add(4) <= bytes.len() as u64 => offset as usize,
            _ => {
                return Err(fail(format!(
                    "mesh {shape_index} starts past the end of the file"
                )));
            }
        }
    };
    if u16_at(start) != Some(MAGIC) {
        return Err(fail(format!("mesh {shape_index} has no 0x041C header")));
    }
    let mut stream = Stream {
        inner: ZlibDecoder::new(&bytes[start + 4..]),
        path,
        shape_index,
    };
    stream.mesh(version)
}

/// The decompressed body of one mesh.
struct Stream<'a, R> {
    inner: R,
    path: &'a Path,
    shape_index: u32,
}

impl<R: Read> Stream<'_, R> {
    fn fail(&self, message: impl std::fmt::Display) -> LoadError {
        LoadError::file(self.path, format!("mesh {}: {message}", self.shape_index))
    }

    fn bytes<const N: usize>(&mut self) -> Result<[u8; N], LoadError> {
        let mut buffer = [0; N];
        self.inner
            .read_exact(&mut buffer)
            .map_err(|e| self.fail(format!("the compressed data ends early ({e})")))?;
        Ok(buffer)
    }

    /// `count` values of `width` bytes each, decoded by `decode`, read in
    /// chunks so that a count larger than the data fails before it allocates.
    fn values<T>(
        &mut self,
        count: u64,
        width: usize,
        decode: impl Fn(&[u8]) -> T,
    ) -> Result<Vec<T>, LoadError> {
        let count = usize::try_from(count).map_err(|_| self.fail("too many values"))?;
        let mut out = Vec::with_capacity(count.min(CHUNK));
        let mut buffer = vec![0u8; CHUNK.min(count.max(1)) * width];
        let mut left = count;
        while left > 0 {
            let n = left.min(CHUNK);
            let chunk = &mut buffer[..n * width];
            self.inner
                .read_exact(chunk)
                .map_err(|e| self.fail(format!("the compressed data ends early ({e})")))?;
            out.extend(chunk.chunks_exact(width).map(&decode));
            left -= n;
        }
        Ok(out)
    }

    /// `count` · 3 floats (f32 or f64) as vectors.
    fn vectors(&mut self, count: u64, double: bool) -> Result<Vec<Vec3>, LoadError> {
        let scalars = self.scalars(count.saturating_mul(3), double)?;
        Ok(scalars.chunks_exact(3).map(Vec3::from_slice).collect())
    }

    fn scalars(&mut self, count: u64, double: bool) -> Result<Vec<f32>, LoadError> {
        if double {
            self.values(count, 8, |b| {
                f64::from_le_bytes(b.try_into().expect("8 bytes")) as f32
            })
        } else {
            self.values(count, 4, |b| {
                f32::from_le_bytes(b.try_into().expect("4 bytes"))
            })
        }
    }

    fn mesh(&mut self, version: u16) -> Result<TriangleMesh, LoadError> {
        let flags = u32::from_le_bytes(self.bytes()?);
        if version == 4 {
            // The mesh's name, NUL-terminated (at most 64 KiB here).
            let mut length = 0;
            while self.bytes::<1>()?[0] != 0 {
                length += 1;
                if length > 1 << 16 {
                    return Err(self.fail("its name does not end"));
                }
            }
        }
        let vertices = u64::from_le_bytes(self.bytes()?);
        let faces = u64::from_le_bytes(self.bytes()?);
        if vertices > u64::from(u32::MAX) {
            return Err(self.fail(format!(
                "declares {vertices} vertices, more than 32-bit indices reach"
            )));
        }
        let double = flags & DOUBLE_PRECISION != 0;
        let positions = self.vectors(vertices, double)?;
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(self.fail(format!("vertex {i} ({}) is not finite", positions[i])));
        }
        let normals = if flags & HAS_NORMALS != 0 {
            let normals = self.vectors(vertices, double)?;
            Some(normals.into_iter().map(Vec3::normalize_or_zero).collect())
        } else {
            None
        };
        // Stored as Mitsuba holds them (no v flip, unlike OBJ and PLY).
        let uvs = if flags & HAS_TEXCOORDS != 0 {
            let uv = self.scalars(vertices.saturating_mul(2), double)?;
            Some(uv.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect())
        } else {
            None
        };
        if flags & HAS_COLORS != 0 {
            self.scalars(vertices.saturating_mul(3), double)?;
        }
        let corners = self.values(faces.saturating_mul(3), 4, |b| {
            u32::from_le_bytes(b.try_into().expect("4 bytes"))
        })?;
        if let Some(i) = corners.iter().position(|&c| u64::from(c) >= vertices) {
            return Err(self.fail(format!(
                "face {} refers to vertex {} of {vertices}",
                i / 3,
                corners[i]
            )));
        }
        Ok(TriangleMesh {
            positions,
            normals,
            uvs,
            indices: corners
                .chunks_exact(3)
                .map(|t| [t[0], t[1], t[2]])
                .collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::Compression;
    use flate2::write::ZlibEncoder;
    use std::io::Write;

    /// A mesh to write: positions, normals if any, faces.
    type Part = (Vec<Vec3>, Option<Vec<Vec3>>, Vec<[u32; 3]>);

    /// A serialized file of `meshes` (positions, normals?, faces), version 4
    /// or 3, single or double precision.
    fn write(meshes: &[Part], version: u16, double: bool) -> Vec<u8> {
        let mut file = Vec::new();
        let mut offsets = Vec::new();
        for (positions, normals, faces) in meshes {
            offsets.push(file.len() as u64);
            file.extend(MAGIC.to_le_bytes());
            file.extend(version.to_le_bytes());
            let mut body = Vec::new();
            let flags = (u32::from(normals.is_some()) * HAS_NORMALS)
                | HAS_TEXCOORDS
                | if double { DOUBLE_PRECISION } else { 0 };
            body.extend(flags.to_le_bytes());
            if version == 4 {
                body.extend(b"mesh\0");
            }
            body.extend((positions.len() as u64).to_le_bytes());
            body.extend((faces.len() as u64).to_le_bytes());
            let mut put = |v: f32| {
                if double {
                    body.extend(f64::from(v).to_le_bytes());
                } else {
                    body.extend(v.to_le_bytes());
                }
            };
            for p in positions {
                p.to_array().into_iter().for_each(&mut put);
            }
            for n in normals.iter().flatten() {
                n.to_array().into_iter().for_each(&mut put);
            }
            for i in 0..positions.len() {
                put(i as f32 * 0.25);
                put(0.5);
            }
            for f in faces {
                f.iter().for_each(|i| body.extend(i.to_le_bytes()));
            }
            let mut encoder = ZlibEncoder::new(Vec::new(), Compression::default());
            encoder.write_all(&body).unwrap();
            file.extend(encoder.finish().unwrap());
        }
        for offset in &offsets {
            if version == 4 {
                file.extend(offset.to_le_bytes());
            } else {
                file.extend((*offset as u32).to_le_bytes());
            }
        }
        file.extend((offsets.len() as u32).to_le_bytes());
        file
    }

    fn quad(z: f32) -> Part {
        let positions = vec![
            Vec3::new(0.0, 0.0, z),
            Vec3::new(1.0, 0.0, z),
            Vec3::new(1.0, 1.0, z),
            Vec3::new(0.0, 1.0, z),
        ];
        (
            positions,
            Some(vec![Vec3::new(0.0, 0.0, 2.0); 4]),
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn reads_every_mesh_of_both_versions_and_precisions() {
        for version in [3, 4] {
            for double in [false, true] {
                let mut second = quad(2.0);
                second.1 = None;
                let bytes = write(&[quad(1.0), second, quad(3.0)], version, double);
                for (index, z) in [(0, 1.0), (1, 2.0), (2, 3.0)] {
                    let mesh = parse(&bytes, index, Path::new("t.serialized")).unwrap();
                    assert_eq!(
                        mesh.positions[2],
                        Vec3::new(1.0, 1.0, z),
                        "v{version} {double}"
                    );
                    assert_eq!(mesh.indices, vec![[0, 1, 2], [0, 2, 3]]);
                    // The uvs as written (i/4, 1/2), not flipped.
                    let uvs = mesh.uvs.as_ref().expect("texture coordinates");
                    assert_eq!(uvs[3], glam::Vec2::new(0.75, 0.5), "v{version} {double}");
                    assert_eq!(mesh.normals.is_some(), index != 1);
                    if let Some(normals) = mesh.normals {
                        assert_eq!(normals[0], Vec3::Z);
                    }
                }
                let err = parse(&bytes, 3, Path::new("t.serialized")).unwrap_err();
                assert!(err.message.contains("out of range"), "{err}");
            }
        }
    }

    #[test]
    fn damaged_files_are_errors() {
        let bytes = write(&[quad(1.0)], 4, false);
        let path = Path::new("t.serialized");
        for cut in [0, 3, 10, 40, bytes.len() - 20] {
            assert!(parse(&bytes[..cut], 0, path).is_err(), "cut at {cut}");
        }
        let mut wrong = bytes.clone();
        wrong[2] = 9;
        assert!(
            parse(&wrong, 0, path)
                .unwrap_err()
                .message
                .contains("version 9")
        );
        // A face pointing past the vertices.
        let mut bad = quad(1.0);
        bad.2[1] = [0, 2, 4];
        let err = parse(&write(&[bad], 4, false), 0, path).unwrap_err();
        assert!(err.message.contains("vertex 4 of 4"), "{err}");
    }
}
