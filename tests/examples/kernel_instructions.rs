//! Runs one T13 kernel workload (see `tests::kernel_cost`) a fixed number of
//! times, for instruction counts under callgrind (`tests/benches/callgrind.sh`
//! runs them all and prints instructions per test). The `frame_*` workloads are
//! whole a2/a3 frames (per "test" = per pixel); `frame_spheres_*` run the same
//! functions (`run_frame_a2_*`) on the sphere scene.
//!
//! ```text
//! cargo build --release -p tests --example kernel_instructions
//! valgrind --tool=callgrind --toggle-collect='*run_sphere_robust*' \
//!     target/release/examples/kernel_instructions sphere_robust 10
//! ```

use std::hint::black_box;

use tests::kernel_cost as k;
use tests::stress::NaiveBruteForce;

fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let (Some(kernel), repeats) = (args.next(), args.next().and_then(|r| r.parse::<usize>().ok()).unwrap_or(10)) else {
        eprintln!("usage: kernel_instructions KERNEL [REPEATS]");
        return std::process::ExitCode::FAILURE;
    };
    let (sphere, sphere_rays) = k::sphere_workload();
    let (tris, tri_rays) = k::triangle_workload();
    let spawns = k::spawn_workload();
    let (boxes, box_rays) = k::slab_workload();
    // Whole frames: the pipelines are built here, outside the measured functions.
    let frame = k::frame_scene(k::FRAME_SIZE);
    let a2 = a2_shading::pipeline(&frame).expect("a2 pipeline");
    let a2_naive = a2_shading::pipeline(&frame).expect("a2 pipeline").with_aggregate(NaiveBruteForce::new(&frame));
    let a3 = a3_accel::pipeline(&frame, &a3_accel::BvhOptions::default()).expect("a3 pipeline");
    let balls = k::frame_scene_spheres(k::FRAME_SIZE);
    let balls_a2 = a2_shading::pipeline(&balls).expect("a2 pipeline");
    let balls_naive = a2_shading::pipeline(&balls).expect("a2 pipeline").with_aggregate(NaiveBruteForce::new(&balls));
    for _ in 0..repeats {
        match kernel.as_str() {
            "sphere_robust" => drop(black_box(k::run_sphere_robust(&sphere, &sphere_rays))),
            "sphere_naive" => drop(black_box(k::run_sphere_naive(&sphere, &sphere_rays))),
            "triangle_watertight" => drop(black_box(k::run_triangle_watertight(&tris, &tri_rays))),
            "triangle_watertight_per_test" => drop(black_box(k::run_triangle_watertight_per_test(&tris, &tri_rays))),
            "triangle_cramer" => drop(black_box(k::run_triangle_cramer(&tris, &tri_rays))),
            "spawn_robust" => drop(black_box(k::run_spawn_robust(&spawns))),
            "spawn_naive_offset" => drop(black_box(k::run_spawn_naive_offset(&spawns))),
            "spawn_naive_t_min" => drop(black_box(k::run_spawn_naive_t_min(&spawns))),
            "slab_robust" => drop(black_box(k::run_slab_robust(&boxes, &box_rays))),
            "slab_naive" => drop(black_box(k::run_slab_naive(&boxes, &box_rays))),
            "frame_a2_robust" => drop(black_box(k::run_frame_a2_robust(&a2))),
            "frame_a2_naive" => drop(black_box(k::run_frame_a2_naive(&a2_naive))),
            "frame_a3_robust" => drop(black_box(k::run_frame_a3_robust(&a3))),
            "frame_spheres_a2_robust" => drop(black_box(k::run_frame_a2_robust(&balls_a2))),
            "frame_spheres_a2_naive" => drop(black_box(k::run_frame_a2_naive(&balls_naive))),
            other => {
                eprintln!("unknown kernel {other}");
                return std::process::ExitCode::FAILURE;
            }
        }
    }
    println!("{kernel}: {repeats} × {} tests", k::tests_per_call(&kernel));
    std::process::ExitCode::SUCCESS
}
