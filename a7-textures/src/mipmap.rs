//! The mip pyramid of a linear image, and its lookups: nearest, bilinear,
//! trilinear and anisotropic (DESIGN §5, textures.md §2.1, §3).
//!
//! # Coordinates
//!
//! (u, v) = (0, 0) is the bottom-left corner of the image and (1, 1) the top-right
//! (OBJ's and pbrt's convention): v = 0 is the bottom row. On a level W × H texels
//! wide, the continuous texel coordinates are
//!
//! ```text
//! x = u·W − 0.5        y = (1 − v)·H − 0.5      (y counts rows from the top)
//! ```
//!
//! so texel (i, j) is centred at u = (i + 0.5)/W, v = 1 − (j + 0.5)/H. Indices
//! outside the level are wrapped per axis ([`wrap`]): repeat (Euclidean modulo),
//! clamp, or mirror (period 2n: 0 … n−1, n−1 … 0).
//!
//! # Lookups
//!
//! * **nearest**: texel (⌊u·W⌋, ⌊(1 − v)·H⌋) of level 0.
//! * **bilinear**: with i = ⌊x⌋, s = x − i, j = ⌊y⌋, t = y − j, nested lerps
//!   `lerp(lerp(T[i,j], T[i+1,j], s), lerp(T[i,j+1], T[i+1,j+1], s), t)`,
//!   lerp(a, b, s) = a + s·(b − a), so a constant image returns its value exactly.
//! * **trilinear** by a footprint width w in level-0 texels: λ = log₂ w; at λ ≤ 0
//!   level-0 bilinear (bit for bit), at λ ≥ levels − 1 the top level, else
//!   lerp(bilinear(⌊λ⌋), bilinear(⌊λ⌋ + 1), λ − ⌊λ⌋). The width of a footprint with
//!   uv derivatives (∂u/∂x, ∂v/∂x), (∂u/∂y, ∂v/∂y) is the OpenGL rule,
//!   w = max(|a|, |b|) with a = (W·∂u/∂x, H·∂v/∂x), b = (W·∂u/∂y, H·∂v/∂y)
//!   ([`footprint_width`]; textures.md §3.5 measured it best of the isotropic rules).
//! * **anisotropic**: the longer of a, b is the major axis. The minor length is
//!   raised to at least major/[`MAX_ANISOTROPY`] (8), n = ⌈major/minor⌉ ≤ 8
//!   trilinear taps of width = minor are placed evenly along the major axis, at
//!   uv + ((k + ½)/n − ½)·(duv of the major axis), k = 0 … n−1, and averaged.
//!   A footprint whose major axis is at most one texel is magnified: level-0
//!   bilinear, bit for bit.
//!
//! Averages are running means m ← m + (x − m)/k (lerps), so a constant image gives
//! its constant exactly through every filter.
//!
//! # The pyramid
//!
//! Level L is max(1, W >> L) × max(1, H >> L) (the GPU convention), down to 1 × 1:
//! 1 + ⌊log₂ max(W, H)⌋ levels, for any size, powers of two or not (the Earth map
//! 720 × 360 has 10: 720, 360, …, 45, 22, 11, 5, 2, 1 wide). Each level is made from
//! the one below by an **area-weighted box**: output texel i of m covers source
//! texels [i·n/m, (i + 1)·n/m) of n, each source texel weighted by how much of it
//! lies inside (separably in x and y, product weights). For even sizes that is the
//! plain 2 × 2 average; for odd ones (45 → 22) a texel straddling two outputs is
//! split between them, so no texel is dropped and the mean is kept. The weighted
//! mean is accumulated in `f64` as a running mean, so a uniform image stays exactly
//! uniform at every level, and the 1 × 1 level of an exact 0/1 checker is 0.5. The
//! pyramid is built from the linear values, never the sRGB codes.

use common::color::Rgb;
use common::image::Image;
use common::math::Vec2;
use common::scene::texture::{TextureFilter, Wrap};

