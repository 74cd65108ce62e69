//! The scene options of every command that reads a scene (`SceneArgs`), and
//! the one way they load it.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use render::load::{LoadedScene, load_scene};

/// Which scene, and how to read it.
#[derive(Args, Clone, Debug)]
pub struct SceneArgs {
    /// Scene file: Mitsuba 3 `.xml` (which may reference `.obj` and `.ply`
    /// meshes) or Wavefront `.obj` (+ `.mtl`). Without one, the built-in
    /// Cornell box.
    pub scene: Option<PathBuf>,
    /// Set a scene `<default>` parameter, e.g. `-D spp=16` (repeatable; XML
    /// scenes only).
    #[arg(short = 'D', value_name = "NAME=VALUE", value_parser = parse_define)]
    pub define: Vec<(String, String)>,
    /// Camera from an orbiter text file (for OBJ/PLY scenes).
    #[arg(long, value_name = "FILE")]
    pub camera: Option<PathBuf>,
    /// Film size WIDTHxHEIGHT, replacing the scene's (and its crop window),
    /// for every scene format.
    #[arg(long, value_name = "WxH", value_parser = parse_resolution)]
    pub res: Option<(u32, u32)>,
}

impl SceneArgs {
    /// Loads the scene (the built-in Cornell box without a file), printing
    /// the loader's warnings and the number of degenerate triangles it skipped.
    pub fn load(&self) -> Result<LoadedScene> {
        let mut loaded = load_scene(self.scene.as_deref(), &self.define, self.camera.as_deref())?;
        if let Some((width, height)) = self.res {
            let film = &mut loaded.scene.film;
            (film.width, film.height, film.crop) = (width, height, None);
        }
        for warning in &loaded.scene.warnings {
            eprintln!("mcrender: warning: {warning}");
        }
        if loaded.degenerate_triangles > 0 {
            eprintln!(
                "mcrender: warning: {}: skipped {} degenerate triangle{}",
                loaded.scene.source,
                loaded.degenerate_triangles,
                if loaded.degenerate_triangles == 1 {
                    ""
                } else {
                    "s"
                }
            );
        }
        Ok(loaded)
    }
}

/// `WxH` (or `W×H`): a film size within the renderer's limits.
fn parse_resolution(text: &str) -> Result<(u32, u32), String> {
    let size = text
        .split_once(['x', 'X', '×'])
        .and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)));
    let (width, height) =
        size.ok_or_else(|| format!("expected WIDTHxHEIGHT (e.g. 640x480), got `{text}`"))?;
    render::scene::validate::check_film_size(width, height)?;
    Ok((width, height))
}

fn parse_define(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((name, value)) if !name.is_empty() => Ok((name.to_owned(), value.to_owned())),
        _ => Err(format!("expected NAME=VALUE, got `{text}`")),
    }
}
