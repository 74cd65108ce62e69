//! Samplers: where the numbers of one pixel sample come from — independent
//! hashes, jittered strata over the render's samples, or Owen-scrambled Sobol
//! points — behind one concrete type, [`PixelSample`], that integrators draw
//! 1D and 2D values from, dimension after dimension.
//!
//! Every value is a pure function of `(seed, pixel, sample index, dimension)`
//! and of the render-wide [`Sampler`] (kind and total samples per pixel), so
//! renders are the same on any thread count, and renders of disjoint
//! sample-index ranges merge into the render of their union.
//!
//! # The kinds
//!
//! - [`SamplerKind::Independent`]: dimension `d` is
//!   [`SampleStream::bits_at`]`(d)` — exactly the numbers of the plain stream.
//! - [`SamplerKind::Stratified`]: with `N` the render's samples per pixel, a 1D
//!   request puts sample `i` in stratum `π_d(i)` of `N` equal strata and
//!   jitters it inside: `(π_d(i) + ξ) / N`. A 2D request uses a jittered grid
//!   of `a × b` cells, `a` the largest divisor of `N` with `a ≤ √N` and
//!   `b = N / a`, when `b ≤ 2a` (so every power of two is exact); otherwise the
//!   `m × m` grid, `m = ⌊√N⌋`, takes the samples with `π_d(i) < m²` and the
//!   other `N − m²` are independent. `π_d` is a pseudo-random permutation of
//!   `0..N` per pixel and dimension (Kensler 2013, "Correlated multi-jittered
//!   sampling", §3), so each sample's stratum is a pure function of its index,
//!   and each sample is marginally uniform. Sample indices `≥ N` (past the
//!   render's total) are independent.
//! - [`SamplerKind::Sobol`]: padded Owen-scrambled Sobol (Burley 2020,
//!   "Practical hash-based Owen scrambling", §4; pbrt-v4's `PaddedSobolSampler`):
//!   the aligned dimension pair `(2k, 2k + 1)` is Sobol dimensions 0 and 1 —
//!   a (0, 2)-sequence in base 2 — Owen-scrambled and index-shuffled with a seed
//!   `hash(seed, pixel, k)`. Every 2D request is therefore a (0, 2)-net at
//!   power-of-two counts, pairs are decorrelated from each other, and there is
//!   no dimension limit. Sobol_burley has 2¹⁶ samples: sample indices past it
//!   are independent.
//!
//! 2D requests start at an even dimension: a request at an odd dimension
//! skips it (one dimension of padding), for every kind, so that a pair never
//! straddles two Sobol seeds.
//!
//! What depends only on the pixel — its key, and the Sobol keys of the first
//! pair, which every sample draws — a renderer hashes once per pixel
//! ([`Sampler::pixel_keys`]) and starts every sample from
//! ([`Sampler::start_sample`]).

use glam::Vec2;

use crate::ONE_MINUS_EPSILON;
use crate::rng::{SampleStream, mix64};

/// Samples of one sobol_burley sequence.
const SOBOL_SAMPLES: u32 = 1 << 16;
/// Salts keeping the per-pixel, per-dimension keys of different uses apart.
const PIXEL_SALT: u64 = 0xA076_1D64_78BD_642F;
const SALT_1D: u64 = 0xE703_7ED1_A0B4_28DB;
const SALT_2D: u64 = 0x8EBC_6AF0_9C88_C6E3;
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The closed set of samplers (the CLI and the Mitsuba loader name them).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SamplerKind {
    /// Independent uniform numbers.
    #[default]
    Independent,
    /// Jittered strata over the render's samples per pixel.
    Stratified,
    /// Padded Owen-scrambled Sobol points.
    Sobol,
}

impl SamplerKind {
    /// Every sampler.
    pub const ALL: [Self; 3] = [Self::Independent, Self::Stratified, Self::Sobol];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Independent => "independent",
            Self::Stratified => "stratified",
            Self::Sobol => "sobol",
        }
    }

    /// The sampler called `name`, or an error listing the valid names.
    pub fn parse(name: &str) -> Result<Self, String> {
        crate::names::parse_name(&Self::ALL, name, Self::name, "sampler")
    }
}