/// The largest ratio of the major to the minor footprint axis that anisotropic
/// filtering resolves, which is also its largest number of taps (textures.md §3.5:
/// 8 gave 0.0124 RMSE against 0.018 for 4 and 0.011 for 16).
pub const MAX_ANISOTROPY: f32 = 8.0;

/// An index `i` into `n` texels, wrapped by `mode`.
#[inline]
#[must_use]
pub fn wrap(mode: Wrap, i: i64, n: u32) -> u32 {
    let n = i64::from(n);
    let k = match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp => i.clamp(0, n - 1),
        Wrap::Mirror => {
            let k = i.rem_euclid(2 * n);
            if k < n { k } else { 2 * n - 1 - k }
        }
    };
    k as u32
}

/// a + t·(b − a), exact where a = b.
#[inline]
fn lerp(a: Rgb, b: Rgb, t: f32) -> Rgb {
    a + t * (b - a)
}

/// A linear-RGB image with its mip pyramid.
#[derive(Clone, Debug, PartialEq)]
pub struct MipMap {
    levels: Vec<Image>,
}

impl MipMap {
    /// The pyramid of `image` (level 0 is `image` itself). The image must have at
    /// least one texel.
    #[must_use]
    pub fn new(image: Image) -> Self {
        assert!(image.width() > 0 && image.height() > 0, "a texture has at least one texel");
        let mut levels = vec![image];
        loop {
            let last = &levels[levels.len() - 1];
            if last.width() == 1 && last.height() == 1 {
                break;
            }
            let next = downsample(last);
            levels.push(next);
        }
        Self { levels }
    }

    /// The number of levels, 1 + ⌊log₂ max(W, H)⌋.
    #[must_use]
    pub fn levels(&self) -> usize {
        self.levels.len()
    }

    /// Level `i` (0 is the full image).
    #[must_use]
    pub fn level(&self, i: usize) -> &Image {
        &self.levels[i]
    }

    /// Level 0's size (W, H).
    #[must_use]
    pub fn size(&self) -> (u32, u32) {
        (self.levels[0].width(), self.levels[0].height())
    }

    /// The nearest texel of level 0 to `uv`.
    #[must_use]
    pub fn nearest(&self, uv: Vec2, wrap_uv: [Wrap; 2]) -> Rgb {
        let uv = finite(uv);
        let img = &self.levels[0];
        let (w, h) = (img.width(), img.height());
        let i = wrap(wrap_uv[0], (uv.x * w as f32).floor() as i64, w);
        let j = wrap(wrap_uv[1], ((1.0 - uv.y) * h as f32).floor() as i64, h);
        img.get(i, j)
    }

