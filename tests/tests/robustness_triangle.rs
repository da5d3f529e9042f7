//! Ray/triangle robustness, robustness.md §7 tests T1, T2 and T3 (§1 explains the
//! failure modes and has the measurements the thresholds come from).
//!
//! * **T1, watertightness.** A closed icosphere (level 3, 1280 triangles) around
//!   every ray origin, at radius 1e-3, 1 and 1e3 at the origin, R = 1 at
//!   (1e3, 1e3, 1e3) and R = 2 at Embree's (148376, 1234, −223423); per mesh 5·10⁴
//!   rays aimed at f32 points on shared edges and 1.25·10⁴ at vertices, from inside
//!   (see [`EDGE_RAYS`]). Threshold **0 rays with no hit**
//!   (pbrt-v4's `Triangle.Watertight` needs a hit for every ray; Embree allows 2e-5,
//!   i.e. none at these counts). Here through brute force; [`assert_watertight`] is
//!   generic over the aggregate, so the BVH is one more line per case.
//!   Negative control: the slides' Cramer test with fixed epsilons lets ~10 % of
//!   edge and ~5 % of vertex rays through at R = 1 and 1e3, and all of them at
//!   R = 1e-3 (robustness.md measured 5.2 % / 2.0 % and 100 %). Far from the origin
//!   it passes (at Embree's position), which is why T1 is not run there alone.
//! * **T2, hit accuracy** (Embree's `TriangleHitTest`): rays from (0, 0, −s) to
//!   interior points of the triangle s·{0, x̂, ŷ} with u, v ≥ 0.001; u, v, t, the hit
//!   point (relative to s) and the normal each within **16·ε** (Embree's bound), at
//!   scales s = 1, 2⁻¹⁰, 1e-3 and 1e3. Negative control: Cramer's fixed `|det| < 1e-6`
//!   loses every ray at s = 1e-3.
//! * **T3, degenerate, tiny and needle triangles.** Exactly collinear and
//!   repeated-vertex triangles must never be hit; rays to the centroid of needles
//!   (aspect 1e6), triangles with 1e-6 edges at the origin and 1e-3 edges at 1e3 must
//!   all hit (**100 %**); rays to random points must agree with an f64 reference
//!   wherever it is decisive (farther from an edge than 8ε of the coordinates);
//!   **0 NaN or infinite** values in any hit. Negative control: Cramer misses every
//!   centroid ray of the small triangles (its `|det| < 1e-6`) and hits zero-area
//!   ones, with NaN normals.

use a1_casting::brute_force::BruteForce;
use common::math::{DVec3, Vec3};
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::Shape;
use common::stats::RayStats;
use tests::stress::{
    CramerBruteForce, Rng, aimed_rays, count_fall_through, icosphere, mesh_scene, object, percent, scene_of,
};

// ---------------------------------------------------------------------------
// T1: watertightness
// ---------------------------------------------------------------------------

/// Edge-aimed and vertex-aimed rays per mesh: robustness.md's proposal (10⁵ +
/// 2.5·10⁴), 5× the counts at which it measured the naive tests failing 5–10 % of
/// the time (brute force tests each against all 1280 triangles: a few seconds).
const EDGE_RAYS: usize = 100_000;
const VERTEX_RAYS: usize = 25_000;
/// Of those, how many the (slower, non-robust) negative control traces.
const NAIVE_EDGE_RAYS: usize = 10_000;
const NAIVE_VERTEX_RAYS: usize = 2_500;

/// T1's check on any aggregate over the closed mesh: every ray hits.
fn assert_watertight<A: Aggregate>(aggregate_name: &str, aggregate: &A, mesh: &str, edge: &[Ray], vertex: &[Ray]) {
    let (e, v) = (count_fall_through(aggregate, edge), count_fall_through(aggregate, vertex));
    eprintln!(
        "T1 {mesh}, {aggregate_name}: fall-through {e}/{} edge rays, {v}/{} vertex rays",
        edge.len(),
        vertex.len()
    );
    assert_eq!((e, v), (0, 0), "T1 {mesh}, {aggregate_name}: rays slipped through the closed mesh");
}