/// The render-wide sampler: its kind and the render's total samples per
/// pixel (which the stratified sampler divides into strata; it is the same
/// for every sample-index range of one render).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampler {
    kind: SamplerKind,
    spp: u32,
    /// The stratified 2D grid: columns and rows (`columns · rows ≤ spp`).
    grid: (u32, u32),
}

impl Default for Sampler {
    /// The independent sampler.
    fn default() -> Self {
        Self::new(SamplerKind::Independent, 1)
    }
}

impl Sampler {
    /// A `kind` sampler for a render of `spp` samples per pixel in total
    /// (0 counts as 1). Only the stratified sampler depends on `spp`; the
    /// others keep 1, so that samplers (and render fingerprints) of renders
    /// with different spp compare equal when their numbers are the same.
    pub fn new(kind: SamplerKind, spp: u32) -> Self {
        let spp = match kind {
            SamplerKind::Stratified => spp.max(1),
            SamplerKind::Independent | SamplerKind::Sobol => 1,
        };
        Self {
            kind,
            spp,
            grid: grid(spp),
        }
    }

    /// The kind.
    pub fn kind(&self) -> SamplerKind {
        self.kind
    }

    /// The render's total samples per pixel (stratified), or 1.
    pub fn spp(&self) -> u32 {
        self.spp
    }

    /// The stratified 2D grid, columns × rows.
    pub fn grid(&self) -> (u32, u32) {
        self.grid
    }

    /// What every sample of pixel `pixel` under `seed` shares (see
    /// [`PixelKeys`]); each kind computes only what it uses.
    pub fn pixel_keys(&self, seed: u64, pixel: u32) -> PixelKeys {
        let pixel_key = match self.kind {
            SamplerKind::Independent => 0,
            SamplerKind::Stratified | SamplerKind::Sobol => pixel_key(seed, pixel),
        };
        let first_pair = match self.kind {
            SamplerKind::Sobol => PairKeys::new(key(pixel_key, 0, 0)),
            SamplerKind::Independent | SamplerKind::Stratified => PixelKeys::INDEPENDENT.first_pair,
        };
        PixelKeys {
            pixel_key,
            first_pair,
        }
    }

    /// The numbers of sample `index` of pixel `pixel` under `seed`.
    #[inline]
    pub fn pixel_sample(&self, seed: u64, pixel: u32, index: u32) -> PixelSample {
        let mode = match self.kind {
            SamplerKind::Stratified if index < self.spp => Mode::Stratified {
                spp: self.spp,
                grid: self.grid,
            },
            SamplerKind::Sobol if index < SOBOL_SAMPLES => Mode::Sobol {
                mixed_index: mixed_index(index),
            },
            _ => Mode::Independent,
        };
        // Each kind hashes only what it uses: independent numbers need no
        // pixel key (it keys permutations and Sobol seeds), and Sobol points
        // draw no independent numbers (only the stream's dimension counter).
        let (stream, pixel_key) = match mode {
            Mode::Independent => (SampleStream::new(seed, pixel, index), 0),
            Mode::Stratified { .. } => (
                SampleStream::new(seed, pixel, index),
                pixel_key(seed, pixel),
            ),
            Mode::Sobol { .. } => (SampleStream::counter_only(), pixel_key(seed, pixel)),
        };
        PixelSample {
            mode,
            stream,
            pixel_key,
            index,
            pair_index: None,
        }
    }

