//! Robust traversal, robustness.md §7 tests T1 (through the BVH), T1b, T7 and T7b
//! (§4 explains the slab test's failure modes and has the measurements the
//! thresholds come from). The brute-force half of T1 is in `robustness_triangle.rs`.
//!
//! * **T1 through the BVH.** The same five closed icospheres as T1 (R = 1e-3, 1,
//!   1e3 at the origin, R = 1 at (1e3, 1e3, 1e3), R = 2 at Embree's
//!   (148376, 1234, −223423)), now with robustness.md's full counts, 10⁵ rays aimed at
//!   f32 points of shared edges and 2.5·10⁴ at vertices, from inside, through
//!   a3's [`Bvh`] at leaf sizes 1 and 4. Threshold **0 rays with no hit**. Through a
//!   BVH a ray must also get past every box on the way to the triangle it hits, and
//!   an edge- or vertex-aimed ray meets the triangles' boxes exactly at their rims.
//!   Negative control: the same rays through a "BVH" of one unpadded box per
//!   triangle tested with the naive slab test ([`tests::stress::slab_hit_naive`])
//!   in front of the *watertight* kernel: rays fall through.
//! * **T1b, Embree's `WatertightTest`** (`tutorials/verify/verify.cpp`): a UV sphere
//!   of radius 2 with 200 rings at (148376, 1234, −223423), rays from inside in
//!   random directions, and a 12 × 12 plane of 200 × 200 quads at x = 148376, hit
//!   from 3 units in front, 10⁵ rays each through the BVH. Threshold Embree's
//!   **failure rate ≤ 2·10⁻⁵**. Random rays and a far-away mesh hide cracks (the
//!   slides' Cramer test passes this too, see the printout), which is why T1 aims
//!   its rays. Negative control, to show the check can fail at all: the same sphere
//!   with one ring of triangles removed (a real hole) fails it.
//! * **T7, slab false misses.** 2·10⁵ random boxes (a third of them flat: zero
//!   thickness, as the box of an axis-aligned triangle), at scales 1e-30 … 1e30 and
//!   offsets of 10³ sizes, rays to exact points of their rims and corners from 1 to
//!   1000 sizes away (`d = target − o`, or normalised), and rays with 0 and −0.0
//!   direction components from origins in the planes of the faces (where 0·∞ = NaN).
//!   Reference: the slab test in f64 with division on the same f32 inputs; a *false
//!   miss* is a ray whose f64 entry distance is not after its exit distance (within
//!   10⁻⁹ relative, which only makes the reference stricter) that the f32 test
//!   rejects. Threshold **0 false misses** for [`Aabb::hit`] and for the 8-wide
//!   [`Node8::hit`] of the traversal (SSE, and AVX where the processor has it); rays
//!   with ±∞ or NaN components must not panic.
//!   Negative control: the naive slab test (no `1 + 2γ` factor, near plane by
//!   `d ≥ 0`, NaN-propagating min/max) misses several per cent.
//! * **T7b, BVH ≡ brute force.** `tests/tests/a3_accel.rs` already checks that the
//!   BVH returns brute force's hit bit for bit (object, primitive, t, and every
//!   field of the hit; closest-hit and any-hit; leaf sizes 1, 4, 16) on the default
//!   scene, the course scenes a1-course and a2-course, seven SPD scenes, rays aimed
//!   at shared edges and vertices of overlapping copies, and instanced scenes:
//!   about 9.2·10⁵ distinct rays. This file adds the case robustness.md singles out,
//!   a scene of many axis-aligned, coplanar and edge-sharing triangles (a box of grid
//!   walls with a coplanar floor grid, a block and a tessellated sphere) with camera,
//!   random, axis-aligned (±0.0 components) and edge-aimed rays, plus the Cornell box
//!   and a4-course scenes (when the shared scene folder is present): 2.3·10⁵ more
//!   rays, so about 1.15·10⁶ in all. Threshold **0 mismatches** in (object,
//!   primitive, bits of t). Negative control: how many of these hits a leaf-size-1
//!   BVH with unpadded boxes and the naive slab test would certainly lose (the box
//!   of the very triangle brute force hits is rejected).

use std::sync::Arc;

