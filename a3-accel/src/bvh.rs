//! The BVH aggregate: two levels, instancing, ordered traversal, any-hit queries.
//!
//! # Two levels
//!
//! Objects without a transform are flattened into one world-space tree, the *top
//! level*: their spheres, cones and triangles are its leaves' primitives. An object
//! with a transform (or a mesh several objects share) becomes an *instance*: its
//! primitives get a tree of their own in object space — built once per mesh, however
//! many objects use it — and the top level holds one [`Primitive::Instance`] whose box
//! is the transformed box of that tree. A ray reaching an instance is carried into
//! object space exactly as brute force carries it (`Transform::ray_to_object`, which
//! keeps t), and continues down the instance's tree (or, when a finite but extreme
//! transform made the ray infinite, NaN or zero, tests every primitive of that tree as
//! brute force does: `Bvh::scan`). Memory is then proportional to
//! the distinct meshes plus a small record per instance.
//!
//! # Traversal
//!
//! Depth-first with a fixed-size stack of (node, entry distance), one per thread and
//! reused from ray to ray. The root's eight children are tested before the loop is
//! set up, so a ray that meets none of them (a camera ray past the model) costs one
//! node test and little else. At a wide node the eight child boxes are tested at once
//! ([`Node8::hit`]; with AVX where the processor has it, [`crate::node_test`], for
//! which the whole traversal is compiled a second time); the ray goes on into the
//! nearest child met and the others are pushed, to be skipped when popped if the ray
//! has meanwhile found a hit nearer than where it would enter them; the node or leaf
//! block of every child met, entered or pushed, is prefetched as soon as the test
//! names it ([`crate::prefetch`]). A leaf's triangles are tested four at a time by
//! [`crate::triangle4`] (a1's watertight test in SIMD lanes, bit for bit, with a1's
//! own kernel for the rare lanes it leaves undecided), and the hits go through
//! [`crate::closest`], which keeps the result exactly brute force's. An
//! any-hit query ([`Bvh::occluded`], for shadow rays) goes on into the farthest
//! child instead, where what blocks a ray leaving a surface is likelier to be, and
//! stops at the first primitive that blocks the ray. All per-ray data (inverse
//! direction, the triangle test's shear) is computed once per ray and space; the
//! triangle part only once a leaf with triangles is reached. A closest hit is
//! resolved with the vertices its leaf tested, not read again from the mesh.
//!
//! # Cost of a tiny scene
//!
//! A scene of a handful of primitives is a single leaf (one box test, then its
//! primitives) or a single wide node whose eight boxes are tested at once: a node
//! test beyond what brute force does, and usually fewer primitive tests.
//!
//! # Statistics
//!
//! `nodes_visited` counts the box tests of traversal: one per wide node whose eight
//! children are tested, and one for the root box when the whole tree is a leaf.
//! `primitive_tests` counts primitives tested: every triangle of a block tested
//! (four lanes at once), and every other primitive (not the rare tie re-tests of
//! [`crate::closest`]); instances are not primitives, their trees' nodes count.

use std::cell::Cell;
use std::collections::HashMap;
use std::mem::size_of;
use std::sync::Arc;

use a1_casting::brute_force::BruteForce;
use a1_casting::cone::Cone;
use a1_casting::sphere::Sphere;
use a1_casting::surface::{PrimitiveHit, resolve_with_vertices};
use a1_casting::triangle::{self, TriangleHit, TriangleRay, has_zero_area};
use common::math::{DVec3, Vec3, Vec3A, Vec4};
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::{Mesh, Object, Scene, Shape};
use common::stats::RayStats;
use common::transform::Transform;

use crate::aabb::{Aabb, SlabRay};
use crate::build::{self, MAX_DEPTH};
use crate::closest::{Candidate, Retest, Search, band};
use crate::node_test::{Avx, ChildrenMet, NodeTest, Sse, Traversal};
use crate::prefetch::prefetch;
use crate::primitive::{PrimId, Primitive, Slot, shape_primitives};
use crate::triangle4::{BlockLanes, BlockRay, TriangleBlock};
use crate::wide::{ChildRef, Node8, WIDTH, collapse};

/// How the BVH is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BvhOptions {
    /// Most primitives in one leaf (≥ 1).
    pub leaf_size: usize,
    /// Test nodes with AVX where the processor has it and it pays ([`Avx::new`]; the
    /// baseline SSE otherwise); both give the same hits, bit for bit.
    pub avx: bool,
}

impl Default for BvhOptions {
    fn default() -> Self {
        Self { leaf_size: 4, avx: true }
    }
}

/// One BVH over primitives in one space (the world, or an object's own).
///
/// Each leaf's primitives start at a multiple of four in `slots` (padded with
/// [`Slot::Empty`]), so that leaf slot `i` is lane `i % 4` of block `i / 4`. A
/// triangle is stored once, in its block; a slot costs 8 bytes (its [`Slot`]) plus
/// its lane of the block (36, and 8 for its [`PrimId`]).
#[derive(Clone, Debug, Default)]
pub struct Tree {
    nodes: Vec<Node8>,
    root: ChildRef,
    bounds: Aabb,
    slots: Vec<Slot>,
    blocks: Vec<Block>,
    lanes: Vec<BlockLanes>,
    /// Whether every primitive is a triangle (then `lanes` follows from a leaf's count).
    only_triangles: bool,
    spheres: Vec<Sphere>,
    cones: Vec<Cone>,
    count: usize,
}

/// Four slots of a leaf: their triangles, as the block test reads them, and the ids of
/// all four, read only for a lane that is hit. Side by side, a hit's id shares the
/// cache lines of its triangle, as in Embree's leaves; in an array of its own it was a
/// cache miss of its own for each candidate on a mesh too big for the cache (primary
/// rays on the 1.1M-triangle bunny 6 % faster). The price: 176 bytes a block instead
/// of 144 take more of the cache, so incoherent shadow rays, which read no id, miss a
/// little more often (`docs/speed.md`, tenth round).
#[derive(Clone, Copy, Debug)]
struct Block {
    triangles: TriangleBlock,
    ids: [PrimId; 4],
}

impl Block {
    const EMPTY: Self = Self { triangles: TriangleBlock::EMPTY, ids: [PrimId { object: 0, index: 0 }; 4] };