    /// [`Self::pixel_sample`] followed by its first [`PixelSample::next_2d`]
    /// (dimensions 0–1, which a renderer draws in every sample: the film
    /// jitter), given the pixel's `keys` ([`Self::pixel_keys`]`(seed,
    /// pixel)`, computed once for all its samples): the same numbers,
    /// without hashing the pixel key, nor, for Sobol, pair 0's keys. Returns
    /// the sample, at dimension 2, and the point.
    #[inline]
    pub fn start_sample(
        &self,
        keys: &PixelKeys,
        seed: u64,
        pixel: u32,
        index: u32,
    ) -> (PixelSample, Vec2) {
        // Each kind apart: the render loop's code for one kind holds no
        // other's tests or stores.
        match self.kind {
            SamplerKind::Sobol if index < SOBOL_SAMPLES => {
                let mixed_index = mixed_index(index);
                let mut stream = SampleStream::counter_only();
                stream.set_dimension(2);
                let first = Vec2::from(sobol_pair(mixed_index, keys.first_pair));
                let mode = Mode::Sobol { mixed_index };
                (PixelSample::new(mode, stream, keys, index), first)
            }
            SamplerKind::Stratified if index < self.spp => {
                let mode = Mode::Stratified {
                    spp: self.spp,
                    grid: self.grid,
                };
                let stream = SampleStream::new(seed, pixel, index);
                let mut sample = PixelSample::new(mode, stream, keys, index);
                let first = sample.next_2d();
                (sample, first)
            }
            _ => {
                let mut stream = SampleStream::new(seed, pixel, index);
                let first = stream.next_2d();
                // Independent numbers use no key (as in `pixel_sample`).
                let keys = &PixelKeys::INDEPENDENT;
                (
                    PixelSample::new(Mode::Independent, stream, keys, index),
                    first,
                )
            }
        }
    }
}

/// `hash(seed, pixel)`: the key of a pixel's permutations and Sobol seeds.
#[inline]
fn pixel_key(seed: u64, pixel: u32) -> u64 {
    mix64(seed.wrapping_mul(GOLDEN_GAMMA) ^ mix64(pixel as u64 ^ PIXEL_SALT))
}

/// What every sample of one pixel shares, a pure function of the sampler,
/// the seed and the pixel: the pixel's key and, for Sobol, the keys of its
/// first pair (dimensions 0–1, which a renderer draws in every sample: the
/// film jitter). A renderer computes it once per pixel and passes it to
/// [`Sampler::start_sample`] for each sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelKeys {
    /// `hash(seed, pixel)` (0, unused, for independent numbers).
    pixel_key: u64,
    /// Sobol: the [`PairKeys`] of pair 0 (unused otherwise).
    first_pair: PairKeys,
}

impl PixelKeys {
    /// The keys of every pixel under the independent sampler, which uses
    /// none: [`Sampler::pixel_keys`] of any seed and pixel.
    pub const INDEPENDENT: Self = Self {
        pixel_key: 0,
        first_pair: PairKeys {
            shuffle: 0,
            scramble: [0; 2],
        },
    };
}

/// The three 32-bit hashes that scramble one Sobol pair under its seed: the
/// index shuffle's and each dimension's Owen scramble (the seeds of
/// sobol_burley's `sample_4d`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct PairKeys {
    shuffle: u32,
    scramble: [u32; 2],
}

impl PairKeys {
    /// The keys of the pair seeded `seed`.
    #[inline(always)]
    fn new(seed: u32) -> Self {
        use sobol_burley::parts::hash;
        const SALTS: [u32; 2] = [0x912f_69ba, 0x174f_18ab];
        let scramble = seed.wrapping_mul(0x9c8f_2d3b);
        Self {
            shuffle: hash(seed ^ 0x79c6_8e4a),
            scramble: SALTS.map(|salt| hash(scramble ^ salt)),
        }
    }
}

/// A 32-bit key of the pixel keyed `pixel_key`, `dimension` and `salt`.
#[inline]
fn key(pixel_key: u64, dimension: u32, salt: u64) -> u32 {
    let k = pixel_key ^ salt ^ (dimension as u64 + 1).wrapping_mul(GOLDEN_GAMMA);
    (mix64(k) >> 32) as u32
}

