//! Which instructions test a wide node's eight boxes: the baseline's SSE, as two
//! groups of four lanes ([`Sse`]), or AVX, all eight lanes in one register
//! ([`Avx`]), chosen when the BVH is built from what the processor has.
//!
//! The workspace forbids `unsafe`, so the AVX path goes through `pulp`: a [`V3`]
//! token exists only where the processor has AVX2 and FMA, and
//! [`V3::vectorize`] runs a function compiled with those features enabled. Only
//! code inlined into that function gets them, so the traversal's functions are
//! `#[inline(always)]` and the traversal enters through [`NodeTest::enable`] (an
//! instance's tree is entered through it again, as the traversal is recursive
//! there).
//!
//! Both compute the same slab test, operation for operation, so they agree to the
//! bit: `max(a, b)` and `min(a, b)` return `b` when either is NaN in SSE and AVX alike.
//! No FMA: the slab test's bound (far distances scaled by 1 + 2γ₅, [`crate::aabb`])
//! assumes (b − o) and its product with 1/d are each rounded.
//!
//! Where AVX pays: on a core with full-width 256-bit units (Intel since Haswell, AMD
//! since Zen 2) a node is half the micro-ops; Zen 1 and Zen+ split every 256-bit
//! operation in two, and there the AVX test was no faster (primary rays 6 % slower,
//! `docs/speed.md`, sixth round), so [`Avx::new`] declines those processors.

use common::glam::BVec4A;
use common::math::Vec4;
#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::{__m256 as F32x8, _CMP_LE_OQ};
#[cfg(target_arch = "x86_64")]
use pulp::{NullaryFnOnce, x86::V3};

use crate::aabb::SlabRay;
use crate::wide::{Node8, WideRay};

/// How a node's eight child boxes are tested against a ray.
pub trait NodeTest: Copy {
    /// The ray in the form the test reads.
    type Ray: Copy;

    /// The test's form of a precomputed ray.
    fn ray(self, slab: &SlabRay) -> Self::Ray;

    /// The scalar form again, for a tree whose root is a leaf and so is met by
    /// [`crate::aabb::Aabb::hit`]: a ray keeps one form, not both.
    fn slab(self, ray: &Self::Ray) -> SlabRay;

    /// [`Node8::hit`]: which children are met with 0 ≤ t ≤ `t_max`, and where.
    fn hit(self, node: &Node8, ray: &Self::Ray, t_max: f32) -> ChildrenMet;

    /// Runs `op` where this test's instructions are enabled.
    fn enable<O: Traversal<Self>>(self, op: O) -> O::Output;
}

/// The children of a node a ray meets, and where it enters them.
#[derive(Clone, Copy, Debug)]
pub struct ChildrenMet {
    /// Bit i for child i.
    pub mask: u32,
    /// The same as lane masks, children 0–3 and 4–7 (an any-hit query picks its
    /// farthest child with them; a closest-hit query never makes them).
    pub lanes: [BVec4A; 2],
    /// The entry distances, children 0–3, then 4–7.
    pub t: [Vec4; 2],
}

impl ChildrenMet {
    /// From the lane masks of a four-lane test.
    #[inline(always)]
    #[must_use]
    pub fn of_lanes(lanes: [BVec4A; 2], t: [Vec4; 2]) -> Self {
        Self { mask: (lanes[0].bitmask() | lanes[1].bitmask() << 4) & 0xff, lanes, t }
    }
}

/// Something that traverses with a [`NodeTest`]: the traversal of a tree, run by
/// [`NodeTest::enable`].
pub trait Traversal<T: NodeTest> {
    /// What it returns.
    type Output;

    /// Runs it with `test`.
    fn run(self, test: T) -> Self::Output;
}

/// The baseline: SSE, two groups of four lanes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sse;

impl NodeTest for Sse {
    type Ray = WideRay;

    #[inline(always)]
    fn ray(self, slab: &SlabRay) -> WideRay {
        WideRay::new(slab)
    }

    #[inline(always)]
    fn slab(self, ray: &WideRay) -> SlabRay {
        ray.slab()
    }

    #[inline(always)]
    fn hit(self, node: &Node8, ray: &WideRay, t_max: f32) -> ChildrenMet {
        let (lanes, t) = node.hit(ray, t_max);
        ChildrenMet::of_lanes(lanes, t)
    }

    #[inline(always)]
    fn enable<O: Traversal<Self>>(self, op: O) -> O::Output {
        op.run(self)
    }
}

#[cfg(target_arch = "x86_64")]
/// AVX: the eight lanes in one 256-bit register.
#[derive(Clone, Copy, Debug)]
pub struct Avx(pub V3);

#[cfg(target_arch = "x86_64")]
impl Avx {
    /// The AVX test, where the processor has AVX2 and FMA (pulp's `V3`) and full-width
    /// 256-bit units (not Zen 1 or Zen+: AMD family 17h below model 30h).
    #[must_use]
    pub fn new() -> Option<Self> {
        Self::available().filter(|_| !halves_256_bit_operations())
    }

