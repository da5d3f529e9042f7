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
    // `MAX < v` is false for NaN and true only for +∞: one `minss` a channel.
    // Channel by channel on purpose: `c` was usually just returned through memory,
    // and a `Vec3A` made from it is loaded as x and then y, z together, a load that
    // straddles the two stores the colour was written with (x, y and z). Store
    // forwarding fails and the load waits for both stores to retire: that wait was a
    // quarter of the frame loop's time (docs/speed.md).
    c.map(|v| if f32::MAX < v { f32::MAX } else { v })
}

/// One channel as stored in a PNG: clamp to [0, 1], encode to sRGB, round to 8 bits:
/// `⌊255·srgb(clamp(c, 0, 1)) + ½⌋`. NaN maps to 0 (the render loop counts NaNs
/// before they get here).
///
/// The result is a step function of `c`, so it is looked up ([`Srgb8Steps`]): the
/// same byte as the formula for every `f32`, several times faster than `powf` (an
/// image's encoding used to take as long as tracing it).
#[inline]
#[must_use]
pub fn encode_srgb8(c: f32) -> u8 {
    Srgb8Steps::get().encode(c)
}

/// The formula of [`encode_srgb8`], evaluated directly with `powf`: what the table
/// is built from and checked against.
#[must_use]
pub fn encode_srgb8_by_formula(c: f32) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    (linear_to_srgb(c) * 255.0 + 0.5) as u8
}

/// The 8-bit sRGB encoding as a table. A float's bit pattern without its low 15
/// bits names a bucket (its exponent and the top 8 bits of its mantissa, so a bucket
/// spans 1/256 of its value). The encoding's relative slope `c·de/dc` is at most
/// 255·1.055/2.4 ≈ 112 levels, so it steps at most once inside a bucket: the
/// encoding is the bucket's first value, plus one past the step that may lie inside.
pub struct Srgb8Steps {
    /// `at[v]`: the smallest `f32` that encodes to `v` or more (`at[0]` unused,
    /// `at[256]` = ∞: there is no level above 255).
    at: [f32; 257],
    /// The encoding of each bucket's smallest float, for the buckets of [0, 1).
    first: Box<[u8]>,
}

impl Srgb8Steps {
    /// The table, computed once: each step found by bisection over the bit patterns
    /// of [0, 1] (for non-negative floats the bit pattern orders like the value).
    pub fn get() -> &'static Self {
        static STEPS: std::sync::OnceLock<Srgb8Steps> = std::sync::OnceLock::new();
        STEPS.get_or_init(|| {
            let mut at = [f32::INFINITY; 257];
            for (v, step) in at.iter_mut().enumerate().take(256).skip(1) {
                let (mut lo, mut hi) = (0u32, 1f32.to_bits()); // encode(lo) < v ≤ encode(hi)
                while hi - lo > 1 {
                    let mid = lo + (hi - lo) / 2;
                    if usize::from(encode_srgb8_by_formula(f32::from_bits(mid))) >= v { hi = mid } else { lo = mid }
                }
                *step = f32::from_bits(hi);
            }
            let buckets = 1f32.to_bits() >> Self::BUCKET_SHIFT;
            let first =
                (0..buckets).map(|b| encode_srgb8_by_formula(f32::from_bits(b << Self::BUCKET_SHIFT))).collect();
            Self { at, first }
        })
    }

    const BUCKET_SHIFT: u32 = 15;

    /// The 8-bit encoding of `c` (see [`encode_srgb8`]).
    #[inline]
    #[must_use]
    pub fn encode(&self, c: f32) -> u8 {
        if c.is_nan() || c <= 0.0 {
            return 0;
        }
        if c >= 1.0 {
            return 255;
        }
        let v = self.first[(c.to_bits() >> Self::BUCKET_SHIFT) as usize];
        v + u8::from(c >= self.at[usize::from(v) + 1])
    }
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

    /// The table against the formula: at and just below every step (so no bucket
    /// holds two), over [0, 1] at every 61st float (17 M values), and outside [0, 1].
    #[test]
    fn the_step_table_encodes_as_the_formula() {
        let steps = Srgb8Steps::get();
        for v in 1..=255usize {
            let at = steps.at[v];
            assert_eq!(usize::from(steps.encode(at)), v);
            assert_eq!(encode_srgb8_by_formula(at), steps.encode(at));
            let below = f32::from_bits(at.to_bits() - 1);
            assert_eq!(encode_srgb8_by_formula(below), steps.encode(below), "just below step {v}");
        }
        for bits in (0..=1f32.to_bits()).step_by(61) {
            let c = f32::from_bits(bits);
            assert_eq!(encode_srgb8_by_formula(c), steps.encode(c), "{c}");
        }
        for c in [-0.0, -1e-30, -1.0, f32::NEG_INFINITY, 1.0, 1.000_001, 7.0, f32::MAX, f32::INFINITY, f32::NAN] {
            assert_eq!(encode_srgb8_by_formula(c), steps.encode(c), "{c}");
        }
    }

    #[test]
    fn srgb_round_trips_every_level() {
        for v in 0..=255u8 {
            assert_eq!(encode_srgb8(decode_srgb8(v)), v);
        }
    }
}
