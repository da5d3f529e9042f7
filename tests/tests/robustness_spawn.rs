//! Self-intersection and false occlusion of spawned rays, robustness.md §7 tests T5
//! and T6 (§3 explains the error bounds and has the measurements).
//!
//! Rays are spawned with a5's [`spawn`] functions: the origin moved off the surface
//! by the hit point's own error bound, never by a fixed epsilon.
//!
//! * **T5, reintersection.** (i) pbrt-v4's `Triangle.Reintersect`: 1000 triangles
//!   with log-uniform coordinates 10^U(−8, 8), rays spawned in random directions and
//!   towards random log-uniform points; (ii) a sphere, a triangle and a capped cone at
//!   Mitsuba's (translation T, size S) ∈ {(0, 1), (1e3, 1), (0, 1e-3), (1e4, 1e3)}
//!   plus (1e5, 1) and (0, 1e3), 2000 hits × 200 directions each (outward hemisphere
//!   on the convex shapes, all directions on the triangle) plus 50 `spawn_ray_to`
//!   segments per hit; (iii) the RTIOW ground sphere (R = 1000 at (0, −1000, 0), seen
//!   from (13, 2, 3)) at scales 2⁻¹⁰, 1, 2¹⁰. Thresholds: **0 self-hits** (pbrt
//!   `EXPECT_EQ(0, …)`, Mitsuba `dr.none`); **blind zone** (median offset / S)
//!   **≤ 1e-3** wherever ulp(T) ≤ 1e-6·S; **offset ≤ 16ε(|p| + |c| + S)** (the
//!   analogue of Mitsuba's 12ε·reach).
//! * **T6, no false occlusion** (Mitsuba `test_ray_offset` test02): shadow segments
//!   from hits on the shape to points on a receiver rectangle 3 sizes above, mutually
//!   facing pairs only, same (T, S) grid, with `spawn_ray_between` (both ends offset
//!   by their own bounds). Threshold: **0 occluded** of ≥ 300 pairs per
//!   configuration (Mitsuba). (`spawn_ray_to` is for bare target points such as
//!   point lights: it knows no error bound at the target end, so a target *on* a
//!   surface may be hit at t ≈ 1; robustness-wise it is covered by T5.)
//!
//! Negative controls: the same hits spawned the slides' way, from `o + t·d` with
//! `t_min = 1e-3`, and with a fixed `p + 1e-4·n` offset. robustness.md measured
//! 35 % self-hits at S = 1e3 and 42 % at T = 1e5 for `t_min`, 27 % on the ground
//! sphere at scale 2¹⁰, and a blind zone of the whole object at S = 1e-3.
//!
//! [`spawn`]: a5_shadows_reflect::spawn

use std::sync::Arc;

use a1_casting::brute_force::BruteForce;
use a5_shadows_reflect::spawn::{self, NAIVE_T_MIN, spawn_ray, spawn_ray_between, spawn_ray_to};
use common::math::{DVec3, Vec3};
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::{Mesh, Scene, Shape};
use common::stats::RayStats;
use tests::stress::{Rng, object, percent, scene_of, ulp};

/// Mitsuba's (T, S) grid plus two of robustness.md's.
const CONFIGS: [(f64, f64); 6] = [(0.0, 1.0), (1e3, 1.0), (0.0, 1e-3), (1e4, 1e3), (1e5, 1.0), (0.0, 1e3)];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Sphere,
    Triangle,
    Cone,
}

/// A shape of size `s` centred at (t, t, t), randomly oriented, as a one-object scene.
fn shape_scene(kind: Kind, t: f64, s: f64, rng: &mut Rng) -> Scene {
    let c = DVec3::splat(t);
    let shape = match kind {
        Kind::Sphere => Shape::Sphere { center: c.as_vec3(), radius: s as f32 },
        Kind::Triangle => {
            let v = [0, 1, 2].map(|i| {
                let angle = (f64::from(i) + rng.range(-0.2, 0.2)) * std::f64::consts::TAU / 3.0;
                DVec3::new(angle.cos(), angle.sin(), rng.range(-0.1, 0.1)) * s
            });
            let (x, y) = random_frame(rng);
            let z = x.cross(y);
            Shape::Triangle { vertices: v.map(|p| (c + x * p.x + y * p.y + z * p.z).as_vec3()) }
        }
        Kind::Cone => {
            let axis = rng.unit_vector();
            Shape::Cone {
                base: (c - axis * 0.5 * s).as_vec3(),
                base_radius: (0.5 * s) as f32,
                apex: (c + axis * 0.5 * s).as_vec3(),
                apex_radius: (0.2 * s) as f32,
                capped: true,
            }
        }
    };
    scene_of(vec![object(shape)])
}

