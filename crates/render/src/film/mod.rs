//! The film: per-pixel sums of each pixel's own samples, from which a render
//! reports each pixel's mean and the variance of that mean. Reconstruction
//! filters other than the box draw a pixel's samples around its centre by
//! importance sampling ([`filter`]), so that each sample still belongs to one
//! pixel and everything below holds for every filter.
//!
//! Each pixel holds, per channel, Σx and Σx² as exact fixed-point integers and
//! the count n of its samples. Mean = Σx / n; variance of the mean = s² / n
//! with s² = (Σx² − (Σx)² / n) / (n − 1), clamped at 0 (DESIGN §1), both
//! converted to f64 only when read. A sample with a NaN or infinite component,
//! or one beyond ±[`MAX_SAMPLE`], never reaches the sums: the tile rejects it
//! and counts it, and it does not count towards n.
//!
//! The sums are exact fixed-point integers ([`fixed_point`]: the scalings,
//! their quanta and the bounds that keep them from overflowing).
//!
//! # Determinism contract
//!
//! Integer addition is associative and commutative, so a pixel's sums are the
//! exact sums of its accepted samples, whatever their grouping: a film is bit
//! for bit the same for any thread count, tile order, split into passes,
//! resume from a saved state ([`Film::to_bytes`]) or [`Film::merge`] of films
//! holding disjoint sets of samples — as long as each sample is added once.
//! (Sums wrap on overflow, which keeps even that case associative; the bound
//! above keeps it out of reach.)

use glam::{DVec3, Vec3};
use rayon::prelude::*;

pub mod filter;
mod fixed_point;

use fixed_point::{fixed_point, real};

use crate::hash;
use crate::image_io::Image;

/// The largest accepted |x| of a sample component, 2^24.
pub const MAX_SAMPLE: f32 = 16_777_216.0;
/// Σx holds round(x · 2^SUM_SHIFT).
pub const SUM_SHIFT: i32 = 64;
/// Σx² holds round(x² · 2^SQUARE_SHIFT).
pub const SQUARE_SHIFT: i32 = 40;

/// The f32 bits of [`MAX_SAMPLE`]: a component is accepted iff its bits with
/// the sign cleared are at most these (NaN's and ±∞'s are above).
const MAX_SAMPLE_BITS: u32 = 0x4b80_0000;
/// Marks the branch that calls it as rare (`std::hint::cold_path`, stable
/// only past this crate's MSRV): a call to a cold function is one, and this
/// one compiles to nothing.
#[cold]
#[inline(always)]
fn cold_path() {}

/// One pixel's running sums, in the fixed point of the module documentation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PixelStats {
    /// Σ round(x · 2^64) per channel.
    pub sum: [i128; 3],
    /// Σ round(x² · 2^40) per channel.
    pub sum_sq: [i128; 3],
    /// Number of accepted samples n.
    pub count: u64,
}

impl PixelStats {
    /// Adds a sample given as its components' f32 bits (each component
    /// within ±[`MAX_SAMPLE`]).
    #[inline(always)]
    fn add(&mut self, bits: [u32; 3]) {
        for (c, bits) in bits.into_iter().enumerate() {
            let (x, square) = fixed_point(bits);
            self.sum[c] = self.sum[c].wrapping_add(x);
            self.sum_sq[c] = self.sum_sq[c].wrapping_add(square);
        }
        self.count = self.count.wrapping_add(1);
    }

    /// Adds the sample `rgb` unless a component is NaN, infinite or beyond
    /// ±[`MAX_SAMPLE`]; returns whether it did.
    #[inline(always)]
    fn add_sample(&mut self, rgb: Vec3) -> bool {
        let bits = rgb.to_array().map(f32::to_bits);
        // With the sign cleared, NaN and ±∞ have larger bits than any finite value.
        let largest = bits.map(|b| b & 0x7fff_ffff).into_iter().max().unwrap_or(0);
        if largest > MAX_SAMPLE_BITS {
            // Rejections are rare: the hot side falls through.
            cold_path();
            return false;
        }
        if largest == 0 {
            // A black sample (often a shadowed one) adds only to the count.
            self.count = self.count.wrapping_add(1);
        } else {
            self.add(bits);
        }
        true
    }