/// The 2D grid for `n` strata: `a × n/a` with `a` the largest divisor
/// `≤ √n` when `n/a ≤ 2a`, otherwise `⌊√n⌋ × ⌊√n⌋`.
fn grid(n: u32) -> (u32, u32) {
    let m = n.isqrt();
    let a = (1..=m).rev().find(|&a| n.is_multiple_of(a)).unwrap_or(1);
    if n / a <= 2 * a { (n / a, a) } else { (m, m) }
}

/// What a [`PixelSample`] computes, resolved per sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Independent,
    Stratified {
        spp: u32,
        grid: (u32, u32),
    },
    /// [`mixed_index`] of the sample index (once per sample: every pair
    /// starts from it).
    Sobol {
        mixed_index: u32,
    },
}

/// The numbers of one pixel sample: the type every integrator draws from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PixelSample {
    mode: Mode,
    /// The independent numbers (the jitter inside strata, and the fallback);
    /// under Sobol only its dimension counter.
    stream: SampleStream,
    /// `hash(seed, pixel)`: keys the permutations and Sobol seeds (0, unused,
    /// for independent numbers).
    pixel_key: u64,
    index: u32,
    /// Sobol: the shuffled index's dimension 0 ([`shuffled_dimension_0`]) of
    /// the pair whose first half a 1D request drew — `(the pair's second
    /// dimension, value)` — should that second half be drawn next (a light
    /// pick followed by a lobe choice).
    pair_index: Option<(u32, u32)>,
}

impl PixelSample {
    /// A sample of `mode` drawing from `stream`, of the pixel keyed `keys`.
    #[inline(always)]
    fn new(mode: Mode, stream: SampleStream, keys: &PixelKeys, index: u32) -> Self {
        Self {
            mode,
            stream,
            pixel_key: keys.pixel_key,
            index,
            pair_index: None,
        }
    }

    /// The dimension the next request starts at.
    #[inline]
    pub fn dimension(&self) -> u32 {
        self.stream.dimension()
    }

    /// Jump to `dimension` (the integrators' dimension allocation does).
    #[inline]
    pub fn set_dimension(&mut self, dimension: u32) {
        self.stream.set_dimension(dimension);
    }

    /// The next uniform number in `[0, 1)` (one dimension).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        // Independent numbers inline; the other kinds out of line.
        match self.mode {
            Mode::Independent => self.stream.next_f32(),
            Mode::Stratified { spp, .. } => self.stratified_1d(spp),
            Mode::Sobol { mixed_index } => self.sobol_1d(mixed_index),
        }
    }

    /// [`Self::next_1d`] in stratum `π_d(index)` of `spp`.
    #[inline(never)]
    fn stratified_1d(&mut self, spp: u32) -> f32 {
        let d = self.stream.dimension();
        let jitter = self.stream.next_f32();
        let stratum = permute(self.index, spp, key(self.pixel_key, d, SALT_1D));
        ((stratum as f32 + jitter) / spp as f32).min(ONE_MINUS_EPSILON)
    }

    /// [`Self::next_1d`]: the dimension's half of its Sobol pair, alone (the
    /// other half is often never drawn: the roulette's is padding).
    #[inline(never)]
    fn sobol_1d(&mut self, mixed_index: u32) -> f32 {
        let d = self.stream.dimension();
        self.stream.set_dimension(d.wrapping_add(1));
        let keys = PairKeys::new(key(self.pixel_key, d >> 1, 0));
        let x = match self.pair_index.take() {
            Some((dimension, x)) if dimension == d => x,
            _ => shuffled_dimension_0(mixed_index, keys.shuffle),
        };
        if d & 1 == 0 {
            self.pair_index = Some((d.wrapping_add(1), x));
            sobol_value(x, keys.scramble[0])
        } else {
            sobol_value(pascal(x), keys.scramble[1])
        }
    }

    /// The next point of `[0, 1)²` (an aligned pair of dimensions: an odd
    /// dimension is skipped first).
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        // The next even dimension (wrapping, like the stream, far past any path).
        let d = self.stream.dimension();
        let d = d.wrapping_add(d & 1);
        self.stream.set_dimension(d);
        match self.mode {
            Mode::Independent => self.stream.next_2d(),
            Mode::Stratified { spp, grid } => self.stratified_2d(d, spp, grid),
            Mode::Sobol { mixed_index } => self.sobol_2d(mixed_index, d),
        }
    }

    /// [`Self::next_2d`]: the Sobol pair at the even dimension `d`.
    #[inline(never)]
    fn sobol_2d(&mut self, mixed_index: u32, d: u32) -> Vec2 {
        self.stream.set_dimension(d.wrapping_add(2));
        let keys = PairKeys::new(key(self.pixel_key, d >> 1, 0));
        Vec2::from(sobol_pair(mixed_index, keys))
    }

    /// [`Self::next_2d`] at the even dimension `d` in cell `π_d(index)` of
    /// the `columns × rows` grid, or independent past the grid's cells.
    #[inline(never)]
    fn stratified_2d(&mut self, d: u32, spp: u32, (columns, rows): (u32, u32)) -> Vec2 {
        let jitter = self.stream.next_2d();
        let cell = permute(self.index, spp, key(self.pixel_key, d, SALT_2D));
        if cell >= columns * rows {
            return jitter;
        }
        let (x, y) = (cell % columns, cell / columns);
        let u = (x as f32 + jitter.x) / columns as f32;
        let v = (y as f32 + jitter.y) / rows as f32;
        Vec2::new(u.min(ONE_MINUS_EPSILON), v.min(ONE_MINUS_EPSILON))
    }
}

