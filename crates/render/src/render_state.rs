//! A render's saved state — its film and what the film is a render of — for
//! checkpoints, resumes, and merges of one render split over processes.
//!
//! A state names its render by a [`RenderIdentity`]: resolution, seed, and
//! 64-bit FNV-1a fingerprints of the scene ([`scene_fingerprint`]) and of the
//! settings that change the image ([`settings_fingerprint`]). Two states of the
//! same identity hold samples of the same per-sample random streams, so their
//! films merge exactly when their [`SampleSet`]s are disjoint.
//!
//! File format ([`RenderState::to_bytes`]), little-endian: magic `MCRSTATE`,
//! version (u32), width, height (u32), seed, scene and settings fingerprints
//! (u64), the requested sample range (two u32), the number of held ranges
//! (u32, at most [`MAX_SAMPLE_RANGES`]) and each range (two u32), the FNV-1a
//! hash of all of that (u64), then the film ([`Film::to_bytes`], which
//! carries its own checksum). Reading checks the header's checksum before it
//! interprets any field but the magic, version and range count (which says
//! where the checksum is), and takes time linear in the header's length.

use std::fmt;
use std::ops::Range;

use crate::film::{Film, FilmError};
use crate::hash;
use crate::integrator::Integrator;
use crate::renderer::RenderSettings;
use crate::scene::SceneDescription;

/// The fingerprint of everything in `scene` that can change its image: camera,
/// film (size and filter), materials, shapes (meshes included) and emitters —
/// the FNV-1a hash of their `Debug` representations. Left out: the scene's
/// source path (the same scene may live at different paths on different
/// machines), its spp (how many samples, not which), and its integrator and
/// sampler (the ones actually used are in [`settings_fingerprint`]). Because it hashes
/// the loaded scene, it covers `-D` defines, included meshes and `--camera`.
pub fn scene_fingerprint(scene: &SceneDescription) -> u64 {
    // Destructured so that a new field fails to compile until it is sorted
    // into one side or the other.
    let SceneDescription {
        source: _,
        spp: _,
        integrator: _,
        sampler: _,
        camera,
        film,
        materials,
        shapes,
        emitters,
        warnings: _,
    } = scene;
    hash::debug_hash(&(camera, film, materials, shapes, emitters))
}

/// The fingerprint of the settings that change the image for a given scene,
/// seed and sample index: the integrator with all its options (max depth,
/// strategy, NEE…) and the render settings other than which samples to take
/// (spp, first sample, time limit) and the seed (compared on its own). New
/// fields of either type — a sampler choice, say — enter it automatically.
pub fn settings_fingerprint(integrator: &Integrator, settings: &RenderSettings) -> u64 {
    // Field by field, so that the fields not named here stay in.
    let mut image_settings = *settings;
    image_settings.spp = 0;
    image_settings.first_sample = 0;
    image_settings.seed = 0;
    image_settings.time_limit = None;
    hash::debug_hash(&(integrator, image_settings))
}

/// What a film is a render of: two films merge or resume each other only when
/// their identities are equal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderIdentity {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The seed of every random stream.
    pub seed: u64,
    /// [`scene_fingerprint`].
    pub scene: u64,
    /// [`settings_fingerprint`].
    pub settings: u64,
}

/// The first field in which two identities differ.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mismatch {
    /// "resolution", "seed", "scene" or "settings".
    pub field: &'static str,
    /// This identity's value.
    pub ours: String,
    /// The other identity's value.
    pub theirs: String,
    hint: &'static str,
}

impl Mismatch {
    /// "different seed: 3 in `theirs`, 0 in `ours`", with a hint at the cause
    /// for the fingerprints.
    pub fn describe(&self, theirs: &str, ours: &str) -> String {
        format!(
            "different {}: {} in {theirs}, {} in {ours}{}",
            self.field, self.theirs, self.ours, self.hint
        )
    }
}

