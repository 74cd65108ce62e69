//! Cameras with Mitsuba 3's sensor conventions: the pinhole (`perspective`,
//! with its principal point offset), the thin lens (`thinlens`) and the
//! orthographic projection (`orthographic`).
//!
//! Camera space looks down +z with +x to the image's left and +y up (the
//! `to_world` columns of a look-at are −right, up, forward, origin). The film
//! point (x, y), in pixels from the top-left corner, maps to the camera-space
//! direction (−(2x/W − 1)·tan(fovₓ/2), (1 − 2y/H)·tan(fov_y/2), 1), which is the
//! formula of `refs/README.md` (a principal point offset (ox, oy) adds
//! (2ox, 2oy) to (2x/W − 1, 2y/H − 1)). Rays start on the near plane and end
//! on the far plane. A thin lens aims from a point of its aperture disk at the
//! pinhole ray's point at the focus distance; an orthographic camera sends
//! rays along +z from the point (−(2x/W − 1), (1 − 2y/H)/aspect) of its near
//! plane.

use glam::{Mat4, Vec2, Vec3};
use sampling::warp::disk::sample_concentric_disk;

use crate::scene::{CameraDescription, FovAxis, Projection};

/// A camera ray: unit direction, origin on the near plane, extent to the far plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRay {
    /// Start of the ray (on the near plane).
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
    /// Distance from `origin` to the far plane along `direction`.
    pub t_max: f32,
}

/// A perspective camera ready to generate rays for a film of a given size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    to_world: Mat4,
    origin: Vec3,
    /// (2/W, 2/H): film point → [0, 2]² (the doubling is exact, so this
    /// equals scaling by 1/W, 1/H and then by 2).
    film_to_ndc: Vec2,
    /// −tan of half the field of view along x and y (negating is exact).
    minus_tan_half: Vec2,
    /// 1 − 2 · principal point offset: subtracted from the doubled film
    /// point (exactly 1 without an offset).
    ndc_shift: Vec2,
    near_clip: f32,
    far_clip: f32,
    lens: Lens,
}

/// What the camera does beyond a centred pinhole.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Lens {
    Pinhole,
    Thin {
        aperture_radius: f32,
        focus_distance: f32,
    },
    /// The near-plane rectangle's half extents (1, 1/aspect), negated, and
    /// the unit world direction of every ray.
    Orthographic {
        minus_half: Vec2,
        direction: Vec3,
    },
}

impl Camera {
    /// The camera of `description` for a `width` × `height` film.
    pub fn new(description: &CameraDescription, width: u32, height: u32) -> Self {
        let (w, h) = (width as f32, height as f32);
        let tan_half = tan_half_fov(description.fov_degrees, description.fov_axis, w, h);
        let (principal_point, lens) = match description.projection {
            Projection::Perspective { principal_point } => (principal_point, Lens::Pinhole),
            Projection::ThinLens {
                aperture_radius,
                focus_distance,
            } => (
                Vec2::ZERO,
                Lens::Thin {
                    aperture_radius,
                    focus_distance,
                },
            ),
            Projection::Orthographic => (
                Vec2::ZERO,
                Lens::Orthographic {
                    minus_half: -Vec2::new(1.0, h / w),
                    direction: description.to_world.transform_vector3(Vec3::Z).normalize(),
                },
            ),
        };
        Self {
            to_world: description.to_world,
            origin: description.to_world.transform_point3(Vec3::ZERO),
            film_to_ndc: Vec2::new(1.0 / w, 1.0 / h) * 2.0,
            minus_tan_half: -tan_half,
            ndc_shift: Vec2::ONE - 2.0 * principal_point,
            near_clip: description.near_clip,
            far_clip: description.far_clip,
            lens,
        }
    }

    /// Whether rays need a point on the lens ([`Camera::generate_ray_through`]).
    #[inline]
    pub fn has_aperture(&self) -> bool {
        matches!(self.lens, Lens::Thin { .. })
    }

