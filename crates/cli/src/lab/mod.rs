//! The estimator lab: `compare`, `diff` and `convergence` — which estimator
//! is better, where, by how much, and why, as measurements and pictures.
//!
//! Shared here: the scene set-up for the direct integrator, the progressive
//! render that snapshots the film's mean at every power of two, the reference
//! (read from a file or rendered), and small file helpers (PNG of 8-bit
//! pixels, base64, the embedded font).
//!
//! The power-of-two series reuses samples exactly: the render of `N` spp is
//! the merge of the renders of samples `[0, 1)`, `[1, 2)`, `[2, 4)`, … (the
//! render loop's `first_sample` ranges), so the snapshot at `2^k` spp holds
//! the first `2^k` samples of every pixel of the final image.

pub mod colormap;
pub mod compare;
pub mod convergence;
pub mod diff;
pub mod grid;
pub mod heatmap;
pub mod plots;
pub mod report;
pub mod table;
pub mod warp;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::Args;
use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};
use render::film::Film;
use render::image_io::{Image, WriteOptions, read_image, write_image};
use render::integrator::{Integrator, Strategy};
use render::metrics::{self, ErrorMetrics};
use render::renderer::{self, RenderSettings};
use render::scene::IntegratorKind;
use render::world::World;
use sampling::{Sampler, SamplerKind};

use crate::output::create_output_dir;
use crate::scene_args::SceneArgs;
use crate::workers::{cancel_flag, thread_pool};

/// The reference is rendered with this many times the compared budget.
pub const REFERENCE_FACTOR: u32 = 16;

/// The strategy a reference is rendered with when none is given.
pub const REFERENCE_STRATEGY: Strategy = Strategy::Mis;

/// Added to the seed for a rendered reference, so its noise is independent of
/// the compared renders (the same samples would hide the error of `mis`).
const REFERENCE_SEED_OFFSET: u64 = 0x9E37_79B9_7F4A_7C15;

/// The options of the lab commands that render (`compare`, `convergence`):
/// the reference, where the files go, the seed and the worker threads.
#[derive(Args, Debug)]
pub struct LabArgs {
    /// Reference image (.exr, .pfm, .hdr, .png) of the same size. Without one,
    /// `mis` is rendered at 16× the budget with an independent seed.
    #[arg(long, value_name = "FILE")]
    reference: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seed of every random stream (the same for every strategy).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true)]
    pub seed: u64,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    threads: Option<usize>,
}

impl LabArgs {
    /// Creates the output directory, loads `scene` and gets the reference:
    /// what every strategy is then rendered and measured with, within the
    /// budget of `spp` and `time` (see [`Budget::from_options`]).
    pub fn start(&self, scene: &SceneArgs, spp: Option<u32>, time: Option<f64>) -> Result<Session> {
        create_output_dir(&self.out)?;
        let scene = LabScene::load(scene, self.threads)?;
        let budget = Budget::from_options(spp, time, scene.spp)?;
        let cancel = cancel_flag()?;
        let reference = reference(
            &scene,
            self.reference.as_deref(),
            budget,
            self.seed,
            &cancel,
        )?;
        Ok(Session {
            scene,
            budget,
            reference,
            seed: self.seed,
            cancel,
        })
    }
}

/// What the lab renders and compares: a strategy with a sampler, under a name
/// (the strategy's, or `strategy+sampler` when samplers are compared).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Technique {
    /// The direct-lighting strategy.
    pub strategy: Strategy,
    /// Where its numbers come from.
    pub sampler: SamplerKind,
    /// The name in tables, plots and file names.
    pub name: String,
}

impl Technique {
    /// `strategy` with `sampler`, named after the strategy alone, or after
    /// both when `show_sampler`.
    pub fn new(strategy: Strategy, sampler: SamplerKind, show_sampler: bool) -> Self {
        let name = if show_sampler {
            format!("{}+{}", strategy.name(), sampler.name())
        } else {
            strategy.name().to_owned()
        };
        Self {
            strategy,
            sampler,
            name,
        }
    }

    /// Every strategy of `strategies` with every sampler of `samplers` (the
    /// independent one when empty), samplers named when any is given.
    pub fn product(strategies: &[Strategy], samplers: &[SamplerKind]) -> Vec<Self> {
        let show = !samplers.is_empty();
        let samplers = if show {
            samplers
        } else {
            &[SamplerKind::Independent]
        };
        strategies
            .iter()
            .flat_map(|&s| samplers.iter().map(move |&k| Self::new(s, k, show)))
            .collect()
    }
}

