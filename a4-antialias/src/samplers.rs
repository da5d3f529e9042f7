//! Pixel samplers: where in the unit square [0, 1)² of a pixel its n samples go.
//! Each is a pure function of (sample index, n, pixel seed), so any sample can be
//! recomputed anywhere (DESIGN §6). From worst to best at equal n:
//!
//! | sampler | how |
//! |---|---|
//! | regular | an √n × √n grid of cell centres (n must be a square); aliases on regular detail |
//! | random | independent uniform points; clumps and holes, error ∝ n^(−1/2) |
//! | jittered | one random point in each cell of an √n × √n grid (stratified) |
//! | n-rooks | n points, one in each of n columns and each of n rows (Latin hypercube) |
//! | multi-jittered | jittered *and* n-rooks at once (Chiu, Shirley, Wang 1994), in Kensler's correlated form (2013), any n |
//! | hammersley | (i/n, φ₂(i)), the base-2 radical inverse; shifted per pixel (Cranley–Patterson) |
//! | sobol | the first two Sobol′ dimensions, Owen-scrambled per pixel (Burley 2020) |

use common::math::Vec2;

use crate::hash::{hash, hash_all, unit_float};

/// The kinds of pixel sampler.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SamplerKind {
    /// √n × √n cell centres.
    Regular,
    /// Independent uniform points.
    Random,
    /// One random point per cell of an √n × √n grid.
    #[default]
    Jittered,
    /// One point per row and per column.
    NRooks,
    /// Jittered and n-rooks at once (correlated multi-jittered).
    MultiJittered,
    /// The Hammersley set with a per-pixel random shift.
    Hammersley,
    /// Owen-scrambled Sobol′.
    Sobol,
}

impl SamplerKind {
    /// Every sampler.
    pub const ALL: [SamplerKind; 7] = [
        SamplerKind::Regular,
        SamplerKind::Random,
        SamplerKind::Jittered,
        SamplerKind::NRooks,
        SamplerKind::MultiJittered,
        SamplerKind::Hammersley,
        SamplerKind::Sobol,
    ];

    /// Checks that the sampler can place `n` samples.
    ///
    /// # Errors
    /// A message when n is 0, or not a square for the grid samplers.
    pub fn check(self, n: u32) -> Result<(), String> {
        if n == 0 {
            return Err("the number of samples per pixel must be at least 1".into());
        }
        if matches!(self, SamplerKind::Regular | SamplerKind::Jittered) && square_root(n).is_none() {
            return Err(format!("the {self:?} sampler needs a square number of samples (1, 4, 9, 16, …), not {n}"));
        }
        Ok(())
    }

    /// Sample `i` of `n` (`i < n`) in the unit square of the pixel with seed `seed`.
    /// `n` must pass [`SamplerKind::check`].
    #[must_use]
    pub fn sample(self, i: u32, n: u32, seed: u32) -> Vec2 {
        // assignment: begin sample i of n in [0, 1)² for each sampler kind
        match self {
            SamplerKind::Regular => {
                let m = square_root(n).unwrap_or(1);
                Vec2::new(((i % m) as f32 + 0.5) / m as f32, ((i / m) as f32 + 0.5) / m as f32)
            }
            SamplerKind::Random => Vec2::new(unit_float(hash_all(&[seed, i, 0])), unit_float(hash_all(&[seed, i, 1]))),
            SamplerKind::Jittered => {
                let m = square_root(n).unwrap_or(1);
                let (u, v) = (unit_float(hash_all(&[seed, i, 2])), unit_float(hash_all(&[seed, i, 3])));
                Vec2::new(((i % m) as f32 + u) / m as f32, ((i / m) as f32 + v) / m as f32)
            }
            SamplerKind::NRooks => {
                let row = permute(i, n, hash(seed ^ 0x5bd1_e995));
                let (u, v) = (unit_float(hash_all(&[seed, i, 4])), unit_float(hash_all(&[seed, i, 5])));
                Vec2::new((i as f32 + u) / n as f32, (row as f32 + v) / n as f32)
            }
            SamplerKind::MultiJittered => correlated_multi_jittered(i, n, seed),
            SamplerKind::Hammersley => {
                let p = hammersley(i, n) + hammersley_shift(seed);
                p - p.floor()
            }
            SamplerKind::Sobol => sobol_owen(i, seed),
        }
        // assignment: end
    }
}

/// √n when n is a perfect square.
#[must_use]
pub fn square_root(n: u32) -> Option<u32> {
    let r = (f64::from(n)).sqrt().round() as u32;
    (r * r == n).then_some(r)
}

/// φ₂(i): the bits of i mirrored about the binary point (0.b₀b₁b₂…).
#[must_use]
pub fn radical_inverse_2(i: u32) -> f32 {
    unit_float(i.reverse_bits())
}

