//! Four triangles at once: a SIMD prefilter in front of a1's watertight test.
//!
//! Most triangles a ray is tested against in a leaf are misses, and a1's watertight
//! test rejects a miss after its first step: transform the three vertices into the
//! ray's frame (translate by the origin, permute so the direction's largest axis is
//! z, shear) and evaluate the edge functions
//!
//! ```text
//! x = A[kx] − Sx·A[kz]      y = A[ky] − Sy·A[kz]      (A = vertex − origin)
//! U = Cx·By − Cy·Bx         V = Ax·Cy − Ay·Cx         W = Bx·Ay − By·Ax
//! ```
//!
//! rejecting when they have mixed signs and none is zero. A leaf stores its
//! triangles four to a [`TriangleBlock`], coordinate by coordinate, so these steps
//! run on four triangles in the four lanes of SSE registers. The lanes compute
//! **the same floating-point operations as a1** (`a.dot(mx)` is `A[kx] − Sx·A[kz]`
//! plus exact zeros, see a1's `TriangleRay`), so U, V and W are bit-identical to a1's
//! (up to the sign of a zero, which neither test looks at) and the prefilter rejects
//! exactly the triangles a1 rejects at that step. Every lane it keeps goes to a1's
//! kernel, which decides the hit, its t and barycentrics, as brute force's does.

use a1_casting::triangle::Shear;
use common::math::{Vec3, Vec4};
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
    /// Lanes holding another primitive, which the prefilter always passes on.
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

    /// The triangle in `lane`, exactly as it was stored.
    #[inline(always)]
    #[must_use]
    pub fn triangle(&self, lane: usize) -> [Vec3; 3] {
        let lane = lane & 3;
        self.vertices.map(|v| Vec3::new(v[0][lane], v[1][lane], v[2][lane]))
    }

    /// The lanes whose primitive a1's kernel must still test: triangles the edge
    /// functions do not reject, and every other primitive.
    #[inline(always)]
    #[must_use]
    pub fn candidates(&self, ray: &BlockRay, lanes: BlockLanes) -> u32 {
        let [kx, ky, kz] = ray.axes;
        // Vertices relative to the origin, permuted and sheared, as a1 does it.
        let sheared = |v: &[Vec4; 3]| {
            let z = v[kz] - ray.origin[kz];
            (v[kx] - ray.origin[kx] - ray.sx * z, v[ky] - ray.origin[ky] - ray.sy * z)
        };
        let (ax, ay) = sheared(&self.vertices[0]);
        let (bx, by) = sheared(&self.vertices[1]);
        let (cx, cy) = sheared(&self.vertices[2]);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let zero = Vec4::ZERO;
        let negative = u.cmplt(zero) | v.cmplt(zero) | w.cmplt(zero);
        let positive = u.cmpgt(zero) | v.cmpgt(zero) | w.cmpgt(zero);
        let some_zero = u.cmpeq(zero) | v.cmpeq(zero) | w.cmpeq(zero);
        let rejected = (negative & positive).bitmask() & !some_zero.bitmask();
        (u32::from(lanes.triangles) & !rejected) | u32::from(lanes.others)
    }
}

/// What the prefilter needs of a ray: a1's permutation of the axes and shear, and
/// the origin, each splatted over four lanes.
#[derive(Clone, Copy, Debug)]
pub struct BlockRay {
    axes: [usize; 3],
    sx: Vec4,
    sy: Vec4,
    origin: [Vec4; 3],
}

impl BlockRay {
    /// The permutation and shear of a1's `TriangleRay::new` ([`Shear::of`]).
    #[inline]
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        Self::with_shear(ray, &Shear::of(ray.dir))
    }

    /// The same from the shear computed beforehand (shared with a1's `TriangleRay`).
    #[inline]
    #[must_use]
    pub fn with_shear(ray: &Ray, shear: &Shear) -> Self {
        let o = ray.origin;
        Self {
            axes: shear.axes,
            sx: Vec4::splat(shear.sx),
            sy: Vec4::splat(shear.sy),
            origin: [Vec4::splat(o.x), Vec4::splat(o.y), Vec4::splat(o.z)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;
    use a1_casting::triangle::{TriangleRay, intersect};

    /// The prefilter never drops a triangle a1 hits, and drops most it misses; on
    /// random triangles, on shared edges and vertices (where U, V or W is 0), and for
    /// axis-aligned rays with ±0 components.
    #[test]
    fn never_rejects_what_a1_accepts() {
        let mut rng = Rng(0x1234_5678_9abc_def1);
        let (mut a1_hits, mut misses, mut rejected_misses) = (0, 0, 0);
        for case in 0..40_000 {
            let scale = [1e-3, 1.0, 1e3][case % 3];
            let tris: Vec<[Vec3; 3]> =
                (0..4).map(|_| [rng.vec(1.0), rng.vec(1.0), rng.vec(1.0)].map(|v| v * scale)).collect();
            let target = match case % 4 {
                0 => tris[0][0],
                1 => tris[1][1] + rng.unit() * (tris[1][2] - tris[1][1]),
                _ => rng.vec(1.0) * scale * 0.5,
            };
            let origin = rng.vec(1.0) * scale * 4.0;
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
            let kept = block.candidates(&BlockRay::new(&ray), BlockLanes { triangles: 0b1111, others: 0 });
            let tr = TriangleRay::new(&ray);
            for (lane, t) in tris.iter().enumerate() {
                let hit = intersect(*t, &tr, f32::INFINITY).is_some();
                let passed = kept & (1 << lane) != 0;
                assert!(passed || !hit, "case {case}: lane {lane} rejected but a1 hits {t:?} with {ray:?}");
                a1_hits += usize::from(hit);
                misses += usize::from(!hit);
                rejected_misses += usize::from(!hit && !passed);
            }
        }
        assert!(a1_hits > 1000, "{a1_hits}");
        assert!(rejected_misses * 10 > misses * 8, "{rejected_misses} of {misses} misses rejected");
    }

    #[test]
    fn other_primitives_always_pass_and_empty_lanes_never() {
        let block = TriangleBlock::EMPTY;
        let ray = Ray::new(Vec3::ZERO, Vec3::Z);
        assert_eq!(block.candidates(&BlockRay::new(&ray), BlockLanes { triangles: 0, others: 0b100 }), 0b100);
    }
}