    /// Adds another set of samples' sums and count (exact, in any order).
    pub fn merge(&mut self, other: &PixelStats) {
        for c in 0..3 {
            self.sum[c] = self.sum[c].wrapping_add(other.sum[c]);
            self.sum_sq[c] = self.sum_sq[c].wrapping_add(other.sum_sq[c]);
        }
        self.count = self.count.wrapping_add(other.count);
    }

    /// Σx per channel, in f64.
    pub fn sum(&self) -> DVec3 {
        DVec3::from_array(self.sum.map(|s| real(s, SUM_SHIFT)))
    }

    /// Σx² per channel, in f64.
    pub fn sum_of_squares(&self) -> DVec3 {
        DVec3::from_array(self.sum_sq.map(|s| real(s, SQUARE_SHIFT)))
    }

    /// The mean Σx / n, zero when n = 0.
    pub fn mean(&self) -> DVec3 {
        if self.count == 0 {
            DVec3::ZERO
        } else {
            self.sum() / self.count as f64
        }
    }

    /// The variance of the mean s² / n with s² = (Σx² − (Σx)²/n) / (n − 1)
    /// clamped at 0; zero when n < 2.
    pub fn variance_of_mean(&self) -> DVec3 {
        if self.count < 2 {
            return DVec3::ZERO;
        }
        let (n, sum) = (self.count as f64, self.sum());
        let s2 = (self.sum_of_squares() - sum * sum / n) / (n - 1.0);
        s2.max(DVec3::ZERO) / n
    }
}

/// A rectangle of pixels `[x0, x1) × [y0, y1)` in film coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TileRect {
    /// First column.
    pub x0: u32,
    /// First row.
    pub y0: u32,
    /// One past the last column.
    pub x1: u32,
    /// One past the last row.
    pub y1: u32,
}

impl TileRect {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.x1.saturating_sub(self.x0)
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.y1.saturating_sub(self.y0)
    }

    /// Number of pixels.
    pub fn pixel_count(&self) -> usize {
        self.width() as usize * self.height() as usize
    }

    /// Whether pixel `(x, y)` lies inside.
    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }
}

/// The sums of one tile in one pass, filled by one worker.
#[derive(Clone, Debug, PartialEq)]
pub struct FilmTile {
    rect: TileRect,
    pixels: Vec<PixelStats>,
    rejected: u64,
}

impl AsRef<FilmTile> for FilmTile {
    fn as_ref(&self) -> &FilmTile {
        self
    }
}

impl FilmTile {
    /// An empty tile covering `rect`.
    pub fn new(rect: TileRect) -> Self {
        Self {
            rect,
            pixels: vec![PixelStats::default(); rect.pixel_count()],
            rejected: 0,
        }
    }

    /// Empties the tile and moves it to `rect`, reusing its memory.
    pub fn reset(&mut self, rect: TileRect) {
        self.rect = rect;
        self.pixels.clear();
        self.pixels
            .resize(rect.pixel_count(), PixelStats::default());
        self.rejected = 0;
    }

    /// The pixels the tile covers.
    pub fn rect(&self) -> TileRect {
        self.rect
    }

    /// Adds a sample to pixel `(x, y)`, in film (global) coordinates. Returns
    /// false, and counts the sample as rejected, if a component is NaN,
    /// infinite or beyond ±[`MAX_SAMPLE`].
    ///
    /// # Panics
    /// If `(x, y)` lies outside the tile.
    pub fn add_sample(&mut self, x: u32, y: u32, rgb: Vec3) -> bool {
        if !self.rect.contains(x, y) {
            outside_tile(x, y, self.rect);
        }
        let (lx, ly) = ((x - self.rect.x0) as usize, (y - self.rect.y0) as usize);
        let accepted = self.pixels[ly * self.rect.width() as usize + lx].add_sample(rgb);
        self.rejected += u64::from(!accepted);
        accepted
    }

