//! Runs one T13 kernel workload (see `tests::kernel_cost`) a fixed number of
//! times, for instruction counts under callgrind (`tests/benches/callgrind.sh`
//! runs them all and prints instructions per test).
//!
//! ```text
//! cargo build --release -p tests --example kernel_instructions
//! valgrind --tool=callgrind --toggle-collect='*run_sphere_robust*' \
//!     target/release/examples/kernel_instructions sphere_robust 10
//! ```

use std::hint::black_box;

use tests::kernel_cost as k;

fn main() -> std::process::ExitCode {
    let mut args = std::env::args().skip(1);
    let (Some(kernel), repeats) = (args.next(), args.next().and_then(|r| r.parse::<usize>().ok()).unwrap_or(10)) else {
        eprintln!("usage: kernel_instructions KERNEL [REPEATS]");
        return std::process::ExitCode::FAILURE;
    };
    let (sphere, sphere_rays) = k::sphere_workload();
    let (tris, tri_rays) = k::triangle_workload();
    let spawns = k::spawn_workload();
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
            other => {
                eprintln!("unknown kernel {other}");
                return std::process::ExitCode::FAILURE;
            }
        }
    }
    println!("{kernel}: {repeats} × {} tests", k::tests_per_call(&kernel));
    std::process::ExitCode::SUCCESS
}
