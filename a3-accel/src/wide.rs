//! The 8-wide node layout the traversal uses, and how the binary build is turned into it.
//!
//! A binary BVH tests one box per node, and a ray typically visits 30–60 nodes on
//! the way to its hit. A node with eight children stores their eight boxes
//! *structure-of-arrays*, plane by plane (`lo.x` of children 0–3, of children 4–7,
//! then `hi.x`, …), so the slab test of [`crate::aabb`] runs on four children at once
//! in each of glam's `Vec4` registers (SSE on x86-64), and the tree is about a third
//! as deep as the binary one. Each node is 256 bytes, four cache lines, aligned to
//! 128: x86 cores fetch 64-byte lines in aligned pairs (the L2's adjacent-line
//! prefetcher), so two misses bring the whole node.
//!
//! Why eight and not four: a ray's descent is a chain of dependent loads (a node's
//! test decides which node is read next), and eight children make the chain a third
//! shorter (shadow rays on the bunny: 6.7 nodes a ray instead of 10.0). The second
//! group of four lanes costs more instructions (+4 to +7 % a ray), but they are
//! independent of the first, so the core runs both in the time of one. On the bunny's
//! rays that was 3–15 % more rays a second (`docs/speed.md`).
//!
//! # Collapsing
//!
//! The binary SAH tree is converted top-down: a wide node starts with the two
//! children of a binary node and, while it has fewer than eight, replaces the interior
//! child with the largest surface area (the one a ray is most likely to enter) by its
//! two children. Leaves stay leaves. Unused slots get the inverted box
//! (lo = +∞, hi = −∞), which no ray with a finite origin and direction meets:
//! on every axis it enters at +∞ and leaves at −∞.

use common::glam::BVec4A;
use common::math::{Vec3, Vec4};

use crate::aabb::{Aabb, SlabRay};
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

/// Children a node holds: eight, as two groups of four SIMD lanes.
pub const WIDTH: usize = 8;

/// A node with up to eight children, their boxes stored plane by plane.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(128))]
pub struct Node8 {
    /// `bounds[axis][0][half]` holds `lo[axis]` of children `4·half .. 4·half + 4`,
    /// `bounds[axis][1][half]` their `hi[axis]`.
    pub bounds: [[[Vec4; 2]; 2]; 3],
    /// The children; an unused slot holds [`ChildRef::UNUSED`] behind an inverted box.
    pub children: [ChildRef; WIDTH],
}

/// What the wide slab test needs of a ray: each origin and inverse-direction
/// component splatted over four lanes, and the per-axis choice of near plane.
#[derive(Clone, Copy, Debug)]
pub struct WideRay {
    origin: [Vec4; 3],
    inv_dir: [Vec4; 3],
    inv_dir_far: [Vec4; 3],
    /// Whether each component of 1/d is negative (the box's `hi` plane is then met
    /// first), and the opposite (kept, not derived: deriving it in the traversal
    /// loop cost 12–19 instructions a ray on all but camera rays).
    negative: [bool; 3],
    positive: [bool; 3],
}

impl WideRay {
    /// The four-lane form of a precomputed [`crate::aabb::SlabRay`].
    #[inline]
    #[must_use]
    pub fn new(r: &SlabRay) -> Self {
        let splat = |v: Vec3| [Vec4::splat(v.x), Vec4::splat(v.y), Vec4::splat(v.z)];
        Self {
            origin: splat(r.origin),
            inv_dir: splat(r.inv_dir),
            inv_dir_far: splat(r.inv_dir_far),
            negative: r.negative,
            positive: r.negative.map(|n| !n),
        }
    }

    /// The scalar form again (lane 0 of each splat), for a tree whose root is a leaf
    /// and so is met by [`Aabb::hit`]: a ray keeps one form, not both.
    #[inline]
    #[must_use]
    pub fn slab(&self) -> SlabRay {
        let lane0 = |v: &[Vec4; 3]| Vec3::new(v[0].x, v[1].x, v[2].x);
        SlabRay {
            origin: lane0(&self.origin),
            inv_dir: lane0(&self.inv_dir),
            inv_dir_far: lane0(&self.inv_dir_far),
            negative: self.negative,
        }
    }
}

impl Node8 {
    /// A node whose eight slots are all empty.
    pub const EMPTY: Self =
        Self { bounds: [[[Vec4::INFINITY; 2], [Vec4::NEG_INFINITY; 2]]; 3], children: [ChildRef::UNUSED; WIDTH] };

    /// The slab test of [`crate::aabb::Aabb::hit`] against all eight children at once:
    /// which children are met with 0 ≤ t ≤ `t_max` (lane masks), and their entry
    /// distances (children 0–3, then 4–7).
    ///
    /// NaN safety: `_mm_max_ps(a, b)` returns `b` when either is NaN, so with the
    /// running value as `b` a NaN slab (origin in a face's plane) is dropped.
    #[inline(always)]
    #[must_use]
    pub fn hit(&self, ray: &WideRay, t_max: f32) -> ([BVec4A; 2], [Vec4; 2]) {
        let mut enter = [Vec4::ZERO; 2];
        let mut exit = [Vec4::splat(t_max); 2];
        for axis in 0..3 {
            let near = &self.bounds[axis][usize::from(ray.negative[axis])];
            let far = &self.bounds[axis][usize::from(ray.positive[axis])];
            for half in 0..2 {
                enter[half] = ((near[half] - ray.origin[axis]) * ray.inv_dir[axis]).max(enter[half]);
                exit[half] = ((far[half] - ray.origin[axis]) * ray.inv_dir_far[axis]).min(exit[half]);
            }
        }
        ([enter[0].cmple(exit[0]), enter[1].cmple(exit[1])], enter)
    }

