//! Perlin's improved noise, and the fractal sums built from it (DESIGN §5,
//! textures.md §4).
//!
//! # noise(p)
//!
//! K. Perlin, "Improving Noise", SIGGRAPH 2002, as his reference Java: with
//! X = ⌊x⌋ & 255 (a floor, not a truncation: negative inputs differ) and the
//! fractional parts x − ⌊x⌋ (likewise y, z), each of the 8 lattice corners gets a
//! gradient from the hash h = `P[P[P[X] + Y] + Z]` (P his permutation table, stored
//! twice), and the dot products of the gradients with the offsets to the corners
//! are blended by nested lerps with the fade weights
//!
//! ```text
//! fade(t) = 6t⁵ − 15t⁴ + 10t³        (first and second derivatives 0 at t = 0, 1)
//! ```
//!
//! His gradient rule: with h & 15, u = x if h < 8 else y; v = y if h < 4, x if h is
//! 12 or 14, else z; the result is (h & 1 ? −u : u) + (h & 2 ? −v : v). These are the
//! 12 cube-edge vectors (±1, ±1, 0), (±1, 0, ±1), (0, ±1, ±1) padded to 16.
//! (pbrt-v4's `Grad` treats h = 12…15 differently, so it is no oracle for this.)
//! noise is 0 at every integer point, has period 256 in each axis, and |noise| ≤ 1.04
//! (its maximum is about 1.0364, textures.md §4.1).
//!
//! # Fractal sums, and band-limiting them
//!
//! ```text
//! fbm(p)        = Σ_{i<n} ω^i · noise(λ^i · p)        ω = gain (0.5), λ = lacunarity (2)
//! turbulence(p) = Σ_{i<n} ω^i · |noise(λ^i · p)|
//! ```
//!
//! Octave i has frequency λ^i, so over a footprint of size f = max(|∂p/∂x|, |∂p/∂y|)
//! (in noise space) it aliases once λ^i·f ≥ ½, half a lattice cell. Following
//! pbrt-v4's `FBm` (there for λ = 2), the number of octaves kept is continuous:
//!
//! ```text
//! n = clamp(log₂(1/(2f)) / log₂ λ, 0, octaves)
//! ```
//!
//! The ⌊n⌋ first octaves are summed, and octave ⌊n⌋ is faded in by
//! smoothstep(0.3, 0.7, n − ⌊n⌋), so the value is continuous in the footprint (no
//! pops as it changes). Octaves that are dropped contribute their mean: 0 for fBm,
//! and for turbulence pbrt's 0.2 (about the mean of |noise|) each, faded the same
//! way. A footprint of 0 keeps every octave (and filtering off, [`Footprint::NONE`],
//! is the same: every octave), one of half a cell or more keeps none.

use common::math::Vec3;

/// Perlin's permutation table (the reference implementation's), twice over so
/// that P[i + 1] needs no wrap.
const P: [u8; 512] = {
    const PERM: [u8; 256] = [
        151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69, 142, 8, 99, 37,
        240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219, 203, 117, 35, 11, 32, 57, 177,
        33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175, 74, 165, 71, 134, 139, 48, 27, 166, 77, 146,
        158, 231, 83, 111, 229, 122, 60, 211, 133, 230, 220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25,
        63, 161, 1, 216, 80, 73, 209, 76, 132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100,
        109, 198, 173, 186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
        59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163, 70, 221, 153,
        101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232, 178, 185, 112, 104, 218, 246,
        97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162, 241, 81, 51, 145, 235, 249, 14, 239, 107, 49,
        192, 214, 31, 181, 199, 106, 157, 184, 84, 204, 176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93,
        222, 114, 67, 29, 24, 72, 243, 141, 128, 195, 78, 66, 215, 61, 156, 180,
    ];
    let mut p = [0u8; 512];
    let mut i = 0;
    while i < 512 {
        p[i] = PERM[i & 255];
        i += 1;
    }
    p
};

/// 6t⁵ − 15t⁴ + 10t³, in Horner form.
#[inline]
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

/// a + t·(b − a).
#[inline]
fn lerp(t: f32, a: f32, b: f32) -> f32 {
    a + t * (b - a)
}