/// Point `index < 2^16` of Sobol dimensions 0 and 1, Owen-scrambled and
/// index-shuffled by `keys` (those of a seed), given
/// [`mixed_index`]`(index)`: exactly
/// `sobol_burley::sample_4d(index, 0, seed)[..2]`, in a quarter of its work.
/// sobol_burley computes in bit-reversed space; there dimension 0 is
/// [`shuffled_dimension_0`], dimension 1 its [`pascal`] transform, each
/// Owen-scrambled (`owen_scramble_rev`); one 64-bit reversal brings both
/// back: (y, x) → (rev x, rev y).
#[inline]
fn sobol_pair(mixed_index: u32, keys: PairKeys) -> [f32; 2] {
    use sobol_burley::parts::{owen_scramble_rev, u32_to_f32_norm};
    let x = shuffled_dimension_0(mixed_index, keys.shuffle);
    let (x, y) = (
        owen_scramble_rev(x, keys.scramble[0]),
        owen_scramble_rev(pascal(x), keys.scramble[1]),
    );
    let reversed = (u64::from(y) << 32 | u64::from(x)).reverse_bits();
    [
        u32_to_f32_norm((reversed >> 32) as u32),
        u32_to_f32_norm(reversed as u32),
    ]
}

/// One value of [`sobol_pair`] alone: a Sobol dimension from its
/// unscrambled bit-reversed `value` and its dimension's `scramble` key.
#[inline(always)]
fn sobol_value(value: u32, scramble: u32) -> f32 {
    use sobol_burley::parts::{owen_scramble_rev, u32_to_f32_norm};
    u32_to_f32_norm(owen_scramble_rev(value, scramble).reverse_bits())
}

/// The sample `index < 2^16` reversed, as sobol_burley shuffles it, after
/// the first step of that shuffle's Owen scramble (`owen_scramble_rev`:
/// n ⊕ n · 0x3d20adea), which depends on no seed: once per sample instead
/// of once per pair.
#[inline(always)]
fn mixed_index(index: u32) -> u32 {
    debug_assert!(index < SOBOL_SAMPLES);
    let reversed = index.reverse_bits();
    reversed ^ reversed.wrapping_mul(0x3d20_adea)
}

