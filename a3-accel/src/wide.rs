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
//! The binary SAH tree's leaves stay leaves; which of its interior nodes become wide
//! nodes, and which are flattened into the slots of the wide node above them, is
//! chosen by the surface area heuristic so that a ray visits the fewest wide nodes
//! (a small dynamic programme over the binary tree, `Plan`): six children of eight
//! on average on the bunny, where opening the widest child until there were eight
//! left 4.5. Unused slots get the inverted box (lo = +∞, hi = −∞), which no ray with a
//! finite origin and direction meets: on every axis it enters at +∞ and leaves at −∞.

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
        Some(NodeKind::Interior { .. }) => {
            let plan = Plan::new(tree);
            ChildRef { index: plan.convert(tree, 0, &mut nodes), count: 0 }
        }
    };
    (nodes, root)
}

/// How each binary subtree is spread over the slots of wide nodes so that a ray
/// visits the fewest wide nodes, by the surface area heuristic (Ylitie, Karras and
/// Laine, "Efficient incoherent ray traversal on GPUs through compressed wide BVHs",
/// 2017, section 4.1). The binary tree's leaves are kept as they are, so every leaf
/// costs the same however the nodes above it are grouped, and what is left to choose
/// is which binary nodes become wide nodes: a random ray that meets the root meets
/// node `n` with probability A(n)/A(root), so the expected number of wide nodes it
/// visits is the sum of their areas over A(root). The least sum, `C(n, i)` for the
/// subtree of `n` given at most `i` slots of its parent, is
///
/// ```text
/// C(leaf, i) = 0                                    a leaf takes one slot
/// C(n, 1)    = A(n) + D(n, 8)                       n a wide node of its own
/// C(n, i)    = min(C(n, i − 1), D(n, i))            n spread over ≤ i slots (i ≥ 2)
/// D(n, j)    = min over 0 < k < j of C(left, k) + C(right, j − k)
/// ```
///
/// and a wide node made from binary node `n` holds the ≤ 8 subtrees of `D(n, 8)`'s
/// choice. The greedy collapse it replaced (open the widest child until there are
/// eight) left the nodes half empty at the bottom of the tree, where a subtree of,
/// say, ten leaves became one full node and sparse ones under it: 4.5 children of 8
/// on the bunny and 4.1 on the 1.1M-triangle bunny, 6.0 with this.
struct Plan {
    /// `cost[n][i − 1]` = C(n, i).
    cost: Vec<[f32; WIDTH]>,
    /// `split[n][i − 1]` for i ≥ 2: the k of D(n, i), or 0 where C(n, i) = C(n, i − 1)
    /// (fewer slots are as cheap); `split[n][0]`: the k of D(n, 8), for n's own node.
    split: Vec<[u8; WIDTH]>,
}

impl Plan {
    /// The costs of every subtree, children before parents (the array is depth-first).
    fn new(tree: &BinaryTree) -> Self {
        let n = tree.nodes.len();
        let mut plan = Self { cost: vec![[0.0; WIDTH]; n], split: vec![[0; WIDTH]; n] };
        for i in (0..n).rev() {
            let Some((left, right)) = tree.children(i) else { continue }; // a leaf: all 0
            // D(n, j) for j = 2..=8, and its best k.
            let mut spread = [(f32::INFINITY, 1u8); WIDTH];
            for j in 2..=WIDTH {
                for k in 1..j {
                    let c = plan.cost[left][k - 1] + plan.cost[right][j - k - 1];
                    if c < spread[j - 1].0 {
                        spread[j - 1] = (c, k as u8);
                    }
                }
            }
            let (cost, split) = (&mut plan.cost[i], &mut plan.split[i]);
            cost[0] = tree.nodes[i].bounds.surface_area() + spread[WIDTH - 1].0;
            split[0] = spread[WIDTH - 1].1;
            for j in 2..=WIDTH {
                let (c, k) = spread[j - 1];
                // Fewer slots win ties (and NaN costs, from infinite boxes, keep the spread).
                (cost[j - 1], split[j - 1]) = if cost[j - 2] <= c { (cost[j - 2], 0) } else { (c, k) };
            }
        }
        plan
    }

    /// The subtrees that take the `slots` (≥ 1) given to binary node `n`, in
    /// depth-first order.
    fn members(&self, tree: &BinaryTree, n: usize, slots: usize, out: &mut Vec<usize>) {
        let Some((left, right)) = tree.children(n) else { return out.push(n) };
        if slots == 1 {
            return out.push(n); // a wide node of its own
        }
        match self.split[n][slots - 1] {
            0 => self.members(tree, n, slots - 1, out),
            k => {
                self.members(tree, left, usize::from(k), out);
                self.members(tree, right, slots - usize::from(k), out);
            }
        }
    }

