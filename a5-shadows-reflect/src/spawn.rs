//! Spawning secondary rays (shadow, reflection, refraction) from a hit point
//! without hitting the surface they start on again, and without a fixed epsilon.
//!
//! # Why not `t_min = 1e-3` or `p + 1e-4·n`
//!
//! The computed hit point is not exactly on the surface: it is off by its rounding
//! error, a little above or below. A ray started below the surface hits it again at
//! a tiny t ("shadow acne"). The usual cures are constants: ignore hits closer than
//! `t_min`, or push the origin out by a fixed `ε` along the normal. A constant is
//! right for one scene size only. The rounding error of a point grows with its
//! coordinates: at scale 10³, or 10⁵ away from the origin, it is larger than 10⁻³,
//! and the spawned rays hit their own surface (35–48 % of them, robustness.md §3.5);
//! at scale 10⁻³ the constant is as large as the object, and real contact shadows
//! and nearby reflections disappear.
//!
//! # What is done instead (pbrt-v4's `OffsetRayOrigin`)
//!
//! Every [`Hit`] carries `point_error`, a conservative per-axis bound on the rounding
//! error of `point`, computed for the way that point was computed (barycentric on
//! triangles, reprojected onto spheres, see a1). The exact surface point lies in the
//! box `point ± point_error`. Moving the origin along the geometric normal n by
//!
//! ```text
//! d = |n.x|·err.x + |n.y|·err.y + |n.z|·err.z
//! ```
//!
//! takes it out of that box's slab around the surface, i.e. strictly to one side of
//! the true surface: the side the new direction leaves through. The addition
//! `p + d·n` itself rounds, so each moved coordinate is then stepped one float
//! further away (`next_up`/`next_down`). The offset scales with the scene by
//! construction (it *is* the rounding error), so it is about 10⁻⁷ of the object's
//! size at every scale, and nothing here is a tuned constant.
//!
//! Intersection tests then only need `t > 0` (a1's triangle test makes that check
//! conservative too).
//!
//! The naive methods stay below as teaching baselines ([`spawn_ray_naive_t_min`],
//! [`spawn_ray_naive_offset`]); the stress tests show them failing.

use common::math::Vec3;
use common::ray::{Hit, Ray};

/// The smallest `f32` greater than `x` (`x` itself for +∞ and NaN).
///
/// (`f32::next_up` does the same from Rust 1.86 on; the workspace supports 1.85.)
#[inline]
#[must_use]
pub fn next_float_up(x: f32) -> f32 {
    if x.is_nan() || x == f32::INFINITY {
        return x;
    }
    if x == 0.0 {
        // From −0.0 as from +0.0: the smallest positive subnormal.
        return f32::from_bits(1);
    }
    let bits = x.to_bits();
    f32::from_bits(if x > 0.0 { bits + 1 } else { bits - 1 })
}

/// The largest `f32` less than `x` (`x` itself for −∞ and NaN).
#[inline]
#[must_use]
pub fn next_float_down(x: f32) -> f32 {
    -next_float_up(-x)
}

/// The origin for a ray leaving the surface point `p` (with per-axis error bound
/// `error` and unit geometric normal `n`, either orientation) in direction `w`:
/// `p` moved by `Σ|nᵢ|·errorᵢ` along ±n, to the side `w` points to, and rounded
/// away from the surface.
#[inline]
#[must_use]
pub fn offset_ray_origin(p: Vec3, error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(error);
    let offset = if w.dot(n) < 0.0 { -d * n } else { d * n };
    let mut origin = p + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            origin[i] = next_float_up(origin[i]);
        } else if offset[i] < 0.0 {
            origin[i] = next_float_down(origin[i]);
        }
    }
    origin
}

/// A ray leaving `hit` in direction `dir` (a reflection or refraction ray), safe
/// to intersect for any t > 0.
#[inline]
#[must_use]
pub fn spawn_ray(hit: &Hit, dir: Vec3) -> Ray {
    Ray::new(offset_ray_origin(hit.point, hit.point_error, hit.geometric_normal, dir), dir)
}

