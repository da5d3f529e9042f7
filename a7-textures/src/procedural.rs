//! The procedural patterns of DESIGN §5, exactly its formulas, with
//! lerp(a, b, t) = a + t·(b − a) and p the point in the texture's space:
//!
//! ```text
//! marble    = lerp(c0, c1, ½ + ½·sin(frequency·p_x + variation·turbulence(p)))
//! wood      = lerp(c0, c1, frac(rings·√(p_x² + p_z²) + variation·noise(p)))
//! checker3d = c0 where ⌊p_x/s⌋ + ⌊p_y/s⌋ + ⌊p_z/s⌋ is even, c1 where it is odd
//! checker   = c0 where ⌊u·U⌋ + ⌊v·V⌋ is even, c1 where it is odd     (in uv)
//! ```
//!
//! frac(x) = x − ⌊x⌋. The noise inside marble and wood is band-limited by the
//! footprint (see [`crate::noise`]); [`Footprint::NONE`] gives every octave.
//!
//! # Filtered checkers
//!
//! With a footprint, a checker is box-filtered in closed form over the box that
//! bounds the footprint (widths w_i = |∂p_i/∂x| + |∂p_i/∂y| in cells, per axis). In
//! one axis the parity is the square wave s(x) = +1 where ⌊x⌋ is even, −1 where
//! odd; its box average over [x − w/2, x + w/2] is (T(x + w/2) − T(x − w/2))/w with
//! T the triangle wave T(x) = 1 − |x mod 2 − 1|, its antiderivative. The checker is
//! the product of the axes' square waves, and a box is a product of intervals, so
//! the filtered even-fraction is (1 + S_x·S_y(·S_z))/2 and the colour is
//! lerp(c0, c1, (1 − S_x·S_y·S_z)/2). Unfiltered (or where the weight is exactly 0
//! or 1), the colour is c0 or c1 exactly.
//!
//! # The half-cell pitfall (textures.md §4.2)
//!
//! A surface lying on a cell plane — the floor y = 0 under a `checker3d` — sits where
//! ⌊p_y/s⌋ flips between −1 and 0 with the rounding noise of the hit point, which
//! shows as speckle. The formula is kept exact; offset the texture's `transform`
//! by half a cell along that axis (`transform = [{ translate = [0, 0.5, 0] }]` for
//! s = 1) so the surface lies mid-cell.

use common::color::Rgb;
use common::math::{Vec2, Vec3};
use common::scene::texture::Octaves;

use crate::noise::{self, Footprint};

/// a + t·(b − a).
#[inline]
#[must_use]
pub fn lerp(a: Rgb, b: Rgb, t: f32) -> Rgb {
    a + t * (b - a)
}

/// frac(x) = x − ⌊x⌋.
#[inline]
fn frac(x: f32) -> f32 {
    x - x.floor()
}

/// Marble at `p` (module docs), its turbulence band-limited by `footprint`.
#[must_use]
pub fn marble(p: Vec3, footprint: Footprint, frequency: f32, variation: f32, o: &Octaves, colors: [Rgb; 2]) -> Rgb {
    // assignment: begin marble
    let turbulence = noise::turbulence(p, footprint, o.octaves, o.gain, o.lacunarity);
    let t = 0.5 + 0.5 * (frequency * p.x + variation * turbulence).sin();
    lerp(colors[0], colors[1], finite_or_zero(t))
    // assignment: end
}

/// Wood at `p` (module docs), its noise band-limited by `footprint`.
#[must_use]
pub fn wood(p: Vec3, footprint: Footprint, rings: f32, variation: f32, colors: [Rgb; 2]) -> Rgb {
    let r = (p.x * p.x + p.z * p.z).sqrt();
    let t = frac(rings * r + variation * noise::filtered_noise(p, footprint));
    lerp(colors[0], colors[1], finite_or_zero(t))
}

/// The 3D checker of cubes of side `size` at `p`; box-filtered over `footprint`
/// unless it is [`Footprint::NONE`].
#[must_use]
pub fn checker3d(p: Vec3, footprint: Footprint, size: f32, colors: [Rgb; 2]) -> Rgb {
    let q = p / size;
    let w = (footprint.dpdx.abs() + footprint.dpdy.abs()) / size;
    let s = square_wave(q.x, w.x) * square_wave(q.y, w.y) * square_wave(q.z, w.z);
    pick(colors, 0.5 * (1.0 - s))
}

/// The 2D checker of `cells` = (U, V) squares per unit of (u, v) at `uv`, box-filtered
/// over the footprint (`duvdx`, `duvdy`; zero for none).
#[must_use]
pub fn checker(uv: Vec2, duvdx: Vec2, duvdy: Vec2, cells: Vec2, colors: [Rgb; 2]) -> Rgb {
    let q = uv * cells;
    let w = (duvdx.abs() + duvdy.abs()) * cells;
    let s = square_wave(q.x, w.x) * square_wave(q.y, w.y);
    pick(colors, 0.5 * (1.0 - s))
}