    /// Converts binary interior node `i` and everything below it into wide nodes;
    /// returns the index of its own.
    fn convert(&self, tree: &BinaryTree, i: usize, nodes: &mut Vec<Node8>) -> u32 {
        let mut members = Vec::with_capacity(WIDTH);
        if let Some((left, right)) = tree.children(i) {
            let k = usize::from(self.split[i][0]); // 1 to 7, by construction
            self.members(tree, left, k, &mut members);
            self.members(tree, right, WIDTH - k, &mut members);
        }
        let index = nodes.len();
        nodes.push(Node8::EMPTY);
        for (slot, &m) in members.iter().enumerate() {
            let child = match tree.nodes[m].kind {
                NodeKind::Leaf { first, count } => ChildRef { index: first, count },
                NodeKind::Interior { .. } => ChildRef { index: self.convert(tree, m, nodes), count: 0 },
            };
            nodes[index].set_child(slot, &tree.nodes[m].bounds, child);
        }
        index as u32
    }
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

    /// The sum of the surface areas of the wide nodes (each the union of its children).
    fn wide_area(nodes: &[Node8]) -> f64 {
        let used = |n: &Node8| (0..WIDTH).filter(|&s| n.children[s] != ChildRef::UNUSED).collect::<Vec<_>>();
        let union = |n: &Node8| used(n).into_iter().fold(Aabb::EMPTY, |b, s| b.union(n.child_bounds(s)));
        nodes.iter().map(|n| f64::from(union(n).surface_area())).sum()
    }

    /// Every cut of the subtree of `n` (a set of its nodes that every leaf below `n`
    /// has exactly one of above it or at it) with at most `limit` nodes.
    fn cuts(tree: &BinaryTree, n: usize, limit: usize) -> Vec<Vec<usize>> {
        let mut all = vec![vec![n]];
        if let Some((a, b)) = tree.children(n) {
            all.extend(cuts_below(tree, a, b, limit));
        }
        all
    }

    /// Every cut of the subtrees of `a` and `b` together, with at most `limit` nodes.
    fn cuts_below(tree: &BinaryTree, a: usize, b: usize, limit: usize) -> Vec<Vec<usize>> {
        let (left, right) = (cuts(tree, a, limit - 1), cuts(tree, b, limit - 1));
        let mut all = Vec::new();
        for l in &left {
            for r in right.iter().filter(|r| l.len() + r.len() <= limit) {
                all.push([l.as_slice(), r.as_slice()].concat());
            }
        }
        all
    }

    /// The least sum of wide-node areas for the subtree of interior node `w` as a wide
    /// node, found without the slot counts of [`Plan`]: its children are one of the
    /// cuts below it of at most eight nodes, and each interior one is a wide node again.
    fn least_area_by_trying_all(tree: &BinaryTree, w: usize, known: &mut [Option<f64>]) -> f64 {
        let Some((a, b)) = tree.children(w) else { return 0.0 };
        if let Some(area) = known[w] {
            return area;
        }
        let mut below = f64::INFINITY;
        for cut in cuts_below(tree, a, b, WIDTH) {
            let cost = cut.into_iter().map(|m| least_area_by_trying_all(tree, m, known)).sum();
            below = below.min(cost);
        }
        let area = f64::from(tree.nodes[w].bounds.surface_area()) + below;
        known[w] = Some(area);
        area
    }

    /// The collapse is the least-area grouping: on random trees of up to 80 leaves, in
    /// clusters and spread out, its nodes' areas add up to the least sum found by
    /// trying every cut of eight or fewer nodes under every node.
    #[test]
    fn collapse_groups_nodes_with_the_least_area() {
        let mut rng = crate::test_rng::Rng(0x5eed_1234_abcd_0042);
        let mut deep = 0;
        for case in 0..120 {
            let n = 6 + case % 75;
            let clusters: Vec<Vec3> = (0..1 + case % 5).map(|_| rng.vec(8.0)).collect();
            let bounds: Vec<Aabb> = (0..n)
                .map(|i| {
                    let p = clusters[i % clusters.len()] + rng.vec(1.0 + (case % 3) as f32);
                    Aabb::new(p, p + rng.vec(1.0).abs() + Vec3::splat(0.01))
                })
                .collect();
            let tree = build(&bounds, 1);
            let (nodes, _) = collapse(&tree);
            let least = least_area_by_trying_all(&tree, 0, &mut vec![None; tree.nodes.len()]);
            let ours = wide_area(&nodes);
            assert!((ours - least).abs() <= 1e-5 * least, "case {case}: {ours} against the least {least}");
            deep += usize::from(nodes.len() > 2);
        }
        // Enough trees of several levels of wide nodes, so that the grouping was a choice.
        assert!(deep > 60, "{deep} of 120 trees needed more than two nodes");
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