use a1_casting::brute_force::BruteForce;
use a1_casting::triangle::{self, TriangleRay};
use a3_accel::aabb::{Aabb, SlabRay};
use a3_accel::node_test::{Avx, NodeTest, Sse};
use a3_accel::wide::{ChildRef, Node8, WIDTH};
use a3_accel::{Bvh, BvhOptions};
use common::camera::Camera;
use common::math::{DVec3, Vec3};
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::{Mesh, Scene, Shape, generate};
use common::stats::RayStats;
use tests::stress::{
    CramerBruteForce, Rng, aimed_rays, count_fall_through, edges, grid_plane, icosphere, mesh_scene, object, percent,
    slab_hit_naive, uv_sphere,
};
use tests::{load_at, project_scene, shared_scenes};

// ---------------------------------------------------------------------------
// T1 through the BVH
// ---------------------------------------------------------------------------

/// robustness.md's counts per mesh: through the BVH they cost little.
const EDGE_RAYS: usize = 100_000;
const VERTEX_RAYS: usize = 25_000;

/// **Negative control, not a real BVH**: brute force in which every triangle is
/// guarded by its own exact (unpadded) bounding box, tested with the naive slab
/// test, in front of a1's watertight kernel — what a leaf-size-1 BVH without
/// Ize's conservative bound and without padded boxes does.
struct NaiveBoxedTriangles {
    triangles: Vec<([Vec3; 3], Aabb)>,
}

impl NaiveBoxedTriangles {
    fn new(mesh: &Mesh) -> Self {
        let triangles = mesh
            .triangles
            .iter()
            .map(|t| {
                let p = t.map(|i| mesh.positions[i as usize]);
                (p, Aabb::of_points(&p))
            })
            .collect();
        Self { triangles }
    }

    fn hits(&self, ray: &Ray) -> bool {
        let pre = TriangleRay::new(ray);
        self.triangles.iter().any(|(p, b)| {
            slab_hit_naive(b, ray, f32::INFINITY) && triangle::intersect(*p, &pre, f32::INFINITY).is_some()
        })
    }
}

/// One T1 mesh through the BVH (leaf sizes 1 and 4, both node tests), then the negative control.
fn t1_bvh(mesh_name: &str, radius: f64, center: DVec3, seed: u64) -> (usize, usize) {
    let mesh = icosphere(radius, center);
    let scene = mesh_scene(mesh.clone());
    let (edge, vertex) = aimed_rays(&mesh, radius, center, (EDGE_RAYS, VERTEX_RAYS), seed);
    // Leaf sizes 1 and 4 with the node test the processor allows (AVX here), 4 with SSE too.
    for (leaf_size, avx) in [(1, true), (4, true), (4, false)] {
        let bvh = Bvh::new(&scene, &BvhOptions { leaf_size, avx });
        let leaf_size = format!("{leaf_size} ({})", bvh.node_test());
        let (e, v) = (count_fall_through(&bvh, &edge), count_fall_through(&bvh, &vertex));
        eprintln!(
            "T1 {mesh_name}, BVH leaf size {leaf_size}: fall-through {e}/{} edge rays, {v}/{} vertex rays",
            edge.len(),
            vertex.len()
        );
        assert_eq!((e, v), (0, 0), "T1 {mesh_name}, BVH leaf size {leaf_size}: rays slipped through the closed mesh");
    }
    // The negative control on a fifth of the rays (it tests every triangle).
    let naive = NaiveBoxedTriangles::new(&mesh);
    let (edge, vertex) = (&edge[..EDGE_RAYS / 5], &vertex[..VERTEX_RAYS / 5]);
    let e = edge.iter().filter(|r| !naive.hits(r)).count();
    let v = vertex.iter().filter(|r| !naive.hits(r)).count();
    eprintln!(
        "T1 {mesh_name}, negative control (naive slab, unpadded boxes, watertight kernel): fall-through {e}/{} edge \
         rays ({:.3} %), {v}/{} vertex rays ({:.3} %)",
        edge.len(),
        percent(e, edge.len()),
        vertex.len(),
        percent(v, vertex.len())
    );
    (e, v)
}

