//! Building a BVH: top-down binned SAH splits, in parallel for big subtrees.
//!
//! # The surface area heuristic
//!
//! A node is split by a plane into two children. Which plane? The one that makes the
//! expected cost of a ray that reaches the node smallest. For a convex box B inside
//! a convex box P, a random ray that hits P hits B with probability
//! `SA(B) / SA(P)` (SA = surface area), so the expected cost of splitting P into a
//! left part L with N_L primitives and a right part R with N_R is
//!
//! ```text
//! C_split = C_trav + (SA(L)·N_L + SA(R)·N_R) / SA(P) · C_isect
//! C_leaf  = N · C_isect
//! ```
//!
//! with C_trav the cost of visiting a node and C_isect that of one primitive test
//! (we use C_isect = 1, C_trav = [`TRAVERSAL_COST`]). The SAH assumes the children
//! are leaves, a greedy approximation that works very well in practice.
//!
//! # Binning
//!
//! Trying every primitive as a split position costs O(N log N) per node. Binning
//! (Wald, "On fast construction of SAH-based BVHs", 2007) instead drops the
//! primitives' centroids into [`BINS`] equal slots along an axis, keeps a box and a
//! count per slot, and evaluates only the `BINS − 1` planes between slots with two
//! sweeps (prefix unions from the left and from the right): O(N) per node. We do
//! this on all three axes and take the cheapest plane.
//!
//! # When to stop
//!
//! A node with at most `leaf_size` primitives becomes a leaf when that is no more
//! expensive than its best split; a node with more is always split, so no leaf holds
//! more than `leaf_size` primitives. If all centroids coincide, the primitives are
//! split by index. Past depth [`SAH_DEPTH`] splits are at the median centroid, which
//! halves the count at every level, so the tree is never deeper than [`MAX_DEPTH`]
//! and traversal can use a fixed-size stack.
//!
//! # Parallelism
//!
//! The two halves of a split are independent, so big ones (more than
//! [`PARALLEL_MIN`] primitives) are built with `rayon::join`. Each half returns its
//! nodes as its own depth-first array in which an interior node names its second
//! child by *distance* (the first child follows it directly): the two arrays are then
//! simply appended, with no index fix-up.

use common::math::Vec3;

use crate::aabb::Aabb;

/// Number of bins per axis.
pub const BINS: usize = 16;

/// Cost of visiting a node, relative to one primitive test. A wide node tests its
/// boxes and a leaf its triangles four at a time in SIMD lanes, so primitives are
/// cheap next to nodes; 2 was the fastest of 0.5, 1, 2 and 3 on the bunny with
/// 4-wide nodes (`examples/throughput.rs`), with half the nodes of 0.5.
pub const TRAVERSAL_COST: f32 = 2.0;

/// Depth below which splits follow the SAH; deeper ones split at the median.
pub const SAH_DEPTH: usize = 32;

/// No binary node is deeper than this (the root has depth 0).
pub const MAX_DEPTH: usize = 64;

/// Subtrees with more primitives than this are built on two threads.
pub const PARALLEL_MIN: usize = 4096;

/// A node of the binary tree the build produces (depth-first order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BinaryNode {
    /// Bounds of everything below.
    pub bounds: Aabb,
    /// Leaf or interior.
    pub kind: NodeKind,
}

/// What a [`BinaryNode`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// Primitives `first .. first + count` of the build order.
    Leaf {
        /// First primitive (index into [`BinaryTree::order`]).
        first: u32,
        /// How many.
        count: u32,
    },
    /// Two children: the first directly after this node, the second `second` nodes after it.
    Interior {
        /// Distance from this node to its second child.
        second: u32,
    },
}

/// The result of a build: nodes, and the primitives in leaf order.
#[derive(Clone, Debug, Default)]
pub struct BinaryTree {
    /// Depth-first; node 0 is the root (none when there are no primitives).
    pub nodes: Vec<BinaryNode>,
    /// `order[i]` is the input index of the i-th primitive in leaf order.
    pub order: Vec<u32>,
}

impl BinaryTree {
    /// The children of interior node `i`, or `None` for a leaf.
    #[must_use]
    pub fn children(&self, i: usize) -> Option<(usize, usize)> {
        match self.nodes[i].kind {
            NodeKind::Interior { second } => Some((i + 1, i + second as usize)),
            NodeKind::Leaf { .. } => None,
        }
    }
}

/// One primitive as the build sees it.
#[derive(Clone, Copy, Debug)]
struct Item {
    bounds: Aabb,
    centroid: Vec3,
    index: u32,
}

