//! Resampled importance sampling of direct light (Talbot, Cline & Egbert
//! 2005): the lecture's "product of the three terms", `Le · fr · |cos θ|`,
//! sampled approximately without a closed-form inverse.
//!
//! `M` candidates `y₁ … y_M` are drawn — all by light sampling (a light
//! picked, then a direction by solid angle), or alternately by light and by
//! BSDF sampling, `n_L = ⌈M/2⌉` and `n_B = ⌊M/2⌋` of each — and weighted
//! `wᵢ = p̂(yᵢ) / (n_L p_L(yᵢ) + n_B p_B(yᵢ))` with the unshadowed target
//! `p̂ = luminance(Le · fr · |cos θ|)`. One is kept with probability
//! `wᵢ / Σw` (a reservoir: one pass, nothing stored) and shadow-tested once;
//! `f(y) / p̂(y) · Σw` is unbiased for `∫ f` wherever `p̂ > 0` where `f ≠ 0`,
//! which holds since luminance weighs every channel positively. With one
//! technique this is Talbot's estimator (`Σw = (1/M) Σ p̂/p`); with two, the
//! resampling weights are the balance heuristic's over the candidates'
//! techniques (multiple importance resampling; Bitterli et al. 2020, Lin et
//! al. 2022), which is unbiased for any fixed split. A fixed split, rather
//! than a coin per candidate, keeps the number of light candidates — those
//! that reach a small light — from varying.
//!
//! The domain is the union of the light surfaces (directions at infinity for
//! the environment) and the point lights, whose measure counts them: a point
//! light's candidate has the pick's probability for its density and
//! `I / d² · fr |cos θ|` for its target, as a light sample has. A BSDF
//! candidate's point is the nearest emitter along its direction, ignoring
//! other geometry ([`World::emission_along`]); a light candidate behind
//! another emitter is given the BSDF density as if it were in front, which
//! is wrong only where its shadow ray is blocked (by that emitter) and
//! `f = 0`, where the density does not matter.
//!
//! Multiplying `f` by a deterministic function `m(y)` keeps the estimator
//! unbiased for `∫ m f`: the path tracer weighs the kept candidate by the
//! power heuristic of its *light-sampling* density against its bounce
//! density, and emission found by a bounce by the complementary weight — a
//! partition of unity, as Talbot et al. §4 combine RIS with MIS. (The
//! resampled density itself is unknown; a weight built from an estimate of
//! it would be biased.)

use glam::Vec3;
use sampling::PixelSample;
use sampling::pdf::{Density, Pdf, SolidAngle};

use super::dimensions;
use super::directions::{DirectionSampler, Shading};
use crate::bsdf::Scattered;
use crate::light::LightSampling;
use crate::scene::{Rgb, luminance};
use crate::world::{LightPick, SurfaceHit, World};

/// Where the candidates come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RisSource {
    /// Light sampling: a light picked, a direction on it by solid angle.
    Light,
    /// Light and BSDF sampling in turn (even candidates by light sampling).
    Mis,
}

impl RisSource {
    /// Every source, in the order of the lecture.
    pub const ALL: [Self; 2] = [Self::Light, Self::Mis];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Light => "light",
            Self::Mis => "mis",
        }
    }

    /// The source called `name`, or an error listing the valid names.
    pub fn parse(name: &str) -> Result<Self, String> {
        sampling::names::parse_name(&Self::ALL, name, Self::name, "RIS source")
    }
}

/// The knobs of resampling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RisSettings {
    /// Candidates per resampled sample, `M ≥ 1`.
    pub candidates: u32,
    /// Where they come from.
    pub source: RisSource,
}

impl Default for RisSettings {
    /// Four candidates by light sampling: the most efficient of the settings
    /// measured with one BSDF sample beside them (docs/comparisons.md).
    fn default() -> Self {
        Self {
            candidates: 4,
            source: RisSource::Light,
        }
    }
}

/// The candidate kept: where its shadow ray goes and what it adds if unblocked.
#[derive(Clone, Copy, Debug)]
pub struct Resampled {
    /// The direction towards it (world space).
    pub wi: Vec3,
    /// The distance to it (infinite for the environment).
    pub distance: f32,
    /// `f(y) / p̂(y) · Σw`, with `f = Le · fr |cos θ|`.
    pub value: Rgb,
    /// Its density under light sampling (a light pick times its solid-angle
    /// density), for MIS against a bounce; `None` for a point light.
    pub light_pdf: Option<Pdf<SolidAngle>>,
}

/// One candidate, before weighting.
struct Candidate {
    wi: Vec3,
    /// The BSDF sampling density of `wi` where BSDF candidates are drawn too.
    bsdf_pdf: f32,
    distance: f32,
    /// `Le · fr |cos θ|`.
    f: Rgb,
    /// The density of light sampling at it (`Delta` for a point light, with
    /// the pick's probability in `pick`).
    light: Density<SolidAngle>,
    pick: f32,
}

/// Where resampling happens: the shading point and how lights are drawn.
pub struct Resampler<'a> {
    /// The scene.
    pub world: &'a World,
    /// The surface.
    pub hit: &'a SurfaceHit,
    /// Its material and outgoing direction.
    pub shading: &'a Shading<'a>,
    /// The distribution that picks lights.
    pub pick: LightPick,
    /// How a picked light is sampled.
    pub sampling: LightSampling,
}