/// A loaded scene, its budget and reference: renders of strategies to compare.
pub struct Session {
    /// The scene.
    pub scene: LabScene,
    /// The budget of every render.
    pub budget: Budget,
    /// What every render is measured against.
    pub reference: Reference,
    /// The seed of every render.
    seed: u64,
    /// Set by SIGINT/SIGTERM.
    cancel: Arc<AtomicBool>,
}

impl Session {
    /// Renders `technique` within the budget, measured against the reference
    /// at every snapshot (warning first if it cannot see the point lights).
    pub fn render(&self, technique: &Technique) -> Result<Progressive> {
        self.scene.warn_about_unseen_lights(technique.strategy);
        render_progressive(
            &self.scene,
            technique,
            self.seed,
            self.budget,
            Some(&self.reference.image),
            &self.cancel,
        )
    }
}

/// A scene ready for the direct integrator.
pub struct LabScene {
    /// Where it came from (the file, or the built-in Cornell box), for reports.
    pub source: String,
    /// The built world.
    pub world: World,
    /// The direct integrator with the scene's settings (its strategy is replaced per render).
    pub integrator: Integrator,
    /// Film width.
    pub width: u32,
    /// Film height.
    pub height: u32,
    /// The scene's samples per pixel.
    pub spp: u32,
    /// The worker threads.
    pub pool: rayon::ThreadPool,
}

impl LabScene {
    /// Load `args`' scene and build it with `threads` workers (all cores when `None`).
    pub fn load(args: &SceneArgs, threads: Option<usize>) -> Result<Self> {
        let pool = thread_pool(threads)?;
        let mut scene = args.load()?.scene;
        scene.integrator.kind = IntegratorKind::Direct;
        let world = pool.install(|| World::build(&scene))?;
        let integrator = Integrator::new(&scene.integrator)
            .map_err(|e| anyhow::anyhow!("{}: integrator: {e}", scene.source))?;
        Ok(Self {
            source: scene.source.to_string(),
            world,
            integrator,
            width: scene.film.width,
            height: scene.film.height,
            spp: scene.spp,
            pool,
        })
    }

    /// The direct integrator with `strategy`.
    pub fn integrator(&self, strategy: Strategy) -> Integrator {
        let mut integrator = self.integrator;
        if let Integrator::Direct(settings) = &mut integrator {
            settings.strategy = strategy;
        }
        integrator
    }

    /// Warns when `strategy` cannot see the scene's point lights.
    pub fn warn_about_unseen_lights(&self, strategy: Strategy) {
        let delta = self.world.lights().iter().filter(|l| l.is_delta()).count();
        if delta > 0 && !strategy.samples_lights() {
            eprintln!(
                "mcrender: warning: strategy {} cannot see the scene's {delta} point light(s): \
                 its error includes their missing light",
                strategy.name()
            );
        }
    }
}

/// How much one render may do: `spp` samples per pixel at most, and at most
/// `time` (stopping at the first pass boundary past it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Samples per pixel (the cap when `time` is set).
    pub spp: u32,
    /// Wall time of the render loop.
    pub time: Option<Duration>,
}

impl Budget {
    /// The budget from `--spp` and `--time`; without either, the scene's spp.
    /// With `--time` alone the spp are unbounded.
    pub fn from_options(spp: Option<u32>, time: Option<f64>, scene_spp: u32) -> Result<Self> {
        let time = crate::workers::time_budget(time)?;
        let spp = match (spp, time) {
            (Some(0), _) => bail!("--spp must be at least 1"),
            (Some(n), _) => n,
            (None, Some(_)) => u32::MAX / 2,
            (None, None) if scene_spp == 0 => bail!("--spp must be at least 1"),
            (None, None) => scene_spp,
        };
        Ok(Self { spp, time })
    }

    /// The budget of a reference: [`REFERENCE_FACTOR`] times the spp and the time.
    pub fn reference(&self) -> Self {
        Self {
            spp: self.spp.saturating_mul(REFERENCE_FACTOR).min(u32::MAX / 2),
            time: self.time.map(|t| t * REFERENCE_FACTOR),
        }
    }

    /// "64 spp" or "2.5 s" (and its spp cap when one was given), for reports.
    pub fn describe(&self) -> String {
        match self.time {
            None => format!("equal samples: {} spp", self.spp),
            Some(t) if self.spp < u32::MAX / 2 => {
                format!(
                    "equal time: {:.3} s (at most {} spp)",
                    t.as_secs_f64(),
                    self.spp
                )
            }
            Some(t) => format!("equal time: {:.3} s", t.as_secs_f64()),
        }
    }
}

