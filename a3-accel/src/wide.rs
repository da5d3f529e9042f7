//! The 4-wide node layout the traversal uses, and how the binary build is turned into it.
//!
//! A binary BVH tests one box per node, and a ray typically visits 30–60 nodes on
//! the way to its hit. A node with four children stores their four boxes
//! *structure-of-arrays*, one SIMD register per plane (`lo.x` of the four children,
//! then `hi.x`, …), so the slab test of [`crate::aabb`] runs on all four at once with
//! glam's `Vec4` (SSE on x86-64) and the tree is about half as deep. Each node is 128
//! bytes, two cache lines, aligned to 128: x86 cores fetch 64-byte lines in aligned
//! pairs (the L2's adjacent-line prefetcher), so one miss brings the whole node. On
//! incoherent rays through a 1.1M-triangle mesh that gained 6–10 % over 64-byte
//! alignment, where half the nodes straddled two pairs.
//!
//! # Collapsing
//!
//! The binary SAH tree is converted top-down: a wide node starts with the two
//! children of a binary node and, while it has fewer than four, replaces the interior
//! child with the largest surface area (the one a ray is most likely to enter) by its
//! two children. Leaves stay leaves. Unused slots get the inverted box
//! (lo = +∞, hi = −∞), which no ray with a finite origin and direction meets:
//! on every axis it enters at +∞ and leaves at −∞.

use common::glam::BVec4A;
use common::math::{Vec3, Vec4};

use crate::aabb::Aabb;
use crate::build::{BinaryTree, NodeKind};

/// A reference to a child: a wide node, or a leaf's run of primitives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ChildRef {
    /// A node index when `count` is 0, otherwise the first primitive of a leaf.
    pub index: u32,
    /// Primitives in the leaf; 0 for an interior node.
    pub count: u32,
}

impl ChildRef {
    /// What an unused child slot holds: node 0, which is the root and so no node's
    /// child (the slot's inverted box keeps finite rays out of it).
    pub const UNUSED: Self = Self { index: 0, count: 0 };

    /// Whether this is a leaf.
    #[inline]
    #[must_use]
    pub fn is_leaf(self) -> bool {
        self.count > 0
    }
}

/// A node with up to four children, their boxes stored plane by plane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(128))]
pub struct Node4 {
    /// `bounds[axis][0]` holds the four children's `lo[axis]`, `bounds[axis][1]` their `hi[axis]`.
    pub bounds: [[Vec4; 2]; 3],
    /// The children; an unused slot holds [`ChildRef::UNUSED`] behind an inverted box.
    pub children: [ChildRef; 4],
}

/// What the wide slab test needs of a ray: each origin and inverse-direction
/// component splatted over four lanes, and the per-axis choice of near plane.
#[derive(Clone, Copy, Debug)]
pub struct WideRay {
    origin: [Vec4; 3],
    inv_dir: [Vec4; 3],
    inv_dir_far: [Vec4; 3],
    negative: [bool; 3],
    positive: [bool; 3],
}

impl WideRay {
    /// The four-lane form of a precomputed [`crate::aabb::SlabRay`].
    #[inline]
    #[must_use]
    pub fn new(r: &crate::aabb::SlabRay) -> Self {
        let splat = |v: Vec3| [Vec4::splat(v.x), Vec4::splat(v.y), Vec4::splat(v.z)];
        Self {
            origin: splat(r.origin),
            inv_dir: splat(r.inv_dir),
            inv_dir_far: splat(r.inv_dir_far),
            negative: r.negative,
            positive: r.negative.map(|n| !n),
        }
    }
}

impl Node4 {
    /// A node whose four slots are all empty.
    const EMPTY: Self = Self { bounds: [[Vec4::INFINITY, Vec4::NEG_INFINITY]; 3], children: [ChildRef::UNUSED; 4] };

    /// The slab test of [`crate::aabb::Aabb::hit`] against all four children at once:
    /// which children are met with 0 ≤ t ≤ `t_max` (a lane mask), and their entry distances.
    ///
    /// NaN safety: `_mm_max_ps(a, b)` returns `b` when either is NaN, so with the
    /// running value as `b` a NaN slab (origin in a face's plane) is dropped.
    #[inline(always)]
    #[must_use]
    pub fn hit(&self, ray: &WideRay, t_max: f32) -> (BVec4A, Vec4) {
        let mut enter = Vec4::ZERO;
        let mut exit = Vec4::splat(t_max);
        for axis in 0..3 {
            let near = self.bounds[axis][usize::from(ray.negative[axis])];
            let far = self.bounds[axis][usize::from(ray.positive[axis])];
            enter = ((near - ray.origin[axis]) * ray.inv_dir[axis]).max(enter);
            exit = ((far - ray.origin[axis]) * ray.inv_dir_far[axis]).min(exit);
        }
        (enter.cmple(exit), enter)
    }

    /// The box of child `slot`.
    #[must_use]
    pub fn child_bounds(&self, slot: usize) -> Aabb {
        let lane = |v: Vec4| v.to_array()[slot];
        Aabb {
            lo: Vec3::new(lane(self.bounds[0][0]), lane(self.bounds[1][0]), lane(self.bounds[2][0])),
            hi: Vec3::new(lane(self.bounds[0][1]), lane(self.bounds[1][1]), lane(self.bounds[2][1])),
        }
    }