    /// The id of the primitive in `lane`; `object` names its object in an instance's tree.
    #[inline(always)]
    fn id(&self, lane: usize, object: Option<u32>) -> PrimId {
        let id = self.ids[lane & 3];
        PrimId { object: object.unwrap_or(id.object), index: id.index }
    }
}

/// A traversal stack entry: a node or leaf still to visit, and where the ray enters it.
type Entry = (ChildRef, f32);

/// Entries the stack can hold. A tree is at most [`MAX_DEPTH`] deep and a wide node
/// replaces itself by at most [`WIDTH`] children, so one tree needs at most
/// (`WIDTH` − 1)·`MAX_DEPTH` + 1 entries; an instance's tree stacks on top of the
/// world tree's; `WIDTH` more slots take the discarded writes of
/// [`push_farthest_first`]. That is under 1024, a power of two, so indices can be
/// masked with [`STACK_MASK`] (which never changes one) instead of bounds-checked.
const STACK_SIZE: usize = 1024;
const STACK_MASK: usize = STACK_SIZE - 1;
const _: () = assert!(2 * ((WIDTH - 1) * MAX_DEPTH + 1) + WIDTH <= STACK_SIZE);

/// A traversal stack.
type Stack = [Entry; STACK_SIZE];

thread_local! {
    /// Each thread's traversal stack, reused from ray to ray so that a ray pays
    /// neither an allocation nor the initialisation of the array (only the first
    /// search on a thread makes it). Initialised at compile time, so that reaching it
    /// is an address computation and a check that its destructor is registered.
    static STACK: Cell<Option<Box<Stack>>> = const { Cell::new(None) };
}

/// This thread's traversal stack, taken out of the thread-local (and put back with
/// [`put_back_stack`]), or a new one the first time on a thread (and if a search is
/// already running on it, never in practice). Taken, not borrowed through
/// `LocalKey::with`, so that the traversal runs in its caller's code, where the node
/// test's instructions are enabled, and not in a closure, which is compiled without
/// them.
fn take_stack() -> Box<Stack> {
    STACK.take().unwrap_or_else(|| Box::new([(ChildRef::UNUSED, 0.0); STACK_SIZE]))
}

/// Puts a stack [`take_stack`] gave back for this thread's next search.
fn put_back_stack(stack: Box<Stack>) {
    STACK.set(Some(stack));
}

impl Tree {
    /// Builds the tree over `items` (primitive, where it came from, its bounds).
    #[must_use]
    pub fn build(items: Vec<(Primitive, PrimId, Aabb)>, options: &BvhOptions) -> Self {
        // a1 never hits a zero-area triangle, so the tree leaves them out: the block
        // test then need not repeat a1's exact check of the area at every hit.
        let items: Vec<_> =
            items.into_iter().filter(|i| !matches!(i.0, Primitive::Triangle(p) if has_zero_area(p))).collect();
        let boxes: Vec<Aabb> = items.iter().map(|i| i.2).collect();
        let binary = build::build(&boxes, options.leaf_size);
        let (mut nodes, mut root) = collapse(&binary);
        let mut tree = Self {
            bounds: binary.nodes.first().map_or(Aabb::EMPTY, |n| n.bounds),
            count: items.len(),
            only_triangles: items.iter().all(|i| matches!(i.0, Primitive::Triangle(_))),
            ..Self::default()
        };
        // Lay the leaves out block by block, in the order the nodes name them.
        let mut place = |leaf: &mut ChildRef| {
            let first = tree.slots.len();
            for &i in &binary.order[leaf.index as usize..(leaf.index + leaf.count) as usize] {
                let (primitive, id, _) = items[i as usize];
                let (block, lane) = (tree.slots.len() / 4, tree.slots.len() % 4);
                if lane == 0 {
                    tree.blocks.push(Block::EMPTY);
                    tree.lanes.push(BlockLanes::default());
                }
                let slot = match primitive {
                    Primitive::Triangle(v) => {
                        tree.blocks[block].triangles.set_triangle(lane, v);
                        Slot::Triangle
                    }
                    Primitive::Sphere(s) => {
                        tree.spheres.push(s);
                        Slot::Sphere(tree.spheres.len() as u32 - 1)
                    }
                    Primitive::Cone(c) => {
                        tree.cones.push(c);
                        Slot::Cone(tree.cones.len() as u32 - 1)
                    }
                    Primitive::Instance(k) => Slot::Instance(k),
                    Primitive::Empty => Slot::Empty,
                };
                match slot {
                    Slot::Triangle => tree.lanes[block].triangles |= 1 << lane,
                    Slot::Empty => {}
                    _ => tree.lanes[block].others |= 1 << lane,
                }
                tree.slots.push(slot);
                tree.blocks[block].ids[lane] = id;
            }
            while tree.slots.len() % 4 != 0 {
                tree.slots.push(Slot::Empty);
            }
            leaf.index = first as u32;
        };
        if root.is_leaf() {
            place(&mut root);
        }
        for node in &mut nodes {
            for child in node.children.iter_mut().filter(|c| c.is_leaf()) {
                place(child);
            }
        }
        tree.nodes = nodes;
        tree.root = root;
        tree
    }

    /// The box around everything in the tree.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Number of primitives.
    #[must_use]
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether the tree holds nothing.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Prefetches the node, or the leaf's first block, of every child in `mask`
    /// ([`crate::prefetch`]). A branch on the kind, not a select: on coherent rays it
    /// is predicted, and the select cost them 3–4 %.
    #[inline(always)]
    fn prefetch_met(&self, children: &[ChildRef; WIDTH], mask: u32) {
        let mut m = mask;
        while m != 0 {
            let c = children[m.trailing_zeros() as usize & 7];
            m &= m - 1;
            let p = if c.is_leaf() {
                self.blocks.as_ptr().wrapping_add(c.index as usize / 4).cast::<u8>()
            } else {
                self.nodes.as_ptr().wrapping_add(c.index as usize).cast::<u8>()
            };
            prefetch(p);
        }
    }

    /// The root node, unless the root is a leaf.
    #[inline(always)]
    fn wide_root(&self) -> Option<&Node8> {
        self.nodes.get(self.root.index as usize).filter(|_| !self.root.is_leaf())
    }

