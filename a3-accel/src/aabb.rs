//! Axis-aligned bounding boxes and the robust ray/box ("slab") test.
//!
//! # The slab test
//!
//! A box is the intersection of three slabs, `lo.x ≤ x ≤ hi.x` and so on. The ray
//! o + t·d is inside the x slab for t between
//!
//! ```text
//! t₀ = (lo.x − o.x) / d.x      t₁ = (hi.x − o.x) / d.x
//! ```
//!
//! (swapped when d.x < 0), and inside the box where the three intervals overlap:
//!
//! ```text
//! t_enter = max(t_near,x, t_near,y, t_near,z, 0)     t_exit = min(t_far,x, t_far,y, t_far,z, t_max)
//! hit  ⇔  t_enter ≤ t_exit
//! ```
//!
//! Each ray computes `1/d` once ([`SlabRay`]), so a box costs six subtractions and
//! six multiplications. Which plane is "near" on an axis is chosen by the sign of
//! `1/d`, not of `d`: for d = −0.0, `1/d = −∞` is negative, so the planes swap as they
//! must (testing `d ≥ 0` would be true for −0.0 and give t_near = +∞, a miss).
//!
//! # Why it is robust
//!
//! * **Zero direction components.** `1/±0 = ±∞`, so a ray parallel to a slab gets
//!   t = ±∞ from it: −∞ near and +∞ far when the origin is inside the slab (no
//!   constraint), +∞ near when it is outside (a miss). Nothing is special-cased.
//! * **Origins on a face.** Then `(lo − o)·∞ = 0·∞ = NaN`. The running minimum and
//!   maximum are written so that a NaN slab value is dropped (`x.max(running)` keeps
//!   `running` when x is NaN, see [`max_keep`]): the ray lies in the face's plane, on
//!   the boundary of the box, and counting that slab as no constraint is conservative.
//! * **Rounding (Ize, "Robust BVH Ray Traversal", JCGT 2013).** Each computed t has
//!   a relative error of at most γ₃ (one rounding each for `1/d`, the subtraction and
//!   the product). A ray that grazes an edge can therefore get t_near slightly above
//!   t_far and miss a box it touches — a hole in the picture. Scaling every t_far by
//!   `1 + 2γ₃` makes the test conservative: whenever the exact intervals overlap, the
//!   computed ones do. We fold the factor into a second inverse direction,
//!   `inv_far = (1/d)·(1 + 2γ₅)`, precomputed per ray; the extra rounding that costs
//!   is why the factor uses γ₅ rather than γ₃. A false hit only costs a little time;
//!   a false miss would lose geometry.
//!
//! The stress test T7 (`tests/tests/robustness_bvh.rs`) holds this test, and the 8-wide
//! one of [`crate::wide`], to zero false misses on 2·10⁵ rays aimed at the rims of random
//! and flat boxes at scales 1e-30 … 1e30, with ±0.0 components and origins in the faces'
//! planes. The naive variant (no factor, near plane by `d ≥ 0`, NaN-propagating min/max)
//! misses 8 % of the rim rays there.

use common::math::{Vec3, gamma};
use common::ray::Ray;