impl RenderIdentity {
    /// The first field (resolution, seed, scene, settings) in which `other`
    /// differs from `self`, if any.
    pub fn mismatch(&self, other: &RenderIdentity) -> Option<Mismatch> {
        let field = |field, ours: String, theirs: String, hint| {
            (ours != theirs).then_some(Mismatch {
                field,
                ours,
                theirs,
                hint,
            })
        };
        let size = |i: &RenderIdentity| format!("{}×{}", i.width, i.height);
        let fingerprint = |v: u64| format!("{v:016x}");
        field("resolution", size(self), size(other), "")
            .or_else(|| field("seed", self.seed.to_string(), other.seed.to_string(), ""))
            .or_else(|| {
                field(
                    "scene",
                    fingerprint(self.scene),
                    fingerprint(other.scene),
                    " (another scene file, -D define or camera)",
                )
            })
            .or_else(|| {
                field(
                    "settings",
                    fingerprint(self.settings),
                    fingerprint(other.settings),
                    " (another integrator or integrator option, such as --max-depth)",
                )
            })
    }
}

/// The most sample ranges a state's header may list: 2¹⁶ (a header of
/// 512 KiB). A render's own state holds one; only merges of parts with gaps
/// between them make more.
pub const MAX_SAMPLE_RANGES: usize = 1 << 16;

/// A set of sample indices: sorted, disjoint, non-adjacent ranges.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SampleSet {
    ranges: Vec<Range<u32>>,
}

impl SampleSet {
    /// The samples of `range`.
    pub fn from_range(range: Range<u32>) -> Self {
        let ranges = if range.is_empty() {
            Vec::new()
        } else {
            vec![range]
        };
        Self { ranges }
    }

    /// Adds every range of `other`; fails with the first held range that
    /// overlaps one of `other`'s, leaving `self` as it was. Linear in the
    /// number of ranges of both.
    pub fn union(&mut self, other: &SampleSet) -> Result<(), Range<u32>> {
        let (a, b) = (&self.ranges, &other.ranges);
        let mut merged: Vec<Range<u32>> = Vec::with_capacity(a.len() + b.len());
        let mut push = |r: &Range<u32>| match merged.last_mut() {
            // Coalesce with the range before it when they touch.
            Some(last) if last.end == r.start => last.end = r.end,
            _ => merged.push(r.clone()),
        };
        let (mut i, mut j) = (0, 0);
        while let (Some(x), Some(y)) = (a.get(i), b.get(j)) {
            if x.start < y.end && y.start < x.end {
                return Err(x.clone());
            }
            if x.end <= y.start {
                push(x);
                i += 1;
            } else {
                push(y);
                j += 1;
            }
        }
        a[i..].iter().chain(&b[j..]).for_each(&mut push);
        self.ranges = merged;
        Ok(())
    }

    /// The ranges, sorted.
    pub fn ranges(&self) -> &[Range<u32>] {
        &self.ranges
    }

    /// Number of sample indices.
    pub fn len(&self) -> u64 {
        self.ranges.iter().map(|r| u64::from(r.end - r.start)).sum()
    }

    /// Whether it holds no index.
    pub fn is_empty(&self) -> bool {
        self.ranges.is_empty()
    }
}

impl fmt::Display for SampleSet {
    /// `0..4, 8..12` (end exclusive), or `none`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.ranges.is_empty() {
            return f.write_str("none");
        }
        for (i, r) in self.ranges.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{}..{}", r.start, r.end)?;
        }
        Ok(())
    }
}