    /// Bilinear interpolation of level `level` at `uv` (module docs).
    #[must_use]
    pub fn bilinear(&self, level: usize, uv: Vec2, wrap_uv: [Wrap; 2]) -> Rgb {
        // assignment: begin the bilinear lookup with texel centres at (i + 0.5)/W
        let uv = finite(uv);
        let img = &self.levels[level];
        let (w, h) = (img.width(), img.height());
        let x = uv.x * w as f32 - 0.5;
        let y = (1.0 - uv.y) * h as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (s, t) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i64, y0 as i64);
        let (i0, i1) = (wrap(wrap_uv[0], x0, w), wrap(wrap_uv[0], x0 + 1, w));
        let (j0, j1) = (wrap(wrap_uv[1], y0, h), wrap(wrap_uv[1], y0 + 1, h));
        let top = lerp(img.get(i0, j0), img.get(i1, j0), s);
        let bottom = lerp(img.get(i0, j1), img.get(i1, j1), s);
        lerp(top, bottom, t)
        // assignment: end
    }

    /// Trilinear filtering at `uv` over a footprint `width` level-0 texels wide.
    #[must_use]
    pub fn trilinear(&self, uv: Vec2, width: f32, wrap_uv: [Wrap; 2]) -> Rgb {
        let lambda = width.log2();
        // Also NaN and a zero width (λ = −∞): magnification.
        if lambda.is_nan() || lambda <= 0.0 {
            return self.bilinear(0, uv, wrap_uv);
        }
        let top = (self.levels.len() - 1) as f32;
        if lambda >= top {
            return self.bilinear(self.levels.len() - 1, uv, wrap_uv);
        }
        let l0 = lambda.floor();
        let t = lambda - l0;
        let a = self.bilinear(l0 as usize, uv, wrap_uv);
        if t == 0.0 {
            return a;
        }
        lerp(a, self.bilinear(l0 as usize + 1, uv, wrap_uv), t)
    }

    /// Anisotropic filtering at `uv` of the footprint with uv derivatives `duvdx`,
    /// `duvdy` (one pixel step each): trilinear taps along the major axis (module docs).
    #[must_use]
    pub fn anisotropic(&self, uv: Vec2, duvdx: Vec2, duvdy: Vec2, wrap_uv: [Wrap; 2]) -> Rgb {
        let (w, h) = self.size();
        let texels = Vec2::new(w as f32, h as f32);
        let (a, b) = ((duvdx * texels).length(), (duvdy * texels).length());
        let (major, minor, axis) = if a >= b { (a, b, duvdx) } else { (b, a, duvdy) };
        if major.is_nan() || major <= 1.0 || !major.is_finite() || !axis.is_finite() {
            return if major.is_finite() { self.bilinear(0, uv, wrap_uv) } else { self.trilinear(uv, major, wrap_uv) };
        }
        let minor = minor.max(major / MAX_ANISOTROPY);
        let n = ((major / minor).ceil() as usize).clamp(1, MAX_ANISOTROPY as usize);
        let mut mean = Rgb::ZERO;
        for k in 0..n {
            let offset = (k as f32 + 0.5) / n as f32 - 0.5;
            let tap = self.trilinear(uv + offset * axis, minor, wrap_uv);
            mean += (tap - mean) / (k + 1) as f32;
        }
        mean
    }

    /// The lookup of `filter` at `uv` with uv derivatives `duvdx`, `duvdy`.
    #[must_use]
    pub fn lookup(&self, filter: TextureFilter, uv: Vec2, duvdx: Vec2, duvdy: Vec2, wrap_uv: [Wrap; 2]) -> Rgb {
        match filter {
            TextureFilter::Nearest => self.nearest(uv, wrap_uv),
            TextureFilter::Bilinear => self.bilinear(0, uv, wrap_uv),
            TextureFilter::Trilinear => self.trilinear(uv, footprint_width(self.size(), duvdx, duvdy), wrap_uv),
            TextureFilter::Anisotropic => self.anisotropic(uv, duvdx, duvdy, wrap_uv),
        }
    }
}

/// The isotropic footprint width in level-0 texels of an image `size` = (W, H):
/// max(|(W·∂u/∂x, H·∂v/∂x)|, |(W·∂u/∂y, H·∂v/∂y)|).
#[must_use]
pub fn footprint_width(size: (u32, u32), duvdx: Vec2, duvdy: Vec2) -> f32 {
    let texels = Vec2::new(size.0 as f32, size.1 as f32);
    (duvdx * texels).length().max((duvdy * texels).length())
}

/// `uv` with non-finite coordinates replaced by 0 (no NaN reaches a pixel).
#[inline]
fn finite(uv: Vec2) -> Vec2 {
    Vec2::new(if uv.x.is_finite() { uv.x } else { 0.0 }, if uv.y.is_finite() { uv.y } else { 0.0 })
}

/// For an axis of `n` texels halved to m = max(1, n/2): each output's source texels
/// and their weights (the overlap of [j, j+1) with [i·n/m, (i+1)·n/m)).
fn box_weights(n: u32) -> Vec<Vec<(u32, f64)>> {
    let m = (n / 2).max(1);
    let r = f64::from(n) / f64::from(m);
    (0..m)
        .map(|i| {
            let (lo, hi) = (f64::from(i) * r, f64::from(i + 1) * r);
            (lo.floor() as u32..(hi.ceil() as u32).min(n))
                .map(|j| (j, hi.min(f64::from(j + 1)) - lo.max(f64::from(j))))
                .filter(|&(_, w)| w > 0.0)
                .collect()
        })
        .collect()
}