/// Point i of the n-point Hammersley set, ((i + ½)/n, φ₂(i)), before the per-pixel
/// shift; for n = 2^m a (0, m, 2)-net in base 2.
fn hammersley(i: u32, n: u32) -> Vec2 {
    Vec2::new((i as f32 + 0.5) / n as f32, radical_inverse_2(i))
}

/// The pixel's Cranley–Patterson shift of the Hammersley set (added modulo 1).
fn hammersley_shift(seed: u32) -> Vec2 {
    Vec2::new(unit_float(hash_all(&[seed, 6])), unit_float(hash_all(&[seed, 7])))
}

/// A pseudo-random permutation of 0..l applied to i (Kensler 2013, "Correlated
/// Multi-Jittered Sampling", listing 3): a hash restricted to the next power of two,
/// retried until it lands below l ("cycle walking").
#[must_use]
pub fn permute(mut i: u32, l: u32, p: u32) -> u32 {
    let mut w = l.wrapping_sub(1);
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | p >> 27);
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < l {
            return i.wrapping_add(p) % l;
        }
    }
}

/// Kensler's correlated multi-jittered sample s of n: an m × q grid (m = ⌊√n⌋,
/// q = ⌈n/m⌉), one point per cell, whose x and y sub-cell offsets are shuffled
/// permutations, so it is also one point per row and column of the fine grid.
fn correlated_multi_jittered(s: u32, n: u32, seed: u32) -> Vec2 {
    let m = (f64::from(n).sqrt() as u32).max(1);
    let q = n.div_ceil(m);
    let sx = permute(s % m, m, seed.wrapping_mul(0xa511_e9b3));
    let sy = permute(s / m, q, seed.wrapping_mul(0x63d8_3595));
    let jx = unit_float(hash_all(&[seed, s, 8]));
    let jy = unit_float(hash_all(&[seed, s, 9]));
    let x = ((s % m) as f32 + (sy as f32 + jx) / q as f32) / m as f32;
    let y = ((s / m) as f32 + (sx as f32 + jy) / m as f32) / q as f32;
    Vec2::new(x.min(1.0 - f32::EPSILON), y.min(1.0 - f32::EPSILON))
}