/// A segment from `hit` to the point `target` (a shadow ray towards a point
/// light): the ray and its `t_max`, to test with t in (0, `t_max`).
///
/// The origin is offset as in [`spawn_ray`], and the direction is
/// `target − hit.point`: the segment from the hit point to the target, moved off
/// the surface as a whole (pbrt-v4 does the same). Re-aiming it from the offset
/// origin at the target instead would make it cross the surface whenever the target
/// lies within rounding of the surface's plane but the side test (`dir·n`, itself
/// rounded) picked the wrong side; moved as a whole, it can only cross if the
/// target is farther than the offset beyond the plane. The far end is shortened by
/// the same bound (the offset length, and at least one float below t = 1), so that
/// a light sitting on a surface (within rounding) is not shadowed by that surface.
/// For a target that is itself a hit point with its own error bound, use
/// [`spawn_ray_between`].
#[inline]
#[must_use]
pub fn spawn_ray_to(hit: &Hit, target: Vec3) -> (Ray, f32) {
    let n = hit.geometric_normal;
    let dir = target - hit.point;
    let origin = offset_ray_origin(hit.point, hit.point_error, n, dir);
    let shortening = n.abs().dot(hit.point_error) / dir.length();
    (Ray::new(origin, dir), next_float_down(1.0 - shortening).max(0.0))
}

/// A segment between two hit points (e.g. a point on a surface and a point sampled
/// on an area light or a receiver): both ends are offset by their own error bounds
/// towards each other, so neither surface is hit. Test with t in (0, `t_max`).
#[inline]
#[must_use]
pub fn spawn_ray_between(from: &Hit, to: &Hit) -> (Ray, f32) {
    let origin = offset_ray_origin(from.point, from.point_error, from.geometric_normal, to.point - from.point);
    let end = offset_ray_origin(to.point, to.point_error, to.geometric_normal, origin - to.point);
    // The end is already off `to`'s surface; one float below 1 covers the rounding
    // of `end − origin`.
    (Ray::new(origin, end - origin), next_float_down(1.0))
}

/// The `t_min` of the naive method [`spawn_ray_naive_t_min`].
pub const NAIVE_T_MIN: f32 = 1e-3;

/// The fixed offset of the naive method [`spawn_ray_naive_offset`].
pub const NAIVE_OFFSET: f32 = 1e-4;

/// **Teaching baseline, not on the render path.** The slides' method: start at
/// `p = o + t·d` recomputed from the incoming ray, and ignore hits with
/// t < [`NAIVE_T_MIN`] (the caller applies that `t_min`). Self-hits at scale 10³ and
/// far from the origin; blind to everything within 10⁻³ at small scale.
#[must_use]
pub fn spawn_ray_naive_t_min(incoming: &Ray, t_hit: f32, dir: Vec3) -> (Ray, f32) {
    (Ray::new(incoming.at(t_hit), dir), NAIVE_T_MIN)
}

/// **Teaching baseline, not on the render path.** `p + ε·n` with a fixed
/// ε = [`NAIVE_OFFSET`] towards the side `dir` leaves through, from `p = o + t·d`.
#[must_use]
pub fn spawn_ray_naive_offset(incoming: &Ray, t_hit: f32, n: Vec3, dir: Vec3) -> Ray {
    let side = if dir.dot(n) < 0.0 { -n } else { n };
    Ray::new(incoming.at(t_hit) + NAIVE_OFFSET * side, dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_float_steps_one_ulp() {
        assert_eq!(next_float_up(1.0), 1.0 + f32::EPSILON);
        assert_eq!(next_float_down(1.0), 1.0 - f32::EPSILON / 2.0);
        assert_eq!(next_float_up(-1.0), -1.0 + f32::EPSILON / 2.0);
        assert_eq!(next_float_up(0.0), f32::from_bits(1));
        assert_eq!(next_float_up(-0.0), f32::from_bits(1));
        assert_eq!(next_float_down(0.0), -f32::from_bits(1));
        assert_eq!(next_float_up(f32::MAX), f32::INFINITY);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
        assert!(next_float_up(f32::NAN).is_nan());
    }

    #[test]
    fn offset_goes_to_the_side_of_the_direction() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        let err = Vec3::splat(1e-6);
        let up = offset_ray_origin(p, err, Vec3::Z, Vec3::new(0.3, 0.0, 1.0));
        let down = offset_ray_origin(p, err, Vec3::Z, Vec3::new(0.3, 0.0, -1.0));
        assert!(up.z > p.z + 1e-6 && down.z < p.z - 1e-6);
        assert_eq!((up.x, up.y), (p.x, p.y), "only the normal's components move");
        // The normal's orientation does not matter, only the direction's side.
        assert_eq!(offset_ray_origin(p, err, -Vec3::Z, Vec3::Z), up);
        // No error, no offset beyond one float.
        assert_eq!(offset_ray_origin(p, Vec3::ZERO, Vec3::Z, Vec3::Z), p);
    }
}