/// An axis-aligned box `lo ≤ p ≤ hi`. The empty box has `lo = +∞`, `hi = −∞`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub lo: Vec3,
    /// The corner with the largest coordinates.
    pub hi: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The box that contains nothing (the identity of [`Aabb::union`]).
    pub const EMPTY: Self = Self { lo: Vec3::INFINITY, hi: Vec3::NEG_INFINITY };

    /// The box spanning two corners (in any order).
    #[must_use]
    pub fn new(a: Vec3, b: Vec3) -> Self {
        Self { lo: a.min(b), hi: a.max(b) }
    }

    /// The smallest box containing `points`.
    #[must_use]
    pub fn of_points(points: &[Vec3]) -> Self {
        points.iter().fold(Self::EMPTY, |b, &p| b.with_point(p))
    }

    /// This box grown to contain `p`.
    #[must_use]
    pub fn with_point(self, p: Vec3) -> Self {
        Self { lo: self.lo.min(p), hi: self.hi.max(p) }
    }

    /// The smallest box containing both.
    #[must_use]
    pub fn union(self, o: Self) -> Self {
        Self { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi) }
    }

    /// True when the box contains no point.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lo.cmpgt(self.hi).any()
    }

    /// Whether `p` lies in the box (boundary included).
    #[must_use]
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.lo).all() && p.cmple(self.hi).all()
    }

    /// The centre (used to sort primitives in the build).
    #[must_use]
    pub fn centroid(&self) -> Vec3 {
        0.5 * self.lo + 0.5 * self.hi
    }

    /// The edge lengths (zero for an empty box).
    #[must_use]
    pub fn extent(&self) -> Vec3 {
        if self.is_empty() { Vec3::ZERO } else { self.hi - self.lo }
    }

    /// The surface area, 2(xy + yz + zx): the SAH's measure of how likely a random
    /// ray is to hit the box.
    #[must_use]
    pub fn surface_area(&self) -> f32 {
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// The box grown by `margin` on every side.
    #[must_use]
    pub fn padded(&self, margin: f32) -> Self {
        Self { lo: self.lo - Vec3::splat(margin), hi: self.hi + Vec3::splat(margin) }
    }

    /// The box grown by a few units in the last place of its largest coordinate
    /// (2⁻²⁰ relative, about 16 ulps), so that it also holds every point a
    /// primitive's intersection kernel may report: the kernels round too, and can
    /// accept a ray that passes a hair outside the exact shape.
    #[must_use]
    pub fn padded_relative(&self) -> Self {
        let scale = self.lo.abs().max(self.hi.abs()).max_element();
        self.padded(scale * RELATIVE_PAD)
    }

    /// The robust slab test: the t at which `ray` enters the box, if it meets it
    /// with 0 ≤ t ≤ `t_max` (conservatively: see the module documentation).
    #[inline]
    #[must_use]
    pub fn hit(&self, ray: &SlabRay, t_max: f32) -> Option<f32> {
        // assignment: begin the robust ray/box slab test
        let mut t_enter = 0.0f32;
        let mut t_exit = t_max;
        for axis in 0..3 {
            let (near, far) = if ray.negative[axis] { (self.hi, self.lo) } else { (self.lo, self.hi) };
            let t_near = (near[axis] - ray.origin[axis]) * ray.inv_dir[axis];
            let t_far = (far[axis] - ray.origin[axis]) * ray.inv_dir_far[axis];
            t_enter = max_keep(t_near, t_enter);
            t_exit = min_keep(t_far, t_exit);
        }
        (t_enter <= t_exit).then_some(t_enter)
        // assignment: end
    }
}

/// Relative padding of primitive bounds, see [`Aabb::padded_relative`].
pub const RELATIVE_PAD: f32 = 1.0 / (1 << 20) as f32;

/// `max(x, running)` that keeps `running` when `x` is NaN (IEEE comparisons with NaN
/// are false). The SIMD `max` of the wide nodes has the same rule.
#[inline(always)]
#[must_use]
pub fn max_keep(x: f32, running: f32) -> f32 {
    if x > running { x } else { running }
}

/// `min(x, running)` that keeps `running` when `x` is NaN.
#[inline(always)]
#[must_use]
pub fn min_keep(x: f32, running: f32) -> f32 {
    if x < running { x } else { running }
}

/// What the slab test needs of a ray, computed once per ray (and per object space).
#[derive(Clone, Copy, Debug)]
pub struct SlabRay {
    /// The ray's origin.
    pub origin: Vec3,
    /// 1/d per axis (±∞ for a zero component, with the zero's sign).
    pub inv_dir: Vec3,
    /// 1/d scaled up by 1 + 2γ₅: far distances computed with it are never too small.
    pub inv_dir_far: Vec3,
    /// Whether each component of 1/d is negative (then the box's `hi` plane is met first).
    pub negative: [bool; 3],
}

impl SlabRay {
    /// The precomputed form of `ray`.
    #[inline]
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        let inv_dir = Vec3::ONE / ray.dir;
        Self {
            origin: ray.origin,
            inv_dir,
            inv_dir_far: inv_dir * (1.0 + 2.0 * gamma(5)),
            negative: [inv_dir.x < 0.0, inv_dir.y < 0.0, inv_dir.z < 0.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::ONE)
    }

    fn hit(b: &Aabb, o: Vec3, d: Vec3) -> Option<f32> {
        b.hit(&SlabRay::new(&Ray::new(o, d)), f32::INFINITY)
    }

    #[test]
    fn straight_through_and_past() {
        assert_eq!(hit(&unit(), Vec3::new(0.5, 0.5, -2.0), Vec3::Z), Some(2.0));
        assert_eq!(hit(&unit(), Vec3::new(1.5, 0.5, -2.0), Vec3::Z), None);
        // Behind the origin: no hit; origin inside: enters at 0.
        assert_eq!(hit(&unit(), Vec3::new(0.5, 0.5, 2.0), Vec3::Z), None);
        assert_eq!(hit(&unit(), Vec3::splat(0.5), Vec3::X), Some(0.0));
        // t_max cuts the box off.
        let r = SlabRay::new(&Ray::new(Vec3::new(0.5, 0.5, -2.0), Vec3::Z));
        assert_eq!(unit().hit(&r, 1.5), None);
    }