    /// Number of wide nodes.
    #[must_use]
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Bytes of the tree's own arrays (nodes, slots, blocks with their ids, spheres, cones).
    #[must_use]
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<Node8>()
            + self.slots.len() * size_of::<Slot>()
            + self.blocks.len() * (size_of::<Block>() + size_of::<BlockLanes>())
            + self.spheres.len() * size_of::<Sphere>()
            + self.cones.len() * size_of::<Cone>()
    }
}

/// An object drawn through its own object-space tree.
#[derive(Clone, Copy, Debug)]
pub struct Instance {
    /// The object's index in scene order.
    pub object: u32,
    /// Its tree, an index into the object-space trees.
    pub tree: u32,
    /// Its transform (`None` for a shared mesh drawn as it is).
    pub transform: Option<Transform>,
}

/// A ray as one tree sees it: in that tree's space, with its precomputed forms. The
/// triangle tests' precomputations are made when first needed: the block test's at
/// the first leaf with triangles (a ray that misses everything, or meets only
/// spheres, never pays for it), a1's only for a lane the block test leaves to a1.
struct LocalRay<T: NodeTest> {
    test: T,
    ray: Ray,
    wide: T::Ray,
    block: Option<BlockRay>,
    triangle: Option<TriangleRay>,
}

impl<T: NodeTest> LocalRay<T> {
    /// `ray` with its form for the node test `test`.
    #[inline(always)]
    fn new(ray: Ray, test: T) -> Self {
        Self::with_wide(ray, test, test.ray(&SlabRay::new(&ray)))
    }

    /// `ray` with the wide form already made of it (for a root test that came first).
    #[inline(always)]
    fn with_wide(ray: Ray, test: T, wide: T::Ray) -> Self {
        Self { test, ray, wide, block: None, triangle: None }
    }

    /// Which of `node`'s children the ray meets up to `t_max`, and where it enters them.
    #[inline(always)]
    fn hit(&self, node: &Node8, t_max: f32) -> ChildrenMet {
        self.test.hit(node, &self.wide, t_max)
    }

    /// The block test's form of the ray, made if not done yet.
    #[inline(always)]
    fn block_ray(&mut self) -> &BlockRay {
        let ray = &self.ray;
        self.block.get_or_insert_with(|| BlockRay::new(ray))
    }

    /// a1's form of the ray for its watertight kernel, made if not done yet (rare:
    /// only for lanes the block test leaves undecided). Out of line: inlined, the
    /// shear's set-up made the traversal loop spill more (shadow rays +2.6 %
    /// instructions).
    #[inline(never)]
    fn triangle_ray(&mut self) -> &TriangleRay {
        let ray = &self.ray;
        self.triangle.get_or_insert_with(|| TriangleRay::new(ray))
    }
}

/// Size and shape of a built BVH, for `--stats`, benchmarks and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BvhSummary {
    /// Primitives in the world-space tree (instances count one each).
    pub top_primitives: usize,
    /// Primitives in all object-space trees (each shared tree once).
    pub object_primitives: usize,
    /// Object-space trees (distinct meshes and transformed shapes).
    pub object_trees: usize,
    /// Instances.
    pub instances: usize,
    /// Wide nodes over all trees.
    pub nodes: usize,
    /// Bytes of all BVH arrays (nodes, primitives, ids, instances).
    pub bytes: usize,
}

/// The BVH over a scene's objects: the a3 [`Aggregate`].
pub struct Bvh<'s> {
    objects: &'s [Object],
    top: Tree,
    object_trees: Vec<Tree>,
    instances: Vec<Instance>,
    /// For rays with NaN or infinite components, whose hits are defined by what
    /// brute force does with them.
    brute_force: BruteForce<'s>,
    /// The AVX node test, where the processor has it and the options allow it.
    avx: Option<Avx>,
}

impl<'s> Bvh<'s> {
    /// Builds the BVH over all of `scene`'s objects.
    #[must_use]
    pub fn new(scene: &'s Scene, options: &BvhOptions) -> Self {
        let objects = &scene.objects[..];
        // How many objects use each mesh: a shared mesh is stored once.
        let mut mesh_uses: HashMap<*const Mesh, usize> = HashMap::new();
        for o in objects {
            if let Shape::Mesh(m) = &o.shape {
                *mesh_uses.entry(Arc::as_ptr(m)).or_default() += 1;
            }
        }
        let mut top_items = Vec::new();
        let mut object_trees: Vec<Tree> = Vec::new();
        let mut tree_of_mesh: HashMap<*const Mesh, u32> = HashMap::new();
        let mut instances = Vec::new();
        let object_items = |shape: &Shape, object: u32| -> Vec<(Primitive, PrimId, Aabb)> {
            shape_primitives(shape)
                .into_iter()
                .enumerate()
                .map(|(k, p)| (p, PrimId { object, index: k as u32 }, p.bounds()))
                .collect()
        };
        for (index, object) in objects.iter().enumerate() {
            let id = index as u32;
            let shared = match &object.shape {
                Shape::Mesh(m) => mesh_uses.get(&Arc::as_ptr(m)).is_some_and(|&n| n > 1),
                _ => false,
            };
            if object.transform.is_none() && !shared {
                top_items.extend(object_items(&object.shape, id));
                continue;
            }
            let mut new_tree = || {
                object_trees.push(Tree::build(object_items(&object.shape, 0), options));
                (object_trees.len() - 1) as u32
            };
            let tree = match &object.shape {
                Shape::Mesh(m) => *tree_of_mesh.entry(Arc::as_ptr(m)).or_insert_with(new_tree),
                _ => new_tree(),
            };
            let t = &object_trees[tree as usize];
            if t.is_empty() {
                continue;
            }
            let bounds = world_bounds(&t.bounds, object.transform.as_deref(), scene.camera.eye);
            top_items.push((Primitive::Instance(instances.len() as u32), PrimId { object: id, index: 0 }, bounds));
            instances.push(Instance { object: id, tree, transform: object.transform.as_deref().copied() });
        }
        Self {
            objects,
            top: Tree::build(top_items, options),
            object_trees,
            instances,
            brute_force: BruteForce::new(scene),
            avx: if options.avx { Avx::new() } else { None },
        }
    }

