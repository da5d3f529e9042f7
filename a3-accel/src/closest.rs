//! Keeping the closest hit so that the BVH returns *exactly* what brute force returns.
//!
//! Both compute each candidate with the same a1 kernel on the same (object-space)
//! ray, so a primitive's t is bit-identical in both. They differ in *order*: brute
//! force tests primitives in scene order (object, then triangle), each with
//! `t_max` = the t of the hit it holds so far; the BVH tests them front to back.
//! The order matters only when candidates are (nearly) tied — a ray through the edge
//! two triangles share, or through a vertex six share — and then it decides which
//! primitive, hence which normal, material and pixel, wins.
//!
//! "Nearly": for spheres and cones "the kernel hits with `t_max`" is exactly
//! `t < t_max`, but the watertight triangle test compares a scaled t without
//! dividing (`t_scaled ≤ t_max·det`), so it may accept `t == t_max`, or even a t one
//! rounding above it, or reject one a rounding below. Brute force's answer is then
//! the result of its whole sequence of tests. So we keep every candidate within a
//! narrow band above the closest t found ([`BAND`], 2⁻¹⁶ relative, ≈ 256 ulps; the
//! kernel's slack is ≤ 3 ulps) and, when there is more than one, replay brute
//! force's loop over just those, in scene order:
//!
//! ```text
//! current = t_max
//! for c in candidates sorted by (object, primitive):
//!     if kernel(c, current) hits:  current = t_c,  winner = c
//! ```
//!
//! Candidates outside the band cannot change the outcome: one farther away can never
//! be accepted after a band candidate, and one accepted before a band candidate only
//! leaves a `current` far above it, which it accepts as `t_max` would. Nodes and
//! primitives are therefore culled at the top of the band, not at the closest t, and
//! candidates are collected up to the top of the band above `t_max` too (brute
//! force's `current` may climb a rounding above `t_max`); the replay also decides
//! when the closest candidate lies that near `t_max`.
//! Ties are rare (rays through edges and vertices), so the replay, and the vector
//! that holds the extra candidates, cost nothing on most rays.

use a1_casting::surface::PrimitiveHit;
use a1_casting::triangle::{self, TriangleRay};
use common::math::Vec3;
use common::ray::Ray;
use common::stats::RayStats;

use crate::triangle4::TriangleBlock;

/// Relative width of the band of near-tied candidates (2⁻¹⁶).
pub const BAND: f32 = 1.0 / (1 << 16) as f32;

/// The top of the band above `t` (unchanged at +∞).
#[inline(always)]
#[must_use]
pub fn band(t: f32) -> f32 {
    t + t * BAND
}

/// How to ask a primitive's kernel again, with another `t_max`.
#[derive(Clone, Copy, Debug)]
pub enum Retest<'t> {
    /// The kernel hits exactly when its t is below `t_max` (spheres, cones).
    ByDistance,
    /// A triangle, lane `lane` of `block`, for a1's kernel with the ray in its object's
    /// space. Named where it lies, not copied: a ray offers several hits, and only a
    /// tie or the final answer reads the vertices.
    Triangle(&'t TriangleBlock, usize),
}

/// A candidate hit.
#[derive(Clone, Copy, Debug)]
pub struct Candidate<'t> {
    /// The hit, as a1's `resolve` takes it.
    pub hit: PrimitiveHit,
    /// Position in brute force's scan (see [`crate::primitive::PrimId::order`]).
    pub order: u64,
    retest: Retest<'t>,
}