/// The next level of the pyramid: the area-weighted box average (module docs).
fn downsample(img: &Image) -> Image {
    let (xs, ys) = (box_weights(img.width()), box_weights(img.height()));
    let mut pixels = Vec::with_capacity(xs.len() * ys.len());
    for row in &ys {
        for col in &xs {
            // A running weighted mean in f64: m += (w/Σw)·(t − m) keeps constants exact.
            let (mut mean, mut total) = ([0.0f64; 3], 0.0f64);
            for &(j, wy) in row {
                for &(i, wx) in col {
                    let w = wx * wy;
                    total += w;
                    let t = img.get(i, j).as_dvec3().to_array();
                    for c in 0..3 {
                        mean[c] += (w / total) * (t[c] - mean[c]);
                    }
                }
            }
            pixels.push(Rgb::new(mean[0] as f32, mean[1] as f32, mean[2] as f32));
        }
    }
    Image::from_pixels(xs.len() as u32, ys.len() as u32, pixels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load;
    use common::scene::find_shared_scenes;
    use common::scene::texture::Encoding;

    const REPEAT: [Wrap; 2] = [Wrap::Repeat; 2];

    /// A W × H image with distinct texels in [0, 1], dyadic for power-of-two sizes
    /// (so lerps of them are exact).
    fn ramp(w: u32, h: u32) -> Image {
        let pixels = (0..w * h)
            .map(|k| Rgb::new((k % w) as f32 / w as f32, (k / w) as f32 / h as f32, (k % 5) as f32 * 0.25))
            .collect();
        Image::from_pixels(w, h, pixels)
    }

    /// An exact 0/1 checker of `cells` × `cells` squares, `size` texels square.
    fn checker(size: u32, cells: u32) -> Image {
        let s = size / cells;
        let pixels = (0..size * size).map(|k| Rgb::splat((((k % size) / s + (k / size) / s) % 2) as f32)).collect();
        Image::from_pixels(size, size, pixels)
    }

    fn centre(i: u32, j: u32, (w, h): (u32, u32)) -> Vec2 {
        Vec2::new((i as f32 + 0.5) / w as f32, 1.0 - (j as f32 + 0.5) / h as f32)
    }

    #[test]
    fn wrap_modes() {
        let r: Vec<u32> = (-5..6).map(|i| wrap(Wrap::Repeat, i, 3)).collect();
        assert_eq!(r, [1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2]);
        let c: Vec<u32> = (-2..5).map(|i| wrap(Wrap::Clamp, i, 3)).collect();
        assert_eq!(c, [0, 0, 0, 1, 2, 2, 2]);
        let m: Vec<u32> = (-4..8).map(|i| wrap(Wrap::Mirror, i, 3)).collect();
        assert_eq!(m, [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0, 1]);
        assert_eq!((wrap(Wrap::Repeat, i64::MIN, 7), wrap(Wrap::Mirror, i64::MAX, 7)), (6, 6), "no overflow");
    }

    #[test]
    fn texel_centres_return_texels() {
        for (w, h) in [(8, 4), (16, 16), (7, 5), (45, 22)] {
            let mip = MipMap::new(ramp(w, h));
            for j in 0..h {
                for i in 0..w {
                    let got = mip.bilinear(0, centre(i, j, (w, h)), REPEAT);
                    let want = mip.level(0).get(i, j);
                    if w.is_power_of_two() && h.is_power_of_two() {
                        assert_eq!(got, want, "{w}×{h} ({i}, {j})");
                    } else {
                        assert!((got - want).abs().max_element() <= 1e-6, "{w}×{h} ({i}, {j}): {got} {want}");
                    }
                    assert_eq!(mip.nearest(centre(i, j, (w, h)), REPEAT), want);
                }
            }
        }
    }

    #[test]
    fn v_zero_is_the_bottom_row_and_bilinear_blends_neighbours() {
        let mip = MipMap::new(ramp(4, 4));
        let clamp = [Wrap::Clamp; 2];
        assert_eq!(mip.nearest(Vec2::new(0.1, 0.01), clamp), mip.level(0).get(0, 3), "v = 0: bottom row");
        assert_eq!(mip.nearest(Vec2::new(0.1, 0.99), clamp), mip.level(0).get(0, 0), "v = 1: top row");
        // Half way between texels (1, 2) and (2, 2) horizontally, on row 2's centre.
        let got = mip.bilinear(0, Vec2::new(0.5, 1.0 - 2.5 / 4.0), clamp);
        assert_eq!(got, 0.5 * (mip.level(0).get(1, 2) + mip.level(0).get(2, 2)));
    }

    #[test]
    fn wrap_identities() {
        let mip = MipMap::new(ramp(4, 4));
        // Dyadic points, so both sides are computed exactly and must agree bit for bit.
        let points: Vec<Vec2> =
            (0..16).flat_map(|a| (0..16).map(move |b| Vec2::new(a as f32 / 16.0, b as f32 / 16.0))).collect();
        for &p in &points {
            let f = |wrap: Wrap, uv: Vec2| mip.bilinear(0, uv, [wrap; 2]);
            assert_eq!(f(Wrap::Repeat, p + Vec2::ONE), f(Wrap::Repeat, p), "repeat: f(u+1) = f(u) at {p}");
            assert_eq!(f(Wrap::Repeat, p - Vec2::new(3.0, 1.0)), f(Wrap::Repeat, p));
            assert_eq!(f(Wrap::Mirror, -p), f(Wrap::Mirror, p), "mirror: f(−u) = f(u) at {p}");
            assert_eq!(f(Wrap::Mirror, Vec2::splat(2.0) - p), f(Wrap::Mirror, p), "mirror: f(2−u) = f(u) at {p}");
            // Clamp: outside [0, 1] is the value at the edge (in u, and in v).
            assert_eq!(f(Wrap::Clamp, Vec2::new(-p.x, 0.5)), f(Wrap::Clamp, Vec2::new(0.0, 0.5)), "clamp at {p}");
            assert_eq!(f(Wrap::Clamp, Vec2::new(0.5, 1.0 + p.y)), f(Wrap::Clamp, Vec2::new(0.5, 1.0)));
        }
        // Repeat on arbitrary points, to rounding.
        for k in 0..1000 {
            let p = Vec2::new((k as f32 * 0.618_034).fract(), (k as f32 * 0.414_214).fract());
            let d = mip.bilinear(0, p + Vec2::X, REPEAT) - mip.bilinear(0, p, REPEAT);
            assert!(d.abs().max_element() < 1e-5, "{p}: {d}");
        }
    }

    #[test]
    fn level_sizes_and_counts() {
        let sizes: Vec<(u32, u32)> =
            MipMap::new(ramp(720, 360)).levels.iter().map(|l| (l.width(), l.height())).collect();
        assert_eq!(
            sizes,
            [(720, 360), (360, 180), (180, 90), (90, 45), (45, 22), (22, 11), (11, 5), (5, 2), (2, 1), (1, 1)]
        );
        assert_eq!(MipMap::new(ramp(1024, 1024)).levels(), 11, "Spot's texture");
        assert_eq!(MipMap::new(ramp(200, 200)).levels(), 8, "checker_200");
        assert_eq!(MipMap::new(ramp(1, 1)).levels(), 1);
        assert_eq!(MipMap::new(ramp(3, 1)).levels(), 2);
    }

    #[test]
    fn a_uniform_image_stays_uniform_at_every_level() {
        for (w, h) in [(720, 360), (45, 23), (7, 3), (256, 1)] {
            for c in [Rgb::new(0.1, 0.2, 0.3), Rgb::new(0.7, 1.0 / 3.0, 0.9)] {
                let mip = MipMap::new(Image::filled(w, h, c));
                for l in 0..mip.levels() {
                    assert!(mip.level(l).pixels().iter().all(|&p| p == c), "{w}×{h} level {l}");
                }
            }
        }
    }

    #[test]
    fn box_averages_keep_the_mean() {
        // The 1×1 level of an exact 0/1 checker is 0.5, for powers of two and not.
        for (size, cells) in [(256, 8), (200, 8), (6, 2)] {
            let mip = MipMap::new(checker(size, cells));
            assert_eq!(mip.level(mip.levels() - 1).get(0, 0), Rgb::splat(0.5), "{size}");
        }
        // Odd sizes: an area-weighted box keeps the image mean at every level.
        let img = ramp(45, 23);
        let mean =
            |i: &Image| i.pixels().iter().map(|p| p.as_dvec3()).sum::<common::math::DVec3>() / i.pixels().len() as f64;
        let m0 = mean(&img);
        let mip = MipMap::new(img);
        for l in 1..mip.levels() {
            assert!((mean(mip.level(l)) - m0).abs().max_element() < 1e-6, "level {l}");
        }
        // 3 → 1: the weights are the thirds.
        assert_eq!(box_weights(3), [vec![(0, 1.0), (1, 1.0), (2, 1.0)]]);
        let w = box_weights(5); // 5 → 2: r = 2.5, the middle texel split in halves.
        assert_eq!(w, [vec![(0, 1.0), (1, 1.0), (2, 0.5)], vec![(2, 0.5), (3, 1.0), (4, 1.0)]]);
    }

    #[test]
    fn magnification_is_level_zero_bilinear_bit_for_bit() {
        let mip = MipMap::new(ramp(64, 32));
        for k in 0..500 {
            let uv = Vec2::new((k as f32 * 0.754_877_7).fract() * 3.0 - 1.0, (k as f32 * 0.569_840_3).fract());
            let base = mip.bilinear(0, uv, REPEAT);
            // Zero footprint in every filtered mode.
            for f in [TextureFilter::Bilinear, TextureFilter::Trilinear, TextureFilter::Anisotropic] {
                assert_eq!(mip.lookup(f, uv, Vec2::ZERO, Vec2::ZERO, REPEAT).to_array(), base.to_array(), "{f:?}");
            }
            // A footprint under one texel (λ < 0), isotropic or not.
            let (dx, dy) = (Vec2::new(0.5 / 64.0, 0.1 / 32.0), Vec2::new(-0.2 / 64.0, 0.9 / 32.0));
            assert_eq!(mip.lookup(TextureFilter::Trilinear, uv, dx, dy, REPEAT), base);
            assert_eq!(mip.lookup(TextureFilter::Anisotropic, uv, dx, dy, REPEAT), base);
            assert_eq!(mip.trilinear(uv, 1.0, REPEAT), base, "λ = 0");
        }
    }

    #[test]
    fn minification_picks_and_blends_levels() {
        let mip = MipMap::new(checker(256, 8));
        let uv = Vec2::new(0.3, 0.6);
        assert_eq!(mip.trilinear(uv, 4.0, REPEAT), mip.bilinear(2, uv, REPEAT), "λ = 2 exactly");
        let blend = mip.trilinear(uv, 2.0f32.powf(2.25), REPEAT);
        let (a, b) = (mip.bilinear(2, uv, REPEAT), mip.bilinear(3, uv, REPEAT));
        assert_eq!(blend, a + 0.25 * (b - a));
        assert_eq!(mip.trilinear(uv, 1e9, REPEAT), Rgb::splat(0.5), "past the top: the 1×1 level");
        assert_eq!(mip.trilinear(uv, f32::INFINITY, REPEAT), Rgb::splat(0.5));
        // Anisotropic: a footprint 64 texels along u, 4 along v, uses λ = log2(8)
        // (minor raised to major/8) and 8 taps along u.
        let (dx, dy) = (Vec2::new(64.0 / 256.0, 0.0), Vec2::new(0.0, 4.0 / 256.0));
        let mut mean = Rgb::ZERO;
        for k in 0..8 {
            let tap = mip.trilinear(uv + ((k as f32 + 0.5) / 8.0 - 0.5) * dx, 8.0, REPEAT);
            mean += (tap - mean) / (k + 1) as f32;
        }
        assert_eq!(mip.anisotropic(uv, dx, dy, REPEAT), mean);
        assert_eq!(footprint_width((256, 256), dx, dy), 64.0);
    }

    #[test]
    fn a_constant_image_is_its_constant_through_every_filter() {
        let c = Rgb::new(0.3, 0.55, 0.8);
        let mip = MipMap::new(Image::filled(37, 19, c));
        for k in 0..300 {
            let uv = Vec2::new(k as f32 * 0.37 - 20.0, k as f32 * 0.11);
            let s = 10f32.powf(k as f32 / 50.0 - 3.0);
            let (dx, dy) = (Vec2::new(s, 0.3 * s), Vec2::new(-0.1 * s, s * 0.05));
            for f in
                [TextureFilter::Nearest, TextureFilter::Bilinear, TextureFilter::Trilinear, TextureFilter::Anisotropic]
            {
                for w in [REPEAT, [Wrap::Clamp; 2], [Wrap::Mirror, Wrap::Clamp]] {
                    assert_eq!(mip.lookup(f, uv, dx, dy, w), c, "{f:?} at {uv} footprint {s}");
                }
            }
        }
        assert_eq!(mip.lookup(TextureFilter::Anisotropic, Vec2::NAN, Vec2::NAN, Vec2::INFINITY, REPEAT), c);
    }

    #[test]
    fn the_pole_row_blends_within_row_zero_only() {
        // Rows of 1 (top) and 0 (everything else): with clamp in v, a lookup at v = 1
        // sees row 0 alone, in every mode; with repeat it would not.
        let pixels = (0..8 * 4).map(|k| Rgb::splat(if k < 8 { 1.0 } else { 0.0 })).collect();
        let mip = MipMap::new(Image::from_pixels(8, 4, pixels));
        let sphere = [Wrap::Repeat, Wrap::Clamp];
        for k in 0..64 {
            let uv = Vec2::new(k as f32 / 64.0, 1.0);
            assert_eq!(mip.bilinear(0, uv, sphere), Rgb::ONE, "{uv}");
            let du = Vec2::new(0.5 / 8.0, 0.0);
            assert_eq!(mip.lookup(TextureFilter::Anisotropic, uv, du * 4.0, du * 0.1, sphere), Rgb::ONE);
        }
        assert_eq!(mip.bilinear(0, Vec2::new(0.3, 1.0), REPEAT), Rgb::splat(0.5), "repeat blends the other pole in");
    }

    #[test]
    fn the_earth_map_at_its_centre_and_poles() {
        let Some(shared) = find_shared_scenes(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))) else {
            eprintln!("skipping the_earth_map_at_its_centre_and_poles: shared/scenes not found (set RT_SHARED_SCENES)");
            return;
        };
        let img = load::load(&shared.join("textures/earth_natural_earth_720x360.png"), Encoding::Srgb).unwrap();
        let mip = MipMap::new(img);
        assert_eq!(mip.levels(), 10);
        let l0 = mip.level(0);
        let sphere = [Wrap::Repeat, Wrap::Clamp];
        // (0.5, 0.5) is the mean of texels 359–360 × 179–180 (nested lerps at ½).
        let got = mip.bilinear(0, Vec2::new(0.5, 0.5), sphere);
        let top = 0.5 * (l0.get(359, 179) + l0.get(360, 179));
        let bottom = 0.5 * (l0.get(359, 180) + l0.get(360, 180));
        assert!((got - 0.5 * (top + bottom)).abs().max_element() < 1e-6, "{got}");
        // The pole row: v = 1 blends within row 0 only (Arctic blue, never Antarctic white).
        for k in 0..720 {
            let u = (k as f32 + 0.25) / 720.0;
            let x = u * 720.0 - 0.5;
            let (i, s) = (x.floor() as i64, x - x.floor());
            let (a, b) = (l0.get(wrap(Wrap::Repeat, i, 720), 0), l0.get(wrap(Wrap::Repeat, i + 1, 720), 0));
            assert_eq!(mip.bilinear(0, Vec2::new(u, 1.0), sphere), a + s * (b - a), "u = {u}");
        }
        let south = mip.bilinear(0, Vec2::new(0.5, 0.0), sphere);
        assert!(south.min_element() > 0.7, "Antarctic white at v = 0: {south}");
    }
}