/// The error of the progressive render at one snapshot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot {
    /// Samples per pixel so far.
    pub spp: u32,
    /// Render-loop seconds so far.
    pub seconds: f64,
    /// Rays so far.
    pub rays: u64,
    /// The error of the mean against the reference.
    pub metrics: ErrorMetrics,
}

/// A finished progressive render.
pub struct Progressive {
    /// The film of every sample.
    pub film: Film,
    /// Samples per pixel it holds.
    pub spp: u32,
    /// Seconds in the render loop (snapshots not counted).
    pub seconds: f64,
    /// Rays traced.
    pub rays: u64,
    /// The error at spp 1, 2, 4, … and at the final spp (empty without a reference).
    pub snapshots: Vec<Snapshot>,
}

/// Renders `technique` within `budget` as renders of samples `[0, 1)`,
/// `[1, 2)`, `[2, 4)`, … merged into one film, measuring the mean against
/// `reference` (if given) after each. The sampler is built for the budget's
/// spp (a stratified render is fully stratified only at its last snapshot).
pub fn render_progressive(
    scene: &LabScene,
    technique: &Technique,
    seed: u64,
    budget: Budget,
    reference: Option<&Image>,
    cancel: &AtomicBool,
) -> Result<Progressive> {
    let integrator = scene.integrator(technique.strategy);
    let sampler = Sampler::new(technique.sampler, budget.spp);
    let mut film = Film::new(scene.width, scene.height);
    let (mut spp, mut seconds, mut rays) = (0u32, 0.0f64, 0u64);
    let mut snapshots = Vec::new();
    let mut next = 1u32;
    while spp < budget.spp {
        let end = next.min(budget.spp);
        let time_limit = match budget.time {
            Some(total) => {
                let left = total.as_secs_f64() - seconds;
                if left <= 0.0 {
                    break;
                }
                Some(Duration::from_secs_f64(left))
            }
            None => None,
        };
        let settings = RenderSettings {
            spp: end - spp,
            first_sample: spp,
            seed,
            sampler,
            time_limit,
        };
        let outcome = scene.pool.install(|| {
            renderer::render(
                &scene.world,
                &integrator,
                scene.width,
                scene.height,
                &settings,
                cancel,
                |_| {},
            )
        });
        if outcome.cancelled {
            bail!("interrupted while rendering {}", technique.name);
        }
        film.merge(&outcome.film)
            .context("internal error: film sizes differ")?;
        spp += outcome.spp_done;
        seconds += outcome.elapsed.as_secs_f64();
        rays += outcome.rays;
        if let Some(reference) = reference {
            let metrics = metrics::compare(&film.mean_image(), reference)
                .context("internal error: cannot compare with the reference")?;
            snapshots.push(Snapshot {
                spp,
                seconds,
                rays,
                metrics,
            });
        }
        if outcome.spp_done < settings.spp {
            break; // the time ran out inside this range
        }
        next = next.saturating_mul(2);
    }
    Ok(Progressive {
        film,
        spp,
        seconds,
        rays,
        snapshots,
    })
}

/// Where the reference came from.
#[derive(Clone, Debug, PartialEq)]
pub enum ReferenceSource {
    /// Read from this file.
    File(PathBuf),
    /// Rendered by the lab.
    Rendered {
        /// The strategy.
        strategy: Strategy,
        /// Samples per pixel.
        spp: u32,
        /// Render-loop seconds.
        seconds: f64,
        /// Its seed.
        seed: u64,
    },
}

/// The image every error is measured against.
pub struct Reference {
    /// The image.
    pub image: Image,
    /// Where it came from.
    pub source: ReferenceSource,
}

impl Reference {
    /// One sentence for reports.
    pub fn describe(&self) -> String {
        match &self.source {
            ReferenceSource::File(path) => format!("reference: {}", path.display()),
            ReferenceSource::Rendered {
                strategy,
                spp,
                seconds,
                seed,
            } => format!(
                "no --reference given: the reference was rendered by this run with {} at {spp} spp \
                 ({REFERENCE_FACTOR}× the budget, {seconds:.2} s, independent seed {seed}); \
                 its own noise is included in every error",
                strategy.name()
            ),
        }
    }
}

