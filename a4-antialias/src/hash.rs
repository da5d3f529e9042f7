//! Deterministic randomness: every random number is a hash of what it is for —
//! (pixel, sample index, purpose) — never the next value of a shared generator, so
//! a render is the same for any thread count and any order of work (DESIGN §6).

/// A 32-bit integer hash with good avalanche ("lowbias32", C. Wellons): every output
/// bit depends on every input bit.
#[inline]
#[must_use]
pub const fn hash(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// Hash of several values: each is mixed into the running hash in turn.
#[inline]
#[must_use]
pub fn hash_all(values: &[u32]) -> u32 {
    values
        .iter()
        .fold(0x9e37_79b9, |h, &v| hash(h ^ v.wrapping_add(0x9e37_79b9).wrapping_add(h << 6).wrapping_add(h >> 2)))
}

/// The seed of pixel (j, k): the starting point of all its samples' hashes.
#[inline]
#[must_use]
pub fn pixel_seed(j: u32, k: u32) -> u32 {
    hash_all(&[j, k])
}

/// The purpose tag of lens samples ("LENS" in ASCII): mixed into a hash, it gives
/// the lens its own random numbers, independent of the image-plane ones.
pub const LENS: u32 = 0x4c45_4e53;

/// A float in [0, 1) from the top 24 bits of a hash (every value exactly representable).
#[inline]
#[must_use]
pub fn unit_float(h: u32) -> f32 {
    (h >> 8) as f32 * (1.0 / 16_777_216.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_floats_stay_below_one() {
        assert_eq!(unit_float(u32::MAX), 16_777_215.0 / 16_777_216.0);
        assert_eq!(unit_float(0), 0.0);
    }

    #[test]
    fn seeds_differ_between_neighbouring_pixels() {
        let mut seen = std::collections::HashSet::new();
        for k in 0..64 {
            for j in 0..64 {
                assert!(seen.insert(pixel_seed(j, k)));
            }
        }
    }
}