fn random_frame(rng: &mut Rng) -> (DVec3, DVec3) {
    let x = rng.unit_vector();
    let r = rng.unit_vector();
    (x, (r - x * x.dot(r)).normalize())
}

/// A uniformly random unit vector in the hemisphere around `n`.
fn hemisphere(rng: &mut Rng, n: Vec3) -> Vec3 {
    let w = rng.unit_vector().as_vec3();
    if w.dot(n) < 0.0 { -w } else { w }
}

/// Camera rays from 3–300 sizes away at random points near the centre of the one
/// object of `scene`, and their hits: `count` of them.
fn hits(scene: &Scene, center: DVec3, size: f64, count: usize, rng: &mut Rng) -> Vec<(Ray, Hit)> {
    let bf = BruteForce::new(scene);
    let mut stats = RayStats::default();
    let mut out = Vec::with_capacity(count);
    for _ in 0..count * 20 {
        let origin = (center + rng.unit_vector() * size * rng.log_uniform(0.5, 2.5)).as_vec3();
        let target = center + rng.in_ball(0.7 * size);
        let ray = Ray::new(origin, (target - origin.as_dvec3()).normalize().as_vec3());
        if let Some(h) = bf.intersect(&ray, f32::INFINITY, &mut stats) {
            out.push((ray, h));
            if out.len() == count {
                break;
            }
        }
    }
    assert_eq!(out.len(), count, "too few camera rays hit the shape");
    out
}

/// What a spawning method measured in one configuration.
#[derive(Debug, Default)]
struct SelfHits {
    rays: usize,
    self_hits: usize,
    offsets: Vec<f64>,
    max_offset_ratio: f64,
}

impl SelfHits {
    fn median_offset(&mut self) -> f64 {
        self.offsets.sort_by(f64::total_cmp);
        self.offsets.get(self.offsets.len() / 2).copied().unwrap_or(0.0)
    }
}

/// T5 (ii) for one shape and configuration: robust spawning, then the two naive
/// methods on the same hits and directions.
fn reintersect(kind: Kind, t: f64, s: f64, seed: u64) -> [SelfHits; 3] {
    let mut rng = Rng::new(seed);
    let scene = shape_scene(kind, t, s, &mut rng);
    let bf = BruteForce::new(&scene);
    let mut stats = RayStats::default();
    let mut m: [SelfHits; 3] = Default::default();
    let reach = 3.0 * t + s; // |c| + S
    for (ray, hit) in hits(&scene, DVec3::splat(t), s, 2000, &mut rng) {
        let n = hit.geometric_normal;
        // Offset along n by the error bound: the margin a point target needs to be
        // unambiguously on one side of the surface.
        let margin = f64::from(n.abs().dot(hit.point_error));
        for j in 0..250 {
            let dir = if kind == Kind::Triangle { rng.unit_vector().as_vec3() } else { hemisphere(&mut rng, n) };
            // Robust: spawn_ray for 200 directions, spawn_ray_to for 50 points.
            let (robust, t_max) = if j < 200 {
                (spawn_ray(&hit, dir), f32::INFINITY)
            } else {
                let target = (hit.point.as_dvec3() + dir.as_dvec3() * s * rng.log_uniform(-3.0, 3.0)).as_vec3();
                // On a convex shape a target must be outside the tangent plane by more
                // than the point's own uncertainty: one within it (f32 rounding of the
                // target can put it there) may truly lie on a chord through the shape.
                let height = (target - hit.point).as_dvec3().dot(n.as_dvec3());
                if kind != Kind::Triangle && height <= margin {
                    continue;
                }
                spawn_ray_to(&hit, target)
            };
            m[0].rays += 1;
            m[0].self_hits += usize::from(bf.intersect(&robust, t_max, &mut stats).is_some());
            let offset = f64::from((robust.origin - hit.point).length());
            m[0].offsets.push(offset / s);
            let bound = 16.0 * f64::from(f32::EPSILON) * (hit.point.as_dvec3().length() + reach);
            m[0].max_offset_ratio = m[0].max_offset_ratio.max(offset / bound);
            // Naive: o + t·d with t_min = 1e-3 (hits closer than t_min ignored).
            let (naive, t_min) = spawn::spawn_ray_naive_t_min(&ray, hit.t, dir);
            m[1].rays += 1;
            m[1].self_hits += usize::from(bf.intersect(&naive, f32::INFINITY, &mut stats).is_some_and(|h| h.t > t_min));
            m[1].offsets.push(f64::from(t_min) / s);
            // Naive: o + t·d + 1e-4·n.
            let naive = spawn::spawn_ray_naive_offset(&ray, hit.t, n, dir);
            m[2].rays += 1;
            m[2].self_hits += usize::from(bf.intersect(&naive, f32::INFINITY, &mut stats).is_some());
            m[2].offsets.push(f64::from(spawn::NAIVE_OFFSET) / s);
        }
    }
    m
}

