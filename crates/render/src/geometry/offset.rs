//! Spawning rays off surfaces without self-intersection: the integer-ULP
//! origin offset of Wächter and Binder ("A Fast and Robust Method for Avoiding
//! Self-Intersection", Ray Tracing Gems, ch. 6, 2019), and shadow rays between
//! two surface points that stop just short of the target.
//!
//! The offset is a fixed number of ulps of each coordinate (relative 2⁻¹⁵ per
//! unit of normal: 0.25 at 10⁴, 3·10⁻⁵ at 1), not a fixed epsilon; only
//! within 1/32 of zero does a coordinate move by an absolute 2⁻¹⁶ ≈ 1.5·10⁻⁵
//! instead, so near the origin features thinner than about 10⁻⁴ are not
//! resolved (an offset origin may cross them).
//! Together with the intersection tests' rejection of hits within their own
//! rounding error of the origin (which covers points whose error is that of
//! much larger coordinates, such as a point near the origin on a primitive
//! 10⁴ units across), a spawned ray neither re-hits the surface it leaves nor
//! escapes through the surface it enters.

use glam::Vec3;

use super::Ray;

/// Below this magnitude a coordinate is offset by an absolute amount
/// (Wächter and Binder's `origin()`, 1/32).
const ABSOLUTE_BELOW: f32 = 1.0 / 32.0;
/// The absolute offset near zero (`float_scale()`, 2⁻¹⁶).
const ABSOLUTE_OFFSET: f32 = 1.0 / 65536.0;
/// The offset elsewhere, in ulps per unit of normal (`int_scale()`, 256).
const ULP_OFFSET: f32 = 256.0;

/// Relative shortening of a shadow ray before its target (pbrt-v4's
/// `ShadowEpsilon`), on top of the offset of the target itself.
pub const SHADOW_EPSILON: f32 = 1e-4;

/// The origin for a ray leaving the surface point `p` (unit geometric normal
/// `n`, either side) in `direction`: `p` pushed along `±n` to the side that
/// `direction` goes to, by 256 ulps of each coordinate times the normal's
/// component (Wächter and Binder 2019).
#[inline]
pub fn offset_ray_origin(p: Vec3, n: Vec3, direction: Vec3) -> Vec3 {
    offset_to_side(p, n, leaves_to_back(n, direction))
}

/// Whether `direction` leaves a surface of unit normal `n` to its back (`−n`)
/// side, the side [`offset_ray_origin`] pushes to.
#[inline]
fn leaves_to_back(n: Vec3, direction: Vec3) -> bool {
    n.dot(direction) < 0.0
}