    /// The AVX test wherever the processor has AVX2 and FMA, whether it pays or not
    /// (for tests).
    #[must_use]
    pub fn available() -> Option<Self> {
        V3::try_new().map(Self)
    }
}

/// Whether this is a Zen 1 or Zen+ core (AMD family 17h below model 30h), which
/// splits each 256-bit operation into two 128-bit ones.
#[cfg(target_arch = "x86_64")]
fn halves_256_bit_operations() -> bool {
    let cpuid = raw_cpuid::CpuId::new();
    let amd = cpuid.get_vendor_info().is_some_and(|v| v.as_str() == "AuthenticAMD");
    amd && cpuid.get_feature_info().is_some_and(|f| f.family_id() == 0x17 && f.model_id() < 0x30)
}

#[cfg(target_arch = "x86_64")]
/// A ray's origin and inverse direction, each component splatted over eight lanes.
#[derive(Clone, Copy, Debug)]
pub struct AvxRay {
    origin: [F32x8; 3],
    inv_dir: [F32x8; 3],
    inv_dir_far: [F32x8; 3],
    negative: [bool; 3],
    positive: [bool; 3],
}

#[cfg(target_arch = "x86_64")]
/// Runs a [`Traversal`] inside `V3::vectorize`.
struct Enabled<O>(O, Avx);

#[cfg(target_arch = "x86_64")]
impl<O: Traversal<Avx>> NullaryFnOnce for Enabled<O> {
    type Output = O::Output;

    #[inline(always)]
    fn call(self) -> O::Output {
        self.0.run(self.1)
    }
}

#[cfg(target_arch = "x86_64")]
impl NodeTest for Avx {
    type Ray = AvxRay;

    #[inline(always)]
    fn ray(self, r: &SlabRay) -> AvxRay {
        let avx = self.0.avx;
        let splat = |v: common::math::Vec3| [avx._mm256_set1_ps(v.x), avx._mm256_set1_ps(v.y), avx._mm256_set1_ps(v.z)];
        AvxRay {
            origin: splat(r.origin),
            inv_dir: splat(r.inv_dir),
            inv_dir_far: splat(r.inv_dir_far),
            negative: r.negative,
            positive: r.negative.map(|n| !n),
        }
    }

    #[inline(always)]
    fn slab(self, r: &AvxRay) -> SlabRay {
        let lane0 = |v: &[F32x8; 3]| common::math::Vec3::from_array(v.map(|v| self.0.avx._mm256_cvtss_f32(v)));
        SlabRay {
            origin: lane0(&r.origin),
            inv_dir: lane0(&r.inv_dir),
            inv_dir_far: lane0(&r.inv_dir_far),
            negative: r.negative,
        }
    }

    #[inline(always)]
    fn hit(self, node: &Node8, ray: &AvxRay, t_max: f32) -> ChildrenMet {
        let avx = self.0.avx;
        let load = |p: &[Vec4; 2]| avx._mm256_set_m128(p[1].into(), p[0].into());
        let mut enter = avx._mm256_setzero_ps();
        let mut exit = avx._mm256_set1_ps(t_max);
        for axis in 0..3 {
            let near = load(&node.bounds[axis][usize::from(ray.negative[axis])]);
            let far = load(&node.bounds[axis][usize::from(ray.positive[axis])]);
            let o = ray.origin[axis];
            enter = avx._mm256_max_ps(avx._mm256_mul_ps(avx._mm256_sub_ps(near, o), ray.inv_dir[axis]), enter);
            exit = avx._mm256_min_ps(avx._mm256_mul_ps(avx._mm256_sub_ps(far, o), ray.inv_dir_far[axis]), exit);
        }
        let mask = avx._mm256_movemask_ps(avx._mm256_cmp_ps::<_CMP_LE_OQ>(enter, exit)) as u32;
        let halves =
            |v: F32x8| [Vec4::from(avx._mm256_castps256_ps128(v)), Vec4::from(avx._mm256_extractf128_ps::<1>(v))];
        let (t, exit) = (halves(enter), halves(exit));
        // The same comparison again, by halves: compiled away unless an any-hit query asks.
        ChildrenMet { mask, lanes: [t[0].cmple(exit[0]), t[1].cmple(exit[1])], t }
    }

    #[inline(always)]
    fn enable<O: Traversal<Self>>(self, op: O) -> O::Output {
        self.0.vectorize(Enabled(op, self))
    }
}

/// Elsewhere there is no AVX: [`Avx::new`] is `None` and the baseline tests every node.
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy, Debug)]
pub struct Avx(Sse);

#[cfg(not(target_arch = "x86_64"))]
impl Avx {
    /// None: not an x86-64 processor.
    #[must_use]
    pub fn new() -> Option<Self> {
        None
    }

