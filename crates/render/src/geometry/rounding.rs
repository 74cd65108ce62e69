//! Bounds on floating-point rounding error, for the tests that must not
//! report a hit their own rounding could have put at or behind the origin.

/// Bound on the relative rounding error of `n` floating-point operations,
/// `γₙ = nε / (1 − nε)` with ε = 2⁻²⁴ the unit roundoff (Higham 2002, §3.1;
/// pbrt-v4, §6.8.1).
pub(crate) const fn gamma(n: u32) -> f32 {
    let n_eps = n as f32 * (f32::EPSILON * 0.5);
    n_eps / (1.0 - n_eps)
}
