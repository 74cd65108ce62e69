//! Warps from the unit square `[0, 1)²` to the domains of light transport,
//! each `sample_*` with its `*_pdf` and, where the map is invertible, `invert_*`.

pub mod cone;
pub mod disk;
pub mod hemisphere;
pub mod lobe;
pub mod parallelogram;
pub mod sphere;
pub mod spherical_rectangle;
pub mod spherical_triangle;
pub mod triangle;
mod trig;

pub use cone::{invert_uniform_cone, sample_uniform_cone, uniform_cone_pdf};
pub use disk::{concentric_disk_pdf, invert_concentric_disk, sample_concentric_disk};
pub use hemisphere::{
    cosine_hemisphere_pdf, invert_cosine_hemisphere, invert_cosine_hemisphere_concentric,
    invert_theta_phi, invert_uniform_hemisphere, sample_cosine_hemisphere,
    sample_cosine_hemisphere_concentric, sample_theta_phi, sample_uniform_hemisphere,
    theta_phi_pdf, uniform_hemisphere_pdf,
};
pub use lobe::{
    blinn_phong_reflection_pdf, cosine_power_around_pdf, cosine_power_pdf, invert_cosine_power,
    sample_blinn_phong_reflection, sample_cosine_power, sample_cosine_power_around,
};
pub use parallelogram::{
    invert_parallelogram, parallelogram_area, parallelogram_pdf, sample_parallelogram,
};
pub use sphere::{
    invert_sphere_surface, invert_uniform_sphere, sample_sphere_surface, sample_uniform_sphere,
    sphere_surface_pdf, uniform_sphere_pdf,
};
pub use spherical_rectangle::{Rectangle, SphericalRectangle};
pub use spherical_triangle::{
    MIN_SPHERICAL_TRIANGLE_SOLID_ANGLE, SphericalTriangle, invert_spherical_triangle,
    sample_spherical_triangle, spherical_triangle_pdf, spherical_triangle_solid_angle,
};
pub use triangle::{
    invert_uniform_triangle, invert_uniform_triangle_heitz, sample_uniform_triangle,
    sample_uniform_triangle_heitz, triangle_area, triangle_point, uniform_triangle_pdf,
};