#[test]
fn t5_reintersect_sphere_triangle_cone_at_scales_and_translations() {
    let mut naive_self_hits = 0;
    for (k, kind) in [Kind::Sphere, Kind::Triangle, Kind::Cone].into_iter().enumerate() {
        for (i, &(t, s)) in CONFIGS.iter().enumerate() {
            let [mut robust, mut t_min, mut offset] = reintersect(kind, t, s, 500 + 10 * k as u64 + i as u64);
            let blind = robust.median_offset();
            eprintln!(
                "T5 {kind:?} (T={t:e}, S={s:e}): robust {}/{} self-hits, blind {blind:.1e}, max offset/bound {:.2}; \
                 naive t_min {:.2} % (blind {:.1e}); naive p+1e-4n {:.2} % (blind {:.1e})",
                robust.self_hits,
                robust.rays,
                robust.max_offset_ratio,
                percent(t_min.self_hits, t_min.rays),
                t_min.median_offset(),
                percent(offset.self_hits, offset.rays),
                offset.median_offset(),
            );
            assert_eq!(robust.self_hits, 0, "T5 {kind:?} (T={t:e}, S={s:e}): self-hits");
            assert!(robust.max_offset_ratio <= 1.0, "T5 {kind:?} (T={t:e}, S={s:e}): offset above 16ε·reach");
            if ulp(t as f32) <= 1e-6 * s as f32 {
                assert!(blind <= 1e-3, "T5 {kind:?} (T={t:e}, S={s:e}): blind zone {blind:e} of the object size");
            }
            naive_self_hits += t_min.self_hits;
        }
    }
    assert!(naive_self_hits > 0, "T5: the negative control (t_min = 1e-3) should self-hit");
}