/// Why bytes are not a render state.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum StateError {
    /// The magic number is missing.
    #[error("not an mcrender state file (no MCRSTATE magic number)")]
    NotAState,
    /// Written by an incompatible version.
    #[error("state file version {found} is not supported (expected {STATE_VERSION})")]
    UnsupportedVersion {
        /// The version in the header.
        found: u32,
    },
    /// The header is cut short or its checksum does not match.
    #[error("the state's header is corrupted or truncated (checksum mismatch)")]
    Corrupted,
    /// The header lists more sample ranges than [`MAX_SAMPLE_RANGES`].
    #[error("the header lists {count} sample ranges, more than the {MAX_SAMPLE_RANGES} allowed")]
    TooManyRanges {
        /// The count in the header.
        count: u32,
    },
    /// The header's checksum matches but its contents are inconsistent.
    #[error("inconsistent state: {0}")]
    Inconsistent(String),
    /// The film part is bad.
    #[error("film: {0}")]
    Film(#[from] FilmError),
}

const STATE_MAGIC: &[u8; 8] = b"MCRSTATE";
const STATE_VERSION: u32 = 1;
/// Where the header's range count is: after the magic, version, size, seed,
/// fingerprints and requested range.
const RANGE_COUNT_AT: usize = 8 + 4 * 3 + 8 * 3 + 4 * 2;

/// What a film is a render of and which of its samples it holds.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StateHeader {
    /// What the film is a render of; its size is the film's.
    pub identity: RenderIdentity,
    /// The samples the render was asked for (of every pixel).
    pub requested: Range<u32>,
    /// The samples the film holds (of every pixel).
    pub samples: SampleSet,
}

/// A film with its header.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderState {
    /// What the film is.
    pub header: StateHeader,
    /// The sums.
    pub film: Film,
}

impl StateHeader {
    /// The bytes of the module documentation's format for this header and
    /// `film` (whose size must be the identity's).
    pub fn to_bytes(&self, film: &Film) -> Vec<u8> {
        let id = &self.identity;
        let mut header = Vec::with_capacity(64 + 8 * self.samples.ranges.len());
        header.extend_from_slice(STATE_MAGIC);
        for v in [STATE_VERSION, id.width, id.height] {
            header.extend_from_slice(&v.to_le_bytes());
        }
        for v in [id.seed, id.scene, id.settings] {
            header.extend_from_slice(&v.to_le_bytes());
        }
        let push_range = |header: &mut Vec<u8>, r: &Range<u32>| {
            header.extend_from_slice(&r.start.to_le_bytes());
            header.extend_from_slice(&r.end.to_le_bytes());
        };
        push_range(&mut header, &self.requested);
        // Disjoint, non-adjacent ranges of u32 indices: fewer than 2^31 of them.
        let count = self.samples.ranges.len() as u32;
        header.extend_from_slice(&count.to_le_bytes());
        for r in &self.samples.ranges {
            push_range(&mut header, r);
        }
        let mut bytes = hash::seal(header);
        bytes.extend_from_slice(&film.to_bytes());
        bytes
    }
}

impl RenderState {
    /// The bytes of the module documentation's format.
    pub fn to_bytes(&self) -> Vec<u8> {
        self.header.to_bytes(&self.film)
    }