impl Resampler<'_> {
    /// One resampled sample of `settings.candidates` candidates, candidate
    /// `i` drawing from dimension block `block(i)`; `None` when every
    /// candidate has target 0. Counts in `rays` the rays BSDF candidates
    /// test against the emitters.
    pub fn sample(
        &self,
        settings: RisSettings,
        numbers: &mut PixelSample,
        block: impl Fn(u32) -> u32,
        rays: &mut u32,
    ) -> Option<Resampled> {
        let m = settings.candidates;
        let counts = match settings.source {
            RisSource::Light => (m as f32, 0.0),
            RisSource::Mis => (m.div_ceil(2) as f32, (m / 2) as f32),
        };
        let mut kept: Option<(Candidate, f32)> = None;
        let mut weight_sum = 0.0f32;
        for i in 0..m {
            let k = block(i);
            let candidate = if settings.source == RisSource::Mis && i % 2 == 1 {
                self.bsdf_candidate(numbers, k, rays)
            } else {
                self.light_candidate(numbers, k, counts.1 > 0.0)
            };
            let Some(candidate) = candidate else {
                continue;
            };
            let target = luminance(candidate.f);
            if target <= 0.0 {
                continue;
            }
            let density = self.candidates_density(counts, &candidate);
            if density.is_nan() || density <= 0.0 {
                continue;
            }
            let weight = target / density;
            weight_sum += weight;
            // Kept with probability w / Σw so far: always the first.
            if dimensions::reservoir(numbers, k) * weight_sum < weight {
                kept = Some((candidate, target));
            }
        }
        let (kept, target) = kept?;
        let light_pdf = match kept.light {
            Density::Delta => None,
            Density::Continuous(pdf) => Some(Pdf::new(pdf.value() * kept.pick)),
        };
        Some(Resampled {
            wi: kept.wi,
            distance: kept.distance,
            value: kept.f * (weight_sum / target),
            light_pdf,
        })
    }

    /// `n_L p_L + n_B p_B` at `candidate` for `(n_L, n_B)` light and BSDF
    /// candidates (a point light: `n_L` times its pick's probability, which
    /// BSDF sampling cannot draw).
    fn candidates_density(&self, (lights, bsdfs): (f32, f32), candidate: &Candidate) -> f32 {
        let light = match candidate.light {
            Density::Delta => return lights * candidate.pick,
            Density::Continuous(pdf) => pdf.value() * candidate.pick,
        };
        lights * light + bsdfs * candidate.bsdf_pdf
    }

    /// A light picked and a direction drawn on it (with its BSDF density
    /// where `with_bsdf_pdf`); `None` where its target is 0.
    fn light_candidate(
        &self,
        numbers: &mut PixelSample,
        k: u32,
        with_bsdf_pdf: bool,
    ) -> Option<Candidate> {
        let world = self.world;
        let ctx = self.hit.light_context();
        let (light, pick) =
            world.choose_light(self.pick, &ctx, || dimensions::light_pick(numbers, k))?;
        let u = dimensions::light_point(numbers, k);
        let sample = world.lights()[light].sample(&ctx, u, self.sampling)?;
        if sample.radiance == Rgb::ZERO {
            return None;
        }
        // fr and its density share their costly terms (a cosᵐ): one call.
        let (f_cos, bsdf_pdf) = if with_bsdf_pdf {
            let (f_cos, pdf) = self.shading.eval_pdf(DirectionSampler::Bsdf, sample.wi);
            (f_cos, pdf.value())
        } else {
            (self.shading.eval(sample.wi).0, 0.0)
        };
        Some(Candidate {
            wi: sample.wi,
            bsdf_pdf,
            distance: sample.distance,
            f: f_cos * sample.radiance,
            light: sample.pdf,
            pick: pick.value(),
        })
    }

    /// A direction drawn by the material, and the emission it meets first
    /// (found by a ray against the emitters, counted in `rays`); `None` where
    /// its target is 0.
    fn bsdf_candidate(
        &self,
        numbers: &mut PixelSample,
        k: u32,
        rays: &mut u32,
    ) -> Option<Candidate> {
        let (world, shading) = (self.world, self.shading);
        let u = dimensions::direction(numbers, k);
        let lobe = || dimensions::lobe(numbers, k);
        // A delta lobe's direction is no candidate: its density is no
        // number to resample by, and the strategy's own BSDF samples, which
        // weigh it 1, bring what it sees.
        let Scattered::Continuous {
            wi: wi_local,
            pdf: bsdf_pdf,
            f,
        } = DirectionSampler::Bsdf.sample_eval(shading, lobe, u)?
        else {
            return None;
        };
        let f_cos = f * wi_local.z.abs();
        if f_cos == Rgb::ZERO {
            return None;
        }
        let wi = shading.frame.to_world(wi_local);
        *rays += 1;
        let ray = crate::geometry::Ray {
            origin: world.spawn_origin(self.hit, wi),
            direction: wi,
            t_max: f32::INFINITY,
        };
        let seen = world.emission_along(&ray)?;
        let ctx = self.hit.light_context();
        let pdf = world.lights()[seen.light].pdf(&ctx, wi, seen.point.as_ref(), self.sampling);
        Some(Candidate {
            wi,
            bsdf_pdf: bsdf_pdf.value(),
            distance: seen.distance,
            f: f_cos * seen.radiance,
            light: Density::Continuous(pdf),
            pick: world
                .light_probability_with(self.pick, seen.light, &ctx)
                .value(),
        })
    }
}