/// T5 (i): pbrt-v4's `Triangle.Reintersect` on triangles whose coordinates are
/// log-uniform over 16 decades.
#[test]
fn t5_reintersect_pbrt_log_uniform_triangles() {
    let mut rng = Rng::new(510);
    let mut stats = RayStats::default();
    let p_exp = |rng: &mut Rng| rng.log_uniform(-8.0, 8.0) as f32;
    let (mut triangles, mut rays, mut self_hits, mut naive_self_hits) = (0, 0, 0, 0);
    while triangles < 1000 {
        let v = [0; 3].map(|_| Vec3::new(p_exp(&mut rng), p_exp(&mut rng), p_exp(&mut rng)));
        if a1_casting::triangle::has_zero_area(v) {
            continue;
        }
        let scene = scene_of(vec![object(Shape::Triangle { vertices: v })]);
        let bf = BruteForce::new(&scene);
        let (b1, b2) = {
            let (r1, r2) = (rng.uniform(), rng.uniform());
            if r1 + r2 > 1.0 { (1.0 - r1, 1.0 - r2) } else { (r1, r2) }
        };
        let [p0, p1, p2] = v.map(Vec3::as_dvec3);
        let target = (p0 + b1 * (p1 - p0) + b2 * (p2 - p0)).as_vec3();
        let origin = Vec3::new(p_exp(&mut rng), p_exp(&mut rng), p_exp(&mut rng));
        let ray = Ray::new(origin, target - origin);
        let Some(hit) = bf.intersect(&ray, f32::INFINITY, &mut stats) else { continue };
        triangles += 1;
        for j in 0..1000 {
            let (spawned, t_max) = if j < 500 {
                (spawn_ray(&hit, rng.unit_vector().as_vec3()), f32::INFINITY)
            } else {
                spawn_ray_to(&hit, Vec3::new(p_exp(&mut rng), p_exp(&mut rng), p_exp(&mut rng)))
            };
            rays += 1;
            self_hits += usize::from(bf.occluded(&spawned, t_max, &mut stats));
            if j < 500 {
                let (naive, t_min) = spawn::spawn_ray_naive_t_min(&ray, hit.t, spawned.dir);
                naive_self_hits +=
                    usize::from(bf.intersect(&naive, f32::INFINITY, &mut stats).is_some_and(|h| h.t > t_min));
            }
        }
    }
    eprintln!(
        "T5 pbrt log-uniform triangles: robust {self_hits}/{rays} self-hits; negative control (t_min = 1e-3): {:.2} %",
        percent(naive_self_hits, rays / 2)
    );
    assert_eq!(self_hits, 0, "T5 (i): self-hits");
    assert!(naive_self_hits > 0, "T5 (i): the negative control should self-hit");
}

/// T5 (iii): the RTIOW ground sphere, where the hit points are near the origin but
/// the sphere's centre is 1000 away (a bound in |p| alone fails: 25 %).
#[test]
fn t5_reintersect_rtiow_ground_sphere() {
    let mut naive_at_1024 = 0;
    for (i, k) in [-10, 0, 10].into_iter().enumerate() {
        let s = 2f64.powi(k);
        let center = DVec3::new(0.0, -1000.0, 0.0) * s;
        let scene = scene_of(vec![object(Shape::Sphere { center: center.as_vec3(), radius: (1000.0 * s) as f32 })]);
        let bf = BruteForce::new(&scene);
        let mut stats = RayStats::default();
        let mut rng = Rng::new(520 + i as u64);
        let eye = (DVec3::new(13.0, 2.0, 3.0) * s).as_vec3();
        let (mut rays, mut self_hits, mut naive_self_hits, mut found) = (0, 0, 0, 0);
        while found < 4000 {
            let (x, z) = (rng.range(-10.0, 10.0), rng.range(-10.0, 10.0));
            let target = DVec3::new(x, -0.01, z) * s;
            let ray = Ray::new(eye, (target - eye.as_dvec3()).normalize().as_vec3());
            let Some(hit) = bf.intersect(&ray, f32::INFINITY, &mut stats) else { continue };
            found += 1;
            for _ in 0..100 {
                let dir = hemisphere(&mut rng, hit.geometric_normal);
                rays += 1;
                self_hits += usize::from(bf.occluded(&spawn_ray(&hit, dir), f32::INFINITY, &mut stats));
                let (naive, t_min) = spawn::spawn_ray_naive_t_min(&ray, hit.t, dir);
                naive_self_hits +=
                    usize::from(bf.intersect(&naive, f32::INFINITY, &mut stats).is_some_and(|h| h.t > t_min));
            }
        }
        eprintln!(
            "T5 RTIOW ground sphere at scale 2^{k}: robust {self_hits}/{rays} self-hits; negative control \
             (t_min = 1e-3): {:.3} %",
            percent(naive_self_hits, rays)
        );
        assert_eq!(self_hits, 0, "T5 (iii) scale 2^{k}: self-hits");
        if k == 10 {
            naive_at_1024 = naive_self_hits;
        }
    }
    assert!(naive_at_1024 > 0, "T5 (iii): the negative control should self-hit at scale 2^10");
}

// ---------------------------------------------------------------------------
// T6: no false occlusion
// ---------------------------------------------------------------------------