#[test]
fn t1_watertight_through_the_bvh() {
    let mut naive = 0;
    for (i, (name, radius, center)) in [
        ("R=1 at 0", 1.0, DVec3::ZERO),
        ("R=1e-3 at 0", 1e-3, DVec3::ZERO),
        ("R=1e3 at 0", 1e3, DVec3::ZERO),
        ("R=1 at (1e3,1e3,1e3)", 1.0, DVec3::splat(1e3)),
        ("R=2 at (148376,1234,-223423)", 2.0, DVec3::new(148_376.0, 1234.0, -223_423.0)),
    ]
    .into_iter()
    .enumerate()
    {
        let (e, v) = t1_bvh(name, radius, center, 110 + i as u64);
        naive += e + v;
    }
    assert!(naive > 0, "T1 (BVH): the negative control should let rays through");
}

// ---------------------------------------------------------------------------
// T1b: Embree's WatertightTest
// ---------------------------------------------------------------------------

const EMBREE_POS: DVec3 = DVec3::new(148_376.0, 1234.0, -223_423.0);
const T1B_RAYS: usize = 100_000;

/// Embree's sphere rays: origin `pos + U[−1,1]³` (computed in f32, as Embree's
/// `Vec3fa` sum is), direction `U[−1,1]³`.
fn embree_sphere_rays(rng: &mut Rng, n: usize) -> Vec<Ray> {
    let pos = EMBREE_POS.as_vec3();
    (0..n).map(|_| Ray::new(pos + rng.in_cube(1.0).as_vec3(), rng.in_cube(1.0).as_vec3())).collect()
}

/// Embree's plane rays: from (pos.x − 3, 0, 0), direction (1, U[−1,1], U[−1,1]).
fn embree_plane_rays(rng: &mut Rng, n: usize) -> Vec<Ray> {
    let origin = Vec3::new(EMBREE_POS.x as f32 - 3.0, 0.0, 0.0);
    (0..n).map(|_| Ray::new(origin, Vec3::new(1.0, rng.range(-1.0, 1.0) as f32, rng.range(-1.0, 1.0) as f32))).collect()
}

fn embree_plane() -> Mesh {
    let corner = DVec3::new(EMBREE_POS.x, -6.0, -6.0);
    grid_plane(corner, DVec3::new(0.0, 0.0, 12.0), DVec3::new(0.0, 12.0, 0.0), 200, 200)
}

/// Embree's verdict: the failure rate must not exceed 2·10⁻⁵.
fn embree_passes(failures: usize, rays: usize) -> bool {
    failures as f64 / rays as f64 <= 2e-5
}

#[test]
fn t1b_embree_watertight_replica() {
    let mut rng = Rng::new(120);
    let sphere = uv_sphere(EMBREE_POS, 2.0, 200);
    let plane = embree_plane();
    let sphere_rays = embree_sphere_rays(&mut rng, T1B_RAYS);
    let plane_rays = embree_plane_rays(&mut rng, T1B_RAYS);
    for (name, mesh, rays) in [("sphere", &sphere, &sphere_rays), ("plane", &plane, &plane_rays)] {
        let scene = mesh_scene(mesh.clone());
        let bvh = Bvh::new(&scene, &BvhOptions::default());
        let failures = count_fall_through(&bvh, rays);
        eprintln!(
            "T1b {name} ({} triangles), BVH: {failures}/{} rays fail (rate {:.1e}; Embree allows 2e-5)",
            mesh.triangles.len(),
            rays.len(),
            failures as f64 / rays.len() as f64
        );
        assert!(embree_passes(failures, rays.len()), "T1b {name}: failure rate above Embree's 2e-5");
        // The slides' Cramer test on a few rays (it is brute force over ~10⁵
        // triangles): it passes too — T1b cannot tell the two apart.
        let naive = count_fall_through(&CramerBruteForce::new(&scene), &rays[..200]);
        eprintln!("T1b {name}, Cramer + fixed ε (brute force, 200 rays): {naive} fail");
    }
    // Negative control: a real hole, one ring of the sphere (1/200 of its rings,
    // ≈ 0.8 % of its area at the equator) removed.
    let mut holed = sphere.clone();
    let ring = |t: &[u32; 3]| t.iter().all(|&i| i != 0 && (i - 1) / 400 >= 99 && (i - 1) / 400 <= 100);
    holed.triangles.retain(|t| !ring(t));
    assert!(holed.triangles.len() < sphere.triangles.len());
    let scene = mesh_scene(holed);
    let failures = count_fall_through(&Bvh::new(&scene, &BvhOptions::default()), &sphere_rays);
    eprintln!(
        "T1b negative control (sphere with one ring removed): {failures}/{} rays fail (rate {:.1e})",
        sphere_rays.len(),
        failures as f64 / sphere_rays.len() as f64
    );
    assert!(!embree_passes(failures, sphere_rays.len()), "T1b: the holed sphere should fail the check");
}