impl Candidate<'_> {
    /// A hit found without the BVH's leaves (by brute force), whose vertices a1's
    /// resolve reads from the mesh.
    #[must_use]
    pub fn without_vertices(hit: PrimitiveHit) -> Self {
        Self { hit, order: 0, retest: Retest::ByDistance }
    }

    /// The vertices of a triangle's hit, exactly as its leaf tested them.
    #[inline]
    #[must_use]
    pub fn vertices(&self) -> Option<[Vec3; 3]> {
        match self.retest {
            Retest::Triangle(block, lane) => Some(block.triangle(lane)),
            Retest::ByDistance => None,
        }
    }

    /// Whether brute force's test of this primitive with `t_max` hits
    /// (`object_ray(object)`: the query's ray in that object's space).
    fn hits_below(&self, t_max: f32, object_ray: &dyn Fn(u32) -> Ray) -> bool {
        match self.retest {
            Retest::ByDistance => self.hit.t < t_max,
            Retest::Triangle(block, lane) => {
                let ray = TriangleRay::new(&object_ray(self.hit.object));
                triangle::intersect(block.triangle(lane), &ray, t_max).is_some()
            }
        }
    }
}

/// The state of one ray's search: the caller's `t_max`, the closest candidate and
/// those nearly tied with it, the distance beyond which nothing matters, and the
/// ray's counters.
pub struct Search<'a, 't> {
    t_max: f32,
    closest: Option<Candidate<'t>>,
    ties: Vec<Candidate<'t>>,
    cull: f32,
    /// The counters of this ray (its thread's).
    pub stats: &'a mut RayStats,
}

impl<'a, 't> Search<'a, 't> {
    /// A search for hits with 0 < t < `t_max`.
    #[inline]
    #[must_use]
    pub fn new(t_max: f32, stats: &'a mut RayStats) -> Self {
        Self { t_max, closest: None, ties: Vec::new(), cull: band(t_max), stats }
    }

    /// Nodes entered beyond this distance hold nothing that can change the result.
    #[inline(always)]
    #[must_use]
    pub fn cull_distance(&self) -> f32 {
        self.cull
    }

    /// The caller's `t_max` (what an any-hit query tests against).
    #[inline(always)]
    #[must_use]
    pub fn t_max(&self) -> f32 {
        self.t_max
    }

    /// Offers a primitive: `kernel(t_max)` runs its intersection test with the given
    /// bound; `order(hit)` gives its position in brute force's scan; `retest` says
    /// how to run it again. The order and the retest are asked for only when the
    /// kernel hits (most offers miss, and the order is a load the miss never needs);
    /// the order is given the hit, which may already hold what it needs.
    #[inline(always)]
    pub fn offer(
        &mut self,
        order: impl FnOnce(&PrimitiveHit) -> u64,
        retest: Retest<'t>,
        kernel: impl Fn(f32) -> Option<PrimitiveHit>,
    ) {
        let bound = match &self.closest {
            None => band(self.t_max),
            Some(c) => band(c.hit.t).min(band(self.t_max)),
        };
        let Some(hit) = kernel(bound) else { return };
        let candidate = Candidate { hit, order: order(&hit), retest };
        match self.closest {
            Some(c) if c.hit.t <= hit.t => self.ties.push(candidate),
            Some(c) => {
                // A new closest: keep the old one and the ties still in its band.
                let top = band(hit.t);
                self.ties.retain(|x| x.hit.t <= top);
                if c.hit.t <= top {
                    self.ties.push(c);
                }
                self.closest = Some(candidate);
                self.cull = top.min(band(self.t_max));
            }
            None => {
                self.closest = Some(candidate);
                self.cull = band(hit.t).min(band(self.t_max));
            }
        }
    }

