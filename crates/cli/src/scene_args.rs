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
}

impl SceneArgs {
    /// Loads the scene (the built-in Cornell box without a file), printing
    /// the loader's warnings and the number of degenerate triangles it skipped.
    pub fn load(&self) -> Result<LoadedScene> {
        let loaded = load_scene(self.scene.as_deref(), &self.define, self.camera.as_deref())?;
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

fn parse_define(text: &str) -> Result<(String, String), String> {
    match text.split_once('=') {
        Some((name, value)) if !name.is_empty() => Ok((name.to_owned(), value.to_owned())),
        _ => Err(format!("expected NAME=VALUE, got `{text}`")),
    }
}
