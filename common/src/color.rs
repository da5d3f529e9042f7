//! Colour: linear RGB in `f32`, and the sRGB transfer curve used once, at output.

use crate::math::Vec3;

/// A linear-RGB colour. Components are radiance-like and may exceed 1.
pub type Rgb = Vec3;

/// sRGB opto-electronic transfer function (IEC 61966-2-1) for one channel in [0, 1]:
/// `12.92·c` for c ≤ 0.0031308, else `1.055·c^(1/2.4) − 0.055`.
#[must_use]
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// The inverse of [`linear_to_srgb`], used when decoding textures and 8-bit images.
#[must_use]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// `c` with every +∞ channel replaced by `f32::MAX`: radiance beyond what an `f32`
/// holds (a coefficient of 10³⁸, light summed over many paths) saturates instead of
/// becoming ∞, and a later 0·∞ a NaN. Finite values and NaN pass unchanged.
#[inline]
#[must_use]
pub fn saturate(c: Rgb) -> Rgb {
    Vec3::select(c.cmpeq(Vec3::INFINITY), Vec3::splat(f32::MAX), c)
}

/// One channel as stored in a PNG: clamp to [0, 1], encode to sRGB, round to 8 bits.
/// NaN maps to 0 (the render loop counts NaNs before they get here).
#[must_use]
pub fn encode_srgb8(c: f32) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    (linear_to_srgb(c) * 255.0 + 0.5) as u8
}

/// The linear value an 8-bit sRGB channel stands for.
#[must_use]
pub fn decode_srgb8(v: u8) -> f32 {
    srgb_to_linear(f32::from(v) / 255.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_known_values() {
        assert_eq!(encode_srgb8(0.0), 0);
        assert_eq!(encode_srgb8(1.0), 255);
        assert_eq!(encode_srgb8(2.0), 255);
        assert_eq!(encode_srgb8(-1.0), 0);
        // 0.18 (mid grey) → 118 and 0.5 → 188, as the image crate's colour conversion gives.
        assert_eq!(encode_srgb8(0.18), 118);
        assert_eq!(encode_srgb8(0.5), 188);
    }

    #[test]
    fn infinite_radiance_saturates() {
        let c = saturate(Vec3::new(f32::INFINITY, 1.0, f32::MAX));
        assert_eq!(c, Vec3::new(f32::MAX, 1.0, f32::MAX));
        assert!(saturate(Vec3::splat(f32::NAN)).x.is_nan(), "a NaN is not hidden");
        assert_eq!(saturate(Vec3::splat(f32::MAX) * 2.0) * 0.0, Vec3::ZERO, "so 0·(too bright) is 0, not NaN");
    }

    #[test]
    fn srgb_round_trips_every_level() {
        for v in 0..=255u8 {
            assert_eq!(encode_srgb8(decode_srgb8(v)), v);
        }
    }
}