    /// None: not an x86-64 processor.
    #[must_use]
    pub fn available() -> Option<Self> {
        None
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl NodeTest for Avx {
    type Ray = WideRay;

    fn ray(self, slab: &SlabRay) -> WideRay {
        self.0.ray(slab)
    }

    fn slab(self, ray: &WideRay) -> SlabRay {
        self.0.slab(ray)
    }

    fn hit(self, node: &Node8, ray: &WideRay, t_max: f32) -> ChildrenMet {
        self.0.hit(node, ray, t_max)
    }

    fn enable<O: Traversal<Self>>(self, op: O) -> O::Output {
        op.run(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aabb::Aabb;
    use crate::test_rng::Rng;
    use crate::wide::ChildRef;
    use common::math::Vec3;
    use common::ray::Ray;

    /// A coordinate of a box or ray: mostly random, sometimes on a grid of a few
    /// values, so that origins land exactly in a box's planes (a NaN slab).
    fn coordinate(rng: &mut Rng) -> f32 {
        if rng.unit() < 0.3 { (rng.unit() * 5.0).floor() - 2.0 } else { (rng.unit() - 0.5) * 6.0 }
    }

    /// Same lanes met, same entry distances to the bit, on nodes with empty slots,
    /// flat and inverted boxes, rays with zero direction components (±∞ inverses),
    /// origins in the boxes' planes and rays through their corners, and bounds from
    /// 0 to ∞ and at an entry distance.
    #[test]
    fn avx_decides_as_sse_does_bit_for_bit() {
        let Some(avx) = Avx::available() else {
            eprintln!("skipped: this processor has no AVX2 and FMA, so the AVX test is never used here");
            return;
        };
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let (mut met, mut cases) = (0u32, 0u32);
        for _ in 0..2000 {
            let mut node = Node8::EMPTY;
            for slot in 0..8 {
                if rng.unit() < 0.15 {
                    continue; // left empty: the inverted box
                }
                let (a, b) = (Vec3::from_array([0; 3].map(|_| coordinate(&mut rng))), rng.vec(2.0).abs());
                // A few boxes flat on an axis, or inverted there.
                let b = if rng.unit() < 0.1 { b * Vec3::new(0.0, 1.0, 1.0) } else { b };
                let lo_hi = if rng.unit() < 0.05 { (a + b, a) } else { (a, a + b) };
                node.set_child(slot, &Aabb { lo: lo_hi.0, hi: lo_hi.1 }, ChildRef { index: slot as u32, count: 1 });
            }
            for _ in 0..8 {
                let origin = Vec3::from_array([0; 3].map(|_| coordinate(&mut rng)));
                // Mostly aimed at a child's box, so that lanes are met.
                let aim = node.child_bounds((rng.unit() * 8.0) as usize % 8);
                // Some at a corner, where the ray grazes the box (entry = exit, up to
                // rounding: the far distances' rounding up decides).
                let corner = Vec3::select(rng.vec(1.0).cmplt(Vec3::ZERO), aim.lo, aim.hi);
                let mut dir = match rng.unit() {
                    _ if !aim.lo.cmple(aim.hi).all() => rng.vec(1.0),
                    u if u < 0.4 => (aim.lo + aim.hi) * 0.5 + rng.vec(0.3) - origin,
                    u if u < 0.8 => corner - origin,
                    _ => rng.vec(1.0),
                };
                for axis in 0..3 {
                    if rng.unit() < 0.15 {
                        dir[axis] = if rng.unit() < 0.5 { 0.0 } else { -0.0 };
                    }
                }
                if dir == Vec3::ZERO {
                    dir.x = 1.0;
                }
                let slab = SlabRay::new(&Ray::new(origin, dir));
                // The bound also exactly at a lane's entry distance (met: t ≤ t_max).
                let at_entry = Sse.hit(&node, &Sse.ray(&slab), f32::INFINITY).t[0].to_array()[0];
                for t_max in [f32::INFINITY, 0.0, rng.unit() * 4.0, at_entry] {
                    let sse = Sse.hit(&node, &Sse.ray(&slab), t_max);
                    let avx = avx.hit(&node, &avx.ray(&slab), t_max);
                    let bits = |t: [Vec4; 2]| t.map(|h| h.to_array().map(f32::to_bits));
                    let lanes = |m: &ChildrenMet| ChildrenMet::of_lanes(m.lanes, m.t).mask;
                    assert_eq!(avx.mask, sse.mask, "lanes met: {origin:?} {dir:?} t_max {t_max}\n{node:?}");
                    assert_eq!(lanes(&avx), avx.mask, "the lane masks say what the mask says");
                    assert_eq!(bits(avx.t), bits(sse.t), "entry distances: {origin:?} {dir:?} t_max {t_max}");
                    met += sse.mask.count_ones();
                    cases += 1;
                }
            }
        }
        // Enough lanes met, and enough missed, for the comparison to mean something.
        assert!(met > cases / 4 && met < 4 * cases, "{met} lanes met in {cases} tests");
    }
}
