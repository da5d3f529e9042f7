//! How long the largest SPD files take to load (parsing, triangulating the concave
//! gear faces, building the meshes): a benchmark, not a test, so nothing here
//! asserts a time. It was a test that only printed its timings
//! (`common::scene::nff`'s `load_time_of_the_largest_files`).
//!
//! ```text
//! cargo bench -p tests --bench scene_loading
//! ```
//!
//! It needs the third-party scenes (`../shared/scenes` or `$RT_SHARED_SCENES`) and
//! stops with the reason when they are missing.

use divan::{Bencher, black_box};

fn main() {
    divan::main();
}

fn bench_load(b: Bencher, name: &str) {
    let path = tests::shared_scenes().join("spd").join(format!("{name}.nff"));
    // Fail with the loader's message, not inside the timing loop.
    common::scene::nff::load(&path, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"));
    b.bench(|| common::scene::nff::load(black_box(&path), &mut Vec::new()).map(|s| s.objects.len()));
}

/// 9345 polygons (36 610 triangles), the gear faces concave 144-gons.
#[divan::bench(sample_count = 10)]
fn gears_s4(b: Bencher) {
    bench_load(b, "gears_s4");
}

/// 9120 `pp` patches with normals and 144 polygons (9408 triangles).
#[divan::bench(sample_count = 10)]
fn teapot_s12(b: Bencher) {
    bench_load(b, "teapot_s12");
}
