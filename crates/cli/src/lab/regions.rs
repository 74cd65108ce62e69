//! Where the lab measures (`Regions`): the whole image, and the blocks
//! asked for with `--region NAME=x0,y0,x1,y1` (pixels x0 ≤ x < x1,
//! y0 ≤ y < y1, row 0 at the top) and `--mask FILE.png` (the pixels whose
//! mask value is above ½); `--exclude-emitters` drops from every one of them
//! the pixels that see a light directly (an emitter surface, or the
//! environment), whose huge values would otherwise dominate RMSE.

use std::path::Path;

use anyhow::{Context, Result, bail};
use glam::Vec2;
use render::image_io::{Image, read_image};
use render::metrics::{self, ErrorMetrics};
use render::world::World;

/// A `--region` argument.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RegionArg {
    /// Its name (`region-K` when none is given).
    pub name: Option<String>,
    /// Pixels `x0 ≤ x < x1`, `y0 ≤ y < y1`.
    pub bounds: [u32; 4],
}

impl RegionArg {
    /// `NAME=x0,y0,x1,y1` or `x0,y0,x1,y1` (spaces allowed), as a clap value parser.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (name, numbers) = match text.split_once('=') {
            Some((name, numbers)) => (Some(name.trim().to_owned()), numbers),
            None => (None, text),
        };
        let values: Vec<u32> = numbers
            .split(',')
            .map(|v| v.trim().parse::<u32>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                format!("expected [NAME=]x0,y0,x1,y1 (pixels, non-negative integers), got `{text}`")
            })?;
        let [x0, y0, x1, y1] = values[..] else {
            return Err(format!("expected four numbers x0,y0,x1,y1, got `{text}`"));
        };
        if x0 >= x1 || y0 >= y1 {
            return Err(format!("`{text}` is empty: it needs x0 < x1 and y0 < y1"));
        }
        if name.as_deref().is_some_and(str::is_empty) {
            return Err(format!("`{text}`: the name before = is empty"));
        }
        Ok(Self {
            name,
            bounds: [x0, y0, x1, y1],
        })
    }
}

/// One block of pixels the errors are measured over.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Its name in tables.
    pub name: String,
    /// What it is, for reports.
    pub description: String,
    /// Per pixel (row-major), whether it belongs.
    keep: Vec<bool>,
    /// How many pixels belong.
    pub pixels: usize,
}

impl Region {
    /// Whether the pixel of row-major index `i` belongs.
    pub fn contains(&self, i: usize) -> bool {
        self.keep[i]
    }

    fn new(name: String, description: String, keep: Vec<bool>) -> Result<Self> {
        let pixels = keep.iter().filter(|&&k| k).count();
        if pixels == 0 {
            bail!("region {name} ({description}) holds no pixel");
        }
        Ok(Self {
            name,
            description,
            keep,
            pixels,
        })
    }
}

/// The whole image first, then every `--region` and `--mask`.
#[derive(Clone, Debug, PartialEq)]
pub struct Regions {
    /// The regions, the whole image first.
    pub list: Vec<Region>,
    /// Pixels dropped as seeing a light directly (`--exclude-emitters`).
    pub emitter_pixels: Option<usize>,
}

impl Regions {
    /// The regions of a `width` × `height` film of `world`.
    pub fn build(
        args: &[RegionArg],
        mask: Option<&Path>,
        exclude_emitters: bool,
        world: &World,
        (width, height): (u32, u32),
    ) -> Result<Self> {
        let count = width as usize * height as usize;
        let emitters = exclude_emitters.then(|| emitter_pixels(world, width, height));
        let visible = |i: usize| emitters.as_ref().is_none_or(|e| !e[i]);
        let suffix = if exclude_emitters {
            ", without the pixels that see a light"
        } else {
            ""
        };
        let mut list = vec![Region::new(
            "image".into(),
            format!("the whole {width}×{height} image{suffix}"),
            (0..count).map(visible).collect(),
        )?];
        for (k, arg) in args.iter().enumerate() {
            let [x0, y0, x1, y1] = arg.bounds;
            if x1 > width || y1 > height {
                bail!("--region {x0},{y0},{x1},{y1} reaches past the {width}×{height} film");
            }
            let name = arg
                .name
                .clone()
                .unwrap_or_else(|| format!("region-{}", k + 1));
            let keep = (0..count)
                .map(|i| {
                    let (x, y) = ((i % width as usize) as u32, (i / width as usize) as u32);
                    (x0..x1).contains(&x) && (y0..y1).contains(&y) && visible(i)
                })
                .collect();
            list.push(Region::new(
                name,
                format!("pixels x {x0}..{x1}, y {y0}..{y1}{suffix}"),
                keep,
            )?);
        }
        if let Some(path) = mask {
            let image = read_mask(path, width, height)?;
            let name = path
                .file_stem()
                .map_or_else(|| "mask".into(), |s| s.to_string_lossy().into_owned());
            let keep = image
                .pixels()
                .iter()
                .enumerate()
                .map(|(i, p)| p.max_element() > 0.5 && visible(i))
                .collect();
            list.push(Region::new(
                name,
                format!("the pixels where {} is above ½{suffix}", path.display()),
                keep,
            )?);
        }
        for (i, r) in list.iter().enumerate() {
            if list[..i].iter().any(|q| q.name == r.name) {
                bail!("two regions are called {}", r.name);
            }
        }
        Ok(Self {
            list,
            emitter_pixels: emitters.map(|e| e.iter().filter(|&&x| x).count()),
        })
    }