    /// The camera's position in world space.
    pub fn position(&self) -> Vec3 {
        self.origin
    }

    /// The ray through film point `film` (pixels, y down from the top); a
    /// thin lens's from the centre of its aperture.
    #[inline]
    pub fn generate_ray(&self, film: Vec2) -> CameraRay {
        self.generate_ray_through(film, Vec2::splat(0.5))
    }

    /// The ray through film point `film` from the point of the aperture that
    /// the uniform `lens` gives (concentric map; unused without a lens).
    #[inline]
    pub fn generate_ray_through(&self, film: Vec2, lens: Vec2) -> CameraRay {
        let ndc = film * self.film_to_ndc - self.ndc_shift;
        match self.lens {
            Lens::Pinhole => {}
            Lens::Thin {
                aperture_radius,
                focus_distance,
            } => return self.thin_lens_ray(ndc, lens, aperture_radius, focus_distance),
            Lens::Orthographic {
                minus_half,
                direction,
            } => {
                let local = (ndc * minus_half).extend(self.near_clip);
                return CameraRay {
                    origin: self.to_world.transform_point3(local),
                    direction,
                    t_max: self.far_clip - self.near_clip,
                };
            }
        }
        let local = (ndc * self.minus_tan_half).extend(1.0).normalize();
        let direction = self.to_world.transform_vector3(local).normalize();
        // Distances along the ray to the planes z = near and z = far in camera space.
        let near_t = self.near_clip / local.z;
        let far_t = self.far_clip / local.z;
        CameraRay {
            origin: self.origin + direction * near_t,
            direction,
            t_max: far_t - near_t,
        }
    }

    /// Mitsuba's thin lens: from the aperture point towards the pinhole
    /// ray's point on the plane in focus.
    fn thin_lens_ray(&self, ndc: Vec2, lens: Vec2, radius: f32, focus: f32) -> CameraRay {
        let aperture = sample_concentric_disk(lens) * radius;
        let on_focus = (ndc * self.minus_tan_half).extend(1.0) * focus;
        let local = (on_focus - aperture.extend(0.0)).normalize();
        let direction = self.to_world.transform_vector3(local).normalize();
        let near_t = self.near_clip / local.z;
        CameraRay {
            origin: self.to_world.transform_point3(aperture.extend(0.0)) + direction * near_t,
            direction,
            t_max: (self.far_clip - self.near_clip) / local.z,
        }
    }
}