// ---------------------------------------------------------------------------
// T7: slab false misses
// ---------------------------------------------------------------------------

/// The slab test in f64 with division on the same f32 inputs: the signed margin
/// `t_exit − t_enter` by which the ray meets the closed box with t ≥ 0 (negative:
/// a miss), relative to the distances involved; `None` when a direction component
/// is not finite (no reference).
fn reference_margin(b: &Aabb, ray: &Ray) -> Option<f64> {
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    let mut scale = 0.0f64;
    for a in 0..3 {
        let (o, d) = (f64::from(ray.origin[a]), f64::from(ray.dir[a]));
        let (lo, hi) = (f64::from(b.lo[a]), f64::from(b.hi[a]));
        if !d.is_finite() || !o.is_finite() {
            return None;
        }
        if d == 0.0 {
            if o < lo || o > hi {
                return Some(-1.0);
            }
            continue;
        }
        let (n, f) = if d > 0.0 { ((lo - o) / d, (hi - o) / d) } else { ((hi - o) / d, (lo - o) / d) };
        scale = scale.max(n.abs()).max(f.abs());
        t0 = t0.max(n);
        t1 = t1.min(f);
    }
    if t1.is_infinite() {
        return Some(if t0 <= t1 { 1.0 } else { -1.0 });
    }
    Some((t1 - t0) / scale.max(f64::MIN_POSITIVE))
}

/// A ray meets the box in exact arithmetic if the f64 margin is above −10⁻⁹ (f64
/// computes the margin to ~10⁻¹⁶; rays within 10⁻⁹ of grazing count as hits, which
/// only makes the check stricter: the robust f32 test widens by ~6·10⁻⁷).
const TIE: f64 = 1e-9;

/// Eight boxes as a wide node, box i in slot i.
fn node_of(boxes: [Aabb; WIDTH]) -> Node8 {
    let mut node = Node8::EMPTY;
    for (slot, b) in boxes.iter().enumerate() {
        node.set_child(slot, b, ChildRef::default());
    }
    node
}

/// The children of `node` the ray meets below `t_max` ([`Node8::hit`]), child i in
/// bit i: the SSE test's answer, which the AVX test, wherever the processor has it,
/// must give too, with the same entry distances to the bit.
fn met_bits(node: &Node8, slab: &SlabRay, t_max: f32) -> u32 {
    let sse = Sse.hit(node, &Sse.ray(slab), t_max);
    if let Some(avx) = Avx::available() {
        let got = avx.hit(node, &avx.ray(slab), t_max);
        let bits = |m: &a3_accel::node_test::ChildrenMet| {
            (0..WIDTH).filter(|&i| m.mask >> i & 1 == 1).map(|i| m.t[i / 4][i % 4].to_bits()).collect::<Vec<_>>()
        };
        assert_eq!((got.mask, bits(&got)), (sse.mask, bits(&sse)), "the AVX node test differs: {slab:?} t_max {t_max}");
    }
    sse.mask
}

#[derive(Debug, Default)]
struct SlabCounts {
    rays: usize,
    reference_hits: usize,
    robust_misses: usize,
    wide_misses: usize,
    naive_misses: usize,
    /// Of the reference hits, those aimed at a rim with no zero direction component.
    rim_hits: usize,
    /// The naive test's misses among those.
    naive_rim_misses: usize,
}

/// A random f32 box of size ~`scale` at `offset` (flat in one axis for `flat`).
fn random_box(rng: &mut Rng, scale: f64, offset: DVec3, flat: bool) -> Aabb {
    let lo = offset + rng.in_cube(scale);
    let mut size = DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * scale + DVec3::splat(1e-3 * scale);
    if flat {
        size[rng.below(3)] = 0.0;
    }
    let lo = lo.as_vec3();
    Aabb::new(lo, (lo.as_dvec3() + size).as_vec3())
}