/// One T1 mesh: the robust check through brute force, then the negative control.
/// `naive_fails` is whether robustness.md measured the Cramer baseline failing
/// visibly on this mesh (far from the origin it does not: coordinates there have few
/// significant bits relative to their differences, which is why T1 also has meshes
/// at the origin).
fn t1(mesh_name: &str, radius: f64, center: DVec3, seed: u64, naive_fails: bool) {
    let mesh = icosphere(radius, center);
    let (edge, vertex) = aimed_rays(&mesh, radius, center, (EDGE_RAYS, VERTEX_RAYS), seed);
    let scene = mesh_scene(mesh);
    assert_watertight("brute force", &BruteForce::new(&scene), mesh_name, &edge, &vertex);
    // Through the BVH (a3), at the full ray counts: robustness_bvh.rs.

    let naive = CramerBruteForce::new(&scene);
    let (edge, vertex) = (&edge[..NAIVE_EDGE_RAYS], &vertex[..NAIVE_VERTEX_RAYS]);
    let (e, v) = (count_fall_through(&naive, edge), count_fall_through(&naive, vertex));
    eprintln!(
        "T1 {mesh_name}, negative control (Cramer + fixed ε): fall-through {:.2} % of edge rays, {:.2} % of vertex rays",
        percent(e, edge.len()),
        percent(v, vertex.len())
    );
    if naive_fails {
        assert!(e + v > 0, "T1 {mesh_name}: the negative control should fail this test");
    }
}

#[test]
fn t1_watertight_unit_sphere_at_origin() {
    t1("R=1 at 0", 1.0, DVec3::ZERO, 11, true);
}

#[test]
fn t1_watertight_small_sphere_at_origin() {
    t1("R=1e-3 at 0", 1e-3, DVec3::ZERO, 12, true);
}

#[test]
fn t1_watertight_large_sphere_at_origin() {
    t1("R=1e3 at 0", 1e3, DVec3::ZERO, 13, true);
}

#[test]
fn t1_watertight_far_translations() {
    t1("R=1 at (1e3,1e3,1e3)", 1.0, DVec3::splat(1e3), 14, true);
    // Embree's WatertightTest position: even the naive test passes here (0.005 % /
    // 0 in robustness.md), so only the robust check is asserted.
    t1("R=2 at (148376,1234,-223423)", 2.0, DVec3::new(148_376.0, 1234.0, -223_423.0), 15, false);
}

// ---------------------------------------------------------------------------
// T2: accuracy of a well-conditioned hit
// ---------------------------------------------------------------------------

/// Largest of T2's five errors over the rays of one scale; `None` if a ray missed.
#[derive(Debug, Default)]
struct T2Errors {
    u: f64,
    v: f64,
    t: f64,
    p: f64,
    normal: f64,
    misses: usize,
}

fn t2_errors<A: Aggregate>(aggregate: &A, s: f32, rays: usize, seed: u64) -> T2Errors {
    let mut rng = Rng::new(seed);
    let mut e = T2Errors::default();
    let mut stats = RayStats::default();
    let (p1x, p2y) = (f64::from(s), f64::from(s));
    for _ in 0..rays {
        let (u, v) = loop {
            let (u, v) = (rng.range(0.001, 1.0), rng.range(0.001, 1.0));
            if u + v <= 0.999 {
                break (u, v);
            }
        };
        let target = Vec3::new((u * p1x) as f32, (v * p2y) as f32, 0.0);
        let origin = Vec3::new(0.0, 0.0, -s);
        // target − origin is exact: the ray meets the target at t = 1.
        let ray = Ray::new(origin, target - origin);
        let Some(hit) = aggregate.intersect(&ray, f32::INFINITY, &mut stats) else {
            e.misses += 1;
            continue;
        };
        let (u0, v0) = (f64::from(target.x) / p1x, f64::from(target.y) / p2y);
        e.u = e.u.max((f64::from(hit.uv.x) - u0).abs());
        e.v = e.v.max((f64::from(hit.uv.y) - v0).abs());
        e.t = e.t.max((f64::from(hit.t) - 1.0).abs());
        e.p = e.p.max((hit.point.as_dvec3() - target.as_dvec3()).length() / f64::from(s));
        // The normal faces the incoming ray (from below): −ẑ.
        e.normal = e.normal.max((hit.geometric_normal.as_dvec3() + DVec3::Z).length());
    }
    e
}

