//! Error heat maps: each pixel's relMSE against the reference, coloured on a
//! logarithmic viridis scale, with a title and a labelled colour bar.

use anyhow::Result;

use super::colormap::{LogScale, tick_label, viridis};
use super::picture::{Anchor, Label, Picture};

/// Space around everything.
const MARGIN: u32 = 8;
/// Height of the title line.
const TITLE: u32 = 26;
/// Width of the colour bar itself.
const BAR_WIDTH: u32 = 16;
/// Width of the tick labels beside the bar.
const BAR_LABELS: u32 = 64;
/// The colour bar is at least this tall, however small the image.
const MIN_BAR_HEIGHT: u32 = 160;
const WHITE: [u8; 3] = [255, 255, 255];
const BLACK: [u8; 3] = [0, 0, 0];

/// The heat map of `values` (`width` × `height`, row-major, as
/// [`render::metrics::rel_mse_map`] returns them) on `scale`, magnified
/// `magnify` times, with `title` above and the colour bar at the right.
pub fn heatmap(
    values: &[f64],
    width: u32,
    height: u32,
    magnify: u32,
    scale: &LogScale,
    title: &str,
) -> Result<Picture> {
    let map = map_picture(values, width, height, magnify, scale);
    let bar_height = map.height.max(MIN_BAR_HEIGHT);
    let canvas_width = MARGIN + map.width + 12 + BAR_WIDTH + BAR_LABELS + MARGIN;
    let canvas_height = TITLE + bar_height + MARGIN + 4;
    let mut canvas = Picture::filled(canvas_width, canvas_height, WHITE);
    canvas.blit(&map, MARGIN, TITLE);
    let bar_x = MARGIN + map.width + 12;
    let mut labels = vec![Label::new(title, MARGIN as i32, 5, 15.0)];
    labels.extend(draw_colour_bar(
        &mut canvas,
        scale,
        bar_x,
        TITLE,
        bar_height,
    ));
    canvas.draw_labels(&labels)?;
    Ok(canvas)
}

/// The coloured pixels alone.
pub fn map_picture(
    values: &[f64],
    width: u32,
    height: u32,
    magnify: u32,
    scale: &LogScale,
) -> Picture {
    Picture::from_fn(width, height, magnify, |x, y| {
        let v = values
            .get(y as usize * width as usize + x as usize)
            .copied()
            .unwrap_or(0.0);
        scale.colour(v)
    })
}

/// A colour bar alone, `height` pixels tall, titled `title`.
pub fn colour_bar(scale: &LogScale, height: u32, title: &str) -> Result<Picture> {
    let height = height.max(MIN_BAR_HEIGHT);
    let mut canvas = Picture::filled(
        MARGIN + BAR_WIDTH + BAR_LABELS + MARGIN,
        TITLE + height + MARGIN,
        WHITE,
    );
    let mut labels = vec![Label::new(title, MARGIN as i32, 5, 13.0)];
    labels.extend(draw_colour_bar(&mut canvas, scale, MARGIN, TITLE, height));
    canvas.draw_labels(&labels)?;
    Ok(canvas)
}

/// Paints the bar (high values at the top) with a frame and tick marks at
/// `(x, y)`; returns the tick labels to draw.
fn draw_colour_bar(
    canvas: &mut Picture,
    scale: &LogScale,
    x: u32,
    y: u32,
    height: u32,
) -> Vec<Label> {
    let span = height.saturating_sub(1).max(1);
    for row in 0..height {
        let t = 1.0 - f64::from(row) / f64::from(span);
        let colour = viridis(t);
        for col in 0..BAR_WIDTH {
            canvas.set(x + col, y + row, colour);
        }
    }
    for row in [y, y + height - 1] {
        for col in x..x + BAR_WIDTH {
            canvas.set(col, row, BLACK);
        }
    }
    for col in [x, x + BAR_WIDTH - 1] {
        for row in y..y + height {
            canvas.set(col, row, BLACK);
        }
    }
    let row_of = |v: f64| y + ((1.0 - scale.position(v)) * f64::from(span)).round() as u32;
    let mut ticks: Vec<(f64, u32)> = Vec::new();
    let mut add = |v: f64| {
        let row = row_of(v);
        // Skip a tick that would overlap one already placed.
        if ticks.iter().all(|&(_, r)| r.abs_diff(row) >= 14) {
            ticks.push((v, row));
        }
    };
    add(scale.hi);
    add(scale.lo);
    for v in scale.decades() {
        add(v);
    }
    let mut labels = Vec::new();
    for (v, row) in ticks {
        for col in x + BAR_WIDTH..x + BAR_WIDTH + 4 {
            canvas.set(col, row, BLACK);
        }
        labels.push(
            Label::new(tick_label(v), (x + BAR_WIDTH + 6) as i32, row as i32, 12.0)
                .anchored(Anchor::CentreLeft),
        );
    }
    labels
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_map_has_the_image_and_the_bar() {
        let values: Vec<f64> = (0..16).map(|i| 10f64.powi(-(i % 5))).collect();
        let scale = LogScale::spanning(values.iter().copied());
        let picture = heatmap(&values, 4, 4, 8, &scale, "relMSE").unwrap();
        assert!(picture.width > 32 + BAR_WIDTH + BAR_LABELS);
        assert!(picture.height >= TITLE + MIN_BAR_HEIGHT);
        // Pixel (0, 0) holds 1 = the top of the scale.
        let i = 3 * (TITLE as usize * picture.width as usize + MARGIN as usize);
        assert_eq!(&picture.rgb[i..i + 3], &viridis(1.0));
        assert!(!picture.png_bytes().unwrap().is_empty());
        assert!(colour_bar(&scale, 100, "relMSE").is_ok());
    }
}
