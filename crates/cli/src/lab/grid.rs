//! `grid.png`: every strategy side by side — its render above its error heat
//! map (one shared scale), its name and numbers under them — with the
//! reference and the colour bar in the first column.

use anyhow::Result;
use render::image_io::Image;

use super::colormap::LogScale;
use super::heatmap::{colour_bar, map_picture};
use super::picture::{Label, Picture, preview_scale};

/// One column of the grid.
pub struct Column<'a> {
    /// The heading under the pictures (the strategy's name).
    pub name: String,
    /// The render.
    pub image: &'a Image,
    /// Its per-pixel relMSE; `None` for the reference, whose column shows the colour bar.
    pub errors: Option<&'a [f64]>,
    /// Lines of numbers under the name.
    pub lines: Vec<String>,
}

const MARGIN: u32 = 10;
const GAP: u32 = 12;
const MIN_CELL_WIDTH: u32 = 190;
const LINE: u32 = 17;
const WHITE: [u8; 3] = [255, 255, 255];

/// The grid of `columns`, heat maps on `scale`, renders after `exposure` stops.
pub fn grid(columns: &[Column<'_>], scale: &LogScale, exposure: f32) -> Result<Picture> {
    let Some(first) = columns.first() else {
        return Ok(Picture::filled(1, 1, WHITE));
    };
    let (width, height) = (first.image.width(), first.image.height());
    let magnify = preview_scale(width, height);
    let (image_width, image_height) = (width * magnify, height * magnify);
    let bar = colour_bar(scale, image_height.saturating_sub(34), "relMSE per pixel")?;
    let cell_width = image_width.max(MIN_CELL_WIDTH).max(bar.width);
    let maps_height = image_height.max(bar.height);
    let lines = columns.iter().map(|c| c.lines.len()).max().unwrap_or(0) as u32;
    let text_top = MARGIN + image_height + GAP + maps_height + GAP;
    let canvas_width = MARGIN + columns.len() as u32 * (cell_width + GAP) - GAP + MARGIN;
    let canvas_height = text_top + (lines + 1) * LINE + MARGIN;
    let mut canvas = Picture::filled(canvas_width, canvas_height, WHITE);
    let mut labels = Vec::new();
    for (i, column) in columns.iter().enumerate() {
        let x = MARGIN + i as u32 * (cell_width + GAP);
        canvas.blit(
            &Picture::from_image(column.image, exposure, magnify),
            x,
            MARGIN,
        );
        let maps_top = MARGIN + image_height + GAP;
        match column.errors {
            Some(errors) => canvas.blit(
                &map_picture(errors, width, height, magnify, scale),
                x,
                maps_top,
            ),
            None => canvas.blit(&bar, x, maps_top),
        }
        labels.push(Label::new(column.name.as_str(), x as i32, text_top as i32, 14.0).bold());
        for (k, line) in column.lines.iter().enumerate() {
            labels.push(Label::new(
                line.as_str(),
                x as i32,
                (text_top + (k as u32 + 1) * LINE) as i32,
                12.5,
            ));
        }
    }
    canvas.draw_labels(&labels)?;
    Ok(canvas)
}
