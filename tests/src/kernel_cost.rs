//! Fixed workloads for robustness.md's T13 "cost vs error" benchmark: the same
//! rays through each kernel variant, robust and naive. The divan benchmark
//! (`tests/benches/robustness_kernels.rs`) times them; the example
//! `kernel_instructions` runs one of them under `valgrind --tool=callgrind`, whose
//! instruction counts repeat exactly (wall time on a shared 2-core machine jitters
//! by ±30 %). Each `run_*` function is `#[inline(never)]` so that callgrind can
//! collect exactly its instructions (`--toggle-collect=*run_sphere_robust*`).
//!
//! # Cost against error (measured on the project's 2-core machine)
//!
//! Wall time: `cargo bench -p tests --bench robustness_kernels` (median, ±30 %
//! between runs on a shared machine). Instructions: `bash tests/benches/callgrind.sh`
//! (exact). Error: the stress tests' metrics (`tests/tests/robustness_*.rs`).
//!
//! | kernel | ns/test | instr./test | error |
//! |---|---|---|---|
//! | sphere, robust (RTG ch. 7 discriminant + stable roots) | 12–16 | 93 | T4: ≤ 2.61 scaled ulps, 0 false misses |
//! | sphere, slides' quadratic | 8–10 | 67 | T4: up to 5107 scaled ulps, 19 % false misses at D/R = 1e4 |
//! | triangle, watertight, per-ray precompute | 21–26 | 89 | T1: 0 fall-through (all 5 meshes) |
//! | triangle, watertight, precompute per test | 24–29 | 162 | (same) |
//! | triangle, Cramer + fixed ε | 19–21 | 118 | T1: 10 % edge / 5.5 % vertex rays fall through; 100 % at R = 1e-3 |
//! | spawn, error-bound offset | 6–7.5 | 48 | T5: 0 self-hits; blind zone ≤ 9·10⁻⁶ of the size where ulp(T) ≤ 10⁻⁶·S (0.07 at T = 1e5, S = 1) |
//! | spawn, `p + 1e-4·n` | 3–3.5 | 24 | T5: up to 50 % self-hits (S = 1e3, T = 1e4); blind 0.1 at S = 1e-3 |
//! | spawn, `t_min = 1e-3` | 1.1–1.3 | 6.5 | T5: up to 42 % self-hits (T = 1e5); blind 1.0 at S = 1e-3 |
//! | a1 frame, 48², icosphere(2), watertight | 27.6 ms | | |
//! | a1 frame, same, Cramer | 28.0 ms | | |
//!
//! The watertight test runs *fewer* instructions than Cramer's rule (no divisions
//! until a hit is certain) but is branchier; per frame the two cost the same.

use a1_casting::sphere::{self, Sphere};
use a1_casting::triangle::{self, TriangleRay};
use a5_shadows_reflect::spawn;
use common::math::Vec3;
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::Shape;
use common::stats::RayStats;

use crate::stress::{Rng, object, scene_of};

/// The sphere workload: a unit sphere and rays from 10, 100 and 1000 radii away,
/// aimed within 0.9 R of the centre (every ray hits).
#[must_use]
pub fn sphere_workload() -> (Sphere, Vec<Ray>) {
    let sphere = Sphere { center: Vec3::ZERO, radius: 1.0 };
    let mut rng = Rng::new(1300);
    let rays = (0..4096)
        .map(|i| {
            let d = [10.0, 100.0, 1000.0][i % 3];
            let o = (rng.unit_vector() * d).as_vec3();
            Ray::new(o, (rng.in_ball(0.9) - o.as_dvec3()).normalize().as_vec3())
        })
        .collect();
    (sphere, rays)
}

/// Robust sphere (Ray Tracing Gems ch. 7 form) over the workload; the hit count.
#[inline(never)]
#[must_use]
pub fn run_sphere_robust(sphere: &Sphere, rays: &[Ray]) -> usize {
    rays.iter().filter(|r| sphere.intersect(r, f32::INFINITY).is_some()).count()
}

/// The slides' quadratic over the workload; the hit count.
#[inline(never)]
#[must_use]
pub fn run_sphere_naive(sphere: &Sphere, rays: &[Ray]) -> usize {
    rays.iter().filter(|r| sphere::intersect_naive(sphere, r, f32::INFINITY).is_some()).count()
}