    /// The hit brute force would return: the closest candidate, or, among nearly
    /// tied ones, the winner of brute force's loop replayed in scene order
    /// (`object_ray(object)`: the query's ray in that object's space, for a1's kernel;
    /// asked only then). (Taken by reference: a ray's search is not moved or copied,
    /// which on the path of every ray shows; the common case is inlined into the
    /// caller, the rare ties are not.)
    #[inline]
    #[must_use]
    pub fn result(&mut self, object_ray: impl Fn(u32) -> Ray) -> Option<Candidate<'t>> {
        let closest = self.closest?;
        // Alone and clearly below t_max, the closest candidate is the answer.
        if self.ties.is_empty() && band(closest.hit.t) < self.t_max {
            return Some(closest);
        }
        self.winner_among_ties(closest, &object_ray)
    }

    /// [`Search::result`] when other candidates lie within the band of the closest
    /// (or it lies within the band of t_max): brute force's loop, replayed.
    #[inline(never)]
    fn winner_among_ties(&mut self, closest: Candidate<'t>, object_ray: &dyn Fn(u32) -> Ray) -> Option<Candidate<'t>> {
        self.ties.push(closest);
        self.ties.sort_unstable_by_key(|c| c.order);
        let (mut current, mut winner) = (self.t_max, None);
        for c in &self.ties {
            if c.hits_below(current, object_ray) {
                current = c.hit.t;
                winner = Some(*c);
            }
        }
        winner
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use common::ray::Ray;

    /// A sphere-like candidate at `t`, named by its `order` (as its primitive index).
    fn candidate(order: u64, t: f32) -> impl Fn(f32) -> Option<PrimitiveHit> {
        move |t_max| (t < t_max).then_some(PrimitiveHit { t, object: 0, primitive: order as u32, b: Vec3::ZERO })
    }

    /// The winner after offering `(order, t)` pairs in the given sequence.
    fn winner(offers: &[(u64, f32)], t_max: f32) -> Option<u64> {
        let mut stats = RayStats::default();
        let mut s = Search::new(t_max, &mut stats);
        for &(order, t) in offers {
            s.offer(|_| order, Retest::ByDistance, candidate(order, t));
        }
        s.result(|_| unreachable!("no triangle offered")).map(|c| u64::from(c.hit.primitive))
    }

    #[test]
    fn equal_distances_go_to_the_first_in_scene_order_for_spheres() {
        // Offered late-first, as a BVH may: the earlier one (order 1) still wins.
        assert_eq!(winner(&[(5, 2.0), (1, 2.0)], f32::INFINITY), Some(1));
        assert_eq!(winner(&[(1, 2.0), (5, 2.0)], f32::INFINITY), Some(1));
        // Closer wins whatever the order, tied or not.
        assert_eq!(winner(&[(1, 2.0), (5, 2.0), (9, 1.0)], f32::INFINITY), Some(9));
        assert_eq!(winner(&[(9, 1.0), (1, 2.0), (5, 1.0)], f32::INFINITY), Some(5));
        // t_max is respected.
        assert_eq!(winner(&[(1, 1.0)], 1.0), None);
    }

    #[test]
    fn triangle_ties_follow_the_kernel_in_either_order() {
        // Two triangles sharing the edge x = 0.5 of a quad in the plane z = 0, and a
        // ray through that edge: both hit at the same t. Whatever brute force picks,
        // the search must pick it in both offer orders.
        let left = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.5, 1.0, 0.0)];
        let right = [Vec3::new(0.5, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.5, 1.0, 0.0)];
        let ray = Ray::new(Vec3::new(0.5, 0.2, 1.0), -Vec3::Z);
        let tr = TriangleRay::new(&ray);
        let kernel = |p: [Vec3; 3], i: u32| {
            move |t_max: f32| {
                triangle::intersect(p, &tr, t_max).map(|h| PrimitiveHit { t: h.t, object: 0, primitive: i, b: h.b })
            }
        };
        // Brute force: left (0) first with t_max = ∞, then right (1) with t_max = t_left.
        let first = triangle::intersect(left, &tr, f32::INFINITY).unwrap();
        let brute = if triangle::intersect(right, &tr, first.t).is_some() { 1 } else { 0 };
        let mut block = TriangleBlock::EMPTY;
        block.set_triangle(0, left);
        block.set_triangle(1, right);
        for offers in [[0, 1], [1, 0]] {
            let mut stats = RayStats::default();
            let mut s = Search::new(f32::INFINITY, &mut stats);
            for i in offers {
                let p = [left, right][i as usize];
                s.offer(|_| u64::from(i), Retest::Triangle(&block, i as usize), kernel(p, i));
            }
            let winner = s.result(|_| ray).unwrap();
            assert_eq!(winner.hit.primitive, brute, "offered {offers:?}");
            assert_eq!(winner.vertices(), Some([left, right][brute as usize]));
        }
    }
}