/// A square receiver of side 4S, 3S above the centre (+y), as a two-triangle mesh.
fn receiver(t: f64, s: f64) -> Shape {
    let c = DVec3::splat(t) + DVec3::new(0.0, 3.0 * s, 0.0);
    let corner = |x: f64, z: f64| (c + DVec3::new(x, 0.0, z) * 2.0 * s).as_vec3();
    Shape::Mesh(Arc::new(Mesh {
        source: "receiver".into(),
        positions: vec![corner(-1.0, -1.0), corner(1.0, -1.0), corner(1.0, 1.0), corner(-1.0, 1.0)],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..Mesh::default()
    }))
}

/// Points on the receiver's underside, as hits of rays from below.
fn receiver_hits(t: f64, s: f64, count: usize, rng: &mut Rng) -> Vec<Hit> {
    let scene = scene_of(vec![object(receiver(t, s))]);
    let bf = BruteForce::new(&scene);
    let mut stats = RayStats::default();
    (0..count)
        .map(|_| {
            let q = DVec3::splat(t) + DVec3::new(rng.range(-1.9, 1.9), 3.0, rng.range(-1.9, 1.9)) * s;
            let from = (q + DVec3::new(rng.range(-0.5, 0.5), -1.0, rng.range(-0.5, 0.5)) * s).as_vec3();
            let ray = Ray::new(from, (q - from.as_dvec3()).as_vec3());
            bf.intersect(&ray, f32::INFINITY, &mut stats).expect("the receiver is hit from below")
        })
        .collect()
}

/// A shadow segment spawned the slides' way: from `p = o + t·d` along the unit
/// direction to `q`, where only hits with t in (t_min, |q − p| − t_min) count (the
/// fixed epsilon at both ends). Starting t_min further on is the same test, and
/// works with any aggregate.
fn naive_occluded(scene: &Scene, ray: &Ray, hit: &Hit, q: Vec3) -> bool {
    let p = ray.at(hit.t);
    let dist = (q - p).length();
    let dir = (q - p) / dist;
    let shadow = Ray::new(p + NAIVE_T_MIN * dir, dir);
    BruteForce::new(scene).occluded(&shadow, dist - 2.0 * NAIVE_T_MIN, &mut RayStats::default())
}

#[test]
fn t6_shadow_rays_no_false_occlusion() {
    let mut naive_false = 0;
    for (k, kind) in [Kind::Sphere, Kind::Triangle].into_iter().enumerate() {
        for (i, &(t, s)) in CONFIGS.iter().enumerate() {
            let mut rng = Rng::new(600 + 10 * k as u64 + i as u64);
            let shape = shape_scene(kind, t, s, &mut rng);
            let mut scene = shape.clone();
            scene.objects.push(object(receiver(t, s)));
            let bf = BruteForce::new(&scene);
            let mut stats = RayStats::default();
            let targets = receiver_hits(t, s, 40, &mut rng);
            let (mut pairs, mut occluded, mut naive) = (0, 0, 0);
            for (ray, hit) in hits(&shape, DVec3::splat(t), s, 400, &mut rng) {
                for q in &targets {
                    let facing = hit.geometric_normal.dot(q.point - hit.point) > 0.0
                        && q.geometric_normal.dot(hit.point - q.point) > 0.0;
                    if !facing {
                        continue;
                    }
                    pairs += 1;
                    let (segment, t_max) = spawn_ray_between(&hit, q);
                    occluded += usize::from(bf.occluded(&segment, t_max, &mut stats));
                    naive += usize::from(naive_occluded(&scene, &ray, &hit, q.point));
                }
            }
            eprintln!(
                "T6 {kind:?} (T={t:e}, S={s:e}): {pairs} facing pairs, {occluded} occluded; negative control \
                 (o+td, t_min = 1e-3 at both ends) {:.2} %",
                percent(naive, pairs)
            );
            assert!(pairs >= 300, "T6 {kind:?} (T={t:e}, S={s:e}): only {pairs} facing pairs");
            assert_eq!(occluded, 0, "T6 {kind:?} (T={t:e}, S={s:e}): false occlusion");
            naive_false += naive;
        }
    }
    assert!(naive_false > 0, "T6: the negative control should report false occlusion");
}