/// An f32 point of the box's rim: two coordinates (three for a corner) on the
/// bounds, the rest uniform between them.
fn rim_point(rng: &mut Rng, b: &Aabb, corner: bool) -> Vec3 {
    let mut p = Vec3::ZERO;
    for a in 0..3 {
        p[a] = (f64::from(b.lo[a]) + rng.uniform() * f64::from(b.hi[a] - b.lo[a])) as f32;
        p[a] = p[a].clamp(b.lo[a], b.hi[a]);
    }
    let free = rng.below(3);
    for a in 0..3 {
        if a != free || corner {
            p[a] = if rng.uniform() < 0.5 { b.lo[a] } else { b.hi[a] };
        }
    }
    p
}

/// The rays of case `i` at box `b`: aimed at the rim (unnormalised or normalised
/// direction), or axis-parallel with exact ±0.0 components from an origin whose
/// zero-direction coordinates lie on the box's bounds (0·∞ = NaN) or inside.
fn slab_ray(rng: &mut Rng, b: &Aabb, i: usize) -> Ray {
    let size = f64::from((b.hi - b.lo).max_element()).max(f64::from(b.hi.abs().max_element()) * 1e-6);
    let target = rim_point(rng, b, i % 7 == 0);
    match i % 4 {
        0 | 1 => {
            let k = rng.log_uniform(0.0, 3.0) * size;
            let o = (target.as_dvec3() + rng.unit_vector() * k).as_vec3();
            let d = target - o;
            Ray::new(o, if i % 4 == 0 { d } else { d.normalize_or(d) })
        }
        2 => {
            // Grazing: origin in the plane of a face (one coordinate on a bound),
            // moving with that direction component exactly ±0.0.
            let k = rng.log_uniform(0.0, 3.0) * size;
            let mut o = (target.as_dvec3() + rng.unit_vector() * k).as_vec3();
            let mut d = target - o;
            let axis = rng.below(3);
            o[axis] = target[axis];
            d[axis] = if rng.uniform() < 0.5 { 0.0 } else { -0.0 };
            Ray::new(o, d)
        }
        _ => {
            // Axis-parallel along one axis, the other two components ±0.0.
            let axis = rng.below(3);
            let mut o = target;
            let away = rng.log_uniform(0.0, 3.0) * size;
            let sign = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
            o[axis] = (f64::from(target[axis]) - sign * away) as f32;
            let mut d = Vec3::new(
                if rng.uniform() < 0.5 { 0.0 } else { -0.0 },
                if rng.uniform() < 0.5 { 0.0 } else { -0.0 },
                if rng.uniform() < 0.5 { 0.0 } else { -0.0 },
            );
            d[axis] = sign as f32;
            Ray::new(o, d)
        }
    }
}

fn slab_counts(cases: usize, seed: u64) -> SlabCounts {
    let mut rng = Rng::new(seed);
    let mut c = SlabCounts::default();
    let scales = [1e-30, 1e-3, 1.0, 1e3, 1e30];
    for i in 0..cases {
        let scale = scales[i % scales.len()];
        let offset = if i / scales.len() % 2 == 0 { DVec3::ZERO } else { rng.unit_vector() * 1e3 * scale };
        let b = random_box(&mut rng, scale, offset, i % 3 == 0);
        // i selects the scale (i % 5) and the offset (i / 5 % 2); i / 10 the kind of
        // ray, so that every kind meets every scale and offset.
        let ray = slab_ray(&mut rng, &b, i / 10);
        let Some(margin) = reference_margin(&b, &ray) else { continue };
        c.rays += 1;
        if margin < -TIE {
            continue;
        }
        c.reference_hits += 1;
        let slab = SlabRay::new(&ray);
        c.robust_misses += usize::from(b.hit(&slab, f32::INFINITY).is_none());
        // The box in every slot in turn (both halves of the node), random ones around it.
        let slot = i % WIDTH;
        let mut boxes = [0; WIDTH].map(|_| random_box(&mut rng, scale, offset, false));
        boxes[slot] = b;
        c.wide_misses += usize::from(met_bits(&node_of(boxes), &slab, f32::INFINITY) >> slot & 1 == 0);
        let naive_miss = !slab_hit_naive(&b, &ray, f32::INFINITY);
        c.naive_misses += usize::from(naive_miss);
        if (i / 10) % 4 < 2 {
            c.rim_hits += 1;
            c.naive_rim_misses += usize::from(naive_miss);
        }
    }
    c
}

