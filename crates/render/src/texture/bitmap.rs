//! Mitsuba's `bitmap` texture: an image read from a PNG, JPEG, OpenEXR or
//! Radiance HDR file, looked up at `to_uv · uv` with bilinear or nearest
//! filtering and a wrap mode (`repeat`, `mirror`, `clamp`).
//!
//! Conventions, as Mitsuba 3 (`src/textures/bitmap.cpp`, Dr.Jit's
//! `Texture`; /work/notes/mitsuba-conventions.md §5): `v = 0` is the first
//! (top) row of the file; the texel of integer coordinates `(i, j)` covers
//! `[i, i+1) × [j, j+1)` of `(u·width, v·height)`, so bilinear filtering
//! reads the four texels around `uv·res − ½` and nearest the texel at
//! `⌊uv·res⌋`, each wrapped. 8-bit and 16-bit files (PNG, JPEG) hold sRGB
//! codes, decoded to linear per texel at load (so filtering is linear in
//! radiometric units, as Mitsuba's); `raw` keeps the codes' values (for
//! roughness or normal maps). Float files are linear. Alpha is dropped; grey
//! files keep one channel, read as that grey in every colour channel.
//!
//! The decoded texels ([`Texels`]) are shared: every [`Bitmap`] holds them
//! behind an [`Arc`], and the loader keeps one per file.

use std::fmt;
use std::io::Cursor;
use std::path::Path;
use std::sync::Arc;

use glam::Vec2;
use image::{DynamicImage, ImageReader};

use super::{Texel, UvTransform};
use crate::image_io::{self, ImageFormat, srgb_to_linear};
use crate::input;
use crate::scene::Rgb;

/// How a lookup between texel centres is filtered (Mitsuba's `filter_type`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FilterType {
    /// The four nearest texels, weighted bilinearly (the default).
    Bilinear,
    /// The texel the point falls in.
    Nearest,
}

/// How texel coordinates outside the image are brought back into it
/// (Mitsuba's `wrap_mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrapMode {
    /// Periodically (the default).
    Repeat,
    /// Periodically, every other period mirrored.
    Mirror,
    /// To the nearest edge texel.
    Clamp,
}

impl WrapMode {
    /// The texel index of the integer coordinate `i` along a side of `n`
    /// texels.
    #[inline]
    fn wrap(self, i: i64, n: u32) -> usize {
        let n = i64::from(n);
        let index = match self {
            Self::Repeat => i.rem_euclid(n),
            Self::Mirror => {
                let j = i.rem_euclid(2 * n);
                if j >= n { 2 * n - 1 - j } else { j }
            }
            Self::Clamp => i.clamp(0, n - 1),
        };
        index as usize
    }
}

/// The decoded texels of an image file: linear values, row 0 at the top,
/// one channel (grey) or three (RGB) per texel, with their range and mean.
#[derive(Clone, Debug, PartialEq)]
pub struct Texels {
    name: String,
    width: u32,
    height: u32,
    channels: usize,
    data: Vec<f32>,
    low: Rgb,
    high: Rgb,
    mean: Rgb,
}

impl Texels {
    /// `width × height` texels of `channels` (1 or 3) values each, row by
    /// row from the top, named `name` in messages; every value must be
    /// finite.
    pub fn new(
        name: impl Into<String>,
        width: u32,
        height: u32,
        channels: usize,
        data: Vec<f32>,
    ) -> Result<Self, String> {
        if width == 0 || height == 0 {
            return Err("the image has no pixels".into());
        }
        if !matches!(channels, 1 | 3) {
            return Err(format!("{channels} channels (1 or 3 are read)"));
        }
        if data.len() != width as usize * height as usize * channels {
            return Err(format!(
                "{} values for {width} × {height} texels of {channels} channels",
                data.len()
            ));
        }
        if let Some(bad) = data.iter().find(|v| !v.is_finite()) {
            return Err(format!("a texel value is {bad}"));
        }
        let mut texels = Self {
            name: name.into(),
            width,
            height,
            channels,
            data,
            low: Rgb::ZERO,
            high: Rgb::ZERO,
            mean: Rgb::ZERO,
        };
        let mut sum = glam::DVec3::ZERO;
        let (mut low, mut high) = (Rgb::splat(f32::INFINITY), Rgb::splat(f32::NEG_INFINITY));
        for y in 0..height {
            for x in 0..width {
                let c = texels.rgb(x as usize, y as usize);
                sum += c.as_dvec3();
                low = low.min(c);
                high = high.max(c);
            }
        }
        texels.low = low;
        texels.high = high;
        texels.mean = (sum / (f64::from(width) * f64::from(height))).as_vec3();
        Ok(texels)
    }

    /// The texels of the image file at `path` (PNG, JPEG, OpenEXR, Radiance
    /// HDR, by extension); `raw`: 8- and 16-bit codes are not sRGB-decoded.
    pub fn load(path: &Path, raw: bool) -> Result<Self, String> {
        Self::read(path, raw).map_err(|reason| {
            let format = ImageFormat::from_path(path).map_or("image".to_owned(), |f| f.to_string());
            format!(
                "cannot read the {format} texture {}: {reason}",
                path.display()
            )
        })
    }