/// The triangle workload: the 320 triangles of a level-2 icosphere of radius 1 and
/// 256 rays from 2–10 radii away towards points inside it (each ray is tested
/// against every triangle, as brute force does).
#[must_use]
pub fn triangle_workload() -> (Vec<[Vec3; 3]>, Vec<Ray>) {
    let mesh = common::scene::generate::icosphere(2);
    let tris = mesh.triangles.iter().map(|t| t.map(|i| mesh.positions[i as usize])).collect();
    let mut rng = Rng::new(1301);
    let rays = (0..256)
        .map(|_| {
            let o = (rng.unit_vector() * rng.range(2.0, 10.0)).as_vec3();
            Ray::new(o, (rng.in_ball(0.8) - o.as_dvec3()).as_vec3())
        })
        .collect();
    (tris, rays)
}

/// Watertight test, permutation and shear computed once per ray (as a1's brute
/// force and the BVH do); the number of (ray, closest) hits.
#[inline(never)]
#[must_use]
pub fn run_triangle_watertight(tris: &[[Vec3; 3]], rays: &[Ray]) -> usize {
    let mut hits = 0;
    for ray in rays {
        let pre = TriangleRay::new(ray);
        let mut t_max = f32::INFINITY;
        for &p in tris {
            if let Some(h) = triangle::intersect(p, &pre, t_max) {
                t_max = h.t;
                hits += 1;
            }
        }
    }
    hits
}

/// Watertight test with the per-ray precompute redone for every test (what it
/// costs without the precompute).
#[inline(never)]
#[must_use]
pub fn run_triangle_watertight_per_test(tris: &[[Vec3; 3]], rays: &[Ray]) -> usize {
    let mut hits = 0;
    for ray in rays {
        let mut t_max = f32::INFINITY;
        for &p in tris {
            if let Some(h) = triangle::intersect(p, &TriangleRay::new(ray), t_max) {
                t_max = h.t;
                hits += 1;
            }
        }
    }
    hits
}

/// The slides' Cramer test with fixed epsilons.
#[inline(never)]
#[must_use]
pub fn run_triangle_cramer(tris: &[[Vec3; 3]], rays: &[Ray]) -> usize {
    let mut hits = 0;
    for ray in rays {
        let mut t_max = f32::INFINITY;
        for &p in tris {
            if let Some(h) = triangle::intersect_cramer(p, ray, t_max) {
                t_max = h.t;
                hits += 1;
            }
        }
    }
    hits
}

/// The spawning workload: 4096 hits on a unit sphere (seen from 13 away) with a
/// random direction each, on the outward side.
#[must_use]
pub fn spawn_workload() -> Vec<(Ray, Hit, Vec3)> {
    let scene = scene_of(vec![object(Shape::Sphere { center: Vec3::ZERO, radius: 1.0 })]);
    let bf = a1_casting::brute_force::BruteForce::new(&scene);
    let mut rng = Rng::new(1302);
    let mut stats = RayStats::default();
    let mut out = Vec::new();
    while out.len() < 4096 {
        let o = (rng.unit_vector() * 13.0).as_vec3();
        let ray = Ray::new(o, (rng.in_ball(0.9) - o.as_dvec3()).normalize().as_vec3());
        if let Some(h) = bf.intersect(&ray, f32::INFINITY, &mut stats) {
            let w = rng.unit_vector().as_vec3();
            out.push((ray, h, if w.dot(h.geometric_normal) < 0.0 { -w } else { w }));
        }
    }
    out
}

/// Robust spawning (error-bound offset, rounded away); a checksum of the origins.
#[inline(never)]
#[must_use]
pub fn run_spawn_robust(work: &[(Ray, Hit, Vec3)]) -> f32 {
    work.iter().map(|(_, h, w)| spawn::spawn_ray(h, *w).origin.x).sum()
}

/// `p + 1e-4·n` from `p = o + t·d`; a checksum.
#[inline(never)]
#[must_use]
pub fn run_spawn_naive_offset(work: &[(Ray, Hit, Vec3)]) -> f32 {
    work.iter().map(|(r, h, w)| spawn::spawn_ray_naive_offset(r, h.t, h.geometric_normal, *w).origin.x).sum()
}

/// `o + t·d` with `t_min = 1e-3`; a checksum.
#[inline(never)]
#[must_use]
pub fn run_spawn_naive_t_min(work: &[(Ray, Hit, Vec3)]) -> f32 {
    work.iter().map(|(r, h, w)| spawn::spawn_ray_naive_t_min(r, h.t, *w).0.origin.x).sum()
}

/// How many tests one call of each `run_*` function makes, for per-test costs.
#[must_use]
pub fn tests_per_call(kernel: &str) -> usize {
    match kernel {
        "sphere_robust" | "sphere_naive" => 4096,
        "triangle_watertight" | "triangle_watertight_per_test" | "triangle_cramer" => 256 * 320,
        _ => 4096,
    }
}
