//! Four triangles at once: a1's watertight test in SIMD lanes, bit for bit.
//!
//! a1's watertight test transforms the three vertices into the ray's frame
//! (translate by the origin, permute so the direction's largest axis is z, shear)
//! and evaluates the edge functions
//!
//! ```text
//! x = A[kx] − Sx·A[kz]      y = A[ky] − Sy·A[kz]      (A = vertex − origin)
//! U = Cx·By − Cy·Bx         V = Ax·Cy − Ay·Cx         W = Bx·Ay − By·Ax
//! ```
//!
//! rejecting when they have mixed signs and none is zero (most triangles a leaf
//! tests: a block where all four are rejected stops there), then goes on to the depth
//! test, `det = U + V + W`, `t = (U·Az + V·Bz + W·Cz) / det` and its error bound δt.
//! A leaf stores its triangles four to a [`TriangleBlock`], coordinate by coordinate,
//! so all of it runs on four triangles in the four lanes of SSE registers
//! ([`TriangleBlock::test`]). The lanes compute **the same floating-point operations
//! as a1** (`a.dot(mx)` is `A[kx] − Sx·A[kz]` plus exact zeros, see a1's
//! `TriangleRay`), in the same order, so U, V, W, det, t, δt and the barycentrics
//! are bit-identical to a1's (up to the sign of a zero, which neither test looks at).
//!
//! What the lanes cannot decide goes to a1's kernel itself, as brute force would
//! run it: a lane with an edge function exactly 0 (a1 recomputes them in `f64`) and a
//! lane whose t is within δt of 0 (a1 certifies it in `f64`). Both are rare: rays
//! through an edge, and rays leaving the triangle. The one step left to the caller is
//! the comparison with `t_max` ([`BlockHits::answer`]), because a closest-hit search
//! tightens its bound from one lane to the next.

use a1_casting::triangle::{Shear, TriangleHit};
use common::glam::BVec4A;
use common::math::{Vec3, Vec4, gamma};
use common::ray::Ray;

/// Four triangles of a leaf, stored coordinate by coordinate: the only copy of a
/// leaf's triangles (a1's kernel reads its triangle back with [`TriangleBlock::triangle`]).
/// 144 bytes, no padding: which lanes are in use is kept apart, in [`BlockLanes`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
pub struct TriangleBlock {
    /// `vertices[v][axis]` holds coordinate `axis` of vertex `v` of the four triangles.
    pub vertices: [[Vec4; 3]; 3],
}

/// What the four lanes of a block hold, one bit per lane.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BlockLanes {
    /// Lanes holding a triangle.
    pub triangles: u8,
    /// Lanes holding another primitive (tested by its own kernel).
    pub others: u8,
}

impl TriangleBlock {
    /// An empty block (no lanes in use).
    pub const EMPTY: Self = Self { vertices: [[Vec4::ZERO; 3]; 3] };

    /// Puts triangle `p` in `lane`.
    pub fn set_triangle(&mut self, lane: usize, p: [Vec3; 3]) {
        for (v, vertex) in p.iter().enumerate() {
            for axis in 0..3 {
                let mut a = self.vertices[v][axis].to_array();
                a[lane] = vertex[axis];
                self.vertices[v][axis] = Vec4::from_array(a);
            }
        }
    }

    /// The triangle in `lane`, exactly as it was stored. (Read from arrays: indexing a
    /// `Vec4` by a lane known only at run time is glam's `match`, a jump table, which
    /// on incoherent rays mispredicted at three hits in four.)
    #[inline(always)]
    #[must_use]
    pub fn triangle(&self, lane: usize) -> [Vec3; 3] {
        let lane = lane & 3;
        let at = |v: usize, axis: usize| AsRef::<[f32; 4]>::as_ref(&self.vertices[v][axis])[lane];
        [0, 1, 2].map(|v| Vec3::new(at(v, 0), at(v, 1), at(v, 2)))
    }