/// The 2D checker filtered anisotropically: the footprint split along its longer
/// axis into n = ⌈major/minor⌉ ≤ 8 parts, each box-filtered, averaged.
#[must_use]
pub fn checker_anisotropic(uv: Vec2, duvdx: Vec2, duvdy: Vec2, cells: Vec2, colors: [Rgb; 2]) -> Rgb {
    let (a, b) = ((duvdx * cells).length(), (duvdy * cells).length());
    let (major, minor, long, short) = if a >= b { (a, b, duvdx, duvdy) } else { (b, a, duvdy, duvdx) };
    if !(major > 0.0 && major.is_finite()) {
        return checker(uv, duvdx, duvdy, cells, colors);
    }
    let n = if minor > 0.0 { ((major / minor).ceil() as usize).clamp(1, 8) } else { 8 };
    if n == 1 {
        return checker(uv, duvdx, duvdy, cells, colors);
    }
    let part = long / n as f32;
    let mut mean = Rgb::ZERO;
    for k in 0..n {
        let at = uv + ((k as f32 + 0.5) / n as f32 - 0.5) * long;
        mean += (checker(at, part, short, cells, colors) - mean) / (k + 1) as f32;
    }
    mean
}

/// c0 at t = 0 and c1 at t = 1 exactly, lerp between.
#[inline]
fn pick(colors: [Rgb; 2], t: f32) -> Rgb {
    if t <= 0.0 {
        colors[0]
    } else if t >= 1.0 {
        colors[1]
    } else {
        lerp(colors[0], colors[1], t)
    }
}

/// The square wave s(x) = +1 where ⌊x⌋ is even, −1 where odd, box-averaged over a
/// width `w` around x (module docs); w = 0 (or not finite) is the point value.
#[must_use]
pub fn square_wave(x: f32, w: f32) -> f32 {
    if !x.is_finite() {
        return 1.0;
    }
    if w.is_nan() || w <= 0.0 || w.is_infinite() {
        return if (x.floor() as i64).rem_euclid(2) == 0 { 1.0 } else { -1.0 };
    }
    // In f64: the difference of two nearby triangle-wave values cancels.
    let triangle = |x: f64| 1.0 - (x.rem_euclid(2.0) - 1.0).abs();
    let (x, w) = (f64::from(x), f64::from(w));
    (((triangle(x + 0.5 * w) - triangle(x - 0.5 * w)) / w).clamp(-1.0, 1.0)) as f32
}