    /// A box around everything in the scene (world space; padded, see
    /// [`Primitive::bounds`]).
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.top.bounds
    }

    /// Which instructions test the nodes: `"AVX"` (eight lanes in one register) or
    /// `"SSE"` (two groups of four), see [`crate::node_test`].
    #[must_use]
    pub fn node_test(&self) -> &'static str {
        if self.avx.is_some() { "AVX" } else { "SSE" }
    }

    /// Size and memory of the structure.
    #[must_use]
    pub fn summary(&self) -> BvhSummary {
        BvhSummary {
            top_primitives: self.top.len(),
            object_primitives: self.object_trees.iter().map(Tree::len).sum(),
            object_trees: self.object_trees.len(),
            instances: self.instances.len(),
            nodes: self.top.node_count() + self.object_trees.iter().map(Tree::node_count).sum::<usize>(),
            bytes: self.top.memory_bytes()
                + self.object_trees.iter().map(Tree::memory_bytes).sum::<usize>()
                + self.instances.len() * size_of::<Instance>(),
        }
    }

    /// Runs the search for `ray` (in world space) through the whole scene, from the
    /// children of the top-level root: `met` where the caller has tested them
    /// ([`Bvh::nearest_candidate`] does, for closest-hit rays), else they are
    /// tested inside, in [`Bvh::traverse_top`]. Inlined into the code where the node
    /// test's instructions are enabled, as everything down to the node test must be.
    #[inline(always)]
    fn search<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        ray: &mut LocalRay<T>,
        met: Option<&RootMet<'_>>,
        search: &mut Search<'_, 't>,
    ) -> bool {
        let mut stack = take_stack();
        let blocked = self.traverse_top::<ANY, T>(ray, met, search, &mut stack);
        put_back_stack(stack);
        blocked
    }

    /// Traverses instance `inst`'s `tree` with `ray` (world space), carried into
    /// object space exactly as brute force carries it. Out of line: the traversal is
    /// recursive here, and enters [`NodeTest::enable`] anew.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn search_instance<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        inst: &Instance,
        tree: &'t Tree,
        ray: &LocalRay<T>,
        search: &mut Search<'_, 't>,
        stack: &mut Stack,
        top: usize,
    ) -> bool {
        let test = ray.test;
        let ray = inst.transform.as_ref().map_or(ray.ray, |t| t.ray_to_object(&ray.ray));
        test.enable(InstanceSearch::<ANY> { bvh: self, tree, ray, object: inst.object, search, stack, top })
    }

    /// [`Bvh::traverse`] of the top-level tree, with the root's children met first
    /// (`met`, where [`Bvh::nearest_candidate`] has done it): the child to enter
    /// first goes on top of the others, to be popped first, and the traversal loop
    /// takes it from there, without the root's entry on the stack.
    #[inline(always)]
    fn traverse_top<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        ray: &mut LocalRay<T>,
        met: Option<&RootMet<'_>>,
        search: &mut Search<'_, 't>,
        stack: &mut Stack,
    ) -> bool {
        let tree = &self.top;
        let met = match (met, tree.wide_root()) {
            (Some(met), _) => *met,
            (None, Some(root)) => {
                match RootMet::test(root, ray.test, &ray.wide, search.cull_distance(), search.stats) {
                    Some(met) => met,
                    None => return false,
                }
            }
            (None, None) => return self.traverse::<ANY, T>(tree, ray, None, search, stack, 0),
        };
        let Some((top, next)) = next_children::<ANY>(stack, 0, met.met, met.children) else {
            return false;
        };
        stack[top & STACK_MASK] = (next, 0.0);
        self.visit::<ANY, T>(tree, ray, None, search, stack, 0, top + 1)
    }

    /// Traverses `tree` with `ray` (in the tree's space); `object` names the object of
    /// every primitive when the tree is an instance's. Returns true when an any-hit
    /// query found its hit.
    #[inline(always)]
    fn traverse<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        tree: &'t Tree,
        ray: &mut LocalRay<T>,
        object: Option<u32>,
        search: &mut Search<'_, 't>,
        stack: &mut Stack,
        base: usize,
    ) -> bool {
        // This tree's entries sit above `base`, those of the tree that led here.
        if tree.root.is_leaf() {
            search.stats.nodes_visited += 1;
            match tree.bounds.hit(&ray.test.slab(&ray.wide), search.cull_distance()) {
                Some(t) => stack[base & STACK_MASK] = (tree.root, t),
                None => return false,
            }
        } else {
            stack[base & STACK_MASK] = (tree.root, 0.0);
        }
        self.visit::<ANY, T>(tree, ray, object, search, stack, base, base + 1)
    }

    /// The traversal loop of [`Bvh::traverse`]: visits what the stack holds between
    /// `base` and `top`, and what the ray meets below it.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn visit<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        tree: &'t Tree,
        ray: &mut LocalRay<T>,
        object: Option<u32>,
        search: &mut Search<'_, 't>,
        stack: &mut Stack,
        base: usize,
        mut top: usize,
    ) -> bool {
        // Counted in registers and added to the statistics once, on the way out (a
        // counter in memory behind `search` would be loaded and stored at every node).
        let (mut nodes, mut tests) = (0u64, 0u64);
        let blocked = 'visit: {
            while top > base {
                top -= 1;
                let (mut node, t_enter) = stack[top & STACK_MASK];
                // A closest hit found since the entry was pushed may have culled it. An
                // any-hit query's bound never moves, and every entry was met within it:
                // it asks nothing (shadow rays 3 % fewer instructions, 2 % faster).
                if !ANY && t_enter > search.cull_distance() {
                    continue;
                }
                // Down through interior nodes, nearest child first (farthest for any-hit), the others onto the stack.
                while !node.is_leaf() {
                    nodes += 1;
                    let n = &tree.nodes[node.index as usize];
                    let met = ray.hit(n, search.cull_distance());
                    tree.prefetch_met(&n.children, met.mask);
                    (top, node) = match next_children::<ANY>(stack, top, met, &n.children) {
                        Some(next) => next,
                        None => break,
                    };
                }
                if node.is_leaf() && self.visit_leaf::<ANY, T>(tree, node, ray, object, search, stack, top, &mut tests)
                {
                    break 'visit true;
                }
            }
            false
        };
        search.stats.nodes_visited += nodes;
        search.stats.primitive_tests += tests;
        blocked
    }

    /// Tests the primitives of leaf `node`, block by block: the block test decides
    /// the block's triangles (a1's kernel the rare lanes it leaves undecided), then the
    /// other primitives are tested one by one. Adds the triangles tested to `tests`;
    /// returns true when an any-hit query found its hit.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn visit_leaf<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        tree: &'t Tree,
        node: ChildRef,
        ray: &mut LocalRay<T>,
        object: Option<u32>,
        search: &mut Search<'_, 't>,
        stack: &mut Stack,
        top: usize,
        tests: &mut u64,
    ) -> bool {
        let first_block = node.index as usize / 4;
        // A mesh's leaf (at the default leaf size, every one): one block of triangles
        // filled from lane 0, with no block loop and nothing read but the block.
        if tree.only_triangles && node.count <= 4 {
            let Some(block) = tree.blocks.get(first_block) else { return false };
            *tests += u64::from(node.count);
            let triangles = (1u8 << node.count) - 1;
            return Self::visit_triangles::<ANY, T>(block, triangles, ray, object, search);
        }
        let blocks = first_block..first_block + (node.count as usize).div_ceil(4);
        for (b, block) in tree.blocks[blocks].iter().enumerate() {
            let used = if tree.only_triangles {
                // A leaf fills its blocks from lane 0: no need to read which
                // lanes are used (on incoherent rays, a cache miss a leaf).
                let filled = (node.count as usize).saturating_sub(4 * b).min(4);
                BlockLanes { triangles: (1u8 << filled) - 1, others: 0 }
            } else {
                tree.lanes.get(first_block + b).copied().unwrap_or_default()
            };
            if used.triangles != 0 {
                *tests += u64::from(LANES_SET[usize::from(used.triangles & 15)]);
                if Self::visit_triangles::<ANY, T>(block, used.triangles, ray, object, search) && ANY {
                    return true;
                }
            }
            let first_slot = (first_block + b) * 4;
            let mut others = u32::from(used.others);
            while others != 0 {
                let lane = others.trailing_zeros() as usize;
                others &= others - 1;
                let slot = tree.slots.get(first_slot + lane).copied().unwrap_or(Slot::Empty);
                let id = block.id(lane, object);
                if self.test_other::<ANY, T>(tree, slot, id, ray, search, stack, top) && ANY {
                    return true;
                }
            }
        }
        false
    }

    /// Tests the triangles of `block` in lanes `triangles` (not counted here); returns
    /// true when an any-hit query found its hit.
    #[inline(always)]
    fn visit_triangles<'t, const ANY: bool, T: NodeTest>(
        block: &'t Block,
        triangles: u8,
        ray: &mut LocalRay<T>,
        object: Option<u32>,
        search: &mut Search<'_, 't>,
    ) -> bool {
        let hits = block.triangles.test(ray.block_ray(), triangles);
        let mut lanes = hits.ahead | hits.undecided;
        while lanes != 0 {
            let lane = lanes.trailing_zeros() as usize;
            lanes &= lanes - 1;
            // A triangle's id is not read unless it is hit, nor its vertices unless a1 decides.
            let id = || block.id(lane, object);
            let retest = Retest::Triangle(&block.triangles, lane);
            let hit = if hits.ahead >> lane & 1 != 0 {
                test_triangle::<ANY>(search, id, retest, |t_max| hits.answer(lane, t_max))
            } else {
                let (p, tr) = (block.triangles.triangle(lane), *ray.triangle_ray());
                test_triangle::<ANY>(search, id, retest, |t_max| triangle::intersect(p, &tr, t_max))
            };
            if hit && ANY {
                return true;
            }
        }
        false
    }

    /// Every primitive of `tree`, with no box test: how an instance answers a ray its
    /// transform made infinite, NaN or zero (a finite but extreme transform can), as
    /// brute force answers it, which tests every primitive with that ray. No box test
    /// can be trusted with such a ray: NaN slabs are dropped, so every slot, the
    /// unused ones too, would be "met"; here [`ChildRef::UNUSED`] marks them. Rare, so
    /// a `Vec` is its stack.
    fn scan<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        tree: &'t Tree,
        ray: &mut LocalRay<T>,
        object: Option<u32>,
        search: &mut Search<'_, 't>,
        stack: &mut Stack,
        top: usize,
    ) -> bool {
        let (mut pending, mut tests, mut blocked) = (vec![tree.root], 0, false);
        while let Some(node) = pending.pop() {
            if node.is_leaf() {
                if self.visit_leaf::<ANY, T>(tree, node, ray, object, search, stack, top, &mut tests) {
                    blocked = true;
                    break;
                }
            } else if let Some(n) = tree.nodes.get(node.index as usize) {
                search.stats.nodes_visited += 1;
                pending.extend(n.children.iter().filter(|&&c| c != ChildRef::UNUSED));
            }
        }
        search.stats.primitive_tests += tests;
        blocked
    }

    /// Tests a primitive that is not a triangle; returns true when it blocks the ray
    /// (any-hit) or an any-hit query below it (in an instance) found its hit.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn test_other<'t, const ANY: bool, T: NodeTest>(
        &'t self,
        tree: &'t Tree,
        slot: Slot,
        id: PrimId,
        ray: &mut LocalRay<T>,
        search: &mut Search<'_, 't>,
        stack: &mut Stack,
        top: usize,
    ) -> bool {
        match slot {
            Slot::Sphere(k) => {
                let Some(s) = tree.spheres.get(k as usize) else { return false };
                return test_analytic::<ANY>(search, id, |t_max| s.intersect(&ray.ray, t_max).map(|t| (t, id.index)));
            }
            Slot::Cone(k) => {
                let Some(c) = tree.cones.get(k as usize) else { return false };
                let part = |t_max| c.intersect(&ray.ray, t_max).map(|(t, part)| (t, part as u32));
                return test_analytic::<ANY>(search, id, part);
            }
            Slot::Instance(i) => {
                let Some(inst) = self.instances.get(i as usize) else { return false };
                let Some(tree) = self.object_trees.get(inst.tree as usize) else { return false };
                return self.search_instance::<ANY, T>(inst, tree, ray, search, stack, top);
            }
            Slot::Triangle | Slot::Empty => {}
        }
        false
    }
}

