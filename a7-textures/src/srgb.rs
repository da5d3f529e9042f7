//! Decoding sRGB-encoded texture samples to linear values (DESIGN §5, textures.md §3.1).
//!
//! The exact IEC 61966-2-1 curve, for a code c scaled to [0, 1]:
//!
//! ```text
//! linear(c) = c / 12.92                    for c ≤ 0.04045
//!           = ((c + 0.055) / 1.055)^2.4    otherwise
//! ```
//!
//! 8-bit codes go through a 256-entry table computed once from the curve in `f64`
//! and rounded to `f32` (so 255 is exactly 1.0); 16-bit codes apply the curve to
//! v/65535 in `f64`. The `image` crate's float conversion (`to_rgb32f`) is only the
//! rescale v/255 — it does not apply this curve — so it is not used for decoding.

use std::sync::LazyLock;

/// The sRGB → linear curve on a value in [0, 1], in `f64`.
#[must_use]
pub fn srgb_to_linear(c: f64) -> f64 {
    // assignment: begin the sRGB decoding curve
    if c <= 0.040_45 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    // assignment: end
}

/// The linear value of every 8-bit code.
static TABLE8: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|i| srgb_to_linear(i as f64 / 255.0) as f32));

/// The linear value of an 8-bit sRGB code (a table lookup).
#[inline]
#[must_use]
pub fn decode8(code: u8) -> f32 {
    TABLE8[usize::from(code)]
}

/// The linear value of a 16-bit sRGB code: the curve at v/65535.
#[inline]
#[must_use]
pub fn decode16(code: u16) -> f32 {
    srgb_to_linear(f64::from(code) / 65535.0) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_codes() {
        // textures.md §7.5: 0, 128, 188, 255 → 0, 0.2158, 0.5029, 1.0 (±1e-4).
        for (code, linear) in [(0u8, 0.0f32), (128, 0.2158), (188, 0.5029), (255, 1.0)] {
            assert!((decode8(code) - linear).abs() <= 1e-4, "{code} → {}", decode8(code));
        }
        assert_eq!((decode8(0), decode8(255)), (0.0, 1.0), "the ends are exact");
        // Not the plain rescale that `to_rgb32f` does (128/255 = 0.502).
        assert!((decode8(128) - 128.0 / 255.0).abs() > 0.2);
    }

    #[test]
    fn sixteen_bits_agree_with_eight() {
        // v·257 is the 16-bit code of the same value (255·257 = 65535).
        for code in 0..=255u8 {
            let (a, b) = (decode8(code), decode16(u16::from(code) * 257));
            assert!((a - b).abs() <= f32::EPSILON * a.max(1e-3), "{code}: {a} vs {b}");
        }
        assert_eq!((decode16(0), decode16(65535)), (0.0, 1.0));
    }

    #[test]
    fn the_curve_is_continuous_and_increasing() {
        // The two pieces meet at 0.04045 (to 1e-7: the standard rounds its constants).
        let (below, above) = (0.040_45 / 12.92, ((0.040_45f64 + 0.055) / 1.055).powf(2.4));
        assert!((below - above).abs() < 1e-7, "{below} {above}");
        assert!((1..256).all(|i| decode8(i as u8) > decode8(i as u8 - 1)));
        // It inverts common's encoder at every 8-bit level.
        assert!((0..=255u8).all(|v| common::color::encode_srgb8(decode8(v)) == v));
    }
}
