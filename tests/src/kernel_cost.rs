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
//! | slab, Ize (`1 + 2γ`, sign of 1/d, NaN-dropping min/max) | 2.8–3.0 | 22.7 | T7: 0 false misses |
//! | slab, naive | 1.9–3.0 | 23.0 | T7: 8.3 % of rim rays, ~50 % of ±0.0 rays |
//! | a1 frame, 48², icosphere(2), watertight | 27.6 ms | | |
//! | a1 frame, same, Cramer | 28.0 ms | | |
//! | a2 frame, 64², 320 triangles + 2 spheres, robust | 44.8 ms | 39 383 / px | T9: invariant |
//! | a2 frame, same, slides' kernels | 45.3 ms | 49 617 / px | T9: breaks at 2⁻¹⁰ and 1e-3 |
//! | a2 frame, 64², 64 spheres, robust | 8.1 ms | 5 759 / px | |
//! | a2 frame, same, slides' kernels | 3.6 ms | 5 799 / px | |
//! | a3 frame (BVH), the 320-triangle scene | 1.5 ms | 1 695 / px | |
//!
//! The watertight test runs *fewer* instructions than Cramer's rule (no divisions
//! until a hit is certain) but is branchier; per frame the two cost the same. The
//! Ize slab test costs nothing extra per box: its factor is folded into a second
//! inverse direction, computed once per ray. The sphere-dominated a2 frame runs the
//! same number of instructions robust and naive but takes 2.3× the wall time robust;
//! that time is spent in a1's brute-force loop, not in the kernel (in a tight loop
//! over the same rays and spheres the robust kernel is as fast as the naive one) —
//! see `docs/robustness.md`.

use a1_casting::sphere::{self, Sphere};
use a1_casting::triangle::{self, TriangleRay};
use a5_shadows_reflect::spawn;
use common::math::Vec3;
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::Shape;
use common::stats::RayStats;

use a1_casting::brute_force::BruteForce;
use a2_shading::phong::Phong;
use a3_accel::aabb::{Aabb, SlabRay};
use common::camera::CameraSample;
use common::render::{ImageSampler, Integrator, Pipeline, PixelCenter};
use common::scene::Scene;

use crate::stress::{NaiveBruteForce, NaiveSlabRay, Rng, object, scene_of};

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
        "slab_robust" | "slab_naive" => 256 * 256,
        "frame_a2_robust"
        | "frame_a2_naive"
        | "frame_a3_robust"
        | "frame_spheres_a2_robust"
        | "frame_spheres_a2_naive" => (FRAME_SIZE * FRAME_SIZE) as usize,
        _ => 4096,
    }
}

/// The slab workload: 256 random boxes (a third of them flat, as the boxes of
/// axis-aligned triangles are) and 256 rays aimed at points of their rims from 1–100
/// box sizes away; every ray is tested against every box, as a BVH node's children
/// are (the per-ray precompute is made once per ray, as the BVH makes it).
#[must_use]
pub fn slab_workload() -> (Vec<Aabb>, Vec<Ray>) {
    let mut rng = Rng::new(1303);
    let boxes: Vec<Aabb> = (0..256)
        .map(|i| {
            let lo = rng.in_cube(10.0).as_vec3();
            let mut size = Vec3::new(rng.uniform() as f32, rng.uniform() as f32, rng.uniform() as f32);
            if i % 3 == 0 {
                size[i % 3] = 0.0;
            }
            Aabb::new(lo, lo + size)
        })
        .collect();
    let rays = (0..256)
        .map(|i| {
            let b = boxes[i];
            let target = Vec3::new(b.hi.x, b.lo.y + rng.uniform() as f32 * (b.hi.y - b.lo.y), b.lo.z);
            let o = (target.as_dvec3() + rng.unit_vector() * rng.log_uniform(0.0, 2.0)).as_vec3();
            Ray::new(o, (target - o).normalize())
        })
        .collect();
    (boxes, rays)
}

/// Ize's conservative slab test ([`Aabb::hit`]); the number of boxes met.
#[inline(never)]
#[must_use]
pub fn run_slab_robust(boxes: &[Aabb], rays: &[Ray]) -> usize {
    let mut met = 0;
    for ray in rays {
        let slab = SlabRay::new(ray);
        met += boxes.iter().filter(|b| b.hit(&slab, f32::INFINITY).is_some()).count();
    }
    met
}