#[test]
fn t7_slab_test_has_no_false_misses() {
    let c = slab_counts(200_000, 70);
    eprintln!(
        "T7: {} rays, {} meet their box (f64); false misses: Aabb::hit {}, Node8::hit {}; negative control (naive \
         slab) {} ({:.2} %; {:.2} % of the {} rim-aimed rays, the rest are ±0.0 and 0·∞ rays)",
        c.rays,
        c.reference_hits,
        c.robust_misses,
        c.wide_misses,
        c.naive_misses,
        percent(c.naive_misses, c.reference_hits),
        percent(c.naive_rim_misses, c.rim_hits),
        c.rim_hits
    );
    assert!(c.reference_hits > 100_000, "T7: too few rays meet their box to prove anything");
    assert_eq!(c.robust_misses, 0, "T7: Aabb::hit rejected rays that meet the box");
    assert_eq!(c.wide_misses, 0, "T7: Node8::hit rejected rays that meet the box");
    assert!(c.naive_rim_misses > 0, "T7: the negative control should miss rim-aimed rays");
}

/// The −0.0 case of robustness.md §4.3, and a ray in the plane of a face: the naive
/// test misses both, the robust ones do not.
#[test]
fn t7_negative_zero_and_face_plane_rays() {
    let unit = Aabb::new(Vec3::ZERO, Vec3::ONE);
    let mut boxes = [Aabb::EMPTY; WIDTH];
    boxes[0] = unit;
    let node = node_of(boxes);
    let straight = Ray::new(Vec3::new(0.5, 0.5, -5.0), Vec3::new(-0.0, -0.0, 1.0));
    // In the plane z = 0 of a face, moving along x: (0 − 0)·∞ = NaN on the last axis.
    let in_face = Ray::new(Vec3::new(-5.0, 0.5, 0.0), Vec3::new(1.0, 0.0, 0.0));
    for ray in [straight, in_face] {
        let slab = SlabRay::new(&ray);
        assert_eq!(unit.hit(&slab, f32::INFINITY), Some(5.0), "{ray:?}");
        assert_eq!(met_bits(&node, &slab, f32::INFINITY), 0b0001, "{ray:?}");
    }
    assert!(!slab_hit_naive(&unit, &straight, f32::INFINITY), "−0.0 with `d ≥ 0`: the naive test misses");
    assert!(!slab_hit_naive(&unit, &in_face, f32::INFINITY), "0·∞ = NaN: the naive test misses");
}

