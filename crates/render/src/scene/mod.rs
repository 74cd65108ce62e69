//! Scene descriptions and the loaders that produce them.

pub mod description;
pub mod error;

pub mod cornell;
pub mod mitsuba;
pub mod obj;
pub mod orbiter;
pub mod ply;
pub mod serialized;
pub mod transform;
pub mod validate;

pub use description::*;
pub use error::LoadError;