/// Sobol dimension 0 of the index shuffled by the key `shuffle`, in
/// sobol_burley's bit-reversed space, given [`mixed_index`]`(index)`: the van der Corput
/// sequence there is the shuffled (reversed) index's top 16 bits reversed
/// into the low 16. The shuffle is the rest of `owen_scramble_rev` (the
/// test against `sample_4d` checks the two agree).
#[inline(always)]
fn shuffled_dimension_0(mixed_index: u32, shuffle: u32) -> u32 {
    let mut shuffled = mixed_index.wrapping_add(shuffle);
    shuffled = shuffled.wrapping_mul((shuffle >> 16) | 1);
    shuffled ^= shuffled.wrapping_mul(0x0552_6c56);
    shuffled ^= shuffled.wrapping_mul(0x53a2_2864);
    // The top 16 bits reversed, a byte at a time.
    let [high, next, _, _] = shuffled.to_be_bytes();
    u32::from(REVERSED_BYTES[usize::from(high)]) | u32::from(REVERSED_BYTES[usize::from(next)]) << 8
}

/// Every byte with its bits reversed.
const REVERSED_BYTES: [u8; 256] = {
    let mut table = [0; 256];
    let mut i = 0;
    while i < 256 {
        table[i] = (i as u8).reverse_bits();
        i += 1;
    }
    table
};

/// Dimension 1 from dimension 0 in bit-reversed space: the Pascal matrix
/// mod 2 maps the 16 bits to bits q = the parity of the set bits p with
/// q ⊆ p (Lucas: C(p, q) is odd iff q ⊆ p), the superset-sum transform —
/// four shift-xor steps instead of a loop over direction vectors.
#[inline(always)]
fn pascal(mut x: u32) -> u32 {
    x ^= (x >> 1) & 0x5555;
    x ^= (x >> 2) & 0x3333;
    x ^= (x >> 4) & 0x0f0f;
    x ^= (x >> 8) & 0x00ff;
    x
}

/// A pseudo-random permutation of `0..n` chosen by `seed`, applied to `i < n`
/// (Kensler 2013, listing 3: a hash that is a bijection on the enclosing power
/// of two, cycle-walked back into `0..n`).
pub fn permute(mut i: u32, n: u32, seed: u32) -> u32 {
    debug_assert!(i < n);
    let p = seed;
    let w = enclosing_mask(n);
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    ((i as u64 + p as u64) % n as u64) as u32
}