    /// The box of child `slot`.
    #[must_use]
    pub fn child_bounds(&self, slot: usize) -> Aabb {
        let lane = |v: &[Vec4; 2]| v[slot / 4].to_array()[slot % 4];
        let side = |s: usize| Vec3::new(lane(&self.bounds[0][s]), lane(&self.bounds[1][s]), lane(&self.bounds[2][s]));
        Aabb { lo: side(0), hi: side(1) }
    }

    /// Puts child `slot`, with box `b`.
    pub fn set_child(&mut self, slot: usize, b: &Aabb, child: ChildRef) {
        for axis in 0..3 {
            for (side, value) in [b.lo[axis], b.hi[axis]].into_iter().enumerate() {
                let mut lanes = self.bounds[axis][side][slot / 4].to_array();
                lanes[slot % 4] = value;
                self.bounds[axis][side][slot / 4] = Vec4::from_array(lanes);
            }
        }
        self.children[slot] = child;
    }
}

/// The wide form of a binary tree: its nodes (depth-first, root first) and the
/// reference to the root (a leaf when the whole tree is one leaf).
#[must_use]
pub fn collapse(tree: &BinaryTree) -> (Vec<Node8>, ChildRef) {
    let mut nodes = Vec::with_capacity(tree.nodes.len() / 7 + 1);
    let root = match tree.nodes.first().map(|n| n.kind) {
        None => ChildRef::default(),
        Some(NodeKind::Leaf { first, count }) => ChildRef { index: first, count },
        Some(NodeKind::Interior { .. }) => ChildRef { index: convert(tree, 0, &mut nodes), count: 0 },
    };
    (nodes, root)
}

/// Converts binary interior node `i` and everything below it; returns its index.
fn convert(tree: &BinaryTree, i: usize, nodes: &mut Vec<Node8>) -> u32 {
    let mut members: Vec<usize> = Vec::with_capacity(WIDTH);
    if let Some((a, b)) = tree.children(i) {
        members.extend([a, b]);
    }
    while members.len() < WIDTH {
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
    nodes.push(Node8::EMPTY);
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
            for slot in 0..WIDTH {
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
    fn the_scalar_form_comes_back_unchanged() {
        for d in [Vec3::new(0.3, -0.2, 1.0), Vec3::new(-0.0, 0.0, -1.0), Vec3::new(-1e-30, 2.0, 0.0)] {
            let s = SlabRay::new(&Ray::new(Vec3::new(1.0, -2.0, 3.5), d));
            let back = WideRay::new(&s).slab();
            let bits = |v: Vec3| v.to_array().map(f32::to_bits);
            assert_eq!(bits(back.origin), bits(s.origin));
            assert_eq!(bits(back.inv_dir), bits(s.inv_dir), "{d:?}");
            assert_eq!(bits(back.inv_dir_far), bits(s.inv_dir_far));
            assert_eq!(back.negative, s.negative, "{d:?}");
        }
    }

    #[test]
    fn wide_test_agrees_with_the_scalar_test_and_skips_empty_slots() {
        let mut node = Node8::EMPTY;
        let boxes = [
            Aabb::new(Vec3::ZERO, Vec3::ONE),
            Aabb::new(Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 1.0, 0.0)),
            Aabb::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(1.0, 1.0, 6.0)),
        ];
        // In both halves of the node, the others empty.
        let slots = [0, 5, 7];
        for (i, b) in boxes.iter().enumerate() {
            node.set_child(slots[i], b, ChildRef { index: i as u32, count: 1 });
        }
        let dirs = [Vec3::Z, Vec3::new(-0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 0.5), Vec3::new(0.3, -0.2, 1.0), -Vec3::X];
        for o in
            [Vec3::new(0.5, 0.5, -3.0), Vec3::new(0.0, 0.5, -3.0), Vec3::new(2.5, 0.5, 0.0), Vec3::new(4.0, 0.5, 5.5)]
        {
            for d in dirs {
                let s = SlabRay::new(&Ray::new(o, d));
                let (met, t) = node.hit(&WideRay::new(&s), f32::INFINITY);
                let met = met[0].bitmask() | met[1].bitmask() << 4;
                assert_eq!(met & !0b1010_0001, 0, "the empty slots are never hit");
                for (i, b) in boxes.iter().enumerate() {
                    let (slot, scalar) = (slots[i], b.hit(&s, f32::INFINITY));
                    assert_eq!(met >> slot & 1 == 1, scalar.is_some(), "{o:?} {d:?} box {i}");
                    if let Some(t_enter) = scalar {
                        assert_eq!(t[slot / 4].to_array()[slot % 4], t_enter);
                    }
                }
            }
        }
    }
}