    /// Adds one sample to every pixel of the tile, `samples` in row-major
    /// order (top row first, each left to right), as [`Self::add_sample`]
    /// would one by one — without its coordinates to check and index by.
    ///
    /// # Panics
    /// If `samples` does not hold exactly one sample per pixel.
    pub fn add_samples(&mut self, samples: impl ExactSizeIterator<Item = Vec3>) {
        assert_eq!(samples.len(), self.pixels.len(), "one sample per pixel");
        let mut rejected = 0;
        for (pixel, rgb) in self.pixels.iter_mut().zip(samples) {
            rejected += u64::from(!pixel.add_sample(rgb));
        }
        self.rejected += rejected;
    }

    /// Samples rejected for a NaN, infinite or out-of-range component.
    pub fn rejected_samples(&self) -> u64 {
        self.rejected
    }
}

/// The panic of [`FilmTile::add_sample`] for a point outside the tile (out
/// of line: the hot path builds no message).
#[cold]
#[inline(never)]
fn outside_tile(x: u32, y: u32, rect: TileRect) -> ! {
    panic!("sample at ({x}, {y}) outside tile {rect:?}")
}

/// The raw state of a film: plain data for checkpoints and inspection.
#[derive(Clone, Debug, PartialEq)]
pub struct FilmState {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Per-pixel sums, row-major from the top row; `width × height` of them.
    pub pixels: Vec<PixelStats>,
    /// Samples rejected for a NaN, infinite or out-of-range component.
    pub rejected: u64,
}

/// Why two films cannot merge or a film state cannot be loaded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FilmError {
    /// The films' sizes differ.
    #[error("film sizes differ: {}×{} and {}×{}", .ours.0, .ours.1, .theirs.0, .theirs.1)]
    SizeMismatch {
        /// This film's width and height.
        ours: (u32, u32),
        /// The other film's width and height.
        theirs: (u32, u32),
    },
    /// The bytes do not start with the film state's magic number.
    #[error("not a film state: the magic number is missing")]
    NotAFilmState,
    /// The checksum does not match the contents.
    #[error("film state is corrupted or truncated (checksum mismatch)")]
    Corrupted,
    /// The film state was written by an incompatible version.
    #[error("film state version {found} is not supported (expected {FORMAT_VERSION})")]
    UnsupportedVersion {
        /// The version in the header.
        found: u32,
    },
    /// The state's size disagrees with its width and height (truncated file or bad data).
    #[error("film state has {found} {what}, expected {expected}")]
    WrongLength {
        /// "bytes" or "pixels".
        what: &'static str,
        /// The count the width and height require.
        expected: usize,
        /// The count found.
        found: usize,
    },
}

/// Magic number and version of [`Film::to_bytes`] (version 1 held f64 sums).
const MAGIC: &[u8; 8] = b"MCRFILM\0";
const FORMAT_VERSION: u32 = 2;
/// Magic, version, width, height, rejected.
const HEADER_BYTES: usize = 8 + 4 + 4 + 4 + 8;
/// Σx, Σx² (3 i128 each) and n (u64).
const PIXEL_BYTES: usize = 6 * 16 + 8;
/// The trailing checksum.
const CHECKSUM_BYTES: usize = 8;

/// `width × height`, saturated at `usize::MAX` (a length no state matches).
fn pixel_count(width: u32, height: u32) -> usize {
    (width as usize).saturating_mul(height as usize)
}

/// A film of `width` × `height` pixels (row 0 at the top).
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    state: FilmState,
}