    /// The state of [`RenderState::to_bytes`]'s output; checks the magic
    /// number, version, range count, checksums and that the film's size and the held
    /// samples agree with the header.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, StateError> {
        if bytes.get(..8) != Some(STATE_MAGIC) {
            return Err(StateError::NotAState);
        }
        let field = |at| Reader { bytes, at }.u32();
        let version = field(8)?;
        if version != STATE_VERSION {
            return Err(StateError::UnsupportedVersion { found: version });
        }
        // The range count says where the checksum is: bound it, then verify
        // the checksum before reading anything else.
        let count = field(RANGE_COUNT_AT)?;
        if count as usize > MAX_SAMPLE_RANGES {
            return Err(StateError::TooManyRanges { count });
        }
        let header_end = RANGE_COUNT_AT + 4 + 8 * count as usize + 8;
        let header = bytes
            .get(..header_end)
            .and_then(hash::unseal)
            .ok_or(StateError::Corrupted)?;
        let mut reader = Reader {
            bytes: header,
            at: 12,
        };
        let (width, height) = (reader.u32()?, reader.u32()?);
        let (seed, scene, settings) = (reader.u64()?, reader.u64()?, reader.u64()?);
        let requested = reader.range()?;
        reader.u32()?;
        let mut ranges: Vec<Range<u32>> = Vec::with_capacity(count as usize);
        for _ in 0..count {
            let r = reader.range()?;
            if r.start >= r.end {
                return Err(StateError::Inconsistent(format!("empty range {r:?}")));
            }
            if let Some(last) = ranges.last().filter(|last| r.start <= last.end) {
                return Err(StateError::Inconsistent(format!(
                    "range {r:?} does not follow {last:?} with a gap"
                )));
            }
            ranges.push(r);
        }
        if let Some(outside) = ranges
            .iter()
            .find(|r| r.start < requested.start || r.end > requested.end)
        {
            return Err(StateError::Inconsistent(format!(
                "it holds samples {outside:?}, outside the requested {requested:?}"
            )));
        }
        let samples = SampleSet { ranges };
        let film = Film::from_bytes(&bytes[header_end..])?;
        if (film.width(), film.height()) != (width, height) {
            return Err(StateError::Inconsistent(format!(
                "the header says {width}×{height}, the film is {}×{}",
                film.width(),
                film.height()
            )));
        }
        let most = samples.len() * u64::from(width) * u64::from(height);
        if film.total_samples() > most {
            return Err(StateError::Inconsistent(format!(
                "the film holds {} samples, more than {} spp of {width}×{height} pixels",
                film.total_samples(),
                samples.len()
            )));
        }
        Ok(Self {
            header: StateHeader {
                identity: RenderIdentity {
                    width,
                    height,
                    seed,
                    scene,
                    settings,
                },
                requested,
                samples,
            },
            film,
        })
    }
}