/// Builds the tree over primitives with the given `bounds`; leaves hold at most
/// `leaf_size` (≥ 1) primitives.
#[must_use]
pub fn build(bounds: &[Aabb], leaf_size: usize) -> BinaryTree {
    let mut items: Vec<Item> = bounds
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let c = b.centroid();
            // An infinite box has no meaningful centre; any finite one sorts it somewhere.
            Item { bounds: *b, centroid: if c.is_finite() { c } else { Vec3::ZERO }, index: i as u32 }
        })
        .collect();
    if items.is_empty() {
        return BinaryTree::default();
    }
    let nodes = build_range(&mut items, 0, 0, leaf_size.max(1));
    BinaryTree { nodes, order: items.iter().map(|it| it.index).collect() }
}

/// Builds the subtree over `items`, which start at position `first` of the final
/// leaf order; reorders `items` into leaf order.
fn build_range(items: &mut [Item], first: u32, depth: usize, leaf_size: usize) -> Vec<BinaryNode> {
    let n = items.len();
    let bounds = items.iter().fold(Aabb::EMPTY, |b, it| b.union(it.bounds));
    let leaf = || vec![BinaryNode { bounds, kind: NodeKind::Leaf { first, count: n as u32 } }];
    if n == 1 || depth >= MAX_DEPTH {
        return leaf();
    }
    let centroids = items.iter().fold(Aabb::EMPTY, |b, it| b.with_point(it.centroid));
    let mid = if depth >= SAH_DEPTH {
        if n <= leaf_size {
            return leaf();
        }
        median_split(items, centroids)
    } else {
        match best_sah_split(items, &bounds, &centroids) {
            // All centroids in one point: nothing to sort by.
            None if n <= leaf_size => return leaf(),
            None => n / 2,
            Some(split) => {
                if n <= leaf_size && block_cost(n as u32) <= split.cost {
                    return leaf();
                }
                let m = partition(items, |it| bin_of(it.centroid, &centroids, split.axis) <= split.bin);
                if m == 0 || m == n { median_split(items, centroids) } else { m }
            }
        }
    };
    let (left, right) = items.split_at_mut(mid);
    let second_first = first + mid as u32;
    let (l, r) = if n > PARALLEL_MIN {
        rayon::join(
            || build_range(left, first, depth + 1, leaf_size),
            || build_range(right, second_first, depth + 1, leaf_size),
        )
    } else {
        (build_range(left, first, depth + 1, leaf_size), build_range(right, second_first, depth + 1, leaf_size))
    };
    let mut nodes = Vec::with_capacity(1 + l.len() + r.len());
    nodes.push(BinaryNode { bounds, kind: NodeKind::Interior { second: 1 + l.len() as u32 } });
    nodes.extend(l);
    nodes.extend(r);
    nodes
}

/// The cost of testing `n` primitives, as the leaves test them: four at a time
/// (see [`crate::triangle4`]), so 1 to 4 primitives cost the same as 4. Counting
/// whole blocks makes the SAH prefer leaves that fill their blocks, which saves
/// both tests and the memory of padded lanes.
#[inline]
fn block_cost(n: u32) -> f32 {
    (n.div_ceil(4) * 4) as f32
}

/// The cheapest binned split plane.
#[derive(Clone, Copy, Debug)]
struct Split {
    axis: usize,
    /// Items in bins `0..=bin` go left.
    bin: usize,
    /// C_split of the plane (with C_isect = 1).
    cost: f32,
}

/// The bin (0..BINS) of centroid `c` along `axis` of the centroid bounds.
#[inline]
fn bin_of(c: Vec3, centroids: &Aabb, axis: usize) -> usize {
    let extent = centroids.hi[axis] - centroids.lo[axis];
    let k = ((c[axis] - centroids.lo[axis]) / extent * BINS as f32) as usize;
    k.min(BINS - 1)
}

/// Evaluates the SAH at the `BINS − 1` planes of each axis whose centroids spread.
fn best_sah_split(items: &[Item], bounds: &Aabb, centroids: &Aabb) -> Option<Split> {
    // assignment: begin the binned surface-area-heuristic split
    let parent_area = bounds.surface_area();
    let mut best: Option<Split> = None;
    for axis in 0..3 {
        let extent = centroids.hi[axis] - centroids.lo[axis];
        let spread = extent.is_finite() && extent > 0.0;
        if !spread {
            continue;
        }
        // Fill the bins.
        let mut boxes = [Aabb::EMPTY; BINS];
        let mut counts = [0u32; BINS];
        for it in items {
            let k = bin_of(it.centroid, centroids, axis);
            boxes[k] = boxes[k].union(it.bounds);
            counts[k] += 1;
        }
        // Sweep from the right: area·count of everything right of each plane.
        let mut right_cost = [0.0f32; BINS];
        let (mut b, mut c) = (Aabb::EMPTY, 0u32);
        for k in (1..BINS).rev() {
            b = b.union(boxes[k]);
            c += counts[k];
            right_cost[k] = b.surface_area() * block_cost(c);
        }
        // Sweep from the left, combining.
        let (mut b, mut c) = (Aabb::EMPTY, 0u32);
        for k in 0..BINS - 1 {
            b = b.union(boxes[k]);
            c += counts[k];
            if c == 0 || c as usize == items.len() {
                continue;
            }
            let sah = b.surface_area() * block_cost(c) + right_cost[k + 1];
            // A flat or infinite parent has no useful area ratio: count primitives.
            let cost = if parent_area > 0.0 && parent_area.is_finite() {
                TRAVERSAL_COST + sah / parent_area
            } else {
                TRAVERSAL_COST + c.max(items.len() as u32 - c) as f32
            };
            if best.is_none_or(|s| cost < s.cost) {
                best = Some(Split { axis, bin: k, cost });
            }
        }
    }
    best
    // assignment: end
}