/// [`offset_ray_origin`] to the given side: along `−n` if `back`, else `n`.
#[inline]
fn offset_to_side(p: Vec3, n: Vec3, back: bool) -> Vec3 {
    // A product rather than a conditional negation (a vector select).
    let n = n * if back { -1.0 } else { 1.0 };
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    {
        offset_lanes(p, n)
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    {
        offset_coordinates(p, n)
    }
}

/// [`offset_coordinate`] of each coordinate (the definition; on x86-64 the
/// build computes it by [`offset_lanes`]).
#[cfg(any(test, not(all(target_arch = "x86_64", target_feature = "sse2"))))]
#[inline]
fn offset_coordinates(p: Vec3, n: Vec3) -> Vec3 {
    Vec3::new(
        offset_coordinate(p.x, n.x),
        offset_coordinate(p.y, n.y),
        offset_coordinate(p.z, n.z),
    )
}

/// [`offset_coordinates`] in the lanes of one SSE2 register, bit for bit:
/// both branches of each coordinate computed and one selected, the ulps
/// negated by `(u ^ m) − m` with `m` the all-ones mask of negative `p`, the
/// bits added as integers (wrapping, as `wrapping_add_signed`), and the
/// truncation `cvttps2dq`, lane by lane `truncate_small`'s `cvttss2si`.
#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
#[inline]
fn offset_lanes(p: Vec3, n: Vec3) -> Vec3 {
    use std::arch::x86_64::{
        _mm_add_epi32, _mm_add_ps, _mm_and_ps, _mm_andnot_ps, _mm_castps_si128, _mm_castsi128_ps,
        _mm_cmplt_ps, _mm_cvttps_epi32, _mm_mul_ps, _mm_or_ps, _mm_set_ps, _mm_set1_ps,
        _mm_setzero_ps, _mm_storeu_ps, _mm_sub_epi32, _mm_xor_si128,
    };
    let mut out = [0.0f32; 4];
    // SAFETY: the intrinsics need SSE2, enabled in this build (the cfg); the
    // store writes the four floats of `out`.
    unsafe {
        let p4 = _mm_set_ps(0.0, p.z, p.y, p.x);
        let n4 = _mm_set_ps(0.0, n.z, n.y, n.x);
        let magnitude = _mm_andnot_ps(_mm_set1_ps(-0.0), p4);
        let near = _mm_cmplt_ps(magnitude, _mm_set1_ps(ABSOLUTE_BELOW));
        let absolute = _mm_add_ps(p4, _mm_mul_ps(_mm_set1_ps(ABSOLUTE_OFFSET), n4));
        let ulps = _mm_cvttps_epi32(_mm_mul_ps(_mm_set1_ps(ULP_OFFSET), n4));
        let negative = _mm_castps_si128(_mm_cmplt_ps(p4, _mm_setzero_ps()));
        let signed = _mm_sub_epi32(_mm_xor_si128(ulps, negative), negative);
        let moved = _mm_castsi128_ps(_mm_add_epi32(_mm_castps_si128(p4), signed));
        let origin = _mm_or_ps(_mm_and_ps(near, absolute), _mm_andnot_ps(near, moved));
        _mm_storeu_ps(out.as_mut_ptr(), origin);
    }
    Vec3::new(out[0], out[1], out[2])
}

/// The origins of the rays leaving one surface point: [`offset_ray_origin`]
/// depends only on the side a ray leaves to, so the last side's origin is
/// kept and reused (a path vertex's shadow ray and bounce mostly leave to
/// the same side). The direct integrator offsets each ray afresh: carrying
/// one across its light and direction loops measured slower.
#[derive(Clone, Copy, Debug)]
pub struct SpawnOrigins {
    position: Vec3,
    normal: Vec3,
    /// The side (`true`: back) and origin of the last request.
    last: Option<(bool, Vec3)>,
}

impl SpawnOrigins {
    /// The origins for rays leaving `position` (unit geometric normal `normal`).
    #[inline]
    pub fn new(position: Vec3, normal: Vec3) -> Self {
        Self {
            position,
            normal,
            last: None,
        }
    }

    /// The surface point itself, not offset.
    #[inline]
    pub fn position(&self) -> Vec3 {
        self.position
    }

    /// [`offset_ray_origin`] for a ray leaving in `direction`, bit for bit.
    #[inline]
    pub fn towards(&mut self, direction: Vec3) -> Vec3 {
        let back = leaves_to_back(self.normal, direction);
        if let Some((side, origin)) = self.last
            && side == back
        {
            return origin;
        }
        let origin = offset_to_side(self.position, self.normal, back);
        self.last = Some((back, origin));
        origin
    }
}

/// One coordinate of [`offset_ray_origin`]: `n·2⁻¹⁶` near zero, else
/// `256·n` ulps added to the float's bits (away from zero when `n` and `p`
/// share their sign).
#[cfg(any(test, not(all(target_arch = "x86_64", target_feature = "sse2"))))]
#[inline]
fn offset_coordinate(p: f32, n: f32) -> f32 {
    if p.abs() < ABSOLUTE_BELOW {
        p + ABSOLUTE_OFFSET * n
    } else {
        let ulps = truncate_small(ULP_OFFSET * n);
        f32::from_bits(
            p.to_bits()
                .wrapping_add_signed(if p < 0.0 { -ulps } else { ulps }),
        )
    }
}

/// `x` rounded towards zero to an integer, for `|x| < 2³¹` (the offset's
/// `|256·n| ≤ 256`), where it equals `x as i32`. On x86-64 a single
/// `cvttss2si`: `as` adds the saturation of out-of-range and NaN values (six
/// instructions), where the instruction gives `i32::MIN` instead. Other
/// targets' conversions (AArch64's `fcvtzs`) saturate by themselves.
#[cfg(any(test, not(all(target_arch = "x86_64", target_feature = "sse2"))))]
#[inline]
fn truncate_small(x: f32) -> i32 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse"))]
    {
        use std::arch::x86_64::{_mm_cvttss_si32, _mm_set_ss};
        // SAFETY: the intrinsics need SSE, enabled in this build (the cfg).
        unsafe { _mm_cvttss_si32(_mm_set_ss(x)) }
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse")))]
    {
        x as i32
    }
}

/// The ray leaving the surface point `p` (unit geometric normal `n`) in
/// `direction`, without end.
#[inline]
pub fn spawn_ray(p: Vec3, n: Vec3, direction: Vec3) -> Ray {
    Ray::new(offset_ray_origin(p, n, direction), direction)
}

/// The shadow ray from the surface point `p` (unit normal `n`) to the point
/// `target` (unit normal `target_normal`, or zero for a point not on a
/// surface, such as a point light). Both ends are offset towards each other
/// and the ray stops at `t_max = 1 − SHADOW_EPSILON` of the way (pbrt-v4's
/// `SpawnRayTo`): it hits neither the surface it leaves nor the target's.
#[inline]
pub fn spawn_ray_to(p: Vec3, n: Vec3, target: Vec3, target_normal: Vec3) -> Ray {
    let origin = offset_ray_origin(p, n, target - p);
    let end = offset_ray_origin(target, target_normal, origin - target);
    Ray {
        origin,
        direction: end - origin,
        t_max: 1.0 - SHADOW_EPSILON,
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::{offset_coordinates, offset_to_side, truncate_small};

    /// The offset as the build computes it (SSE2 lanes on x86-64) equals the
    /// coordinate-by-coordinate definition bit for bit: on random points and
    /// normals of every scale, both signs and both sides, with coordinates
    /// at and around the absolute-offset threshold, zeros of both signs, and
    /// non-finite values.
    #[test]
    fn the_offset_lanes_equal_the_coordinates() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        let special = [
            0.0,
            -0.0,
            1.0 / 32.0,
            -1.0 / 32.0,
            f32::from_bits((1.0f32 / 32.0).to_bits() - 1),
            1e-30,
            f32::INFINITY,
            f32::NAN,
        ];
        let bits = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
        for k in 0..200_000 {
            let mut coordinate = |scale: f32| {
                let x = (next() - 0.5) * scale;
                if k % 7 == 0 {
                    special[(next() * 8.0) as usize % 8]
                } else {
                    x
                }
            };
            let scale = 10f32.powi(k % 9 - 4);
            let p = Vec3::new(coordinate(scale), coordinate(scale), coordinate(scale));
            let n = Vec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
            for back in [false, true] {
                let reference = offset_coordinates(p, n * if back { -1.0 } else { 1.0 });
                assert_eq!(
                    bits(offset_to_side(p, n, back)),
                    bits(reference),
                    "{p} {n} {back}"
                );
            }
        }
    }

    /// `truncate_small` is `as i32` on every 61st float of [−2³¹, 2³¹)
    /// (both signs, integers and halves included: the multiples of 1/256
    /// are checked too).
    #[test]
    fn truncate_small_is_the_cast_within_its_range() {
        let limit = 2f32.powi(31);
        for bits in (0..limit.to_bits()).step_by(61) {
            for x in [f32::from_bits(bits), -f32::from_bits(bits)] {
                assert_eq!(truncate_small(x), x as i32, "{x}");
            }
        }
        for k in -65536..=65536 {
            let x = k as f32 / 256.0;
            assert_eq!(truncate_small(x), x as i32, "{x}");
        }
    }
}