    /// [`Texels::load`], the error without the file's name.
    fn read(path: &Path, raw: bool) -> Result<Self, String> {
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let name = path.display().to_string();
        match extension.as_str() {
            "png" | "jpg" | "jpeg" => {
                let bytes = input::read_bytes(path, input::MAX_LARGE_FILE_BYTES)
                    .map_err(|e| e.to_string())?;
                let format = if extension == "png" {
                    image::ImageFormat::Png
                } else {
                    image::ImageFormat::Jpeg
                };
                let image = ImageReader::with_format(Cursor::new(bytes), format)
                    .decode()
                    .map_err(|e| e.to_string())?;
                Self::from_codes(name, &image, raw)
            }
            "exr" | "hdr" | "pfm" => {
                let image = image_io::read_image(path).map_err(|e| e.to_string())?;
                let data = image.pixels().iter().flat_map(|p| p.to_array()).collect();
                Self::new(name, image.width(), image.height(), 3, data)
            }
            _ => Err(format!(
                "\"{extension}\" is not an image format textures read (png, jpg, jpeg, exr, hdr, pfm)"
            )),
        }
    }

    /// The texels of a decoded 8- or 16-bit image: each code `c` of `2^b − 1`
    /// levels read as `c / (2^b − 1)`, sRGB-decoded unless `raw` (per texel:
    /// 8-bit codes through a 256-entry table).
    fn from_codes(name: String, image: &DynamicImage, raw: bool) -> Result<Self, String> {
        let grey = !image.color().has_color();
        let channels = if grey { 1 } else { 3 };
        let (width, height) = (image.width(), image.height());
        let decode = |v: f32| if raw { v } else { srgb_to_linear(v) };
        let data = if image.color().bytes_per_pixel() / image.color().channel_count() > 1 {
            let codes: Vec<u16> = if grey {
                image.to_luma16().into_raw()
            } else {
                image.to_rgb16().into_raw()
            };
            codes
                .into_iter()
                .map(|c| decode(f32::from(c) / 65535.0))
                .collect()
        } else {
            let table: Vec<f32> = (0..=255u8)
                .map(|c| decode(f32::from(c) * (1.0 / 255.0)))
                .collect();
            let codes: Vec<u8> = if grey {
                image.to_luma8().into_raw()
            } else {
                image.to_rgb8().into_raw()
            };
            codes.into_iter().map(|c| table[c as usize]).collect()
        };
        Self::new(name, width, height, channels, data)
    }

    /// The width and height in texels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The smallest and largest value of each channel.
    pub fn range(&self) -> (Rgb, Rgb) {
        (self.low, self.high)
    }

    /// The mean texel.
    pub fn mean(&self) -> Rgb {
        self.mean
    }

    /// The texel at column `x`, row `y` as a colour (grey broadcast).
    #[inline]
    fn rgb(&self, x: usize, y: usize) -> Rgb {
        let i = (y * self.width as usize + x) * self.channels;
        if self.channels == 1 {
            Rgb::splat(self.data[i])
        } else {
            Rgb::new(self.data[i], self.data[i + 1], self.data[i + 2])
        }
    }

    /// The texel at column `x`, row `y` as a `T`.
    #[inline]
    fn get<T: Texel>(&self, x: usize, y: usize) -> T {
        let i = (y * self.width as usize + x) * self.channels;
        if self.channels == 1 {
            T::from_grey(self.data[i])
        } else {
            T::from_rgb(Rgb::new(self.data[i], self.data[i + 1], self.data[i + 2]))
        }
    }
}

/// An image texture: shared texels and how they are looked up.
#[derive(Clone, Debug, PartialEq)]
pub struct Bitmap {
    texels: Arc<Texels>,
    /// The filter between texel centres.
    pub filter: FilterType,
    /// How coordinates outside the image wrap.
    pub wrap: WrapMode,
    /// The map applied to the surface's uv first.
    pub to_uv: UvTransform,
}

impl Bitmap {
    /// A texture reading `texels` with `filter`, `wrap` and `to_uv`.
    pub fn new(
        texels: Arc<Texels>,
        filter: FilterType,
        wrap: WrapMode,
        to_uv: UvTransform,
    ) -> Self {
        Self {
            texels,
            filter,
            wrap,
            to_uv,
        }
    }

    /// The texels.
    pub fn texels(&self) -> &Texels {
        &self.texels
    }