/// The reference: `path` read and checked against the film size, or (without
/// one) [`REFERENCE_STRATEGY`] rendered with [`Budget::reference`].
pub fn reference(
    scene: &LabScene,
    path: Option<&Path>,
    budget: Budget,
    seed: u64,
    cancel: &AtomicBool,
) -> Result<Reference> {
    if let Some(path) = path {
        let image = read_image(path)?;
        if (image.width(), image.height()) != (scene.width, scene.height) {
            bail!(
                "{}: the reference is {}×{} but {} renders {}×{}",
                path.display(),
                image.width(),
                image.height(),
                scene.source,
                scene.width,
                scene.height
            );
        }
        if let Some(i) = image.pixels().iter().position(|p| !p.is_finite()) {
            let width = image.width() as usize;
            bail!(
                "{}: reference pixel ({}, {}) is not finite",
                path.display(),
                i % width,
                i / width
            );
        }
        return Ok(Reference {
            image,
            source: ReferenceSource::File(path.to_owned()),
        });
    }
    let seed = seed.wrapping_add(REFERENCE_SEED_OFFSET);
    let budget = budget.reference();
    eprintln!(
        "mcrender: no --reference: rendering one with {} ({}× the budget)",
        REFERENCE_STRATEGY.name(),
        REFERENCE_FACTOR
    );
    let technique = Technique::new(REFERENCE_STRATEGY, SamplerKind::Independent, false);
    let render = render_progressive(scene, &technique, seed, budget, None, cancel)?;
    Ok(Reference {
        image: render.film.mean_image(),
        source: ReferenceSource::Rendered {
            strategy: REFERENCE_STRATEGY,
            spp: render.spp,
            seconds: render.seconds,
            seed,
        },
    })
}

/// Writes `image` as `stem.exr` and `stem.png` in `dir`.
pub fn write_exr_and_png(dir: &Path, stem: &str, image: &Image, exposure: f32) -> Result<()> {
    let options = WriteOptions {
        exposure_stops: exposure,
    };
    write_image(&dir.join(format!("{stem}.exr")), image, &options)?;
    write_image(&dir.join(format!("{stem}.png")), image, &options)?;
    Ok(())
}

/// An 8-bit RGB picture, row-major from the top row.
#[derive(Clone, Debug, PartialEq)]
pub struct Picture {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// R, G, B bytes, `3 × width × height` of them.
    pub rgb: Vec<u8>,
}

impl Picture {
    /// A `width` × `height` picture of one colour.
    pub fn filled(width: u32, height: u32, colour: [u8; 3]) -> Self {
        Self {
            width,
            height,
            rgb: colour
                .iter()
                .copied()
                .cycle()
                .take(3 * width as usize * height as usize)
                .collect(),
        }
    }

    /// Sets pixel `(x, y)`; outside the picture it does nothing.
    pub fn set(&mut self, x: u32, y: u32, colour: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = 3 * (y as usize * self.width as usize + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&colour);
        }
    }

    /// Copies `other` with its top-left corner at `(x, y)`, clipped.
    pub fn blit(&mut self, other: &Picture, x: u32, y: u32) {
        for oy in 0..other.height {
            for ox in 0..other.width {
                let i = 3 * (oy as usize * other.width as usize + ox as usize);
                self.set(
                    x + ox,
                    y + oy,
                    [other.rgb[i], other.rgb[i + 1], other.rgb[i + 2]],
                );
            }
        }
    }

    /// The sRGB preview of a linear image after `exposure` stops, each pixel
    /// repeated `scale` × `scale` times.
    pub fn from_image(image: &Image, exposure: f32, scale: u32) -> Self {
        let gain = exposure.exp2();
        Self::from_fn(image.width(), image.height(), scale, |x, y| {
            (image.get(x, y) * gain).to_array().map(srgb8)
        })
    }

    /// The picture whose source pixel `(x, y)` of a `width` × `height` grid is
    /// `colour(x, y)`, each repeated `scale` × `scale` times.
    pub fn from_fn(
        width: u32,
        height: u32,
        scale: u32,
        mut colour: impl FnMut(u32, u32) -> [u8; 3],
    ) -> Self {
        let scale = scale.max(1);
        let mut picture = Self::filled(width * scale, height * scale, [0; 3]);
        for y in 0..height {
            for x in 0..width {
                let c = colour(x, y);
                for dy in 0..scale {
                    for dx in 0..scale {
                        picture.set(x * scale + dx, y * scale + dy, c);
                    }
                }
            }
        }
        picture
    }

    /// The picture as PNG bytes.
    pub fn png_bytes(&self) -> Result<Vec<u8>> {
        let mut bytes = Vec::new();
        PngEncoder::new(&mut bytes)
            .write_image(&self.rgb, self.width, self.height, ExtendedColorType::Rgb8)
            .map_err(|e| anyhow::anyhow!("cannot encode a PNG: {e}"))?;
        Ok(bytes)
    }

    /// Writes the picture as a PNG file.
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let bytes = self
            .png_bytes()
            .with_context(|| path.display().to_string())?;
        std::fs::write(path, bytes).with_context(|| format!("{}: cannot write", path.display()))
    }
}