#[test]
fn t2_triangle_hit_accuracy() {
    let bound = 16.0 * f64::from(f32::EPSILON);
    for (i, s) in [1.0, 2f32.powi(-10), 1e-3, 1e3].into_iter().enumerate() {
        let scene = scene_of(vec![object(Shape::Triangle { vertices: [Vec3::ZERO, s * Vec3::X, s * Vec3::Y] })]);
        let e = t2_errors(&BruteForce::new(&scene), s, 10_000, 20 + i as u64);
        eprintln!("T2 scale {s}: {e:?} (bound {bound:.2e})");
        assert_eq!(e.misses, 0, "T2 scale {s}: rays to interior points missed");
        for (what, err) in [("u", e.u), ("v", e.v), ("t", e.t), ("point", e.p), ("normal", e.normal)] {
            assert!(err <= bound, "T2 scale {s}: {what} error {err:.3e} > 16ε");
        }
        if i == 0 || s == 1e-3 {
            let naive = t2_errors(&CramerBruteForce::new(&scene), s, 10_000, 20 + i as u64);
            eprintln!("T2 scale {s}, negative control (Cramer + fixed ε): {naive:?}");
            if s == 1e-3 {
                assert_eq!(naive.misses, 10_000, "T2: the negative control should lose every ray at scale 1e-3");
            }
        }
    }
}

// ---------------------------------------------------------------------------
// T3: degenerate, tiny and needle triangles
// ---------------------------------------------------------------------------

/// The ray's hit on triangle `p` in f64 on the same f32 inputs (Cramer's rule, no
/// epsilons): the barycentrics (b0, b1, b2) and t, or `None` when parallel.
fn reference_hit(p: [Vec3; 3], ray: &Ray) -> Option<(DVec3, f64)> {
    let [a, b, c] = p.map(Vec3::as_dvec3);
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let det3 = |c0: DVec3, c1: DVec3, c2: DVec3| c0.dot(c1.cross(c2));
    let (ab, ac, ao) = (a - b, a - c, a - o);
    let det = det3(ab, ac, d);
    if det == 0.0 {
        return None;
    }
    let beta = det3(ao, ac, d) / det;
    let gamma = det3(ab, ao, d) / det;
    Some((DVec3::new(1.0 - beta - gamma, beta, gamma), det3(ab, ac, ao) / det))
}

/// Distance from the point at `t` on `ray` to the nearest edge line of `p`, in f64.
fn edge_distance(p: [Vec3; 3], ray: &Ray, t: f64) -> f64 {
    let h = ray.origin.as_dvec3() + t * ray.dir.as_dvec3();
    let p = p.map(Vec3::as_dvec3);
    (0..3)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % 3]);
            (h - a).cross(b - a).length() / (b - a).length()
        })
        .fold(f64::INFINITY, f64::min)
}

/// What f32 can resolve of a ray's position against `p`'s edges: 8ε of the largest
/// coordinate involved (vertices, and vertices relative to the origin).
fn resolution(p: [Vec3; 3], ray: &Ray) -> f64 {
    let size = p.iter().map(|v| v.abs().max_element().max((*v - ray.origin).abs().max_element())).fold(0.0, f32::max);
    8.0 * f64::from(f32::EPSILON) * f64::from(size)
}

fn finite_hit(hit: &Hit) -> bool {
    hit.t.is_finite()
        && hit.point.is_finite()
        && hit.point_error.is_finite()
        && hit.geometric_normal.is_finite()
        && hit.shading_normal.is_finite()
        && hit.uv.is_finite()
}