    /// Every region's name, description and pixel count, and how many
    /// pixels `--exclude-emitters` dropped.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "list": self.list.iter().map(|r| serde_json::json!({
                "name": r.name,
                "description": r.description,
                "pixels": r.pixels,
            })).collect::<Vec<_>>(),
            "emitter_pixels_excluded": self.emitter_pixels,
        })
    }

    /// The pixels that `--exclude-emitters` dropped, white on black (none
    /// without it): what the lab writes as `emitters.png`.
    pub fn excluded_picture(&self, width: u32, height: u32) -> Option<super::picture::Picture> {
        self.emitter_pixels?;
        let whole = &self.list[0];
        Some(super::picture::Picture::from_fn(
            width,
            height,
            1,
            |x, y| {
                let i = y as usize * width as usize + x as usize;
                if whole.contains(i) { [0; 3] } else { [255; 3] }
            },
        ))
    }

    /// The error of `image` against `reference` in every region.
    pub fn metrics(&self, image: &Image, reference: &Image) -> Result<Vec<ErrorMetrics>> {
        self.list
            .iter()
            .map(|r| {
                metrics::compare_where(image, reference, |i| r.contains(i))
                    .context("internal error: cannot compare with the reference")
            })
            .collect()
    }
}

/// `--mask`: an image of the film's size.
fn read_mask(path: &Path, width: u32, height: u32) -> Result<Image> {
    let image = read_image(path)?;
    if (image.width(), image.height()) != (width, height) {
        bail!(
            "{}: the mask is {}×{} but the film is {width}×{height}",
            path.display(),
            image.width(),
            image.height()
        );
    }
    Ok(image)
}

/// Sub-pixel rays per pixel side of the emitter test.
const EMITTER_RAYS: u32 = 4;

/// Per pixel, whether any of a 4 × 4 grid of camera rays through it sees a
/// light directly: an emitting surface, or nothing under an environment.
fn emitter_pixels(world: &World, width: u32, height: u32) -> Vec<bool> {
    let environment = world.environment().is_some();
    let sees_light = |x: u32, y: u32| {
        (0..EMITTER_RAYS * EMITTER_RAYS).any(|k| {
            let offset = Vec2::new(
                ((k % EMITTER_RAYS) as f32 + 0.5) / EMITTER_RAYS as f32,
                ((k / EMITTER_RAYS) as f32 + 0.5) / EMITTER_RAYS as f32,
            );
            let ray = world
                .camera
                .generate_ray(Vec2::new(x as f32, y as f32) + offset);
            match world.intersect(ray.origin, ray.direction, ray.t_max) {
                Some(hit) => hit.light.is_some(),
                None => environment,
            }
        })
    };
    (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| sees_light(x, y))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn region_arguments() {
        assert_eq!(
            RegionArg::parse("plate=0, 1, 8, 4"),
            Ok(RegionArg {
                name: Some("plate".into()),
                bounds: [0, 1, 8, 4]
            })
        );
        assert_eq!(RegionArg::parse("0,0,2,2").unwrap().name, None);
        for bad in ["1,2,3", "a,b,c,d", "4,0,4,1", "=0,0,1,1", "0,0,-1,1"] {
            assert!(RegionArg::parse(bad).is_err(), "{bad}");
        }
    }
}
