//! The lab's 8-bit pictures (`Picture`): sRGB previews of linear images,
//! text labels in the embedded DejaVu Sans, and PNG encoding.

use std::path::Path;

use anyhow::{Context, Result};
use image::codecs::png::PngEncoder;
use image::{ExtendedColorType, ImageEncoder};
use render::image_io::Image;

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