impl Film {
    /// An empty film.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            state: FilmState {
                width,
                height,
                pixels: vec![PixelStats::default(); width as usize * height as usize],
                rejected: 0,
            },
        }
    }

    /// The film of a raw state, if its pixel count matches its size.
    pub fn from_state(state: FilmState) -> Result<Self, FilmError> {
        let expected = pixel_count(state.width, state.height);
        if state.pixels.len() != expected {
            return Err(FilmError::WrongLength {
                what: "pixels",
                expected,
                found: state.pixels.len(),
            });
        }
        Ok(Self { state })
    }

    /// The raw state.
    pub fn state(&self) -> &FilmState {
        &self.state
    }

    /// The raw state, consuming the film.
    pub fn into_state(self) -> FilmState {
        self.state
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.state.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.state.height
    }

    /// The tiles of at most `tile_size` × `tile_size` pixels that cover the
    /// film, in row-major order (edge tiles are smaller; a size of 0 counts as 1).
    pub fn tiles(&self, tile_size: u32) -> Vec<TileRect> {
        let size = tile_size.max(1);
        let (width, height) = (self.width(), self.height());
        (0..height)
            .step_by(size as usize)
            .flat_map(|y0| {
                (0..width).step_by(size as usize).map(move |x0| TileRect {
                    x0,
                    y0,
                    x1: x0.saturating_add(size).min(width),
                    y1: y0.saturating_add(size).min(height),
                })
            })
            .collect()
    }

    /// Adds a tile's sums and rejections to the film (exact: tiles and passes
    /// may merge in any order).
    ///
    /// # Panics
    /// If the tile does not lie inside the film.
    pub fn merge_tile(&mut self, tile: &FilmTile) {
        let rect = tile.rect;
        assert!(
            rect.x1 <= self.width() && rect.y1 <= self.height(),
            "tile {rect:?} outside a {}×{} film",
            self.width(),
            self.height()
        );
        let width = self.width() as usize;
        add_tile(&mut self.state.pixels, 0, width, tile);
        self.state.rejected = self.state.rejected.wrapping_add(tile.rejected);
    }

    /// Adds a whole pass: one tile for each of [`Film::tiles`]`(tile_size)`,
    /// in that order, merged in parallel over the bands of rows the rows of
    /// tiles cover (the same sums as [`Film::merge_tile`] of each).
    ///
    /// # Panics
    /// If `tiles` are not the film's tiles of `tile_size`.
    pub fn merge_pass<T: AsRef<FilmTile> + Sync>(&mut self, tile_size: u32, tiles: &[T]) {
        let size = tile_size.max(1) as usize;
        let (width, height) = (self.width() as usize, self.height() as usize);
        let per_row = width.div_ceil(size);
        assert_eq!(
            tiles.len(),
            per_row * height.div_ceil(size),
            "one tile per tile rect"
        );
        if tiles.is_empty() {
            return;
        }
        self.state
            .pixels
            .par_chunks_mut(size * width)
            .zip(tiles.par_chunks(per_row))
            .enumerate()
            .for_each(|(band, (pixels, row))| {
                for tile in row {
                    let rect = tile.as_ref().rect;
                    assert!(
                        rect.y0 as usize == band * size && rect.x1 as usize <= width,
                        "tile {rect:?} is not in band {band} of a {width}-wide film"
                    );
                    add_tile(pixels, band * size, width, tile.as_ref());
                }
            });
        for tile in tiles {
            self.state.rejected = self.state.rejected.wrapping_add(tile.as_ref().rejected);
        }
    }

    /// Adds another film's sums, counts and rejections (a render of other
    /// samples of the same pixels): exact, so merging films of disjoint sample
    /// sets in any grouping equals the single render of their union bit for bit.
    pub fn merge(&mut self, other: &Film) -> Result<(), FilmError> {
        if (self.width(), self.height()) != (other.width(), other.height()) {
            return Err(FilmError::SizeMismatch {
                ours: (self.width(), self.height()),
                theirs: (other.width(), other.height()),
            });
        }
        for (p, o) in self.state.pixels.iter_mut().zip(&other.state.pixels) {
            p.merge(o);
        }
        self.state.rejected = self.state.rejected.wrapping_add(other.state.rejected);
        Ok(())
    }

    /// The sums of pixel `(x, y)`.
    ///
    /// # Panics
    /// If `(x, y)` lies outside the film.
    pub fn pixel(&self, x: u32, y: u32) -> &PixelStats {
        assert!(
            x < self.width() && y < self.height(),
            "pixel ({x}, {y}) outside a {}×{} film",
            self.width(),
            self.height()
        );
        &self.state.pixels[y as usize * self.width() as usize + x as usize]
    }

    /// Each pixel's mean, zero where it has no sample.
    pub fn mean_image(&self) -> Image {
        self.image_of(PixelStats::mean)
    }

    /// Each pixel's variance of the mean s²/n, zero where it has under 2 samples.
    pub fn variance_of_mean_image(&self) -> Image {
        self.image_of(PixelStats::variance_of_mean)
    }

    fn image_of(&self, value: impl Fn(&PixelStats) -> DVec3) -> Image {
        let mut pixels = self.state.pixels.iter();
        Image::from_fn(self.width(), self.height(), |_, _| {
            pixels.next().map_or(Vec3::ZERO, |p| value(p).as_vec3())
        })
    }

    /// Accepted samples over all pixels.
    pub fn total_samples(&self) -> u64 {
        self.state.pixels.iter().map(|p| p.count).sum()
    }

    /// Samples rejected for a NaN, infinite or out-of-range component.
    pub fn rejected_samples(&self) -> u64 {
        self.state.rejected
    }

    /// The state as bytes: magic `MCRFILM\0`, version (u32), width, height
    /// (u32), rejected (u64), then per pixel Σx, Σx² (3 × i128 each, the
    /// fixed point of the module documentation) and n (u64), then the FNV-1a
    /// hash of everything before it (u64, [`hash::seal`]); all little-endian.
    /// 104 bytes per pixel.
    pub fn to_bytes(&self) -> Vec<u8> {
        let s = &self.state;
        let mut bytes =
            Vec::with_capacity(HEADER_BYTES + s.pixels.len() * PIXEL_BYTES + CHECKSUM_BYTES);
        bytes.extend_from_slice(MAGIC);
        for v in [FORMAT_VERSION, s.width, s.height] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        bytes.extend_from_slice(&s.rejected.to_le_bytes());
        for p in &s.pixels {
            for v in p.sum.iter().chain(&p.sum_sq) {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
            bytes.extend_from_slice(&p.count.to_le_bytes());
        }
        hash::seal(bytes)
    }

    /// The film of [`Film::to_bytes`]'s output. Checks, in order: the magic
    /// number, the version, the checksum, and the length against the size.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, FilmError> {
        if bytes.get(..MAGIC.len()) != Some(MAGIC) {
            return Err(FilmError::NotAFilmState);
        }
        let half = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
        if bytes.len() >= 12 && half(8) != FORMAT_VERSION {
            return Err(FilmError::UnsupportedVersion { found: half(8) });
        }
        let payload = hash::unseal(bytes).ok_or(FilmError::Corrupted)?;
        let wrong_length = |expected| FilmError::WrongLength {
            what: "bytes",
            expected,
            found: bytes.len(),
        };
        if payload.len() < HEADER_BYTES {
            return Err(wrong_length(HEADER_BYTES + CHECKSUM_BYTES));
        }
        let (width, height) = (half(12), half(16));
        let count = pixel_count(width, height);
        let expected = count
            .checked_mul(PIXEL_BYTES)
            .and_then(|n| n.checked_add(HEADER_BYTES))
            .unwrap_or(usize::MAX);
        if payload.len() != expected {
            return Err(wrong_length(expected.saturating_add(CHECKSUM_BYTES)));
        }
        let word = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"));
        let wide =
            |at: usize| i128::from_le_bytes(bytes[at..at + 16].try_into().expect("16 bytes"));
        let wide3 = |at: usize| [0, 16, 32].map(|o| wide(at + o));
        let pixels = (0..count)
            .map(|i| {
                let at = HEADER_BYTES + i * PIXEL_BYTES;
                PixelStats {
                    sum: wide3(at),
                    sum_sq: wide3(at + 48),
                    count: word(at + 96),
                }
            })
            .collect();
        Ok(Self {
            state: FilmState {
                width,
                height,
                pixels,
                rejected: word(20),
            },
        })
    }
}