/// Where a [`Label`]'s position lies on its text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// The top-left corner.
    TopLeft,
    /// The middle of the left edge.
    CentreLeft,
}

/// A line of text to draw on a [`Picture`], in DejaVu Sans.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// The text.
    pub text: String,
    /// Column of the anchor.
    pub x: i32,
    /// Row of the anchor.
    pub y: i32,
    /// Font size in pixels.
    pub size: f64,
    /// Bold or regular.
    pub bold: bool,
    /// Which point of the text `(x, y)` is.
    pub anchor: Anchor,
}

impl Label {
    /// Regular black text of `size` pixels anchored at its top-left corner.
    pub fn new(text: impl Into<String>, x: i32, y: i32, size: f64) -> Self {
        Self {
            text: text.into(),
            x,
            y,
            size,
            bold: false,
            anchor: Anchor::TopLeft,
        }
    }

    /// The same label in bold.
    pub fn bold(mut self) -> Self {
        self.bold = true;
        self
    }

    /// The same label with another anchor.
    pub fn anchored(mut self, anchor: Anchor) -> Self {
        self.anchor = anchor;
        self
    }
}

impl Picture {
    /// Draws `labels` in black (plotters' bitmap backend on the picture's bytes).
    pub fn draw_labels(&mut self, labels: &[Label]) -> Result<()> {
        use plotters::prelude::*;
        use plotters::style::text_anchor::{HPos, Pos, VPos};
        register_font();
        let (width, height) = (self.width, self.height);
        let root = BitMapBackend::with_buffer(&mut self.rgb, (width, height)).into_drawing_area();
        for label in labels {
            let style = if label.bold {
                FontStyle::Bold
            } else {
                FontStyle::Normal
            };
            let pos = match label.anchor {
                Anchor::TopLeft => Pos::new(HPos::Left, VPos::Top),
                Anchor::CentreLeft => Pos::new(HPos::Left, VPos::Center),
            };
            let font = ("sans-serif", label.size)
                .into_font()
                .style(style)
                .color(&BLACK)
                .pos(pos);
            root.draw(&Text::new(label.text.as_str(), (label.x, label.y), font))
                .map_err(|e| anyhow::anyhow!("cannot draw text: {e}"))?;
        }
        root.present()
            .map_err(|e| anyhow::anyhow!("cannot draw text: {e}"))?;
        Ok(())
    }
}

/// The 8-bit sRGB code of a linear value clamped to [0, 1] (NaN → 0).
fn srgb8(linear: f32) -> u8 {
    if linear.is_nan() || linear <= 0.0 {
        0
    } else if linear >= 1.0 {
        255
    } else {
        (render::image_io::linear_to_srgb(linear) * 255.0).round() as u8
    }
}

/// The integer magnification that makes a `width` × `height` image about
/// 256 pixels on its longer side (1 for images already that large, at most 16).
pub fn preview_scale(width: u32, height: u32) -> u32 {
    let longest = width.max(height).max(1);
    256u32.div_ceil(longest).clamp(1, 16)
}

/// Registers DejaVu Sans (embedded in the binary) as plotters' `sans-serif`, once.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        use plotters::style::FontStyle;
        // The fonts are valid TrueType files: registration cannot fail, and
        // if it did the text would be missing, not the render.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Standard base64 (RFC 4648, with padding) of `bytes`, for data URIs.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(ALPHABET[(n >> shift) as usize & 63] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc_4648() {
        for (input, output) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), output);
        }
    }

    #[test]
    fn budgets() {
        let b = Budget::from_options(None, None, 64).unwrap();
        assert_eq!((b.spp, b.time), (64, None));
        assert_eq!(b.reference().spp, 64 * REFERENCE_FACTOR);
        assert!(Budget::from_options(Some(0), None, 64).is_err());
        assert!(Budget::from_options(None, Some(-1.0), 64).is_err());
        assert!(Budget::from_options(None, Some(f64::NAN), 64).is_err());
        let t = Budget::from_options(None, Some(0.5), 64).unwrap();
        assert_eq!(t.time, Some(Duration::from_millis(500)));
        assert_eq!(t.reference().time, Some(Duration::from_secs(8)));
    }
}