/// A random f32 point on the grid of multiples of 2⁻¹⁰ in [−4, 4)³: sums of a few of
/// them are exact, so a, a + v, a + 2v are exactly collinear.
fn grid_point(rng: &mut Rng) -> Vec3 {
    let g = |rng: &mut Rng| (rng.range(-4096.0, 4096.0).floor() / 1024.0) as f32;
    Vec3::new(g(rng), g(rng), g(rng))
}

/// A random triangle similar to (0, 0, 0), (L, 0, 0), (L/2, w, 0), rotated randomly
/// and moved to `center`, computed in f64 and rounded once.
fn random_triangle(rng: &mut Rng, length: f64, width: f64, center: DVec3) -> [Vec3; 3] {
    let x = rng.unit_vector();
    let r = rng.unit_vector();
    let y = (r - x * x.dot(r)).normalize();
    let local = [DVec3::ZERO, DVec3::new(length, 0.0, 0.0), DVec3::new(0.5 * length, width, 0.0)];
    let centroid = DVec3::new(0.5 * length, width / 3.0, 0.0);
    local.map(|q| (center + x * (q.x - centroid.x) + y * (q.y - centroid.y)).as_vec3())
}

/// An origin `k` triangle sizes away from `target` (k log-uniform in [1, 100]),
/// on the side of the triangle's normal n or the other, a little off the normal.
fn origin_near(rng: &mut Rng, target: DVec3, n: DVec3, size: f64) -> Vec3 {
    let k = rng.log_uniform(0.0, 2.0) * size;
    let side = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
    (target + (n * side + rng.in_ball(0.5)) * k).as_vec3()
}

#[derive(Debug, Default)]
struct T3Counts {
    non_finite: usize,
    degenerate_hits: usize,
    centroid_rays: usize,
    centroid_misses: usize,
    random_rays: usize,
    /// Of those, per kind: needles, tiny triangles at the origin, small ones at 1e3.
    random_rays_by_kind: [usize; 3],
    random_disagreements: usize,
    too_close_to_call: usize,
}