    /// The value at the surface's texture coordinates `uv`.
    #[inline]
    pub fn eval<T: Texel>(&self, uv: Vec2) -> T {
        let t = &*self.texels;
        let (w, h) = (t.width, t.height);
        let p = self.to_uv.apply(uv) * Vec2::new(w as f32, h as f32);
        let wrap = |i: f32, n: u32| self.wrap.wrap(i as i64, n);
        match self.filter {
            FilterType::Nearest => t.get(wrap(p.x.floor(), w), wrap(p.y.floor(), h)),
            FilterType::Bilinear => {
                // Texel centres sit at half-integers.
                let p = p - Vec2::splat(0.5);
                let base = p.floor();
                let f = p - base;
                let (x0, y0) = (wrap(base.x, w), wrap(base.y, h));
                let (x1, y1) = (wrap(base.x + 1.0, w), wrap(base.y + 1.0, h));
                let row = |y: usize| t.get::<T>(x0, y) * (1.0 - f.x) + t.get::<T>(x1, y) * f.x;
                row(y0) * (1.0 - f.y) + row(y1) * f.y
            }
        }
    }
}

impl fmt::Display for Bitmap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let t = &*self.texels;
        write!(f, "bitmap {} ({}×{}", t.name, t.width, t.height)?;
        if self.filter == FilterType::Nearest {
            f.write_str(", nearest")?;
        }
        match self.wrap {
            WrapMode::Repeat => {}
            WrapMode::Mirror => f.write_str(", mirror")?,
            WrapMode::Clamp => f.write_str(", clamp")?,
        }
        if !self.to_uv.is_identity() {
            write!(f, ", {}", self.to_uv)?;
        }
        f.write_str(")")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 × 2 grey image: 0, 1 on the top row, 2, 3 below.
    fn two_by_two(filter: FilterType, wrap: WrapMode) -> Bitmap {
        let texels = Texels::new("test", 2, 2, 1, vec![0.0, 1.0, 2.0, 3.0]).unwrap();
        Bitmap::new(Arc::new(texels), filter, wrap, UvTransform::IDENTITY)
    }

    /// Mitsuba's lookups on a 2 × 2 image (notes §5, verified against
    /// Mitsuba): uv (0.25, 0.25) is texel (0, 0) exactly; (0, 0.25) averages
    /// the first row's two texels under `repeat`, and is texel (0, 0) under
    /// `clamp`; v = 0.75 is the bottom row.
    #[test]
    fn bilinear_lookups_match_mitsuba_conventions() {
        let repeat = two_by_two(FilterType::Bilinear, WrapMode::Repeat);
        assert_eq!(repeat.eval::<f32>(Vec2::new(0.25, 0.25)), 0.0);
        assert_eq!(repeat.eval::<f32>(Vec2::new(0.75, 0.75)), 3.0);
        assert_eq!(repeat.eval::<f32>(Vec2::new(0.0, 0.25)), 0.5);
        assert_eq!(repeat.eval::<f32>(Vec2::new(0.5, 0.5)), 1.5);
        let clamp = two_by_two(FilterType::Bilinear, WrapMode::Clamp);
        assert_eq!(clamp.eval::<f32>(Vec2::new(0.0, 0.25)), 0.0);
        assert_eq!(clamp.eval::<f32>(Vec2::new(-3.0, 7.0)), 2.0);
        // Periodic: one period over is the same (up to the rounding of uv).
        let (a, b) = (
            repeat.eval::<f32>(Vec2::new(1.3, -0.6)),
            repeat.eval::<f32>(Vec2::new(0.3, 0.4)),
        );
        assert!((a - b).abs() < 1e-5, "{a} vs {b}");
    }

    #[test]
    fn nearest_and_mirror_pick_the_right_texel() {
        let nearest = two_by_two(FilterType::Nearest, WrapMode::Repeat);
        assert_eq!(nearest.eval::<f32>(Vec2::new(0.6, 0.1)), 1.0);
        assert_eq!(nearest.eval::<f32>(Vec2::new(0.4, 0.9)), 2.0);
        let mirror = two_by_two(FilterType::Nearest, WrapMode::Mirror);
        // u in [1, 2) mirrors [0, 1): 1.2 reads as 0.8.
        assert_eq!(mirror.eval::<f32>(Vec2::new(1.2, 0.1)), 1.0);
        assert_eq!(mirror.eval::<f32>(Vec2::new(1.7, 0.1)), 0.0);
        assert_eq!(mirror.eval::<f32>(Vec2::new(-0.2, 0.1)), 0.0);
        // Grey reads as that grey in every channel.
        assert_eq!(nearest.eval::<Rgb>(Vec2::new(0.6, 0.1)), Rgb::ONE);
    }

    #[test]
    fn range_and_mean_and_refusals() {
        let t = Texels::new("t", 1, 2, 3, vec![0.1, 0.5, 0.9, 0.3, 0.2, 0.1]).unwrap();
        assert_eq!(
            t.range(),
            (Rgb::new(0.1, 0.2, 0.1), Rgb::new(0.3, 0.5, 0.9))
        );
        assert!((t.mean() - Rgb::new(0.2, 0.35, 0.5)).abs().max_element() < 1e-6);
        assert!(Texels::new("t", 1, 1, 3, vec![0.0, f32::NAN, 0.0]).is_err());
        assert!(Texels::new("t", 2, 1, 3, vec![0.0; 3]).is_err());
        assert!(Texels::new("t", 0, 1, 1, vec![]).is_err());
    }
}