/// NaN or ±∞ (from a non-finite parameter) as 0, so no NaN reaches a pixel.
#[inline]
fn finite_or_zero(t: f32) -> f32 {
    if t.is_finite() { t } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: [Rgb; 2] = [Rgb::new(0.1, 0.2, 0.3), Rgb::new(0.9, 0.7, 0.5)];

    #[test]
    fn marble_and_wood_are_designs_formulas() {
        let o = Octaves { octaves: 5, gain: 0.5, lacunarity: 2.0 };
        for k in 0..200 {
            let p = Vec3::new(k as f32 * 0.13 - 7.0, (k as f32 * 0.37).sin() * 3.0, k as f32 * 0.071);
            let turb = noise::turbulence(p, Footprint::NONE, 5, 0.5, 2.0);
            let t = 0.5 + 0.5 * (2.0 * p.x + 3.0 * turb).sin();
            assert_eq!(marble(p, Footprint::NONE, 2.0, 3.0, &o, C), C[0] + t * (C[1] - C[0]));
            let r = (p.x * p.x + p.z * p.z).sqrt();
            let x = 4.0 * r + 0.5 * noise::noise(p);
            assert_eq!(wood(p, Footprint::NONE, 4.0, 0.5, C), C[0] + (x - x.floor()) * (C[1] - C[0]));
        }
    }

    #[test]
    fn checkers_pick_c0_on_even_cells_exactly() {
        assert_eq!(checker3d(Vec3::new(0.5, 0.5, 0.5), Footprint::NONE, 1.0, C), C[0]);
        assert_eq!(checker3d(Vec3::new(1.5, 0.5, 0.5), Footprint::NONE, 1.0, C), C[1]);
        assert_eq!(checker3d(Vec3::new(-0.5, 0.5, 0.5), Footprint::NONE, 1.0, C), C[1], "floor, not truncation");
        assert_eq!(checker3d(Vec3::new(-0.5, -0.5, 0.5), Footprint::NONE, 1.0, C), C[0]);
        assert_eq!(checker3d(Vec3::new(2.5, 0.5, 0.5), Footprint::NONE, 2.0, C), C[1], "size 2");
        let none = Vec2::ZERO;
        assert_eq!(checker(Vec2::new(0.05, 0.05), none, none, Vec2::splat(8.0), C), C[0]);
        assert_eq!(checker(Vec2::new(0.2, 0.05), none, none, Vec2::splat(8.0), C), C[1]);
        assert_eq!(checker(Vec2::new(0.2, 0.05), none, none, Vec2::new(2.0, 8.0), C), C[0], "U = 2");
    }

    #[test]
    fn a_surface_on_a_cell_plane_speckles_unless_offset_half_a_cell() {
        // The floor y = 0, with the hit point's rounding noise of ±1 ulp around 0.
        let noisy = [-1e-7f32, 0.0, 1e-7, -3e-8];
        let at = |y: f32, offset: f32| checker3d(Vec3::new(0.25, y + offset, 0.25), Footprint::NONE, 1.0, C);
        let speckled: Vec<Rgb> = noisy.iter().map(|&y| at(y, 0.0)).collect();
        assert!(speckled.contains(&C[0]) && speckled.contains(&C[1]), "on the plane: both colours");
        assert!(noisy.iter().all(|&y| at(y, 0.5) == C[0]), "half a cell off: one colour");
    }

    #[test]
    fn box_filtered_square_wave() {
        assert_eq!((square_wave(0.5, 0.0), square_wave(1.5, 0.0), square_wave(-0.5, 0.0)), (1.0, -1.0, -1.0));
        // Over a whole period (or any even width) the mean is 0.
        for x in [0.0f32, 0.3, 1.7, -5.2] {
            assert!(square_wave(x, 2.0).abs() < 1e-6 && square_wave(x, 6.0).abs() < 1e-6, "{x}");
        }
        // Centred on an edge, half in each cell: 0; inside a cell and narrower: ±1.
        assert!(square_wave(1.0, 0.5).abs() < 1e-6);
        assert_eq!(square_wave(0.5, 0.5), 1.0);
        assert!((square_wave(0.9, 0.4) - 0.5).abs() < 1e-6, "a quarter past the edge: (0.3 − 0.1)/0.4");
        // Continuous as the width shrinks to 0.
        assert!((square_wave(0.999, 1e-6) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn filtered_checkers_blend_and_stay_exact_where_flat() {
        let fp = |d: f32| Footprint { dpdx: Vec3::new(d, 0.0, 0.0), dpdy: Vec3::new(0.0, 0.0, d) };
        // Deep inside a cell with a small footprint: still exactly c0.
        assert_eq!(checker3d(Vec3::splat(0.5), fp(0.1), 1.0, C), C[0]);
        // A footprint of two cells in x and z: the mean colour.
        let mean = checker3d(Vec3::new(1.0, 0.5, 1.0), fp(2.0), 1.0, C);
        assert!((mean - 0.5 * (C[0] + C[1])).abs().max_element() < 1e-6, "{mean}");
        let cells = Vec2::splat(8.0);
        let far = checker(Vec2::new(0.3, 0.4), Vec2::new(0.25, 0.0), Vec2::new(0.0, 0.25), cells, C);
        assert!((far - 0.5 * (C[0] + C[1])).abs().max_element() < 1e-6, "{far}");
        // Anisotropic: a footprint long in u, thin in v, deep in a v-row of cells.
        let aniso =
            checker_anisotropic(Vec2::new(0.3, 1.0 / 16.0), Vec2::new(0.5, 0.0), Vec2::new(0.0, 0.01), cells, C);
        let iso = checker(Vec2::new(0.3, 1.0 / 16.0), Vec2::new(0.5, 0.0), Vec2::new(0.0, 0.01), cells, C);
        assert!((aniso - 0.5 * (C[0] + C[1])).abs().max_element() < 1e-3, "{aniso}");
        assert!((aniso - iso).abs().max_element() < 1e-3, "a box already separates the axes here");
        let none = Vec2::ZERO;
        assert_eq!(checker_anisotropic(Vec2::new(0.05, 0.05), none, none, cells, C), C[0]);
    }

    #[test]
    fn equal_colours_give_that_colour_whatever_the_footprint() {
        let c = [Rgb::new(0.3, 0.6, 0.9); 2];
        let o = Octaves::default();
        for k in 0..500 {
            let p = Vec3::new(k as f32 * 0.37 - 50.0, k as f32 * 0.011, (k as f32).sqrt());
            let d = 10f32.powf(k as f32 / 100.0 - 3.0);
            let fp = Footprint { dpdx: Vec3::new(d, 0.2 * d, 0.0), dpdy: Vec3::new(0.0, d, 0.5 * d) };
            for f in [Footprint::NONE, fp] {
                assert_eq!(marble(p, f, 2.0, 3.0, &o, c), c[0]);
                assert_eq!(wood(p, f, 4.0, 1.0, c), c[0]);
                assert_eq!(checker3d(p, f, 0.7, c), c[0]);
            }
            let uv = p.truncate();
            let (dx, dy) = (fp.dpdx.truncate(), fp.dpdy.truncate());
            assert_eq!(checker(uv, dx, dy, Vec2::splat(8.0), c), c[0]);
            assert_eq!(checker_anisotropic(uv, dx, dy, Vec2::splat(8.0), c), c[0]);
        }
    }
}
