//! The dimension allocation every integrator follows: which dimensions of a
//! pixel sample feed which decision (docs/samplers.md).
//!
//! ```text
//! dims 0–1                film jitter (camera, 2D)
//! block k = 2 + 8k:       +0 light pick   (1D)   +1 lobe choice (1D)
//!                         +2 light point  (2D)   +4 direction   (2D)
//!                         +6 roulette     (1D)   +7 a resampling candidate's
//!                                                       reservoir number (1D)
//! ```
//!
//! The path tracer gives block `k` to path vertex `k` (the camera ray's hit is
//! vertex 0). A camera with a lens takes block 0 for itself — its aperture
//! point from the block's light-point pair ([`aperture`]) — and the
//! integrators' blocks then start at 1 ([`crate::world::World::first_block`]);
//! pinhole and orthographic cameras draw nothing, so that their renders are
//! those of the layout above. Resampling (`integrator::ris`) draws candidate `i` from a block
//! of its own — pick and point for a light candidate, lobe and direction for
//! a BSDF one, the reservoir's number at +7: the direct integrator's
//! resampled sample `k` of `M` candidates uses blocks `kM … kM + M − 1` (after
//! a lens's block); the
//! path tracer's vertex `k` its own block for candidate 0 (a light candidate,
//! which needs no reservoir number) and blocks from [`PATH_CANDIDATES`] on for
//! the others, so that no candidate reuses the bounce's direction. The direct integrator gives block `k` to its `k`-th light sample
//! (pick and point) and to its `k`-th direction sample (lobe and direction),
//! so with one sample of each it draws exactly what the path tracer's first
//! vertex draws. Every 2D request starts at an even dimension, so with the
//! Sobol sampler each is a (0, 2)-sequence; the light pick and the lobe choice
//! share a pair too. The pick and the lobe are drawn only where there is a
//! choice; every number is a pure function of its dimension, so leaving one
//! out changes no other.

use glam::Vec2;
use sampling::sampler::PixelKeys;
use sampling::{PixelSample, Sampler};

/// The first dimension of the vertex blocks (after the film jitter).
const FIRST_BLOCK: u32 = 2;
/// Dimensions per block.
const BLOCK: u32 = 8;
const LIGHT_PICK: u32 = 0;
const LOBE: u32 = 1;
const LIGHT_POINT: u32 = 2;
const DIRECTION: u32 = 4;
const ROULETTE: u32 = 6;
const RESERVOIR: u32 = 7;
/// The first block of the path tracer's resampling candidates past the first.
pub const PATH_CANDIDATES: u32 = 1 << 16;

/// Sample `index` of pixel `pixel` under `seed`, and its film jitter inside
/// the pixel: dimensions 0–1, drawn first, with the pixel's `keys`
/// ([`Sampler::start_sample`]).
#[inline]
pub fn film_jitter(
    sampler: &Sampler,
    keys: &PixelKeys,
    seed: u64,
    pixel: u32,
    index: u32,
) -> (PixelSample, Vec2) {
    sampler.start_sample(keys, seed, pixel, index)
}

/// Dimension `offset` of block `k` (saturating, far past any real path).
#[inline]
fn at(k: u32, offset: u32) -> u32 {
    FIRST_BLOCK
        .saturating_add(k.saturating_mul(BLOCK))
        .saturating_add(offset)
}

/// The point on a thin lens's aperture (2D; block 0's light-point pair, when
/// the camera owns block 0).
#[inline]
pub fn aperture(sample: &mut PixelSample) -> Vec2 {
    sample.set_dimension(at(0, LIGHT_POINT));
    sample.next_2d()
}

/// The light pick of block `k` (1D; drawn only where there is a choice: see
/// [`crate::world::World::choose_light`]).
#[inline]
pub fn light_pick(sample: &mut PixelSample, k: u32) -> f32 {
    sample.set_dimension(at(k, LIGHT_PICK));
    sample.next_1d()
}

/// The point on the light of block `k` (2D).
#[inline]
pub fn light_point(sample: &mut PixelSample, k: u32) -> Vec2 {
    sample.set_dimension(at(k, LIGHT_POINT));
    sample.next_2d()
}

/// The lobe choice of block `k` (1D; drawn only where the material has a
/// choice: see [`crate::material::Material::sample_direction`]).
#[inline]
pub fn lobe(sample: &mut PixelSample, k: u32) -> f32 {
    sample.set_dimension(at(k, LOBE));
    sample.next_1d()
}

/// The direction of block `k` (2D).
#[inline]
pub fn direction(sample: &mut PixelSample, k: u32) -> Vec2 {
    sample.set_dimension(at(k, DIRECTION));
    sample.next_2d()
}

/// The Russian-roulette number of block `k`.
#[inline]
pub fn roulette(sample: &mut PixelSample, k: u32) -> f32 {
    sample.set_dimension(at(k, ROULETTE));
    sample.next_1d()
}

/// The reservoir's number of a resampling candidate in block `k`.
#[inline]
pub fn reservoir(sample: &mut PixelSample, k: u32) -> f32 {
    sample.set_dimension(at(k, RESERVOIR));
    sample.next_1d()
}

/// The block of candidate `i` of the direct integrator's resampled sample
/// `k` of `candidates`.
#[inline]
pub fn direct_candidate(k: u32, candidates: u32, i: u32) -> u32 {
    k.saturating_mul(candidates).saturating_add(i)
}

/// The block of candidate `i` of `candidates` at path vertex `vertex`.
#[inline]
pub fn path_candidate(vertex: u32, candidates: u32, i: u32) -> u32 {
    if i == 0 {
        vertex
    } else {
        PATH_CANDIDATES
            .saturating_add(vertex.saturating_mul(candidates - 1))
            .saturating_add(i - 1)
    }
}