/// The closest-hit query of [`Bvh::nearest_candidate`], run by a [`NodeTest`].
struct Nearest<'a, 't, 's> {
    bvh: &'t Bvh<'s>,
    ray: &'a Ray,
    t_max: f32,
    stats: &'a mut RayStats,
}

impl<'t, T: NodeTest> Traversal<T> for Nearest<'_, 't, '_> {
    type Output = Option<Candidate<'t>>;

    #[inline(always)]
    fn run(self, test: T) -> Self::Output {
        let Self { bvh, ray, t_max, stats } = self;
        let wide = test.ray(&SlabRay::new(ray));
        let met = match bvh.top.wide_root() {
            Some(root) => Some(RootMet::test(root, test, &wide, band(t_max), stats)?),
            None => None,
        };
        let mut search = Search::new(t_max, stats);
        bvh.search::<false, T>(&mut LocalRay::with_wide(*ray, test, wide), met.as_ref(), &mut search);
        search.result(|object| bvh.object_ray(object, ray))
    }
}

/// The any-hit query of [`Aggregate::occluded`], run by a [`NodeTest`].
struct Occluded<'a, 's> {
    bvh: &'a Bvh<'s>,
    ray: &'a Ray,
    t_max: f32,
    stats: &'a mut RayStats,
}