/// 2^k − 1 for the smallest power of two 2^k ≥ `n` (0 for n ≤ 1): the bits
/// of n − 1 smeared down, by one leading-zero count.
fn enclosing_mask(n: u32) -> u32 {
    match n {
        0 | 1 => 0,
        _ => u32::MAX >> (n - 1).leading_zeros(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for kind in SamplerKind::ALL {
            assert_eq!(SamplerKind::parse(kind.name()), Ok(kind));
        }
        assert!(SamplerKind::parse("halton").unwrap_err().contains("sobol"));
    }

    #[test]
    fn independent_is_the_plain_stream() {
        let mut a = Sampler::default().pixel_sample(5, 17, 3);
        let mut b = SampleStream::new(5, 17, 3);
        assert_eq!(a.next_1d(), b.next_f32());
        assert_eq!(a.next_1d(), b.next_f32());
        assert_eq!(a.next_2d(), b.next_2d());
    }

    #[test]
    fn sobol_1d_requests_equal_the_2d_pair_in_any_order() {
        let sampler = Sampler::new(SamplerKind::Sobol, 64);
        for index in [0, 1, 5, 63] {
            let fresh = || sampler.pixel_sample(9, 4, index);
            let mut pair = fresh();
            pair.set_dimension(6);
            let expected = pair.next_2d();
            let mut in_order = fresh();
            in_order.set_dimension(6);
            assert_eq!(Vec2::new(in_order.next_1d(), in_order.next_1d()), expected);
            // The odd dimension alone.
            let mut odd = fresh();
            odd.set_dimension(7);
            assert_eq!(odd.next_1d(), expected.y);
            // The first half's cached index is not reused for another pair.
            let mut jump = fresh();
            jump.set_dimension(6);
            jump.next_1d();
            jump.set_dimension(9);
            let mut direct = fresh();
            direct.set_dimension(9);
            assert_eq!(jump.next_1d(), direct.next_1d());
        }
    }

    #[test]
    fn sobol_pair_equals_sobol_burley() {
        for seed in [0, 1, 0x79c6_8e4a, 0xdead_beef, u32::MAX] {
            for index in 0..SOBOL_SAMPLES {
                let [x, y, _, _] = sobol_burley::sample_4d(index, 0, seed);
                let mixed = mixed_index(index);
                let keys = PairKeys::new(seed);
                let digits = shuffled_dimension_0(mixed, keys.shuffle);
                let alone = [
                    sobol_value(digits, keys.scramble[0]),
                    sobol_value(pascal(digits), keys.scramble[1]),
                ];
                assert_eq!(sobol_pair(mixed, keys), [x, y], "index {index} seed {seed}");
                assert_eq!(alone, [x, y], "index {index} seed {seed}");
            }
        }
    }

    #[test]
    fn started_samples_equal_the_plain_ones() {
        // Every kind, inside and past the stratified spp and the Sobol count.
        for kind in SamplerKind::ALL {
            let sampler = Sampler::new(kind, 8);
            for (pixel, index) in [(0, 0), (17, 3), (5, 9), (2, SOBOL_SAMPLES + 1)] {
                let keys = sampler.pixel_keys(11, pixel);
                if kind == SamplerKind::Independent {
                    assert_eq!(keys, PixelKeys::INDEPENDENT);
                }
                let (mut started, first) = sampler.start_sample(&keys, 11, pixel, index);
                let mut plain = sampler.pixel_sample(11, pixel, index);
                assert_eq!(first, plain.next_2d(), "{kind:?} {pixel} {index}");
                assert_eq!(started, plain, "{kind:?} {pixel} {index}");
                for _ in 0..5 {
                    assert_eq!(started.next_2d(), plain.next_2d());
                    assert_eq!(started.next_1d(), plain.next_1d());
                }
            }
        }
    }

    #[test]
    fn grids() {
        assert_eq!(grid(1), (1, 1));
        assert_eq!(grid(2), (2, 1));
        assert_eq!(grid(8), (4, 2));
        assert_eq!(grid(64), (8, 8));
        assert_eq!(grid(12), (4, 3));
        assert_eq!(grid(7), (2, 2));
        assert_eq!(grid(22), (4, 4));
    }

    #[test]
    fn enclosing_masks_smear_the_bits_of_n_minus_1() {
        let smeared = |n: u32| {
            let mut w = n.saturating_sub(1);
            for shift in [1, 2, 4, 8, 16] {
                w |= w >> shift;
            }
            w
        };
        let ns = (0..=4096).chain((12..32).flat_map(|k| [(1 << k) - 1, 1 << k, (1 << k) + 1]));
        for n in ns.chain([u32::MAX - 1, u32::MAX]) {
            assert_eq!(enclosing_mask(n), smeared(n), "n = {n}");
        }
    }

    #[test]
    fn permute_is_a_permutation() {
        for n in [1, 2, 3, 7, 64, 100, 1000] {
            for seed in [0, 1, 0xDEAD_BEEF] {
                let mut seen = vec![false; n as usize];
                for i in 0..n {
                    let j = permute(i, n, seed) as usize;
                    assert!(!seen[j], "n {n} seed {seed}: {j} twice");
                    seen[j] = true;
                }
            }
        }
    }

    #[test]
    fn two_d_requests_are_aligned() {
        let mut s = Sampler::new(SamplerKind::Sobol, 16).pixel_sample(1, 2, 3);
        s.next_1d();
        let u = s.next_2d();
        assert_eq!(s.dimension(), 4);
        let mut t = Sampler::new(SamplerKind::Sobol, 16).pixel_sample(1, 2, 3);
        t.set_dimension(2);
        assert_eq!(t.next_2d(), u);
    }
}