    #[test]
    fn zero_and_negative_zero_direction_components() {
        for d in [Vec3::new(0.0, 0.0, 1.0), Vec3::new(-0.0, -0.0, 1.0), Vec3::new(0.0, -0.0, 1.0)] {
            assert_eq!(hit(&unit(), Vec3::new(0.5, 0.5, -5.0), d), Some(5.0), "{d:?}");
            assert_eq!(hit(&unit(), Vec3::new(1.5, 0.5, -5.0), d), None, "{d:?}");
            assert_eq!(hit(&unit(), Vec3::new(-0.5, 0.5, -5.0), d), None, "{d:?}");
        }
        // Pointing the other way along z, with −0.0 elsewhere.
        assert_eq!(hit(&unit(), Vec3::new(0.5, 0.5, 5.0), Vec3::new(-0.0, 0.0, -1.0)), Some(4.0));
    }

    #[test]
    fn origins_on_a_face_and_in_its_plane() {
        // In the plane x = 0 of a face, moving along it: 0·∞ = NaN is dropped.
        for dx in [0.0, -0.0] {
            assert_eq!(hit(&unit(), Vec3::new(0.0, 0.5, -1.0), Vec3::new(dx, 0.0, 1.0)), Some(1.0));
            assert_eq!(hit(&unit(), Vec3::new(1.0, 1.0, -1.0), Vec3::new(dx, -0.0, 1.0)), Some(1.0));
        }
        // Starting on a face, going in or out.
        assert_eq!(hit(&unit(), Vec3::new(0.5, 0.5, 0.0), Vec3::Z), Some(0.0));
        assert_eq!(hit(&unit(), Vec3::new(0.5, 0.5, 1.0), Vec3::Z), Some(0.0));
        assert_eq!(hit(&unit(), Vec3::new(0.5, 0.5, 1.0), Vec3::new(0.3, 0.0, 1.0)), Some(0.0));
        // A flat box (zero thickness in z), hit head-on and edge-on.
        let flat = Aabb::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0));
        assert_eq!(hit(&flat, Vec3::new(0.5, 0.5, -1.0), Vec3::Z), Some(1.0));
        assert_eq!(hit(&flat, Vec3::new(-1.0, 0.5, 0.0), Vec3::X), Some(1.0));
    }

    #[test]
    fn infinite_direction_components_do_not_panic() {
        // 1/∞ = 0: a slab along an infinite axis constrains nothing but cannot crash.
        let r = hit(&unit(), Vec3::new(0.5, 0.5, -1.0), Vec3::new(0.0, 0.0, f32::INFINITY));
        assert_eq!(r, Some(0.0));
        let _ = hit(&unit(), Vec3::new(0.5, 0.5, -1.0), Vec3::new(f32::NEG_INFINITY, f32::NAN, 1.0));
    }

    /// The slab test in f64 with division, on the same f32 inputs: the reference.
    fn hit_f64(b: &Aabb, ray: &Ray) -> bool {
        let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
        for a in 0..3 {
            let (o, d) = (f64::from(ray.origin[a]), f64::from(ray.dir[a]));
            let (lo, hi) = (f64::from(b.lo[a]), f64::from(b.hi[a]));
            if d == 0.0 {
                if o < lo || o > hi {
                    return false;
                }
                continue;
            }
            let (n, f) = if d > 0.0 { ((lo - o) / d, (hi - o) / d) } else { ((hi - o) / d, (lo - o) / d) };
            t0 = t0.max(n);
            t1 = t1.min(f);
        }
        t0 <= t1
    }

    #[test]
    fn rays_aimed_at_a_rim_never_miss() {
        // Targets exactly on the edges of thin and flat boxes, origins up to 1000
        // box sizes away (robustness.md §4.4: a naive test misses several per cent).
        let (mut misses, mut reference_hits) = (0, 0);
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        for i in 0..20_000 {
            let lo = Vec3::new(next(), next(), next()) * 100.0 - 50.0;
            let size = Vec3::new(next(), next(), if i % 2 == 0 { 0.0 } else { next() }) * 3.0;
            let b = Aabb::new(lo, lo + size);
            let target = Vec3::new(b.hi.x, b.lo.y + next() * size.y, b.hi.z);
            let origin = target + (Vec3::new(next(), next(), next()) - 0.5) * 2000.0;
            let dir = if i % 4 < 2 { target - origin } else { (target - origin).normalize() };
            let ray = Ray::new(origin, dir);
            if hit_f64(&b, &ray) {
                reference_hits += 1;
                misses += usize::from(b.hit(&SlabRay::new(&ray), f32::INFINITY).is_none());
            }
        }
        assert!(reference_hits > 5000, "{reference_hits}");
        assert_eq!(misses, 0, "of {reference_hits} rays that meet their box");
    }
}