/// Adds `tile`'s sums to `pixels`, the film's rows from `first_row` on, of
/// `width` pixels each.
///
/// # Panics
/// If the tile's rows lie outside `pixels`.
fn add_tile(pixels: &mut [PixelStats], first_row: usize, width: usize, tile: &FilmTile) {
    let rect = tile.rect;
    let tile_width = rect.width() as usize;
    if tile_width == 0 {
        return;
    }
    for (ly, row) in tile.pixels.chunks_exact(tile_width).enumerate() {
        let start = (rect.y0 as usize + ly - first_row) * width + rect.x0 as usize;
        for (p, t) in pixels[start..start + tile_width].iter_mut().zip(row) {
            p.merge(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition, in f64: x and x² are exact there (an f32's square has
    /// 48 significant bits), the scalings are powers of two, and the rounded
    /// value (≤ 2^88) converts to i128 exactly.
    fn reference(x: f32) -> (i128, i128) {
        let x = f64::from(x);
        let fixed = |v: f64, shift: i32| (v * 2f64.powi(shift)).round() as i128;
        (fixed(x, SUM_SHIFT), fixed(x * x, SQUARE_SHIFT))
    }

    /// Σx and Σx² of each channel of a one-pixel tile after one sample `rgb`.
    fn sums_of(rgb: Vec3) -> [(i128, i128); 3] {
        let mut tile = FilmTile::new(TileRect {
            x0: 0,
            y0: 0,
            x1: 1,
            y1: 1,
        });
        assert!(tile.add_sample(0, 0, rgb), "{rgb} rejected");
        let p = tile.pixels[0];
        [0, 1, 2].map(|c| (p.sum[c], p.sum_sq[c]))
    }

    #[test]
    fn black_samples_count_and_add_nothing() {
        let mut tile = FilmTile::new(TileRect {
            x0: 0,
            y0: 0,
            x1: 1,
            y1: 1,
        });
        for rgb in [Vec3::ZERO, -Vec3::ZERO, Vec3::new(0.0, -0.0, 0.0)] {
            assert!(tile.add_sample(0, 0, rgb));
        }
        assert_eq!(
            tile.pixels[0],
            PixelStats {
                count: 3,
                ..PixelStats::default()
            }
        );
    }

    #[test]
    fn integer_fixed_point_equals_the_f64_definition() {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            MAX_SAMPLE,
            -MAX_SAMPLE,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            2f32.powi(-20),
            2f32.powi(-21) * 3.0,
            2f32.powi(-65),
            2f32.powi(-66) * 3.0,
            0.1,
            -12345.678,
        ];
        // The edges of exact Σx (2^-41), of the fast path (2^-29, 2^23), of
        // its two cases of Σx² (2^3) and the limit, and the value below each.
        for e in [-41, -29, 3, 23, 24] {
            let x = 2f32.powi(e);
            values.extend([x, x.next_down(), -x, -x.next_down()]);
        }
        // Every exponent of the range: pseudo-random mantissas and signs, and
        // ± the mantissas 2^23 + 2^j and 2^24 − 2^j, whose Σx terms are exact
        // halves (rounded away from zero) where x = m · 2^e has e = −65 − j.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        for biased in 0..=151u32 {
            for _ in 0..64 {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                let sign = (state >> 40) as u32 & 0x8000_0000;
                values.push(f32::from_bits(
                    sign | biased << 23 | (state as u32 & 0x7f_ffff),
                ));
            }
            for j in 0..23 {
                for mantissa in [1 << j, 0x7f_ffff ^ ((1 << j) - 1)] {
                    let x = f32::from_bits(biased << 23 | mantissa);
                    values.extend([x, -x]);
                }
            }
        }
        let values: Vec<f32> = values
            .into_iter()
            .filter(|x| x.abs() <= MAX_SAMPLE)
            .collect();
        // Each value in every channel, beside other values.
        for (i, &x) in values.iter().enumerate() {
            let (y, z) = (
                values[(i + 1) % values.len()],
                values[(i + 7) % values.len()],
            );
            let sums = sums_of(Vec3::new(x, y, z));
            for (c, v) in [x, y, z].into_iter().enumerate() {
                assert_eq!(
                    sums[c],
                    reference(v),
                    "channel {c}: x = {v:e} ({:#010x})",
                    v.to_bits()
                );
            }
        }
    }
}