/// Perlin's gradient rule: the dot product of gradient `hash & 15` with (x, y, z).
#[inline]
fn grad(hash: u8, x: f32, y: f32, z: f32) -> f32 {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// The lattice index of a coordinate's cell, ⌊c⌋ & 255 (wrapping, as Perlin's `& 255`).
#[inline]
fn cell(floor: f32) -> usize {
    // Saturating cast, then the low 8 bits of the two's-complement value.
    ((floor as i64) & 255) as usize
}

/// Perlin's improved noise at `p` (module docs).
#[must_use]
pub fn noise(p: Vec3) -> f32 {
    // assignment: begin Perlin's improved noise
    if !p.is_finite() {
        return 0.0;
    }
    let f = p.floor();
    let (xi, yi, zi) = (cell(f.x), cell(f.y), cell(f.z));
    let (x, y, z) = (p.x - f.x, p.y - f.y, p.z - f.z);
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let a = usize::from(P[xi]) + yi;
    let aa = usize::from(P[a]) + zi;
    let ab = usize::from(P[a + 1]) + zi;
    let b = usize::from(P[xi + 1]) + yi;
    let ba = usize::from(P[b]) + zi;
    let bb = usize::from(P[b + 1]) + zi;
    lerp(
        w,
        lerp(
            v,
            lerp(u, grad(P[aa], x, y, z), grad(P[ba], x - 1.0, y, z)),
            lerp(u, grad(P[ab], x, y - 1.0, z), grad(P[bb], x - 1.0, y - 1.0, z)),
        ),
        lerp(
            v,
            lerp(u, grad(P[aa + 1], x, y, z - 1.0), grad(P[ba + 1], x - 1.0, y, z - 1.0)),
            lerp(u, grad(P[ab + 1], x, y - 1.0, z - 1.0), grad(P[bb + 1], x - 1.0, y - 1.0, z - 1.0)),
        ),
    )
    // assignment: end
}

/// The footprint of a shading point in noise space: its derivatives along the
/// image's x and y, one pixel step each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    /// ∂p/∂x.
    pub dpdx: Vec3,
    /// ∂p/∂y.
    pub dpdy: Vec3,
}

impl Footprint {
    /// No footprint: every octave (filtering off, or a point sample).
    pub const NONE: Footprint = Footprint { dpdx: Vec3::ZERO, dpdy: Vec3::ZERO };

    /// Its size f = max(|∂p/∂x|, |∂p/∂y|); non-finite parts count as 0.
    #[must_use]
    pub fn size(&self) -> f32 {
        let s = self.dpdx.length_squared().max(self.dpdy.length_squared()).sqrt();
        if s.is_finite() { s } else { 0.0 }
    }
}

/// The number of octaves (fractional) that a footprint of size `f` keeps out of
/// `octaves`: clamp(log₂(1/(2f)) / log₂ λ, 0, octaves) (module docs).
#[must_use]
pub fn octaves_kept(f: f32, octaves: u32, lacunarity: f32) -> f32 {
    let max = octaves as f32;
    if f.is_nan() || f <= 0.0 {
        return max;
    }
    let n = (-1.0 - f.log2()) / lacunarity.log2();
    if n.is_nan() { max } else { n.clamp(0.0, max) }
}