/// The naive slab test ([`crate::stress::slab_hit_naive`]); the number of boxes met.
#[inline(never)]
#[must_use]
pub fn run_slab_naive(boxes: &[Aabb], rays: &[Ray]) -> usize {
    let mut met = 0;
    for ray in rays {
        let slab = NaiveSlabRay::new(ray);
        met += boxes.iter().filter(|b| slab.hit(b, f32::INFINITY)).count();
    }
    met
}

/// The whole-frame scene: a ground quad, two spheres, a level-2 icosphere (320
/// triangles) and a point light, `size`² pixels. Small enough for brute force to
/// be the honest a2 configuration, large enough that intersection dominates.
#[must_use]
pub fn frame_scene(size: u32) -> Scene {
    let mut scene = crate::scenes::looking_down_z(size);
    scene.camera.eye = Vec3::new(0.0, 1.0, 5.0);
    scene.camera.view = Vec3::new(0.0, -1.0, -5.0);
    scene.materials[0].ks = 0.5;
    let g = [(-4.0, -4.0), (4.0, -4.0), (4.0, 4.0), (-4.0, 4.0)].map(|(x, z)| Vec3::new(x, -1.0, z));
    let mut mesh = common::scene::generate::icosphere(2);
    for p in &mut mesh.positions {
        *p = *p * 0.7 + Vec3::new(0.9, -0.3, 0.0);
    }
    scene.objects = vec![
        object(Shape::Triangle { vertices: [g[0], g[2], g[1]] }),
        object(Shape::Triangle { vertices: [g[0], g[3], g[2]] }),
        object(Shape::Sphere { center: Vec3::new(-1.0, -0.2, 0.0), radius: 0.8 }),
        object(Shape::Sphere { center: Vec3::new(0.2, 0.6, -2.0), radius: 0.5 }),
        object(Shape::Mesh(std::sync::Arc::new(mesh))),
    ];
    scene.lights = vec![crate::scenes::white_point_light(Vec3::new(2.0, 4.0, 3.0))];
    scene
}

/// The sphere-only whole-frame scene: the ground quad and an 8 × 8 grid of
/// spheres, so that the sphere kernel (the robust variant costs 1.4× the naive one
/// in instructions) dominates instead of the triangle kernel.
#[must_use]
pub fn frame_scene_spheres(size: u32) -> Scene {
    let mut scene = frame_scene(size);
    scene.objects.truncate(2);
    for i in 0..64 {
        let (x, z) = ((i % 8) as f32 - 3.5, (i / 8) as f32 - 6.0);
        scene.objects.push(object(Shape::Sphere { center: Vec3::new(0.7 * x, -0.7, 0.7 * z), radius: 0.3 }));
    }
    scene
}

/// Every pixel centre of `p`'s frame traced on this thread (the render loop minus
/// its thread pool, so that callgrind, which collects per thread, sees it all);
/// a checksum of the pixels.
fn trace_frame<A: Aggregate, S: ImageSampler, I: Integrator<A>>(p: &Pipeline<'_, A, S, I>) -> f32 {
    let mut stats = RayStats::default();
    let mut sum = 0.0;
    for k in 0..p.camera.height() {
        for j in 0..p.camera.width() {
            sum += p.trace_primary(CameraSample::at(j as f32, k as f32), &mut stats).x;
        }
    }
    sum
}

/// An a2 frame (brute force, Phong) with the robust kernels: watertight
/// triangles, the RTG ch. 7 sphere.
#[inline(never)]
#[must_use]
pub fn run_frame_a2_robust(p: &Pipeline<'_, BruteForce<'_>, PixelCenter, Phong>) -> f32 {
    trace_frame(p)
}

/// The same a2 frame over the slides' kernels ([`NaiveBruteForce`]: Cramer's rule
/// with fixed ε, the algebraic quadratic).
#[inline(never)]
#[must_use]
pub fn run_frame_a2_naive(p: &Pipeline<'_, NaiveBruteForce<'_>, PixelCenter, Phong>) -> f32 {
    trace_frame(p)
}

/// The same frame through a3's BVH (robust kernels and slab test); for scale: the
/// BVH has no naive variant to plug in (see `docs/robustness.md`).
#[inline(never)]
#[must_use]
pub fn run_frame_a3_robust(p: &Pipeline<'_, a3_accel::Bvh<'_>, PixelCenter, a3_accel::phong4::Phong4>) -> f32 {
    trace_frame(p)
}

/// The side of the whole-frame benchmark's square image.
pub const FRAME_SIZE: u32 = 64;