/// Infinite and NaN components: no panic, and a box around the origin is never
/// missed by a ray with a finite origin (t = 0 is inside it).
#[test]
fn t7_infinite_and_nan_components_are_safe() {
    let values = [0.0, -0.0, 1.0, -1.0, 1e-30, f32::INFINITY, f32::NEG_INFINITY, f32::NAN];
    let b = Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0));
    let node = node_of([b; WIDTH]);
    let mut checked = 0;
    for &x in &values {
        for &y in &values {
            for &z in &values {
                let d = Vec3::new(x, y, z);
                for o in [Vec3::ZERO, Vec3::new(1.0, 0.5, -1.0), Vec3::new(5.0, 0.0, 0.0)] {
                    let slab = SlabRay::new(&Ray::new(o, d));
                    for t_max in [f32::INFINITY, 1.0, 0.0] {
                        let scalar = b.hit(&slab, t_max);
                        let met = met_bits(&node, &slab, t_max);
                        if b.contains(o) && !d.is_nan() {
                            checked += 1;
                            assert!(scalar.is_some() && met == 0xff, "{o:?} {d:?} {t_max}: origin inside");
                        }
                        if let Some(t) = scalar {
                            assert!(!t.is_nan(), "{o:?} {d:?}: NaN entry distance");
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

// ---------------------------------------------------------------------------
// T7b: BVH ≡ brute force on axis-aligned, coplanar, edge-sharing geometry
// ---------------------------------------------------------------------------

/// A box of grid walls (5 sides of [−2, 2]³, 6 × 6 quads each), a floor grid of
/// 12 × 12 quads coplanar with the bottom wall, an axis-aligned block and a
/// tessellated sphere: many flat bounding boxes, coplanar overlaps and shared edges.
fn grid_box_scene() -> Scene {
    let mut objects = Vec::new();
    let mut mesh = |m: Mesh| objects.push(object(Shape::Mesh(Arc::new(m))));
    let (x, y, z) = (DVec3::X * 4.0, DVec3::Y * 4.0, DVec3::Z * 4.0);
    let c = DVec3::splat(-2.0);
    mesh(grid_plane(c, x, z, 6, 6)); // floor
    mesh(grid_plane(c + y, x, z, 6, 6)); // ceiling
    mesh(grid_plane(c, y, z, 6, 6)); // left
    mesh(grid_plane(c + x, y, z, 6, 6)); // right
    mesh(grid_plane(c, x, y, 6, 6)); // back
    mesh(grid_plane(c, x, z, 12, 12)); // coplanar with the floor
    // A block [−1.2, −0.2] × [−2, −0.5] × [−1, 0] of six grid faces.
    let (lo, e) = (DVec3::new(-1.2, -2.0, -1.0), DVec3::new(1.0, 1.5, 1.0));
    let (ex, ey, ez) = (DVec3::X * e.x, DVec3::Y * e.y, DVec3::Z * e.z);
    for (corner, u, v) in
        [(lo, ex, ey), (lo + ez, ex, ey), (lo, ex, ez), (lo + ey, ex, ez), (lo, ey, ez), (lo + ex, ey, ez)]
    {
        mesh(grid_plane(corner, u, v, 2, 2));
    }
    let mut ball = generate::icosphere(2);
    for p in &mut ball.positions {
        *p = (p.as_dvec3() * 0.7 + DVec3::new(0.9, -1.3, 0.4)).as_vec3();
    }
    mesh(ball);
    mesh(generate::icosphere(1));
    let mut scene = tests::stress::scene_of(objects);
    scene.camera.eye = Vec3::new(0.0, 0.0, 6.0);
    scene
}

/// `count` rays at `scene`: camera rays through random image points, rays from
/// random points of the bounds in random directions (a fifth axis-aligned with
/// ±0.0 components), and rays aimed at f32 points of random mesh edges and at
/// vertices.
fn t7b_rays(scene: &Scene, count: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng::new(seed);
    let bounds = Bvh::new(scene, &BvhOptions::default()).bounds();
    let (lo, hi) = (bounds.lo.as_dvec3(), bounds.hi.as_dvec3());
    let camera = Camera::new(scene.camera, 101, 101).expect("camera");
    let meshes: Vec<&Mesh> =
        scene.objects.iter().filter_map(|o| if let Shape::Mesh(m) = &o.shape { Some(&**m) } else { None }).collect();
    let mesh_edges: Vec<Vec<[u32; 2]>> = meshes.iter().map(|m| edges(m)).collect();
    let inside = |rng: &mut Rng| (lo + (hi - lo) * DVec3::new(rng.uniform(), rng.uniform(), rng.uniform())).as_vec3();
    (0..count)
        .map(|i| match i % 4 {
            0 => camera.ray(rng.range(0.0, 100.0) as f32, rng.range(0.0, 100.0) as f32),
            1 => {
                let o = inside(&mut rng);
                if i % 20 == 1 {
                    let mut d = Vec3::new(-0.0, 0.0, -0.0);
                    d[rng.below(3)] = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
                    Ray::new(o, d)
                } else {
                    Ray::new(o, rng.unit_vector().as_vec3())
                }
            }
            _ if meshes.is_empty() => Ray::new(inside(&mut rng), rng.unit_vector().as_vec3()),
            k => {
                let m = rng.below(meshes.len());
                let target = if k == 2 && !mesh_edges[m].is_empty() {
                    let [a, b] = mesh_edges[m][rng.below(mesh_edges[m].len())].map(|v| meshes[m].positions[v as usize]);
                    a + rng.uniform() as f32 * (b - a)
                } else {
                    meshes[m].positions[rng.below(meshes[m].positions.len())]
                };
                let o = if rng.uniform() < 0.5 { camera.ray(50.0, 50.0).origin } else { inside(&mut rng) };
                let d = target - o;
                Ray::new(o, if i % 8 < 4 { d } else { d.normalize_or(d) })
            }
        })
        .collect()
}

fn key(h: &Option<Hit>) -> Option<(u32, u32, u32)> {
    h.as_ref().map(|h| (h.object, h.primitive, h.t.to_bits()))
}

/// The triangle of `scene` a hit names, if it is a triangle.
fn hit_triangle(scene: &Scene, h: &Hit) -> Option<[Vec3; 3]> {
    match &scene.objects[h.object as usize].shape {
        Shape::Triangle { vertices } => Some(*vertices),
        Shape::Mesh(m) => Some(m.triangles[h.primitive as usize].map(|i| m.positions[i as usize])),
        _ => None,
    }
}

/// T7b on one scene: BVH (leaf sizes 1 and 4) against brute force; returns the rays
/// traced and the negative control's certain losses.
fn t7b(name: &str, scene: &Scene, count: usize, seed: u64) -> (usize, usize) {
    let rays = t7b_rays(scene, count, seed);
    let brute = BruteForce::new(scene);
    let mut stats = RayStats::default();
    let expected: Vec<Option<Hit>> = rays.iter().map(|r| brute.intersect(r, f32::INFINITY, &mut stats)).collect();
    let hits = expected.iter().filter(|h| h.is_some()).count();
    for (leaf_size, avx) in [(1, true), (4, true), (4, false)] {
        let bvh = Bvh::new(scene, &BvhOptions { leaf_size, avx });
        let leaf_size = format!("{leaf_size} ({})", bvh.node_test());
        let bad: Vec<usize> = (0..rays.len())
            .filter(|&i| key(&bvh.intersect(&rays[i], f32::INFINITY, &mut stats)) != key(&expected[i]))
            .collect();
        eprintln!("T7b {name}, leaf size {leaf_size}: {} mismatches of {} rays ({hits} hit)", bad.len(), rays.len());
        assert!(bad.is_empty(), "T7b {name}, leaf size {leaf_size}: e.g. ray {:?}", rays[bad[0]]);
    }
    assert!(hits > count / 4, "T7b {name}: only {hits} of {count} rays hit");
    // Negative control: the hit triangle's own unpadded box, naive slab test.
    let lost = rays
        .iter()
        .zip(&expected)
        .filter(|(r, h)| {
            let Some(h) = h else { return false };
            // In the object's space, where its triangles and their boxes are.
            let object = &scene.objects[h.object as usize];
            let local = object.transform.as_ref().map_or(**r, |t| t.ray_to_object(r));
            hit_triangle(scene, h).is_some_and(|p| !slab_hit_naive(&Aabb::of_points(&p), &local, f32::INFINITY))
        })
        .count();
    eprintln!(
        "T7b {name}, negative control (naive slab, unpadded leaf boxes): {lost} hits certainly lost ({:.3} % of hits)",
        percent(lost, hits)
    );
    (rays.len(), lost)
}

#[test]
fn t7b_bvh_equals_brute_force_on_axis_aligned_and_coplanar_geometry() {
    let (rays, lost) = t7b("grid box", &grid_box_scene(), 120_000, 71);
    assert!(lost > 0, "T7b: the negative control should lose hits");
    eprintln!(
        "T7b: {rays} rays on the grid box (2.3e5 with the Cornell box and a4-course), plus ~9.2e5 in a3_accel.rs"
    );
}

/// T7b on the Cornell box and the a4-course scene (their meshes are third-party).
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn t7b_bvh_equals_brute_force_on_the_cornell_box_and_a4_course() {
    let _ = shared_scenes();
    for (i, (file, count)) in [("cornell-box.toml", 100_000), ("a4-course.toml", 10_000)].into_iter().enumerate() {
        let scene = load_at(&project_scene(file), 64, 64);
        t7b(file, &scene, count, 72 + i as u64);
    }
}