/// Traces rays at the kinds of small and degenerate triangles of T3 through
/// `aggregate_of` (an aggregate over a one-triangle scene).
fn t3_counts<F: FnMut(&common::scene::Scene, &Ray) -> Option<Hit>>(mut trace: F, seed: u64) -> T3Counts {
    let mut rng = Rng::new(seed);
    let mut c = T3Counts::default();
    // Exactly zero-area triangles: collinear and with repeated vertices.
    for i in 0..400 {
        let a = grid_point(&mut rng);
        let v = grid_point(&mut rng) * 0.25;
        let b = grid_point(&mut rng);
        let tri = match i % 4 {
            0 => [a, a + v, a + v + v],
            1 => [a, a, b],
            2 => [a, b, b],
            _ => [a, a + v + v, a + v],
        };
        let scene = scene_of(vec![object(Shape::Triangle { vertices: tri })]);
        let span = (tri[2] - tri[0]).max((tri[1] - tri[0]).abs()).as_dvec3().length().max(1e-3);
        for _ in 0..50 {
            let s = rng.uniform() as f32;
            let target = tri[0] + s * (tri[1] - tri[0]) + (1.0 - s) * rng.uniform() as f32 * (tri[2] - tri[1]);
            let n = rng.unit_vector();
            let o = origin_near(&mut rng, target.as_dvec3(), n, span);
            let ray = Ray::new(o, target - o);
            if let Some(h) = trace(&scene, &ray) {
                c.degenerate_hits += 1;
                c.non_finite += usize::from(!finite_hit(&h));
            }
        }
    }
    // Needles (aspect 1e6), tiny triangles at the origin, small ones far away.
    let kinds = [(1.0, 1e-6, DVec3::ZERO), (1e-6, 0.8e-6, DVec3::ZERO), (1e-3, 0.8e-3, DVec3::splat(1e3))];
    for (kind, &(length, width, center)) in kinds.iter().enumerate() {
        for _ in 0..300 {
            let center = center + rng.in_cube(0.1 * length);
            let tri = random_triangle(&mut rng, length, width, center);
            let scene = scene_of(vec![object(Shape::Triangle { vertices: tri })]);
            let n = (tri[1] - tri[0]).as_dvec3().cross((tri[2] - tri[0]).as_dvec3()).normalize();
            let centroid = ((tri[0].as_dvec3() + tri[1].as_dvec3() + tri[2].as_dvec3()) / 3.0).as_vec3();
            for j in 0..20 {
                // Ray to the centroid (j = 0..10) or to a random point inside.
                let (target, is_centroid) = if j < 10 {
                    (centroid, true)
                } else {
                    let (r1, r2) = (rng.uniform(), rng.uniform());
                    let (b1, b2) = if r1 + r2 > 1.0 { (1.0 - r1, 1.0 - r2) } else { (r1, r2) };
                    let [p0, p1, p2] = tri.map(Vec3::as_dvec3);
                    ((p0 + b1 * (p1 - p0) + b2 * (p2 - p0)).as_vec3(), false)
                };
                // 1–100 widths away: the f32 direction (relative error ε) must
                // still point within the needle's width of its centroid.
                let o = origin_near(&mut rng, target.as_dvec3(), n, width);
                let ray = Ray::new(o, target - o);
                let hit = trace(&scene, &ray);
                if let Some(h) = &hit {
                    c.non_finite += usize::from(!finite_hit(h));
                }
                // The f64 reference on the same f32 inputs. Where it passes closer
                // to an edge than f32 can resolve (8ε of the coordinates' size) the
                // answer is too close to call; T1 covers those rays.
                let Some((b, t)) = reference_hit(tri, &ray) else { continue };
                if !is_centroid && edge_distance(tri, &ray, t) < resolution(tri, &ray) {
                    c.too_close_to_call += 1;
                    continue;
                }
                let margin = b.min_element();
                let expected = margin > 0.0 && t > 0.0;
                if is_centroid {
                    assert!(expected, "T3: the f64 reference should hit the centroid of {tri:?}");
                    c.centroid_rays += 1;
                    c.centroid_misses += usize::from(hit.is_none());
                } else {
                    c.random_rays += 1;
                    c.random_rays_by_kind[kind] += 1;
                    c.random_disagreements += usize::from(hit.is_some() != expected);
                }
            }
        }
    }
    c
}

#[test]
fn t3_degenerate_tiny_and_needle_triangles() {
    let mut stats = RayStats::default();
    let robust = t3_counts(|scene, ray| BruteForce::new(scene).intersect(ray, f32::INFINITY, &mut stats), 30);
    eprintln!("T3 watertight: {robust:?}");
    assert_eq!(robust.non_finite, 0, "T3: NaN or infinite values in hits");
    assert_eq!(robust.degenerate_hits, 0, "T3: zero-area triangles were hit");
    assert!(robust.centroid_rays >= 8000, "T3: too few centroid rays were checked");
    assert_eq!(robust.centroid_misses, 0, "T3: rays to the centroid missed");
    assert_eq!(robust.random_disagreements, 0, "T3: hits disagree with the f64 reference");
    // The random-point check must have checked something. On the tiny triangles at
    // the origin (edges 1e-6, origins within 1e-4) f32 resolves ~1e-10, a 10⁻⁴ of
    // the width, so all but ~0.1 % of their 3000 random rays are decisive: require 99 %.
    // (On the needles and the far triangles f32 cannot place a random point against
    // an edge at all, 8ε of the coordinates is their width; the centroid rays carry them.)
    assert!(
        robust.random_rays_by_kind[1] >= 2970,
        "T3: too few decisive random rays: {:?}",
        robust.random_rays_by_kind
    );

    let naive = t3_counts(|scene, ray| CramerBruteForce::new(scene).intersect(ray, f32::INFINITY, &mut stats), 30);
    eprintln!("T3 negative control (Cramer + fixed ε): {naive:?}");
    assert!(naive.centroid_misses >= 6000, "T3: the negative control should lose the tiny triangles' centroid rays");
}