/// Little-endian fields read in order; running out is corruption.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> Result<[u8; N], StateError> {
        let field = self
            .bytes
            .get(self.at..self.at + N)
            .ok_or(StateError::Corrupted)?;
        self.at += N;
        Ok(field.try_into().expect("N bytes"))
    }

    fn u32(&mut self) -> Result<u32, StateError> {
        self.take().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Result<u64, StateError> {
        self.take().map(u64::from_le_bytes)
    }

    fn range(&mut self) -> Result<Range<u32>, StateError> {
        Ok(self.u32()?..self.u32()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_sets_stay_sorted_and_coalesced_and_refuse_overlaps() {
        let mut set = SampleSet::from_range(8..12);
        for r in [0..4, 12..16, 4..6] {
            set.union(&SampleSet::from_range(r)).unwrap();
        }
        assert_eq!(set.ranges(), &[0..6, 8..16]);
        assert_eq!((set.len(), set.to_string()), (14, "0..6, 8..16".into()));
        assert_eq!(set.union(&SampleSet::from_range(5..9)), Err(0..6));
        assert_eq!(set.union(&SampleSet::from_range(15..20)), Err(8..16));
        // A failed union changes nothing.
        assert_eq!(set.ranges(), &[0..6, 8..16]);
        set.union(&SampleSet::from_range(6..8)).unwrap();
        assert_eq!(set, SampleSet::from_range(0..16));
        assert_eq!(SampleSet::default().to_string(), "none");
        assert!(SampleSet::from_range(3..3).is_empty());
    }

    #[test]
    fn interleaved_sets_unite_into_one_range() {
        let even = SampleSet {
            ranges: (0..1000).map(|i| 2 * i..2 * i + 1).collect(),
        };
        let mut odd = SampleSet {
            ranges: (0..1000).map(|i| 2 * i + 1..2 * i + 2).collect(),
        };
        odd.union(&even).unwrap();
        assert_eq!(odd, SampleSet::from_range(0..2000));
        assert_eq!(odd.union(&even), Err(0..2000));
    }

    fn state() -> RenderState {
        let mut samples = SampleSet::from_range(0..2);
        samples.union(&SampleSet::from_range(5..7)).unwrap();
        RenderState {
            header: StateHeader {
                identity: RenderIdentity {
                    width: 3,
                    height: 2,
                    seed: 7,
                    scene: 0x1234,
                    settings: 0x5678,
                },
                requested: 0..8,
                samples,
            },
            film: Film::new(3, 2),
        }
    }

    #[test]
    fn states_round_trip_and_every_corruption_is_refused() {
        let state = state();
        let bytes = state.to_bytes();
        assert_eq!(RenderState::from_bytes(&bytes).unwrap(), state);
        for i in 0..bytes.len() {
            let mut bad = bytes.clone();
            bad[i] ^= 0x01;
            assert!(RenderState::from_bytes(&bad).is_err(), "flipped byte {i}");
        }
        for n in 0..bytes.len() {
            assert!(RenderState::from_bytes(&bytes[..n]).is_err(), "{n} bytes");
        }
        assert_eq!(
            RenderState::from_bytes(b"MCRFILM\0"),
            Err(StateError::NotAState)
        );
    }

    #[test]
    fn headers_are_verified_before_they_are_read() {
        let state = state();
        let mut bytes = state.to_bytes();
        // Ranges 0..2, 5..7 made to overlap (0..6, 5..7), checksum left as
        // it was: refused as corrupted, not read.
        bytes[RANGE_COUNT_AT + 8..RANGE_COUNT_AT + 12].copy_from_slice(&6u32.to_le_bytes());
        assert_eq!(RenderState::from_bytes(&bytes), Err(StateError::Corrupted));
        // A count over the limit is refused before anything else is read.
        bytes[RANGE_COUNT_AT..RANGE_COUNT_AT + 4].copy_from_slice(&100_000u32.to_le_bytes());
        assert_eq!(
            RenderState::from_bytes(&bytes),
            Err(StateError::TooManyRanges { count: 100_000 })
        );
    }

    #[test]
    fn the_most_ranges_round_trip_and_inconsistent_headers_are_refused() {
        let mut state = state();
        let spp = 2 * MAX_SAMPLE_RANGES as u32;
        state.header.requested = 0..spp;
        state.header.samples = SampleSet {
            ranges: (0..spp).step_by(2).map(|i| i..i + 1).collect(),
        };
        let bytes = state.to_bytes();
        assert_eq!(RenderState::from_bytes(&bytes).unwrap(), state);
        // Checksummed, but holding samples it was not asked for.
        state.header.requested = 0..100;
        let message = RenderState::from_bytes(&state.to_bytes()).unwrap_err();
        assert_eq!(
            message.to_string(),
            "inconsistent state: it holds samples 100..101, outside the requested 0..100"
        );
    }

    #[test]
    fn mismatches_name_the_first_differing_field() {
        let ours = state().header.identity;
        assert_eq!(ours.mismatch(&ours), None);
        let field = |theirs: RenderIdentity| ours.mismatch(&theirs).map(|m| m.field);
        assert_eq!(
            field(RenderIdentity {
                width: 4,
                seed: 1,
                ..ours
            }),
            Some("resolution")
        );
        assert_eq!(
            field(RenderIdentity {
                seed: 1,
                scene: 0,
                ..ours
            }),
            Some("seed")
        );
        assert_eq!(field(RenderIdentity { scene: 0, ..ours }), Some("scene"));
        assert_eq!(
            field(RenderIdentity {
                settings: 0,
                ..ours
            }),
            Some("settings")
        );
        let text = ours
            .mismatch(&RenderIdentity { seed: 3, ..ours })
            .unwrap()
            .describe("b.state", "a.state");
        assert_eq!(text, "different seed: 3 in b.state, 7 in a.state");
    }
}
