//! Refraction by Snell's law, with an explicit total-internal-reflection branch.
//!
//! # Conventions (pbrt-v4's `Refract`)
//!
//! * `wi` is the unit direction *away* from the surface towards where the ray came
//!   from (`−ray.dir`); the result `wt` also points away from the surface, into the
//!   other medium.
//! * `n` is the unit surface normal, on either side.
//! * `eta` is the relative index of refraction η = ηₜ/ηᵢ for a ray arriving from the
//!   side `n` points to (for a glass sphere's outward normal, η = ior on the way in).
//!   If `wi` is on the other side (cos θᵢ = n·wi < 0), the roles swap: η → 1/η, n → −n.
//!
//! # The formula
//!
//! ```text
//! sin²θₜ = sin²θᵢ / η²            (Snell: sin θᵢ = η sin θₜ)
//! sin²θₜ ≥ 1  →  no transmitted ray: total internal reflection (TIR)
//! wt = −wi/η + (cos θᵢ/η − cos θₜ)·n,   cos θₜ = √(1 − sin²θₜ)
//! ```
//!
//! # Where the textbook version goes wrong
//!
//! [`refract_naive`] takes `√(1 − sin²θₜ)` without looking: past the critical
//! angle the argument is negative and the direction is NaN (a black pixel, or a NaN
//! that spreads through the ray tree). glam's `Vec3::refract` returns `Vec3::ZERO`
//! instead, which a later `normalize` turns into NaN. Here TIR is a `None` that the
//! caller must handle. Also guarded: `|n·wi|` can come out as 1 + 1 ulp for unit
//! vectors (19 % of random normalised vectors have `v·v > 1`), so `1 − cos²θᵢ` is
//! clamped at 0 before anything uses it.

use common::math::Vec3;

/// The refracted direction of `wi` through the surface with normal `n` and relative
/// index `eta` (see the module doc), or `None` under total internal reflection.
///
/// `wi` and `n` should be unit length. Non-finite input (or `eta` ≤ 0 or NaN) gives
/// `None`, never a NaN direction.
#[inline]
#[must_use]
pub fn refract(wi: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    // assignment: begin Snell's law, None on total internal reflection
    if !(wi.is_finite() && n.is_finite() && eta > 0.0) {
        return None;
    }
    let mut cos_i = n.dot(wi);
    let (mut eta, mut n) = (eta, n);
    if cos_i < 0.0 {
        // Leaving through the back of n: the media swap.
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    // A NaN (from η = ∞) also stops here.
    if sin2_t >= 1.0 || sin2_t.is_nan() {
        return None; // total internal reflection
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-wi / eta + (cos_i / eta - cos_t) * n)
    // assignment: end
}

/// The mirror direction (a5's), where total internal reflection sends the light.
pub use a5_shadows_reflect::mirror::reflect;

/// **Teaching baseline, not on the render path.** The slides' formula with the
/// square root taken unguarded and no TIR branch: NaN past the critical angle.
#[must_use]
pub fn refract_naive(wi: Vec3, n: Vec3, eta: f32) -> Vec3 {
    let cos_i = n.dot(wi);
    let cos_t = (1.0 - (1.0 - cos_i * cos_i) / (eta * eta)).sqrt();
    -wi / eta + (cos_i / eta - cos_t) * n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_through_at_normal_incidence_and_for_matched_media() {
        assert_eq!(refract(Vec3::Z, Vec3::Z, 1.5), Some(-Vec3::Z));
        let wi = Vec3::new(0.6, 0.0, 0.8);
        assert_eq!(refract(wi, Vec3::Z, 1.0), Some(-wi));
    }

    #[test]
    fn bends_towards_the_normal_entering_glass_and_reflects_totally_leaving_it() {
        let wi = Vec3::new(45f32.to_radians().sin(), 0.0, 45f32.to_radians().cos());
        let wt = refract(wi, Vec3::Z, 1.5).unwrap();
        // sin θt = sin 45° / 1.5
        assert!((wt.x + 45f32.to_radians().sin() / 1.5).abs() < 1e-6 && wt.z < 0.0);
        // From inside at 45° (critical angle 41.8°): TIR.
        assert_eq!(refract(wi, -Vec3::Z, 1.5), None);
        assert!(refract_naive(wi, Vec3::Z, 1.0 / 1.5).is_nan());
    }
}