/// tan(fov/2) along x and y for a `width` × `height` image whose `fov_degrees`
/// is measured along `axis`.
pub fn tan_half_fov(fov_degrees: f32, axis: FovAxis, width: f32, height: f32) -> Vec2 {
    let t = (fov_degrees.to_radians() * 0.5).tan();
    let aspect = width / height;
    let along_x = Vec2::new(t, t / aspect);
    let along_y = Vec2::new(t * aspect, t);
    match axis {
        FovAxis::X => along_x,
        FovAxis::Y => along_y,
        FovAxis::Smaller if width <= height => along_x,
        FovAxis::Smaller => along_y,
        FovAxis::Larger if width >= height => along_x,
        FovAxis::Larger => along_y,
        FovAxis::Diagonal => {
            let diagonal = (width * width + height * height).sqrt();
            Vec2::new(t * width / diagonal, t * height / diagonal)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cornell_camera() -> Camera {
        // refs/cornell-box/scene.xml: lookat (0,0,3.9) → (0,0,2.9), fov 39.3077 on `smaller`.
        let to_world = Mat4::from_cols_array(&[
            -1.0,
            0.0,
            0.0,
            0.0, //
            0.0,
            0.99999994,
            0.0,
            0.0, //
            0.0,
            0.0,
            -0.99999994,
            0.0, //
            0.0,
            0.0,
            3.9,
            1.0,
        ]);
        let description = CameraDescription {
            to_world,
            fov_degrees: 39.3077,
            fov_axis: FovAxis::Smaller,
            near_clip: 0.001,
            far_clip: 100.0,
            projection: Projection::PINHOLE,
        };
        Camera::new(&description, 256, 256)
    }

    #[test]
    fn matches_the_reference_ray_formula() {
        // d = normalize(fwd + (2x/W − 1)·tan·right + (1 − 2y/H)·tan·up), with
        // fwd = −z, right = +x, up = +y for the Cornell box camera.
        let camera = cornell_camera();
        let tan = (39.3077f32.to_radians() / 2.0).tan();
        for (x, y) in [(0.0, 0.0), (128.0, 128.0), (10.5, 200.25), (256.0, 256.0)] {
            let expected = Vec3::new(
                (2.0 * x / 256.0 - 1.0) * tan,
                (1.0 - 2.0 * y / 256.0) * tan,
                -1.0,
            )
            .normalize();
            let ray = camera.generate_ray(Vec2::new(x, y));
            assert!((ray.direction - expected).length() < 1e-6, "{x},{y}");
        }
        let centre = camera.generate_ray(Vec2::new(128.0, 128.0));
        assert!((centre.origin - Vec3::new(0.0, 0.0, 3.9 - 0.001)).length() < 1e-6);
        assert!((centre.t_max - (100.0 - 0.001)).abs() < 1e-3);
    }

    #[test]
    fn rays_equal_the_plain_formula_bit_for_bit() {
        // The formula with nothing precomputed but 1/W, 1/H and tan(fov/2).
        let description = CameraDescription {
            to_world: Mat4::from_rotation_translation(
                glam::Quat::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
                Vec3::new(1.0, -2.0, 3.0),
            ),
            fov_degrees: 45.0,
            fov_axis: FovAxis::X,
            near_clip: 0.01,
            far_clip: 1000.0,
            projection: Projection::PINHOLE,
        };
        let (w, h) = (64.0, 48.0);
        let camera = Camera::new(&description, 64, 48);
        let tan_half = tan_half_fov(45.0, FovAxis::X, w, h);
        let mut state = 1u32;
        for _ in 0..10_000 {
            state = state.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
            let film = Vec2::new(
                (state >> 16) as f32 / 1024.0,
                (state & 0xffff) as f32 / 1365.0,
            );
            let ndc = film * Vec2::new(1.0 / w, 1.0 / h) * 2.0 - Vec2::ONE;
            let local = Vec3::new(-ndc.x * tan_half.x, -ndc.y * tan_half.y, 1.0).normalize();
            let direction = description.to_world.transform_vector3(local).normalize();
            let (near_t, far_t) = (0.01 / local.z, 1000.0 / local.z);
            let ray = camera.generate_ray(film);
            assert_eq!(ray.direction, direction, "{film}");
            assert_eq!(ray.origin, camera.position() + direction * near_t, "{film}");
            assert_eq!(ray.t_max, far_t - near_t, "{film}");
        }
    }

    #[test]
    fn fov_axes() {
        let (w, h) = (400.0, 200.0);
        let t = (60f32.to_radians() / 2.0).tan();
        assert_eq!(tan_half_fov(60.0, FovAxis::X, w, h), Vec2::new(t, t / 2.0));
        assert_eq!(tan_half_fov(60.0, FovAxis::Y, w, h), Vec2::new(2.0 * t, t));
        assert_eq!(
            tan_half_fov(60.0, FovAxis::Smaller, w, h),
            Vec2::new(2.0 * t, t)
        );
        assert_eq!(
            tan_half_fov(60.0, FovAxis::Larger, w, h),
            Vec2::new(t, t / 2.0)
        );
        let d = tan_half_fov(60.0, FovAxis::Diagonal, w, h);
        assert!((d.length() - t).abs() < 1e-6 && (d.x / d.y - 2.0).abs() < 1e-6);
    }
}