    fn set_child(&mut self, slot: usize, b: &Aabb, child: ChildRef) {
        for axis in 0..3 {
            let mut lo = self.bounds[axis][0].to_array();
            let mut hi = self.bounds[axis][1].to_array();
            lo[slot] = b.lo[axis];
            hi[slot] = b.hi[axis];
            self.bounds[axis] = [Vec4::from_array(lo), Vec4::from_array(hi)];
        }
        self.children[slot] = child;
    }
}

/// The wide form of a binary tree: its nodes (depth-first, root first) and the
/// reference to the root (a leaf when the whole tree is one leaf).
#[must_use]
pub fn collapse(tree: &BinaryTree) -> (Vec<Node4>, ChildRef) {
    let mut nodes = Vec::with_capacity(tree.nodes.len() / 3 + 1);
    let root = match tree.nodes.first().map(|n| n.kind) {
        None => ChildRef::default(),
        Some(NodeKind::Leaf { first, count }) => ChildRef { index: first, count },
        Some(NodeKind::Interior { .. }) => ChildRef { index: convert(tree, 0, &mut nodes), count: 0 },
    };
    (nodes, root)
}

/// Converts binary interior node `i` and everything below it; returns its index.
fn convert(tree: &BinaryTree, i: usize, nodes: &mut Vec<Node4>) -> u32 {
    let mut members: Vec<usize> = Vec::with_capacity(4);
    if let Some((a, b)) = tree.children(i) {
        members.extend([a, b]);
    }
    while members.len() < 4 {
        // Open the interior member with the largest surface area.
        let widest = (0..members.len()).filter(|&slot| tree.children(members[slot]).is_some()).max_by(|&a, &b| {
            let area = |slot: usize| tree.nodes[members[slot]].bounds.surface_area();
            area(a).total_cmp(&area(b))
        });
        let Some(slot) = widest else { break };
        let Some((a, b)) = tree.children(members[slot]) else { break };
        members[slot] = a;
        members.insert(slot + 1, b);
    }
    let index = nodes.len();
    nodes.push(Node4::EMPTY);
    for (slot, &m) in members.iter().enumerate() {
        let child = match tree.nodes[m].kind {
            NodeKind::Leaf { first, count } => ChildRef { index: first, count },
            NodeKind::Interior { .. } => ChildRef { index: convert(tree, m, nodes), count: 0 },
        };
        nodes[index].set_child(slot, &tree.nodes[m].bounds, child);
    }
    index as u32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aabb::SlabRay;
    use crate::build::build;
    use common::ray::Ray;

    #[test]
    fn collapsed_tree_keeps_every_leaf_and_box() {
        let bounds: Vec<Aabb> = (0..500)
            .map(|i| {
                let p = Vec3::new((i * 37 % 101) as f32, (i * 61 % 89) as f32, (i % 7) as f32);
                Aabb::new(p, p + Vec3::ONE)
            })
            .collect();
        let tree = build(&bounds, 2);
        let (nodes, root) = collapse(&tree);
        assert!(nodes.len() < tree.nodes.len() / 2);
        // Walk the wide tree: every primitive once, every child box inside its node's.
        let mut seen = vec![0; bounds.len()];
        let mut stack = vec![(root, Aabb { lo: Vec3::NEG_INFINITY, hi: Vec3::INFINITY })];
        while let Some((c, outer)) = stack.pop() {
            if c.is_leaf() {
                for &p in &tree.order[c.index as usize..(c.index + c.count) as usize] {
                    seen[p as usize] += 1;
                    assert_eq!(outer.union(bounds[p as usize]), outer);
                }
                continue;
            }
            let n = &nodes[c.index as usize];
            for slot in 0..4 {
                let b = n.child_bounds(slot);
                if !b.is_empty() {
                    assert_eq!(outer.union(b), outer);
                    stack.push((n.children[slot], b));
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
    }

    #[test]
    fn wide_test_agrees_with_the_scalar_test_and_skips_empty_slots() {
        let mut node = Node4::EMPTY;
        let boxes = [
            Aabb::new(Vec3::ZERO, Vec3::ONE),
            Aabb::new(Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 0.0)),
            Aabb::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(1.0, 1.0, 6.0)),
        ];
        for (i, b) in boxes.iter().enumerate() {
            node.set_child(i, b, ChildRef { index: i as u32, count: 1 });
        }
        let dirs = [Vec3::Z, Vec3::new(-0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.5), Vec3::new(0.3, -0.2, 1.0), -Vec3::X];
        for o in
            [Vec3::new(0.5, 0.5, -3.0), Vec3::new(0.0, 0.5, -3.0), Vec3::new(2.5, 0.5, 0.0), Vec3::new(4.0, 0.5, 5.5)]
        {
            for d in dirs {
                let s = SlabRay::new(&Ray::new(o, d));
                let (met, t) = node.hit(&WideRay::new(&s), f32::INFINITY);
                let mask = met.bitmask();
                assert_eq!(mask & 0b1000, 0, "the empty slot is never hit");
                for (i, b) in boxes.iter().enumerate() {
                    let scalar = b.hit(&s, f32::INFINITY);
                    assert_eq!(mask >> i & 1 == 1, scalar.is_some(), "{o:?} {d:?} box {i}");
                    if let Some(t_enter) = scalar {
                        assert_eq!(t.to_array()[i], t_enter);
                    }
                }
            }
        }
    }
}