impl<T: NodeTest> Traversal<T> for Occluded<'_, '_> {
    type Output = bool;

    #[inline(always)]
    fn run(self, test: T) -> bool {
        // A shadow ray starts on a surface, inside the root's box, and goes on: it
        // meets the root's children inside, where it pays nothing to hand them over.
        let mut search = Search::new(self.t_max, self.stats);
        self.bvh.search::<true, T>(&mut LocalRay::new(*self.ray, test), None, &mut search)
    }
}

/// The search of an instance's tree, with the ray in its object space, run by a
/// [`NodeTest`].
struct InstanceSearch<'a, 's, 'r, 't, const ANY: bool> {
    bvh: &'t Bvh<'s>,
    tree: &'t Tree,
    ray: Ray,
    object: u32,
    search: &'a mut Search<'r, 't>,
    stack: &'a mut Stack,
    top: usize,
}

impl<T: NodeTest, const ANY: bool> Traversal<T> for InstanceSearch<'_, '_, '_, '_, ANY> {
    type Output = bool;

    #[inline(always)]
    fn run(self, test: T) -> bool {
        let Self { bvh, tree, ray, object, search, stack, top } = self;
        let mut ray = LocalRay::new(ray, test);
        if !is_finite(&ray.ray, search.t_max()) {
            return bvh.scan::<ANY, T>(tree, &mut ray, Some(object), search, stack, top);
        }
        bvh.traverse::<ANY, T>(tree, &mut ray, Some(object), search, stack, top)
    }
}

/// One triangle (`intersect(t_max)`: a1's answer for it with that bound; `retest`:
/// where it lies), then either asked whether it blocks the ray (any-hit, the result)
/// or offered to the closest-hit search (false). Counted by the leaf loop with its block.
#[inline(always)]
fn test_triangle<'t, const ANY: bool>(
    search: &mut Search<'_, 't>,
    id: impl Fn() -> PrimId,
    retest: Retest<'t>,
    intersect: impl Fn(f32) -> Option<TriangleHit>,
) -> bool {
    if ANY {
        return intersect(search.t_max()).is_some();
    }
    let hit = |h: TriangleHit| {
        let id = id();
        PrimitiveHit { t: h.t, object: id.object, primitive: id.index, b: h.b }
    };
    // The hit holds the triangle's id: its order needs no second read of it.
    let order = |h: &PrimitiveHit| PrimId { object: h.object, index: h.primitive }.order();
    search.offer(order, retest, |t_max| intersect(t_max).map(hit));
    false
}

/// One sphere or cone (`intersect(t_max)`: its t and primitive index, if hit below
/// `t_max`): counted, then either asked whether it blocks the ray (any-hit, the
/// result) or offered to the closest-hit search (false).
#[inline(always)]
fn test_analytic<const ANY: bool>(
    search: &mut Search<'_, '_>,
    id: PrimId,
    intersect: impl Fn(f32) -> Option<(f32, u32)>,
) -> bool {
    search.stats.primitive_tests += 1;
    if ANY {
        return intersect(search.t_max()).is_some();
    }
    let hit = |(t, primitive)| PrimitiveHit { t, object: id.object, primitive, b: Vec3::ZERO };
    search.offer(|_| id.order(), Retest::ByDistance, |t_max| intersect(t_max).map(hit));
    false
}

/// `LANES_SET[mask]`: how many bits of the 4-bit `mask` are set (a table: the
/// baseline x86-64 target has no popcount instruction).
const LANES_SET: [u8; 16] = [0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4];

/// The children of a tree's root a ray meets ([`Node8::hit`]), tested before the
/// traversal loop is set up.
#[derive(Clone, Copy)]
struct RootMet<'t> {
    children: &'t [ChildRef; WIDTH],
    met: ChildrenMet,
}

impl<'t> RootMet<'t> {
    /// The children of `root` that `ray` meets up to `t_max` (node test `test`), or
    /// `None` when it meets none (the root counts in `stats` as a node visited either way).
    #[inline(always)]
    fn test<T: NodeTest>(root: &'t Node8, test: T, ray: &T::Ray, t_max: f32, stats: &mut RayStats) -> Option<Self> {
        stats.nodes_visited += 1;
        let met = test.hit(root, ray, t_max);
        (met.mask != 0).then_some(Self { children: &root.children, met })
    }
}

/// Where the ray goes from a node whose children `met` it:
/// `None` when it meets none, else the nearest child and the new top of the stack,
/// with the others pushed. One child met (the most common case deep in the tree)
/// needs no stack; two are ordered by one comparison. Three or more are sorted
/// for a closest-hit query, farthest pushed first so that they pop nearest first
/// (a nearer hit found early culls more); an any-hit query, which stops at the
/// first hit wherever it is, pushes them unsorted ([`push_farthest_first`]).
///
/// An any-hit query goes on into the *farthest* child first. Its rays are shadow
/// rays, which start on a surface: the nearest children are the boxes around the
/// origin, full of the surface the ray leaves and its neighbours, which cannot
/// block it; what blocks it lies farther along, towards the light. On the bunny's
/// shadow rays from random surface points that visits 10.5 nodes a ray instead of
/// 14.6 and tests 8.1 triangles instead of 12.7 (1.6–1.8× the rays a second).
#[inline(always)]
fn next_children<const ANY: bool>(
    stack: &mut Stack,
    top: usize,
    met: ChildrenMet,
    children: &[ChildRef; WIDTH],
) -> Option<(usize, ChildRef)> {
    let mask = met.mask;
    if mask == 0 {
        return None;
    }
    let first = mask.trailing_zeros() as usize & 7;
    let rest = mask & (mask - 1);
    if rest == 0 {
        return Some((top, children[first]));
    }
    let td = entry_distances(met.t);
    if rest & (rest - 1) == 0 {
        let second = rest.trailing_zeros() as usize & 7;
        // `next` is entered now, `later` pushed: nearest first, or farthest for any-hit.
        let (next, later) = if (td[second] < td[first]) != ANY { (second, first) } else { (first, second) };
        stack[top & STACK_MASK] = (children[later], td[later]);
        return Some((top + 1, children[next]));
    }
    if ANY {
        return Some(push_farthest_first(stack, top, met, children));
    }
    let mut order = [0usize; WIDTH];
    let mut n = 0;
    let mut m = mask;
    while m != 0 {
        let i = m.trailing_zeros() as usize & 7;
        m &= m - 1;
        let mut k = n & 7;
        while k > 0 && td[order[k - 1]] < td[i] {
            order[k] = order[k - 1];
            k -= 1;
        }
        order[k] = i;
        n += 1;
    }
    let mut top = top;
    for &i in &order[..n - 1] {
        stack[top & STACK_MASK] = (children[i], td[i]);
        top += 1;
    }
    Some((top, children[order[(n - 1) & 7]]))
}

