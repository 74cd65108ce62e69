//! An integrator's settings as named fields (JSON), for `render --stats`
//! and the lab's reports: the kind and every knob by its command-line name,
//! not Rust `Debug` text.

use render::integrator::{DirectionSampler, Integrator, LightAllocation};
use render::light::LightSampling;
use serde_json::{Value, json};

/// The name of a direction sampler as the command line spells it.
fn direction_name(sampler: DirectionSampler) -> &'static str {
    match sampler {
        DirectionSampler::UniformHemisphere => "uniform-hemisphere",
        DirectionSampler::ThetaPhi => "theta-phi",
        DirectionSampler::Cosine => "cosine",
        DirectionSampler::Bsdf => "bsdf",
    }
}

/// `integrator` as `{"kind": …, knob: value, …}`.
pub fn integrator(integrator: &Integrator) -> Value {
    match integrator {
        Integrator::Direct(s) => {
            let heuristic = if s.heuristic.beta() == 1.0 {
                "balance"
            } else {
                "power"
            };
            json!({
                "kind": "direct",
                "strategy": s.strategy.name(),
                "light_samples": s.light_samples,
                "bsdf_samples": s.bsdf_samples,
                "light_allocation": match s.allocation {
                    LightAllocation::PerLight => "per-light",
                    LightAllocation::Total => "total",
                },
                "light_pick": s.pick.name(),
                "mis_heuristic": heuristic,
                "mis_beta": s.heuristic.beta(),
                "hide_emitters": s.hide_emitters,
                "ris_candidates": s.ris.candidates,
                "ris_source": s.ris.source.name(),
            })
        }
        Integrator::Path(s) => json!({
            "kind": "path",
            "max_depth": s.max_depth,
            "rr_depth": s.rr_depth,
            "nee": if s.nee { "on" } else { "off" },
            "bounce": match s.bounce {
                DirectionSampler::UniformHemisphere => "uniform",
                other => direction_name(other),
            },
            "nee_sampling": match (s.nee_ris, s.light_sampling) {
                (Some(_), _) => "ris",
                (None, LightSampling::Area) => "area",
                (None, LightSampling::SolidAngle) => "solid-angle",
                (None, LightSampling::Auto) => "auto",
            },
            "ris_candidates": s.nee_ris.map(|r| r.candidates),
            "ris_source": s.nee_ris.map(|r| r.source.name()),
            "light_pick": s.light_pick.name(),
            "hide_emitters": s.hide_emitters,
        }),
        Integrator::Ao(s) => json!({
            "kind": "ao",
            "ao_sampling": direction_name(s.sampler),
            "ao_distance": if s.distance.is_finite() { json!(s.distance) } else { json!("infinite") },
            "ao_samples": s.samples,
        }),
        Integrator::Albedo => json!({"kind": "albedo"}),
        Integrator::Normals => json!({"kind": "normals"}),
    }
}
