//! What the lab compares (`Variant`): a name and the `render` options it
//! stands for — `--variant NAME='OPTIONS'`, parsed by `render`'s own parser
//! ([`RenderOptions::parse_tokens`]), so that a variant means exactly what
//! the same flags mean to `render`. `--strategies` and `--samplers` are
//! shorthands that generate variants (`--strategy S`, named `S`; with
//! samplers `--strategy S --sampler K`, named `S+K`).

use anyhow::{Result, bail};
use render::integrator::Strategy;
use sampling::SamplerKind;

use crate::render_options::RenderOptions;

/// A named set of render options: one column of a comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// The name in tables, plots and file names.
    pub name: String,
    /// The options, as `render` would read them.
    pub options: RenderOptions,
    /// The options as given (`--strategy mis --light-samples 4`), for reports.
    pub spec: String,
}

impl Variant {
    /// The variant `name` of the options `spec` (whitespace-separated tokens).
    pub fn new(name: &str, spec: &str) -> Result<Self> {
        check_name(name)?;
        let tokens: Vec<&str> = spec.split_whitespace().collect();
        let options = RenderOptions::parse_tokens(&tokens)
            .map_err(|e| anyhow::anyhow!("--variant {name}: {}", crate::one_line(&e)))?;
        Ok(Self {
            name: name.to_owned(),
            options,
            spec: tokens.join(" "),
        })
    }

    /// `NAME=OPTIONS` (the argument of `--variant`), as a clap value parser.
    pub fn parse_arg(text: &str) -> Result<Self, String> {
        let Some((name, spec)) = text.split_once('=') else {
            return Err(format!(
                "expected NAME='RENDER OPTIONS' (e.g. per-light='--light-allocation per-light'), got `{text}`"
            ));
        };
        Self::new(name.trim(), spec).map_err(|e| crate::one_line(&e))
    }

    /// The `--strategies` shorthand: `--strategy S`, named `S`.
    pub fn strategy(strategy: Strategy) -> Self {
        let name = strategy.name();
        Self::new(name, &format!("--strategy {name}")).expect("a strategy is valid options")
    }

    /// This variant with `--sampler K` added, named `NAME+K`; fails if it
    /// chooses a sampler already.
    pub fn with_sampler(&self, sampler: SamplerKind) -> Result<Self> {
        if self.options.sampler.is_some() {
            bail!(
                "--samplers: variant {} already chooses its sampler ({})",
                self.name,
                self.spec
            );
        }
        let spec = format!("{} --sampler {}", self.spec, sampler.name());
        Self::new(&format!("{}+{}", self.name, sampler.name()), spec.trim())
    }
}

/// A variant's name: it names files, so letters, digits and `-_+.` alone.
fn check_name(name: &str) -> Result<()> {
    let allowed = |c: char| c.is_ascii_alphanumeric() || "-_+.".contains(c);
    if name.is_empty() || name == "reference" || !name.chars().all(allowed) || name.starts_with('.')
    {
        bail!(
            "--variant: `{name}` is not a variant name (letters, digits and - _ + ., not `reference`)"
        );
    }
    Ok(())
}

/// The variants of a lab command: those of `strategies` (all of them when
/// nothing is given), then the explicit ones, each with every sampler of
/// `samplers` when any; names must differ.
pub fn variants(
    strategies: &[Strategy],
    samplers: &[SamplerKind],
    explicit: &[Variant],
) -> Result<Vec<Variant>> {
    check_distinct(strategies, Strategy::name, "--strategies")?;
    check_distinct(samplers, SamplerKind::name, "--samplers")?;
    let shorthand: &[Strategy] = if strategies.is_empty() && explicit.is_empty() {
        &Strategy::ALL
    } else {
        strategies
    };
    let mut list: Vec<Variant> = shorthand.iter().map(|&s| Variant::strategy(s)).collect();
    list.extend(explicit.iter().cloned());
    if !samplers.is_empty() {
        list = list
            .iter()
            .flat_map(|v| samplers.iter().map(move |&k| v.with_sampler(k)))
            .collect::<Result<_>>()?;
    }
    for (i, v) in list.iter().enumerate() {
        if list[..i].iter().any(|w| w.name == v.name) {
            bail!("variant {} is given twice", v.name);
        }
    }
    Ok(list)
}

/// Fails when `list` names one member twice.
fn check_distinct<T: PartialEq + Copy>(
    list: &[T],
    name: impl Fn(T) -> &'static str,
    flag: &str,
) -> Result<()> {
    for (i, x) in list.iter().enumerate() {
        if list[..i].contains(x) {
            bail!("{flag}: {} is listed twice", name(*x));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_and_shorthands() {
        let v = Variant::parse_arg(
            "nl4='--strategy mis  --light-samples 4'"
                .replace('\'', "")
                .as_str(),
        )
        .unwrap();
        assert_eq!(v.name, "nl4");
        assert_eq!(v.spec, "--strategy mis --light-samples 4");
        assert_eq!(v.options.direct.light_samples, Some(4));
        assert!(Variant::parse_arg("no-equals").is_err());
        assert!(Variant::parse_arg("a/b=--strategy mis").is_err());
        assert!(
            Variant::parse_arg("x=--strategy nope")
                .unwrap_err()
                .contains("nope")
        );
        let all = variants(&[], &[], &[]).unwrap();
        assert_eq!(all.len(), Strategy::ALL.len());
        let both = variants(
            &[Strategy::Mis],
            &[SamplerKind::Independent, SamplerKind::Sobol],
            &[v],
        )
        .unwrap();
        let names: Vec<&str> = both.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "mis+independent",
                "mis+sobol",
                "nl4+independent",
                "nl4+sobol"
            ]
        );
        assert_eq!(both[1].options.sampler, Some(SamplerKind::Sobol));
        let sobol = Variant::new("s", "--sampler sobol").unwrap();
        assert!(variants(&[], &[SamplerKind::Sobol], &[sobol]).is_err());
        assert!(variants(&[Strategy::Mis, Strategy::Mis], &[], &[]).is_err());
    }
}