/// Sobol′ dimension 1 (dimension 0 is the bit reversal): the generator matrix of the
/// polynomial x + 1, applied bit by bit (Kollig & Keller 2002).
fn sobol_dimension_1(mut i: u32) -> u32 {
    let mut v = 1u32 << 31;
    let mut r = 0;
    while i != 0 {
        if i & 1 != 0 {
            r ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    r
}

/// Laine–Karras style hash that only lets lower bits affect higher ones; on
/// bit-reversed values that is a nested uniform (Owen) scramble (Burley 2020).
fn owen_scramble(x: u32, seed: u32) -> u32 {
    let mut x = x.reverse_bits();
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x.reverse_bits()
}

/// Owen-scrambled Sobol′ point i for the pixel with this seed: the index is shuffled
/// and each dimension scrambled with its own seed.
fn sobol_owen(i: u32, seed: u32) -> Vec2 {
    let index = owen_scramble(i, hash(seed));
    let x = owen_scramble(index.reverse_bits(), hash_all(&[seed, 10]));
    let y = owen_scramble(sobol_dimension_1(index), hash_all(&[seed, 11]));
    Vec2::new(unit_float(x), unit_float(y))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(kind: SamplerKind, n: u32, seed: u32) -> Vec<Vec2> {
        (0..n).map(|i| kind.sample(i, n, seed)).collect()
    }

    #[test]
    fn every_sample_is_in_the_unit_square_and_deterministic() {
        for kind in SamplerKind::ALL {
            for n in [1u32, 4, 16, 64] {
                let a = points(kind, n, 12345);
                assert_eq!(a, points(kind, n, 12345), "{kind:?}");
                assert!(a.iter().all(|p| (0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y)), "{kind:?} n={n}");
            }
        }
    }

    #[test]
    fn jittered_has_one_sample_per_stratum() {
        for seed in 0..20 {
            let mut cells = [0u32; 16];
            for p in points(SamplerKind::Jittered, 16, seed) {
                cells[(p.y * 4.0) as usize * 4 + (p.x * 4.0) as usize] += 1;
            }
            assert_eq!(cells, [1; 16]);
        }
    }

    #[test]
    fn n_rooks_and_multi_jittered_have_one_sample_per_row_and_column() {
        // (Multi-jittered is n-rooks when its m × ⌈n/m⌉ grid has exactly n cells:
        // squares and n = m(m+1) such as 12.)
        for (kind, counts) in
            [(SamplerKind::NRooks, [16u32, 25, 7, 64]), (SamplerKind::MultiJittered, [16, 25, 12, 64])]
        {
            for (seed, n) in counts.into_iter().enumerate() {
                let seed = seed as u32;
                let p = points(kind, n, seed);
                let mut rows = vec![0; n as usize];
                let mut cols = vec![0; n as usize];
                for q in &p {
                    cols[(q.x * n as f32) as usize] += 1;
                    rows[(q.y * n as f32) as usize] += 1;
                }
                assert!(
                    rows.iter().all(|&c| c == 1) && cols.iter().all(|&c| c == 1),
                    "{kind:?} n={n}: {rows:?} {cols:?}"
                );
            }
        }
        // Multi-jittered is jittered too: one per cell of the 4×4 grid.
        let mut cells = [0u32; 16];
        for p in points(SamplerKind::MultiJittered, 16, 9) {
            cells[(p.y * 4.0) as usize * 4 + (p.x * 4.0) as usize] += 1;
        }
        assert_eq!(cells, [1; 16]);
    }

    /// Whether `p` (n = 2^m points) has exactly one point in every elementary
    /// interval of volume 1/n: every box of 2^a × 2^b equal cells with a + b = m.
    fn is_a_0_m_2_net(p: &[Vec2]) -> Result<(), String> {
        let n = p.len();
        let m = n.trailing_zeros();
        assert_eq!(1 << m, n, "n is a power of two");
        for a in 0..=m {
            let (bx, by) = (1usize << a, 1usize << (m - a));
            let mut cells = vec![0; n];
            for q in p {
                cells[(q.y * by as f32) as usize * bx + (q.x * bx as f32) as usize] += 1;
            }
            if cells.iter().any(|&c| c != 1) {
                return Err(format!("boxes {bx}×{by}: {cells:?}"));
            }
        }
        Ok(())
    }

    #[test]
    fn sobol_and_hammersley_are_stratified_in_elementary_intervals() {
        // Sobol′: a (0, m, 2)-net in base 2 for every pixel's scramble: every one of
        // the 1×16, 2×8, 4×4, 8×2 and 16×1 boxes of 16 points holds one point.
        for n in [16u32, 64] {
            for seed in 0..10 {
                let p = points(SamplerKind::Sobol, n, seed);
                is_a_0_m_2_net(&p).unwrap_or_else(|e| panic!("Sobol n={n} seed {seed}: {e}"));
            }
        }
        // Hammersley: the set ((i + ½)/n, φ₂(i)) is such a net …
        for n in [16u32, 64, 256] {
            let p: Vec<Vec2> = (0..n).map(|i| hammersley(i, n)).collect();
            is_a_0_m_2_net(&p).unwrap_or_else(|e| panic!("Hammersley n={n}: {e}"));
            // … with φ₂(i) the base-2 radical inverse (here digit by digit in f64).
            for (i, q) in p.iter().enumerate() {
                let (mut phi, mut scale, mut k) = (0.0f64, 0.5, i);
                while k > 0 {
                    phi += scale * (k & 1) as f64;
                    (k, scale) = (k >> 1, scale / 2.0);
                }
                assert_eq!(f64::from(q.y), phi, "φ₂({i})");
            }
        }
        // … and each pixel's samples are that net shifted modulo 1 by the pixel's
        // own shift (so a shifted elementary interval still holds one point each),
        // which keeps one point in every one of the n columns and n rows of width 1/n.
        for n in [16u32, 64] {
            for seed in 0..10 {
                let shift = hammersley_shift(seed);
                let p = points(SamplerKind::Hammersley, n, seed);
                for (i, q) in p.iter().enumerate() {
                    let unshifted = hammersley(i as u32, n) + shift;
                    assert_eq!(*q, unshifted - unshifted.floor(), "n={n} seed {seed} sample {i}");
                }
                let (mut rows, mut cols) = (vec![0; n as usize], vec![0; n as usize]);
                for q in &p {
                    cols[(q.x * n as f32) as usize] += 1;
                    rows[(q.y * n as f32) as usize] += 1;
                }
                assert!(rows.iter().chain(&cols).all(|&c| c == 1), "Hammersley n={n} seed {seed}: {rows:?} {cols:?}");
            }
        }
        let shifts: std::collections::HashSet<_> =
            (0..10).map(|s| hammersley_shift(s).to_array().map(f32::to_bits)).collect();
        assert_eq!(shifts.len(), 10, "every pixel has its own shift");
        assert_eq!(radical_inverse_2(1), 0.5);
        assert_eq!(radical_inverse_2(3), 0.75);
    }

    #[test]
    fn permute_is_a_permutation() {
        for l in [1u32, 2, 7, 16, 100] {
            let mut seen: Vec<u32> = (0..l).map(|i| permute(i, l, 0xdead_beef)).collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..l).collect::<Vec<_>>());
        }
    }

    #[test]
    fn grid_samplers_need_squares() {
        assert!(SamplerKind::Regular.check(8).is_err());
        assert!(SamplerKind::Jittered.check(9).is_ok());
        assert!(SamplerKind::NRooks.check(8).is_ok());
        assert!(SamplerKind::Random.check(0).is_err());
    }
}