    /// a1's watertight test of the block's triangles (lanes `triangles`), four at a
    /// time, up to the comparison with `t_max`.
    #[inline(always)]
    #[must_use]
    pub fn test(&self, ray: &BlockRay, triangles: u8) -> BlockHits {
        let [kx, ky, kz] = ray.axes;
        // Vertices relative to the origin, permuted and sheared, as a1 does it.
        let sheared = |v: &[Vec4; 3]| {
            let z = v[kz] - ray.origin[kz];
            (v[kx] - ray.origin[kx] - ray.sx * z, v[ky] - ray.origin[ky] - ray.sy * z, z * ray.sz)
        };
        let (ax, ay, az) = sheared(&self.vertices[0]);
        let (bx, by, bz) = sheared(&self.vertices[1]);
        let (cx, cy, cz) = sheared(&self.vertices[2]);
        // Edge functions: a lane with mixed signs misses; one with a zero is a1's.
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let zero = Vec4::ZERO;
        let negative = u.cmplt(zero) | v.cmplt(zero) | w.cmplt(zero);
        let positive = u.cmpgt(zero) | v.cmpgt(zero) | w.cmpgt(zero);
        let some_zero = u.cmpeq(zero) | v.cmpeq(zero) | w.cmpeq(zero);
        let one_sign = !(negative & positive) & !some_zero;
        if (one_sign | some_zero).bitmask() & u32::from(triangles) == 0 {
            return BlockHits::NONE; // most blocks: the ray passes beside all four
        }
        // Depth: det ≠ 0 and not NaN (the ray lies in the triangle's plane, or NaN).
        let det = u + v + w;
        let t_scaled = u * az + v * bz + w * cz;
        let inv_det = Vec4::ONE / det;
        let t = t_scaled * inv_det;
        let plane_crossed = det.cmplt(zero) | det.cmpgt(zero);
        // pbrt-v4's bound δt on t's rounding error, term by term as a1 computes it.
        let max_abs = |a: Vec4, b: Vec4, c: Vec4| a.abs().max(b.abs().max(c.abs()));
        let max_z = max_abs(az, bz, cz);
        let max_z_unscaled = max_z * ray.dz_abs;
        let max_x = max_abs(ax, bx, cx);
        let max_y = max_abs(ay, by, cy);
        let max_e = max_abs(u, v, w);
        let g = |n: i32| Vec4::splat(gamma(n));
        let delta_z = g(3) * max_z;
        let delta_x = g(5) * (max_x + max_z_unscaled);
        let delta_y = g(5) * (max_y + max_z_unscaled);
        let delta_e = Vec4::splat(2.0) * (g(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
        let delta_t = Vec4::splat(3.0) * (g(3) * max_e * max_z + delta_e * max_z + delta_z * max_e) * inv_det.abs();
        let decided = one_sign & plane_crossed;
        let ahead = decided & t.cmpgt(delta_t);
        let near_zero = decided & t.cmple(delta_t) & t.cmpge(-delta_t);
        let lanes = |m: BVec4A| m.bitmask() & u32::from(triangles);
        BlockHits {
            ahead: lanes(ahead),
            undecided: lanes(some_zero | near_zero),
            det: det.to_array(),
            t_scaled: t_scaled.to_array(),
            t: t.to_array(),
            b: [u * inv_det, v * inv_det, w * inv_det],
        }
    }
}

/// What [`TriangleBlock::test`] found, lane by lane. Every lane of the block's
/// triangles not in `ahead` or `undecided` misses.
#[derive(Clone, Copy, Debug)]
pub struct BlockHits {
    /// Lanes that hit at t > δt, if their t is also below the search's bound
    /// ([`BlockHits::answer`], asked lane by lane).
    pub ahead: u32,
    /// Lanes for a1's kernel to decide: an edge function exactly 0, or t within δt of 0.
    pub undecided: u32,
    det: [f32; 4],
    t_scaled: [f32; 4],
    t: [f32; 4],
    b: [Vec4; 3],
}

impl BlockHits {
    /// No lane hits.
    const NONE: Self =
        Self { ahead: 0, undecided: 0, det: [0.0; 4], t_scaled: [0.0; 4], t: [0.0; 4], b: [Vec4::ZERO; 3] };

    /// a1's answer for lane `lane`, one of `ahead`, with the bound `t_max`: the lane's
    /// t and barycentrics if t is within the bound. a1's last check, that the
    /// triangle has area, is not repeated here: a tree holds no zero-area triangle
    /// (`Tree::build` leaves them out, once, where a1 would check at every hit).
    #[inline(always)]
    #[must_use]
    pub fn answer(&self, lane: usize, t_max: f32) -> Option<TriangleHit> {
        self.within(lane, t_max).then(|| self.hit(lane))
    }

    /// a1's comparison with `t_max` without dividing: `t_scaled ≤ t_max·det`, or `≥`
    /// where det < 0.
    #[inline(always)]
    fn within(&self, lane: usize, t_max: f32) -> bool {
        let (det, t_scaled) = (self.det[lane & 3], self.t_scaled[lane & 3]);
        if det > 0.0 { t_scaled <= t_max * det } else { t_scaled >= t_max * det }
    }

    /// The hit of lane `lane` (one of `ahead`): t, and the barycentrics (U, V, W)/det.
    #[inline(always)]
    fn hit(&self, lane: usize) -> TriangleHit {
        let lane = lane & 3;
        TriangleHit { t: self.t[lane], b: Vec3::new(self.b[0][lane], self.b[1][lane], self.b[2][lane]) }
    }
}

/// What the block test needs of a ray: a1's permutation of the axes and shear, the
/// origin and the direction's |d_z|, each splatted over four lanes.
#[derive(Clone, Copy, Debug)]
pub struct BlockRay {
    axes: [usize; 3],
    sx: Vec4,
    sy: Vec4,
    sz: Vec4,
    dz_abs: Vec4,
    origin: [Vec4; 3],
}

impl BlockRay {
    /// The permutation and shear of a1's `TriangleRay::new` ([`Shear::of`]).
    #[inline]
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        let shear = Shear::of(ray.dir);
        let o = ray.origin;
        Self {
            axes: shear.axes,
            sx: Vec4::splat(shear.sx),
            sy: Vec4::splat(shear.sy),
            sz: Vec4::splat(shear.sz),
            dz_abs: Vec4::splat(ray.dir.to_array()[shear.axes[2]].abs()),
            origin: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;
    use a1_casting::triangle::{TriangleRay, intersect};

    /// The block test gives a1's answer for every lane it decides, bit for bit (t and
    /// barycentrics), for several bounds; and it leaves few lanes to a1. On random
    /// triangles, on shared edges and vertices (where U, V or W is 0), for rays that
    /// start on a triangle (t near 0) and for axis-aligned rays with ±0 components.
    #[test]
    fn decides_as_a1_does_bit_for_bit() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        // Counted on the rays aimed at no edge or vertex (cases 2 and 3 of 5), where
        // the block should decide nearly every lane itself.
        let (mut a1_hits, mut ahead_hits, mut undecided, mut tested) = (0, 0, 0, 0);
        for case in 0..40_000 {
            let scale = [1e-3, 1.0, 1e3][case % 3];
            let tris: Vec<[Vec3; 3]> =
                (0..4).map(|_| [rng.vec(1.0), rng.vec(1.0), rng.vec(1.0)].map(|v| v * scale)).collect();
            let target = match case % 5 {
                0 => tris[0][0],
                1 => tris[1][1] + rng.unit() * (tris[1][2] - tris[1][1]),
                _ => rng.vec(1.0) * scale * 0.5,
            };
            let mut origin = rng.vec(1.0) * scale * 4.0;
            if case % 5 == 4 {
                // On triangle 2, as a shadow ray leaving it starts.
                let [a, b, c] = tris[2];
                let (s, t) = (rng.unit() * 0.5, rng.unit() * 0.5);
                origin = a + s * (b - a) + t * (c - a);
            }
            let mut dir = target - origin;
            if case % 7 == 0 {
                let keep = case / 7 % 3;
                for axis in 0..3 {
                    if axis != keep {
                        dir[axis] = if case % 2 == 0 { 0.0 } else { -0.0 };
                    }
                }
            }
            let ray = Ray::new(origin, dir);
            let mut block = TriangleBlock::EMPTY;
            for (lane, t) in tris.iter().enumerate() {
                block.set_triangle(lane, *t);
                assert_eq!(block.triangle(lane), *t);
            }
            let hits = block.test(&BlockRay::new(&ray), 0b1111);
            assert_eq!(hits.ahead & hits.undecided, 0);
            let tr = TriangleRay::new(&ray);
            for (lane, t) in tris.iter().enumerate() {
                let a1_full = intersect(*t, &tr, f32::INFINITY);
                let generic = matches!(case % 5, 2 | 3);
                let (is_ahead, is_undecided) = (hits.ahead >> lane & 1 != 0, hits.undecided >> lane & 1 != 0);
                if generic {
                    tested += 1;
                    a1_hits += usize::from(a1_full.is_some());
                    undecided += usize::from(is_undecided);
                    ahead_hits += usize::from(is_ahead && a1_full.is_some());
                }
                if is_undecided {
                    continue;
                }
                for t_max in [f32::INFINITY, 1.0, a1_full.map_or(2.0, |h| h.t), a1_full.map_or(0.5, |h| h.t * 0.999)] {
                    let a1 = intersect(*t, &tr, t_max);
                    let ours = if is_ahead { hits.answer(lane, t_max) } else { None };
                    let bits = |h: Option<TriangleHit>| h.map(|h| (h.t.to_bits(), h.b.to_array().map(f32::to_bits)));
                    assert_eq!(bits(ours), bits(a1), "case {case}, lane {lane}, t_max {t_max}: {t:?} with {ray:?}");
                }
            }
        }
        assert!(a1_hits > 1000 && ahead_hits * 100 > a1_hits * 99, "{ahead_hits} of {a1_hits} hits decided");
        assert!(undecided * 100 < tested, "{undecided} of {tested} lanes left to a1");
    }

    /// Lanes outside the block's triangles are neither ahead nor undecided.
    #[test]
    fn lanes_not_asked_for_are_never_hits() {
        let mut block = TriangleBlock::EMPTY;
        let t = [Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, -1.0, 1.0), Vec3::new(0.0, 1.0, 1.0)];
        for lane in 0..4 {
            block.set_triangle(lane, t);
        }
        let ray = BlockRay::new(&Ray::new(Vec3::ZERO, Vec3::Z));
        assert_eq!(block.test(&ray, 0b1111).ahead, 0b1111);
        let hits = block.test(&ray, 0b0101);
        assert_eq!((hits.ahead, hits.undecided), (0b0101, 0));
        assert_eq!(hits.hit(2).t, 1.0);
    }
}
