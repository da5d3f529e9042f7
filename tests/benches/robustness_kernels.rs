//! T13 of robustness.md §7: the cost of each robust kernel against its naive
//! variant, on the fixed workloads of `tests::kernel_cost` (a benchmark, not a
//! test: nothing here asserts a time).
//!
//! ```text
//! cargo bench -p tests --bench robustness_kernels      # wall time (divan)
//! bash tests/benches/callgrind.sh                      # instructions (callgrind)
//! ```
//!
//! The error side of the table comes from the stress tests (T1, T4, T5); the
//! measured cost/error table is in the module doc of `tests/src/kernel_cost.rs`.

use divan::{Bencher, black_box, counter::ItemsCount};
use tests::kernel_cost as k;

fn main() {
    divan::main();
}

#[divan::bench_group(name = "sphere")]
mod sphere {
    use super::*;

    #[divan::bench]
    fn robust(b: Bencher) {
        let (s, rays) = k::sphere_workload();
        b.counter(ItemsCount::new(rays.len())).bench(|| k::run_sphere_robust(black_box(&s), black_box(&rays)));
    }

    #[divan::bench]
    fn naive(b: Bencher) {
        let (s, rays) = k::sphere_workload();
        b.counter(ItemsCount::new(rays.len())).bench(|| k::run_sphere_naive(black_box(&s), black_box(&rays)));
    }
}

#[divan::bench_group(name = "triangle")]
mod triangle {
    use super::*;

    fn bench(b: Bencher, run: fn(&[[common::math::Vec3; 3]], &[common::ray::Ray]) -> usize) {
        let (tris, rays) = k::triangle_workload();
        b.counter(ItemsCount::new(tris.len() * rays.len())).bench(|| run(black_box(&tris), black_box(&rays)));
    }

    #[divan::bench]
    fn watertight_per_ray_precompute(b: Bencher) {
        bench(b, k::run_triangle_watertight);
    }

    #[divan::bench]
    fn watertight_precompute_per_test(b: Bencher) {
        bench(b, k::run_triangle_watertight_per_test);
    }

    #[divan::bench]
    fn cramer_fixed_epsilon(b: Bencher) {
        bench(b, k::run_triangle_cramer);
    }
}

#[divan::bench_group(name = "spawn")]
mod spawn {
    use super::*;

    #[divan::bench]
    fn error_bound_offset(b: Bencher) {
        let w = k::spawn_workload();
        b.counter(ItemsCount::new(w.len())).bench(|| k::run_spawn_robust(black_box(&w)));
    }

    #[divan::bench]
    fn naive_fixed_offset(b: Bencher) {
        let w = k::spawn_workload();
        b.counter(ItemsCount::new(w.len())).bench(|| k::run_spawn_naive_offset(black_box(&w)));
    }

    #[divan::bench]
    fn naive_t_min(b: Bencher) {
        let w = k::spawn_workload();
        b.counter(ItemsCount::new(w.len())).bench(|| k::run_spawn_naive_t_min(black_box(&w)));
    }
}

/// A whole a1 frame (48 × 48, one thread): brute force with the watertight test
/// against the same loop with the slides' Cramer test. Both are brute force, so the
/// ratio is the kernel's, diluted by ray generation and hit resolution.
#[divan::bench_group(name = "frame_a1")]
mod frame {
    use std::sync::Arc;

    use common::render::RenderOptions;
    use common::scene::{Shape, generate};
    use tests::stress::{CramerBruteForce, object, scene_of};

    use super::*;

    fn scene() -> common::scene::Scene {
        let mut s = scene_of(vec![object(Shape::Mesh(Arc::new(generate::icosphere(2))))]);
        s.settings.width = 48;
        s.settings.height = 48;
        s
    }

    fn options() -> RenderOptions {
        RenderOptions { threads: Some(1), ..RenderOptions::default() }
    }

    #[divan::bench]
    fn watertight(b: Bencher) {
        let s = scene();
        b.bench(|| a1_casting::pipeline(&s).unwrap().render(&options()).unwrap().stats.hits_primary);
    }

    #[divan::bench]
    fn cramer_fixed_epsilon(b: Bencher) {
        let s = scene();
        b.bench(|| {
            let p = a1_casting::pipeline(&s).unwrap().with_aggregate(CramerBruteForce::new(&s));
            p.render(&options()).unwrap().stats.hits_primary
        });
    }
}

#[divan::bench_group(name = "slab")]
mod slab {
    use super::*;

    #[divan::bench]
    fn ize_conservative(b: Bencher) {
        let (boxes, rays) = k::slab_workload();
        b.counter(ItemsCount::new(boxes.len() * rays.len()))
            .bench(|| k::run_slab_robust(black_box(&boxes), black_box(&rays)));
    }

    #[divan::bench]
    fn naive(b: Bencher) {
        let (boxes, rays) = k::slab_workload();
        b.counter(ItemsCount::new(boxes.len() * rays.len()))
            .bench(|| k::run_slab_naive(black_box(&boxes), black_box(&rays)));
    }
}

/// A whole a2 frame (64 × 64, one thread, through the real render loop): a2's
/// brute force with the robust kernels against the same pipeline over the slides'
/// kernels (`NaiveBruteForce`), and the same frame through a3's BVH for scale.
/// T13's target: robust ≤ 1.3 × naive per frame.
#[divan::bench_group(name = "frame_a2_a3")]
mod frame_a2 {
    use common::render::RenderOptions;
    use tests::stress::NaiveBruteForce;

    use super::*;

    fn options() -> RenderOptions {
        RenderOptions { threads: Some(1), ..RenderOptions::default() }
    }

    #[divan::bench]
    fn a2_robust(b: Bencher) {
        let s = k::frame_scene(k::FRAME_SIZE);
        b.bench(|| a2_shading::pipeline(&s).unwrap().render(&options()).unwrap().stats.hits_primary);
    }

    #[divan::bench]
    fn a2_naive(b: Bencher) {
        let s = k::frame_scene(k::FRAME_SIZE);
        b.bench(|| {
            let p = a2_shading::pipeline(&s).unwrap().with_aggregate(NaiveBruteForce::new(&s));
            p.render(&options()).unwrap().stats.hits_primary
        });
    }

    #[divan::bench]
    fn a2_spheres_robust(b: Bencher) {
        let s = k::frame_scene_spheres(k::FRAME_SIZE);
        b.bench(|| a2_shading::pipeline(&s).unwrap().render(&options()).unwrap().stats.hits_primary);
    }

    #[divan::bench]
    fn a2_spheres_naive(b: Bencher) {
        let s = k::frame_scene_spheres(k::FRAME_SIZE);
        b.bench(|| {
            let p = a2_shading::pipeline(&s).unwrap().with_aggregate(NaiveBruteForce::new(&s));
            p.render(&options()).unwrap().stats.hits_primary
        });
    }

    #[divan::bench]
    fn a3_robust(b: Bencher) {
        let s = k::frame_scene(k::FRAME_SIZE);
        let p = a3_accel::pipeline(&s, &a3_accel::BvhOptions::default()).unwrap();
        b.bench(|| p.render(&options()).unwrap().stats.hits_primary);
    }
}
