//! The exact unpolarised Fresnel reflectance of a dielectric interface (DESIGN §5:
//! reflection weight kr + kt·F, transmission weight kt·(1 − F)).
//!
//! With cos θᵢ the cosine of the incident angle on the side the normal points to,
//! η = ηₜ/ηᵢ (as in [`crate::refract`]) and cos θₜ from Snell's law:
//!
//! ```text
//! r∥ = (η cos θᵢ − cos θₜ) / (η cos θᵢ + cos θₜ)
//! r⊥ = (cos θᵢ − η cos θₜ) / (cos θᵢ + η cos θₜ)
//! F  = (r∥² + r⊥²) / 2,          F = 1 under total internal reflection
//! ```
//!
//! A negative cos θᵢ means the ray arrives from the other side: η → 1/η. F is 0.04
//! for glass (η = 1.5) at normal incidence and rises to 1 at grazing angles.
//!
//! # Where the textbook version goes wrong
//!
//! Schlick's approximation `F ≈ R₀ + (1 − R₀)(1 − cos θ)⁵` is fine *if* θ is the
//! angle on the less dense side. [`fresnel_schlick_naive`] always uses θᵢ: leaving
//! glass just past the critical angle it gives ≈ 0.04–0.1 where the light is in fact
//! totally reflected (F = 1), and the glass turns dark (yocto-gl #595).

/// The exact dielectric Fresnel reflectance for incident cosine `cos_i` (clamped
/// to [−1, 1]) and relative index `eta` (> 0); 1 under total internal reflection.
/// Always in [0, 1]; NaN input gives 1 (everything reflected), never NaN.
#[inline]
#[must_use]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    // assignment: begin the exact unpolarised dielectric Fresnel reflectance
    let mut cos_i = cos_i.clamp(-1.0, 1.0);
    let mut eta = eta;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = sin2_i / (eta * eta);
    // NaN (from NaN input or η = 0) ends here too.
    if sin2_t >= 1.0 || sin2_t.is_nan() {
        return 1.0; // total internal reflection
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let r_parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let f = 0.5 * (r_parallel * r_parallel + r_perpendicular * r_perpendicular);
    // A NaN here can only come from NaN η (a non-physical input): reflect it all.
    if f.is_nan() { 1.0 } else { f }
    // assignment: end
}

/// **Teaching baseline, not on the render path.** Schlick's approximation
/// evaluated with cos θᵢ whichever side the ray comes from: no TIR, wrong on the
/// dense side.
#[must_use]
pub fn fresnel_schlick_naive(cos_i: f32, eta: f32) -> f32 {
    let r0 = ((eta - 1.0) / (eta + 1.0)).powi(2);
    r0 + (1.0 - r0) * (1.0 - cos_i.abs()).powi(5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glass_at_normal_incidence_and_grazing() {
        assert!((fresnel_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
        assert_eq!(fresnel_dielectric(0.0, 1.5), 1.0);
        // Inside glass at 45°: TIR.
        assert_eq!(fresnel_dielectric(-45f32.to_radians().cos(), 1.5), 1.0);
        assert!(fresnel_schlick_naive(-45f32.to_radians().cos(), 1.5) < 0.1);
    }
}
