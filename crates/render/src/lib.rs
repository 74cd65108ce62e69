//! The renderer library of mcrender: scenes and their loaders, shapes and the
//! acceleration structure over them, lights, BSDFs and textures, camera, film
//! and image files, integrators and the deterministic parallel render loop.
//! The estimator mathematics lives in the `sampling` crate; this crate
//! applies it to scenes.

pub mod accel;
pub mod atomic_file;
pub mod bsdf;
pub mod camera;
pub mod film;
pub mod geometry;
pub mod hash;
pub mod image_io;
pub mod input;
pub mod integrator;
pub mod light;
pub mod limits;
pub mod load;
pub mod metrics;
pub mod render_state;
pub mod renderer;
pub mod scene;
pub mod shape;
pub mod texture;
pub mod world;