/// smoothstep(0.3, 0.7, t): the weight that fades the last octave in.
#[inline]
fn fade_in(t: f32) -> f32 {
    let s = ((t - 0.3) / 0.4).clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// The mean of |noise| that turbulence puts in place of a dropped octave (pbrt-v4's 0.2).
pub const TURBULENCE_MEAN: f32 = 0.2;

/// A fractal sum of `octaves` octaves of `term(noise)` (module docs), band-limited by
/// `footprint`, with `mean` standing in for each octave dropped.
fn fractal(
    p: Vec3,
    footprint: Footprint,
    octaves: u32,
    gain: f32,
    lacunarity: f32,
    mean: f32,
    term: impl Fn(f32) -> f32,
) -> f32 {
    let n = octaves_kept(footprint.size(), octaves, lacunarity);
    let whole = n.floor() as u32;
    let (mut sum, mut weight, mut frequency) = (0.0f32, 1.0f32, 1.0f32);
    for _ in 0..whole {
        sum += weight * term(noise(frequency * p));
        weight *= gain;
        frequency *= lacunarity;
    }
    if whole < octaves {
        // The partial octave, then the dropped ones at their mean.
        let t = fade_in(n - whole as f32);
        let partial = if t > 0.0 { term(noise(frequency * p)) } else { mean };
        sum += weight * (mean + t * (partial - mean));
        weight *= gain;
        if mean != 0.0 {
            for _ in whole + 1..octaves {
                sum += weight * mean;
                weight *= gain;
            }
        }
    }
    sum
}

/// fBm: Σ_{i<octaves} gain^i · noise(lacunarity^i · p), band-limited by `footprint`.
#[must_use]
pub fn fbm(p: Vec3, footprint: Footprint, octaves: u32, gain: f32, lacunarity: f32) -> f32 {
    fractal(p, footprint, octaves, gain, lacunarity, 0.0, |n| n)
}

/// Turbulence: Σ_{i<octaves} gain^i · |noise(lacunarity^i · p)|, band-limited by
/// `footprint` (a dropped octave counts [`TURBULENCE_MEAN`]).
#[must_use]
pub fn turbulence(p: Vec3, footprint: Footprint, octaves: u32, gain: f32, lacunarity: f32) -> f32 {
    fractal(p, footprint, octaves, gain, lacunarity, TURBULENCE_MEAN, f32::abs)
}

/// One octave of noise, band-limited like the sums: faded to 0 (its mean) as the
/// footprint grows past a quarter of a cell.
#[must_use]
pub fn filtered_noise(p: Vec3, footprint: Footprint) -> f32 {
    fbm(p, footprint, 1, 1.0, 2.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A deterministic sequence of points in [−r, r)³ (a 64-bit LCG; no RNG crate).
    fn points(count: usize, r: f32) -> impl Iterator<Item = Vec3> {
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = move || {
            s = s.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            ((s >> 40) as f32 / (1u64 << 24) as f32) * 2.0 * r - r
        };
        (0..count).map(move |_| Vec3::new(next(), next(), next()))
    }

    #[test]
    fn the_table_is_a_permutation() {
        let mut seen = [false; 256];
        P[..256].iter().for_each(|&v| seen[usize::from(v)] = true);
        assert!(seen.iter().all(|&s| s));
        assert_eq!(P[..256], P[256..]);
    }

    #[test]
    #[allow(clippy::approx_constant, reason = "(3.14, 42, 7) is a test vector, not π")]
    fn test_vectors() {
        // textures.md §4.1: the dyadic values are exact in f32.
        assert_eq!(noise(Vec3::new(0.5, 0.5, 0.5)), -0.25);
        assert_eq!(noise(Vec3::new(1.5, 2.5, 3.5)), 0.125);
        assert_eq!(noise(Vec3::new(-0.5, -0.5, -0.5)), -0.875);
        assert_eq!(noise(Vec3::new(256.5, 0.5, 0.5)), -0.25);
        let n = noise(Vec3::new(3.14, 42.0, 7.0));
        assert!((f64::from(n) - 0.136_919_958_784_000_12).abs() < 1e-6, "{n}");
    }

    #[test]
    fn zero_at_integer_points() {
        for p in points(100_000, 1000.0) {
            let q = p.round();
            assert_eq!(noise(q), 0.0, "{q}");
        }
    }

    #[test]
    fn period_256() {
        for p in points(10_000, 100.0) {
            // Shift by a multiple of 256 exactly: p + 256 must be exact, so dyadic p.
            let p = (p * 64.0).round() / 64.0;
            for shift in [Vec3::new(256.0, 0.0, 0.0), Vec3::new(0.0, -512.0, 0.0), Vec3::new(0.0, 0.0, 256.0)] {
                assert_eq!(noise(p + shift), noise(p), "{p} + {shift}");
            }
        }
    }

    #[test]
    fn the_lattice_gradients_are_the_table_gradients() {
        // Near a lattice point q, noise(q + ε·e) ≈ ε·g_i, with an error O(ε³) from
        // the fade of the other corners: (1,0,1) at the origin, (0,1,−1) at (1,2,3).
        let eps = 1.0 / 1024.0;
        for (q, g) in [(Vec3::ZERO, Vec3::new(1.0, 0.0, 1.0)), (Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.0, 1.0, -1.0))] {
            let d = Vec3::new(
                noise(q + Vec3::X * eps) - noise(q - Vec3::X * eps),
                noise(q + Vec3::Y * eps) - noise(q - Vec3::Y * eps),
                noise(q + Vec3::Z * eps) - noise(q - Vec3::Z * eps),
            ) / (2.0 * eps);
            assert!((d - g).abs().max_element() < 1e-4, "at {q}: {d} vs {g}");
        }
    }

    #[test]
    fn bounded_by_1_04_and_reaching_past_0_9() {
        let mut max = 0.0f32;
        for p in points(1_000_000, 256.0) {
            let n = noise(p).abs();
            assert!(n <= 1.04, "{p}: {n}");
            max = max.max(n);
        }
        assert!(max > 0.9, "{max}");
        // Near the measured maximum (223.3553, 61.5185, 233.5): 1.0364.
        let top = noise(Vec3::new(223.3553, 61.5185, 233.5)).abs();
        assert!(top > 1.03 && top <= 1.04, "{top}");
        assert_eq!(noise(Vec3::new(f32::NAN, 0.5, 0.5)), 0.0);
    }

    #[test]
    fn fbm_and_turbulence_sum_their_octaves() {
        for p in points(1000, 50.0) {
            let (mut f, mut t, mut w, mut l) = (0.0f32, 0.0f32, 1.0f32, 1.0f32);
            for _ in 0..5 {
                f += w * noise(l * p);
                t += w * noise(l * p).abs();
                w *= 0.5;
                l *= 2.0;
            }
            assert_eq!(fbm(p, Footprint::NONE, 5, 0.5, 2.0), f);
            assert_eq!(turbulence(p, Footprint::NONE, 5, 0.5, 2.0), t);
            assert_eq!(filtered_noise(p, Footprint::NONE), noise(p));
        }
    }

    #[test]
    fn the_octave_clamp() {
        // log₂(1/(2f)): f = 1/8 keeps 2 octaves, f ≥ ½ none, f → 0 all.
        assert_eq!(octaves_kept(0.125, 8, 2.0), 2.0);
        assert_eq!(octaves_kept(0.5, 8, 2.0), 0.0);
        assert_eq!(octaves_kept(3.0, 8, 2.0), 0.0);
        assert_eq!(octaves_kept(1e-30, 8, 2.0), 8.0);
        assert_eq!(octaves_kept(0.0, 8, 2.0), 8.0);
        // λ = 3: f = 1/(2·9) keeps 2 (to rounding: log₂ 3 is not exact).
        assert!((octaves_kept(1.0 / 18.0, 8, 3.0) - 2.0).abs() < 1e-6);
        let p = Vec3::new(1.3, -2.7, 0.4);
        let at = |f: f32| Footprint { dpdx: Vec3::new(f, 0.0, 0.0), dpdy: Vec3::new(0.0, 0.5 * f, 0.0) };
        assert_eq!(fbm(p, at(1e-9), 6, 0.5, 2.0), fbm(p, Footprint::NONE, 6, 0.5, 2.0), "→ 0: all octaves");
        assert_eq!(fbm(p, at(0.5), 6, 0.5, 2.0), 0.0, "half a cell: none");
        assert_eq!(turbulence(p, at(0.5), 6, 0.5, 2.0), (0..6).map(|i| 0.5f32.powi(i) * 0.2).sum::<f32>());
        // Continuous in the footprint: over a fine sweep of f the value never jumps.
        for (name, g) in [("fbm", fbm as fn(Vec3, Footprint, u32, f32, f32) -> f32), ("turbulence", turbulence)] {
            let mut last = g(p, at(1e-4), 6, 0.5, 2.0);
            let steps = 20_000;
            for k in 1..=steps {
                let f = 1e-4 * (0.6f32 / 1e-4).powf(k as f32 / steps as f32);
                let v = g(p, at(f), 6, 0.5, 2.0);
                // Each step changes log₂ f by 6e-4; the smoothstep's slope is at most
                // 3.75 per octave, and an octave's weight·|noise| is under 1.04.
                assert!((v - last).abs() < 3e-3, "{name} jumps at f = {f}: {last} → {v}");
                last = v;
            }
        }
    }
}