/// Splits at the median centroid along the widest axis of the centroid bounds.
fn median_split(items: &mut [Item], centroids: Aabb) -> usize {
    let e = centroids.extent();
    let axis = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let mid = items.len() / 2;
    items.select_nth_unstable_by(mid, |a, b| a.centroid[axis].total_cmp(&b.centroid[axis]));
    mid
}

/// Moves the items for which `left` holds to the front; returns how many there are.
fn partition(items: &mut [Item], left: impl Fn(&Item) -> bool) -> usize {
    let mut m = 0;
    for i in 0..items.len() {
        if left(&items[i]) {
            items.swap(i, m);
            m += 1;
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn boxes(n: usize, f: impl Fn(usize) -> Vec3) -> Vec<Aabb> {
        (0..n).map(|i| Aabb::new(f(i), f(i) + Vec3::splat(0.5))).collect()
    }

    /// Checks the invariants: every primitive in exactly one leaf, leaf sizes, child
    /// bounds inside parent bounds, depth.
    fn check(tree: &BinaryTree, bounds: &[Aabb], leaf_size: usize) {
        let mut seen = vec![0; bounds.len()];
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, depth)) = stack.pop() {
            assert!(depth <= MAX_DEPTH);
            let node = tree.nodes[i];
            match node.kind {
                NodeKind::Leaf { first, count } => {
                    assert!(count as usize <= leaf_size && count > 0);
                    for &p in &tree.order[first as usize..(first + count) as usize] {
                        seen[p as usize] += 1;
                        assert_eq!(node.bounds.union(bounds[p as usize]), node.bounds);
                    }
                }
                NodeKind::Interior { .. } => {
                    let (a, b) = tree.children(i).unwrap();
                    for c in [a, b] {
                        assert_eq!(node.bounds.union(tree.nodes[c].bounds), node.bounds);
                        stack.push((c, depth + 1));
                    }
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1));
    }

    #[test]
    fn builds_valid_trees_for_many_shapes_of_input() {
        let spread = boxes(10_000, |i| Vec3::new((i * 7919 % 1000) as f32, (i * 104_729 % 997) as f32, i as f32));
        let line = boxes(1000, |i| Vec3::new(i as f32, 0.0, 0.0));
        let same = boxes(100, |_| Vec3::ONE);
        let exponential = boxes(200, |i| Vec3::splat(1.5f32.powi(i as i32 % 120)));
        for input in [&spread, &line, &same, &exponential] {
            for leaf in [1, 4, 16] {
                check(&build(input, leaf), input, leaf);
            }
        }
        assert!(build(&[], 4).nodes.is_empty());
    }

    #[test]
    fn small_inputs_make_one_leaf_and_spread_ones_split_by_sah() {
        // Four boxes in one place: one leaf.
        let same = boxes(4, |_| Vec3::ONE);
        assert_eq!(build(&same, 4).nodes.len(), 1);
        // Four apart: split, and the 8-wide layout makes that a single node.
        let apart = boxes(4, |i| Vec3::splat(i as f32 * 10.0));
        let tree = build(&apart, 4);
        assert!(tree.nodes.len() > 1);
        assert_eq!(crate::wide::collapse(&tree).0.len(), 1);
        // Two far clusters: the root splits between them.
        let clusters = boxes(64, |i| Vec3::new(if i < 32 { 0.0 } else { 1000.0 }, i as f32 * 0.01, 0.0));
        let t = build(&clusters, 4);
        let (a, b) = t.children(0).unwrap();
        assert!(t.nodes[a].bounds.hi.x < 1.0 && t.nodes[b].bounds.lo.x > 999.0);
    }

    #[test]
    fn infinite_boxes_do_not_break_the_build() {
        let mut input = boxes(50, |i| Vec3::splat(i as f32));
        input[7] = Aabb { lo: Vec3::NEG_INFINITY, hi: Vec3::INFINITY };
        check(&build(&input, 2), &input, 2);
    }
}