/// The eight entry distances of [`Node8::hit`] as one array.
#[inline(always)]
fn entry_distances(t: [Vec4; 2]) -> [f32; WIDTH] {
    let (a, b) = (t[0].to_array(), t[1].to_array());
    [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
}

/// Of the children `met`, returns the
/// farthest and pushes the others above `top`; returns the new top too (an any-hit
/// query's order, see [`next_children`]). Without branches: the farthest is found by
/// a SIMD maximum, and child i of the others goes to slot `top + (others before i)`
/// — a child not pushed lands on the slot of the next one, which overwrites it, or
/// just past the new top. The others are not sorted: the query stops at its first hit.
#[inline(always)]
fn push_farthest_first(
    stack: &mut Stack,
    top: usize,
    met: ChildrenMet,
    children: &[ChildRef; WIDTH],
) -> (usize, ChildRef) {
    let (mask, lanes, t) = (met.mask, met.lanes, met.t);
    let masked = [Vec4::select(lanes[0], t[0], Vec4::NEG_INFINITY), Vec4::select(lanes[1], t[1], Vec4::NEG_INFINITY)];
    let farthest = Vec4::splat(masked[0].max(masked[1]).max_element());
    let at_farthest = masked[0].cmpeq(farthest).bitmask() | masked[1].cmpeq(farthest).bitmask() << 4;
    let farthest = (at_farthest & mask).trailing_zeros() as usize & 7;
    let others = mask as usize & !(1 << farthest);
    let td = entry_distances(t);
    let mut slot = top;
    for i in 0..WIDTH {
        stack[slot & STACK_MASK] = (children[i], td[i]);
        slot += others >> i & 1;
    }
    (slot, children[farthest])
}

/// The world box of an object-space box under `transform`: its eight corners
/// transformed (in f64), padded for the rounding of `Transform::ray_to_object`.
///
/// A ray is tested against the box in world space but against the geometry in
/// object space, after a transform that rounds; the two can disagree by a few ulps
/// of the ray's coordinates times the transform's condition number κ. The pad,
/// 2⁻¹⁶·κ·(the largest coordinate of the box or of the camera), keeps every hit the
/// object-space test can find inside the box.
fn world_bounds(b: &Aabb, transform: Option<&Transform>, eye: Vec3) -> Aabb {
    let Some(t) = transform else { return *b };
    if !(b.lo.is_finite() && b.hi.is_finite()) {
        return Aabb { lo: Vec3::NEG_INFINITY, hi: Vec3::INFINITY };
    }
    let m = t.world_from_object.as_dmat4();
    let mut lo = DVec3::INFINITY;
    let mut hi = DVec3::NEG_INFINITY;
    for corner in 0..8 {
        let pick = |bit: u32, axis: usize| if corner & (1 << bit) != 0 { b.hi[axis] } else { b.lo[axis] };
        let c = DVec3::new(f64::from(pick(0, 0)), f64::from(pick(1, 1)), f64::from(pick(2, 2)));
        let w = m.transform_point3(c);
        lo = lo.min(w);
        hi = hi.max(w);
    }
    let norm = |m: common::math::Mat4| {
        let a = common::math::Mat3::from_mat4(m).transpose();
        [a.x_axis, a.y_axis, a.z_axis].iter().map(|r| r.abs().element_sum()).fold(0.0f32, f32::max)
    };
    let kappa = norm(t.world_from_object) * norm(t.object_from_world);
    let scale = lo.abs().max(hi.abs()).max_element().max(f64::from(eye.abs().max_element()));
    let pad = scale * f64::from(kappa.max(1.0)) / 65536.0;
    let world = Aabb { lo: (lo - pad).as_vec3(), hi: (hi + pad).as_vec3() };
    if world.lo.is_finite() && world.hi.is_finite() {
        world
    } else {
        Aabb { lo: Vec3::NEG_INFINITY, hi: Vec3::INFINITY }
    }
}

/// True when every component is finite and the direction is not zero: the BVH's
/// own rays. Others (which no camera produces) are answered by brute force, whose
/// behaviour defines them.
///
/// Every ray asks, so the six components are checked in two SIMD registers
/// (`Vec3A`), not one by one (27 instructions fewer a ray).
#[inline(always)]
fn is_finite(ray: &Ray, t_max: f32) -> bool {
    let (o, d) = (Vec3A::from(ray.origin), Vec3A::from(ray.dir));
    (o.is_finite_mask() & d.is_finite_mask()).all() && d.cmpne(Vec3A::ZERO).any() && !t_max.is_nan()
}

impl Bvh<'_> {
    /// The closest hit with t < `t_max`, exactly brute force's, before a1 resolves it
    /// into a surface point: t, the object, the primitive and the barycentrics (what
    /// Embree's `rtcIntersect1` and obvhs return; the throughput benchmark compares
    /// them on this). [`Aggregate::intersect`] is this and a1's resolve.
    #[must_use]
    pub fn nearest(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<PrimitiveHit> {
        self.nearest_candidate(ray, t_max, stats).map(|c| c.hit)
    }

    /// [`Bvh::nearest`] as the winning candidate: the hit, and where a hit triangle
    /// lies in its leaf (whose vertices the resolve then reads there, not in the mesh).
    ///
    /// A closest-hit ray (a camera ray, a reflection) may miss all the root's
    /// children (61 % of the bunny's camera rays). It meets them first, before its
    /// search and its stack are set up, on the registers its wide form was just
    /// made in; one that misses them ends here, having stored nothing.
    ///
    /// A dispatch with no frame of its own: the rare cases and both traversals are
    /// calls, so that a ray pays no register saves here.
    #[inline(never)]
    fn nearest_candidate(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Candidate<'_>> {
        if !is_finite(ray, t_max) || self.top.is_empty() {
            return self.nearest_rare(ray, t_max, stats);
        }
        match self.avx {
            Some(avx) => avx.enable(Nearest { bvh: self, ray, t_max, stats }),
            None => self.nearest_sse(ray, t_max, stats),
        }
    }

    /// [`Bvh::nearest_candidate`] with the baseline node test, out of line. (Given
    /// the query's parts, not the query: a query built in memory for this call was
    /// read back from there for the AVX path's call too, at a width it was not
    /// written at, a failed store forward on every ray.)
    #[inline(never)]
    fn nearest_sse(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Candidate<'_>> {
        Sse.enable(Nearest { bvh: self, ray, t_max, stats })
    }

    /// [`Aggregate::occluded`] with the baseline node test, out of line (see
    /// [`Bvh::nearest_sse`]).
    #[inline(never)]
    fn occluded_sse(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> bool {
        Sse.enable(Occluded { bvh: self, ray, t_max, stats })
    }

    /// [`Bvh::nearest_candidate`] for a ray with a NaN or infinite component (brute
    /// force decides), or an empty scene.
    #[cold]
    #[inline(never)]
    fn nearest_rare(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Candidate<'_>> {
        if self.top.is_empty() {
            return None;
        }
        self.brute_force.nearest(ray, t_max, stats).map(Candidate::without_vertices)
    }

    /// `ray` (world space) carried into the space of object `object`'s primitives, as
    /// [`Bvh::search_instance`] and a1's resolve carry it.
    fn object_ray(&self, object: u32, ray: &Ray) -> Ray {
        let transform = self.objects.get(object as usize).and_then(|o| o.transform.as_deref());
        transform.map_or(*ray, |t| t.ray_to_object(ray))
    }

    /// [`Aggregate::occluded`] for a ray with a NaN or infinite component (brute force
    /// decides), or an empty scene.
    #[cold]
    #[inline(never)]
    fn occluded_rare(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> bool {
        !self.top.is_empty() && self.brute_force.occluded(ray, t_max, stats)
    }
}

impl Aggregate for Bvh<'_> {
    fn intersect(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> Option<Hit> {
        let best = self.nearest_candidate(ray, t_max, stats)?;
        Some(resolve_with_vertices(&self.objects[best.hit.object as usize], best.hit, ray, best.vertices()))
    }

    /// A dispatch with no frame of its own, as `Bvh::nearest_candidate` is.
    fn occluded(&self, ray: &Ray, t_max: f32, stats: &mut RayStats) -> bool {
        if !is_finite(ray, t_max) || self.top.is_empty() {
            return self.occluded_rare(ray, t_max, stats);
        }
        match self.avx {
            Some(avx) => avx.enable(Occluded { bvh: self, ray, t_max, stats }),
            None => self.occluded_sse(ray, t_max, stats),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use common::glam::BVec4A;

    #[test]
    fn lanes_set_counts_the_bits() {
        for (mask, &n) in LANES_SET.iter().enumerate() {
            assert_eq!(u32::from(n), (mask as u32).count_ones());
        }
    }

    /// For every set of children met: each is entered or pushed exactly once, with its
    /// own entry distance; a closest-hit query enters the nearest and pops the others
    /// nearest first; an any-hit query enters the farthest.
    #[test]
    fn next_children_enters_one_and_pushes_the_others_once() {
        let children: [ChildRef; WIDTH] = std::array::from_fn(|i| ChildRef { index: 10 + i as u32, count: 0 });
        let mut stack = Box::new([(ChildRef::UNUSED, 0.0); STACK_SIZE]);
        for mask in 0u32..256 {
            // Distinct distances in a scrambled order.
            let td: [f32; WIDTH] = std::array::from_fn(|i| ((i * 5 + mask as usize) % WIDTH) as f32 + 0.5);
            let t = [Vec4::from_slice(&td[..4]), Vec4::from_slice(&td[4..])];
            let met = [0, 4].map(|h| {
                BVec4A::new(
                    mask >> h & 1 != 0,
                    mask >> (h + 1) & 1 != 0,
                    mask >> (h + 2) & 1 != 0,
                    mask >> (h + 3) & 1 != 0,
                )
            });
            for any in [false, true] {
                let base = 7;
                let next = if any {
                    next_children::<true>(&mut stack, base, ChildrenMet::of_lanes(met, t), &children)
                } else {
                    next_children::<false>(&mut stack, base, ChildrenMet::of_lanes(met, t), &children)
                };
                let Some((top, entered)) = next else {
                    assert_eq!(mask, 0);
                    continue;
                };
                let slot = |c: ChildRef| (c.index - 10) as usize;
                let pushed: Vec<(usize, f32)> = stack[base..top].iter().map(|&(c, d)| (slot(c), d)).collect();
                let mut seen: Vec<usize> = pushed.iter().map(|p| p.0).chain([slot(entered)]).collect();
                seen.sort_unstable();
                let expected: Vec<usize> = (0..WIDTH).filter(|&i| mask >> i & 1 != 0).collect();
                assert_eq!(seen, expected, "mask {mask:#010b}, any-hit {any}");
                assert!(pushed.iter().all(|&(i, d)| d == td[i]), "mask {mask:#010b}: a pushed child's distance");
                let entered_t = td[slot(entered)];
                if any {
                    assert!(expected.iter().all(|&i| td[i] <= entered_t), "mask {mask:#010b}: not the farthest");
                } else {
                    assert!(expected.iter().all(|&i| td[i] >= entered_t), "mask {mask:#010b}: not the nearest");
                    // Popped from the top: nearest first.
                    assert!(pushed.windows(2).all(|w| w[0].1 >= w[1].1), "mask {mask:#010b}: {pushed:?}");
                }
            }
        }
    }
}
