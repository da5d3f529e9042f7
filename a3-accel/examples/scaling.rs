//! The scaling benchmark: how the BVH's build and render times grow with the number
//! of primitives, from about 10 to 2·10⁷, against a1's brute force while brute
//! force is feasible.
//!
//! ```sh
//! cargo run --release -p a3-accel --example scaling                  # the full run (~7–9 min on 2 busy cores, 4.6 GiB)
//! cargo run --release -p a3-accel --example scaling -- --quick       # a smoke run of a few seconds (or SCALE=small)
//! cargo run --release -p a3-accel --example scaling -- --out DIR --max-primitives 1e6 --brute-budget 5 --size 256
//! ```
//!
//! Scene families, each at growing size:
//! * **sphereflake**: Haines' sphereflake (the SPD `balls` scene without its floor),
//!   generated here at levels 1–7: (9^(L+1) − 1)/8 spheres, 10 to 5.4 million;
//! * **icosphere**: the subdivided icosahedron of `common::scene::generate`,
//!   20·4ˢ triangles for s = 1–10 (80 to 21 million);
//! * **bunny**: the Stanford bunny, 69,451 triangles (one point);
//! * **SPD** `balls`, `tetra` and `gears` at their size factors, as Haines generated
//!   them (up to ~37,000 primitives).
//!
//! The bunny and the SPD scenes come from `../shared/scenes`; when it is missing
//! they are skipped with a message.
//!
//! What is measured, for each scene:
//! * **build**: the time of `Bvh::new`, on one thread and on all threads, and the
//!   BVH's memory, `Bvh::summary().bytes`, per primitive (and the scene
//!   description's own bytes per primitive beside it);
//! * **render**: a small image (default 128 × 128 pixel-centre primary rays) with
//!   a2's pipeline — camera ray, closest hit, Phong shading with the scene's lights
//!   (a2 and a3 cast no shadow rays) — with the BVH and with brute force. On one
//!   thread, every pixel is traced on this thread as the render loop's threads do
//!   (`Pipeline::trace_primary`); on all threads, the parallel render loop itself
//!   (`Pipeline::render`). Mrays/s are primary rays over the one-thread time;
//! * **nodes/ray** and **tests/ray**: BVH nodes visited and ray–primitive tests per
//!   primary ray. These are exact counts, so they show the growth free of the noise
//!   of a shared machine.
//!
//! One-thread times are the CPU time of the thread doing the work (Linux
//! `/proc/thread-self/schedstat`; wall time elsewhere), so that other processes on a
//! shared machine count less; quick ones are repeated for at least 0.3 s and
//! averaged. All-thread times are wall times, the median of up to 5 runs (while the
//! runs add up to under a second): on a busy machine they can be *slower* than one
//! thread's CPU time.
//!
//! Brute force is skipped when its time, estimated before running it (seconds per
//! ray–primitive pair at the family's previous size, or the dearest pair seen so far
//! for a family's first scene, × rays × primitives), would exceed `--brute-budget`
//! seconds (default 20); the table gives the estimate instead.
//!
//! Outputs, in `target/scaling/` (or `--out DIR`): `scaling.csv`, `scaling.md` (the
//! table and the fitted slopes of log time against log primitives) and `scaling.svg`
//! (the log–log plot, written by the small SVG writer at the end of this file).

use std::collections::HashSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use a2_shading::phong::Phong;
use a3_accel::{Bvh, BvhOptions};
use common::camera::CameraSpec;
use common::math::{DVec3, Vec3};
use common::render::{Aggregate, CameraSample, Pipeline, PixelCenter, RenderOptions};
use common::scene::{self, Light, Material, Object, RenderSettings, Scene, Shape};
use common::stats::RayStats;

// ---------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------

/// What to run, from the command line.
struct Config {
    /// Where the CSV, markdown table and plot go.
    out_dir: PathBuf,
    /// Width and height of the rendered image, in pixels.
    size: u32,
    /// Scenes with more primitives than this are not built.
    max_primitives: usize,
    /// Brute force is skipped when its estimated render time exceeds this (seconds).
    brute_budget: f64,
    /// Timings are repeated while their total stays under this (seconds), at most
    /// `max_runs` times, and the median is kept.
    repeat_budget: f64,
    /// Most repeats of one timing.
    max_runs: usize,
    /// One-thread timings (CPU time) repeat the work until it adds up to this (seconds).
    cpu_budget: f64,
}

const USAGE: &str =
    "usage: scaling [--quick] [--out DIR] [--size PIXELS] [--max-primitives N] [--brute-budget SECONDS]";

impl Config {
    /// Parses the command line (and `SCALE=small`, the same as `--quick`).
    fn from_args() -> Result<Self, String> {
        let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap_or(Path::new("."));
        let mut config = Self {
            out_dir: workspace.join("target").join("scaling"),
            size: 128,
            max_primitives: 25_000_000,
            brute_budget: 20.0,
            repeat_budget: 1.0,
            max_runs: 5,
            cpu_budget: 0.3,
        };
        let mut args = std::env::args().skip(1);
        let quick = |c: &mut Self| {
            (c.size, c.max_primitives, c.brute_budget) = (32, 10_000, 1.0);
            (c.repeat_budget, c.max_runs, c.cpu_budget) = (0.2, 3, 0.02);
        };
        if std::env::var("SCALE").is_ok_and(|v| v == "small") {
            quick(&mut config);
        }
        while let Some(arg) = args.next() {
            let mut value = || args.next().ok_or_else(|| format!("{arg} needs a value\n{USAGE}"));
            let number = |text: String| text.parse::<f64>().map_err(|_| format!("not a number: {text}\n{USAGE}"));
            match arg.as_str() {
                "--quick" => quick(&mut config),
                "--out" => config.out_dir = PathBuf::from(value()?),
                "--size" => config.size = number(value()?)?.clamp(1.0, 4096.0) as u32,
                "--max-primitives" => config.max_primitives = number(value()?)? as usize,
                "--brute-budget" => config.brute_budget = number(value()?)?,
                "-h" | "--help" => return Err(USAGE.to_string()),
                _ => return Err(format!("unknown argument {arg}\n{USAGE}")),
            }
        }
        Ok(config)
    }
}

// ---------------------------------------------------------------------------------
// Scenes
// ---------------------------------------------------------------------------------

/// One scene of a family, built only when it is measured (the largest take a few
/// GiB, so only one exists at a time).
struct Member {
    /// Its size within the family ("level 3", "s = 4", …).
    size: String,
    /// Its primitive count when known before building it (to honour
    /// `--max-primitives` without building it).
    primitives: Option<usize>,
    /// Builds the scene.
    make: Box<dyn Fn() -> Result<Scene, String>>,
}

/// Scenes of one kind at growing size.
struct Family {
    name: &'static str,
    members: Vec<Member>,
}

/// The primitives a BVH is built over: spheres, cones and triangles (of meshes too).
fn primitive_count(scene: &Scene) -> usize {
    scene.objects.iter().map(|o| if let Shape::Mesh(m) = &o.shape { m.triangles.len() } else { 1 }).sum()
}

/// The nine directions, in the parent's frame (its "up" is +z), in which a
/// sphereflake sphere carries its children, as in Haines' `balls.c`: three sets of
/// three, 120° apart, each one child at 54.7° above the equator (azimuth 45°) and two
/// on the equator (azimuths 15° and 75°). The lower hemisphere is where the sphere
/// itself is attached, so it has none.
fn child_directions() -> [DVec3; 9] {
    let elevation = 2f64.sqrt().atan(); // 54.7°: the direction (1, 1, 2)/√6
    let at = |azimuth_degrees: f64, elevation: f64| {
        let (a, e) = (azimuth_degrees.to_radians(), elevation);
        DVec3::new(a.cos() * e.cos(), a.sin() * e.cos(), e.sin())
    };
    let mut out = [DVec3::ZERO; 9];
    for set in 0..3 {
        let turn = 120.0 * f64::from(set);
        out[3 * set as usize] = at(45.0 + turn, elevation);
        out[3 * set as usize + 1] = at(15.0 + turn, 0.0);
        out[3 * set as usize + 2] = at(75.0 + turn, 0.0);
    }
    out
}

/// Rotates `v` by the rotation that takes +z to the unit vector `d` along the great
/// circle between them (Rodrigues' formula). For d = −z any half turn about a
/// horizontal axis would do; the one about y is the one that reproduces the spheres
/// `balls.c` writes.
fn rotate_z_to(d: DVec3, v: DVec3) -> DVec3 {
    let axis = DVec3::Z.cross(d);
    let (sin, cos) = (axis.length(), d.z);
    if sin < 1e-12 {
        return if cos > 0.0 { v } else { DVec3::new(-v.x, v.y, -v.z) };
    }
    let k = axis / sin;
    v * cos + k.cross(v) * sin + k * k.dot(v) * (1.0 - cos)
}

/// The spheres (centre, radius) of a sphereflake of `levels` levels: a sphere of
/// radius 0.5 at the origin carrying nine spheres of a third of its radius, touching
/// it, in [`child_directions`] turned to point away from it, each carrying nine
/// more, and so on: (9^(levels+1) − 1)/8 spheres, parents before their children.
/// They are the spheres of the SPD's `balls_sL.nff` for L = `levels`, in the same
/// order ([`check_sphereflake`] compares level 3 at every run).
fn sphereflake(levels: u32) -> Vec<(DVec3, f64)> {
    fn grow(out: &mut Vec<(DVec3, f64)>, dirs: &[DVec3; 9], center: DVec3, radius: f64, up: DVec3, levels: u32) {
        out.push((center, radius));
        if levels == 0 {
            return;
        }
        let child_radius = radius / 3.0;
        for &d in dirs {
            let d = rotate_z_to(up, d);
            grow(out, dirs, center + d * (radius + child_radius), child_radius, d, levels - 1);
        }
    }
    let mut out = Vec::with_capacity(sphereflake_count(levels));
    grow(&mut out, &child_directions(), DVec3::ZERO, 0.5, DVec3::Z, levels);
    out
}

/// (9^(levels+1) − 1)/8, the number of spheres of a sphereflake.
fn sphereflake_count(levels: u32) -> usize {
    (9usize.pow(levels + 1) - 1) / 8
}

/// Checks the generator against Haines' own output: the spheres of `balls_s3.nff`
/// (if present) must be those of `sphereflake(3)`, in the same order, to the six
/// digits the file prints. Returns what to report.
fn check_sphereflake(shared: &Path) -> Option<String> {
    let path = shared.join("spd/balls_s3.nff");
    let scene = scene::load(&path, &mut Vec::new()).ok()?;
    let theirs: Vec<(Vec3, f32)> = scene
        .objects
        .iter()
        .filter_map(|o| if let Shape::Sphere { center, radius } = o.shape { Some((center, radius)) } else { None })
        .collect();
    let ours = sphereflake(3);
    let worst = ours
        .iter()
        .zip(&theirs)
        .map(|(&(c, r), &(c2, r2))| (c.as_vec3() - c2).length().max((r as f32 - r2).abs()))
        .fold(0.0, f32::max);
    Some(if ours.len() == theirs.len() && worst < 1e-5 {
        format!(
            "sphereflake level 3 = the {} spheres of {} (largest difference {worst:.1e})",
            ours.len(),
            path.display()
        )
    } else {
        format!("warning: sphereflake level 3 differs from {} (largest difference {worst:.1e})", path.display())
    })
}

/// The SPD `balls` scene's camera, lights and sphere material around a generated
/// sphereflake (without the floor: spheres only). The NFF conventions of DESIGN §3
/// give each of the 3 lights, and the ambient light, √3/6 white.
fn sphereflake_scene(levels: u32, size: u32) -> Scene {
    let share = 3f32.sqrt() / 6.0;
    let lights = [[4.0, 3.0, 2.0], [1.0, -4.0, 4.0], [-3.0, 1.0, 5.0]].map(|p| Light::Point {
        position: Vec3::from(p),
        color: Vec3::splat(share),
        attenuation: Vec3::X,
    });
    let material = Material {
        name: "sphereflake".into(),
        color: Vec3::new(1.0, 0.9, 0.7),
        ka: 0.5,
        kd: 0.5,
        ks: 0.5,
        shininess: 3.0827,
        ..Material::default()
    };
    let objects = sphereflake(levels)
        .into_iter()
        .map(|(c, r)| Object {
            name: None,
            shape: Shape::Sphere { center: c.as_vec3(), radius: r as f32 },
            material: 0,
            transform: None,
            inside_out: false,
        })
        .collect();
    let eye = Vec3::new(2.1, 1.3, 1.7);
    Scene {
        source: None,
        camera: CameraSpec { eye, view: -eye, up: Vec3::Z, fov_degrees: 45.0, distance: 1.0 },
        settings: RenderSettings { width: size, height: size, ..RenderSettings::default() },
        background: Vec3::new(0.078, 0.361, 0.753),
        ambient: Vec3::splat(share),
        materials: vec![material],
        lights: lights.to_vec(),
        objects,
        textures: Vec::new(),
    }
}

/// The unit icosphere of `subdivisions` steps (20·4ˢ triangles, smooth normals),
/// seen from 2.8 radii so that it fills most of a 45° view, under one point light.
fn icosphere_scene(subdivisions: u32, size: u32) -> Scene {
    let mesh = scene::generate::icosphere(subdivisions);
    let eye = Vec3::new(1.6, 1.2, 2.0);
    Scene {
        source: None,
        camera: CameraSpec { eye, view: -eye, up: Vec3::Y, fov_degrees: 45.0, distance: 1.0 },
        settings: RenderSettings { width: size, height: size, ..RenderSettings::default() },
        background: Vec3::ZERO,
        ambient: Vec3::splat(0.2),
        materials: vec![Material { ks: 0.4, ..Material::default() }],
        lights: vec![Light::Point { position: Vec3::new(4.0, 5.0, 6.0), color: Vec3::ONE, attenuation: Vec3::X }],
        objects: vec![Object {
            name: None,
            shape: Shape::Mesh(Arc::new(mesh)),
            material: 0,
            transform: None,
            inside_out: false,
        }],
        textures: Vec::new(),
    }
}

/// A scene file (NFF, OBJ…) as it is, at `size` × `size` pixels.
fn file_scene(path: &Path, size: u32) -> Result<Scene, String> {
    let mut scene = scene::load(path, &mut Vec::new()).map_err(|e| e.to_string())?;
    (scene.settings.width, scene.settings.height) = (size, size);
    Ok(scene)
}

/// Every family, smallest member first; the file-based ones only if their files exist.
fn families(config: &Config) -> Vec<Family> {
    let size = config.size;
    let mut out = vec![
        Family {
            name: "sphereflake",
            members: (1..=7)
                .map(|level| Member {
                    size: format!("level {level}"),
                    primitives: Some(sphereflake_count(level)),
                    make: Box::new(move || Ok(sphereflake_scene(level, size))),
                })
                .collect(),
        },
        Family {
            name: "icosphere",
            members: (1..=scene::generate::MAX_SUBDIVISIONS)
                .map(|s| Member {
                    size: format!("s = {s}"),
                    primitives: Some(20 << (2 * s)),
                    make: Box::new(move || Ok(icosphere_scene(s, size))),
                })
                .collect(),
        },
    ];
    let Some(shared) = scene::find_shared_scenes(Path::new(env!("CARGO_MANIFEST_DIR"))) else {
        println!("no ../shared/scenes folder: skipping the bunny and the SPD scenes");
        return out;
    };
    if let Some(report) = check_sphereflake(&shared) {
        println!("{report}");
    }
    let file_member = |path: PathBuf, size_name: String| Member {
        size: size_name,
        primitives: None,
        make: Box::new(move || file_scene(&path, size)),
    };
    let bunny = shared.join("obj/bunny/stanford-bunny.obj");
    if bunny.is_file() {
        out.push(Family { name: "bunny", members: vec![file_member(bunny, "69k".into())] });
    } else {
        println!("no {}: skipping the bunny", bunny.display());
    }
    for (name, size_factors) in [("balls", 1..=4), ("tetra", 1..=6), ("gears", 1..=4)] {
        let members: Vec<Member> = size_factors
            .map(|sf| (sf, shared.join(format!("spd/{name}_s{sf}.nff"))))
            .filter(|(_, path)| path.is_file())
            .map(|(sf, path)| file_member(path, format!("SF {sf}")))
            .collect();
        if members.is_empty() {
            println!("no {}/spd/{name}_s*.nff: skipping SPD {name}", shared.display());
        } else {
            out.push(Family { name, members });
        }
    }
    out
}

// ---------------------------------------------------------------------------------
// Measuring
// ---------------------------------------------------------------------------------

/// The median of `values` (the mean of the middle two for an even count).
fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 { values[n / 2] } else { 0.5 * (values[n / 2 - 1] + values[n / 2]) }
}

/// Runs `run` (which returns the seconds it measured) at least once, and again while
/// the total stays under the repeat budget, and returns the median.
fn median_seconds(config: &Config, mut run: impl FnMut() -> Result<f64, String>) -> Result<f64, String> {
    let mut times = Vec::new();
    while times.is_empty() || (times.len() < config.max_runs && times.iter().sum::<f64>() < config.repeat_budget) {
        times.push(run()?);
    }
    Ok(median(times))
}

/// Seconds this thread has spent on a CPU (Linux `/proc/thread-self/schedstat`), if
/// the system says. On a shared machine this counts this thread's work only, where
/// wall time also counts the time other processes hold the core.
fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(text.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

/// The seconds one call of `run` takes on this thread: its CPU time (wall time where
/// that is unavailable) averaged over batches of 1, 2, 4… calls until the total
/// reaches the CPU budget. The kernel brings the CPU time up to date only every few
/// milliseconds, so quick calls must be timed many at a time.
fn cpu_seconds_per_call(config: &Config, mut run: impl FnMut()) -> f64 {
    let (wall, cpu) = (Instant::now(), thread_cpu_seconds());
    let elapsed = || match (cpu, thread_cpu_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    };
    let (mut calls, mut batch) = (0u64, 1u64);
    loop {
        for _ in 0..batch {
            run();
        }
        calls += batch;
        let seconds = elapsed();
        if seconds >= config.cpu_budget {
            return seconds / calls as f64;
        }
        batch *= 2;
    }
}

/// Traces every pixel centre of the image on this thread, as each thread of the
/// render loop does (`Pipeline::trace_primary`: camera ray, closest hit, Phong
/// shading), and returns the statistics. The colours are summed and kept so that
/// the shading cannot be optimised away.
fn trace_image<A: Aggregate>(pipeline: &Pipeline<'_, A, PixelCenter, Phong>) -> RayStats {
    let (w, h) = (pipeline.camera.width(), pipeline.camera.height());
    let mut stats = RayStats::default();
    let mut sum = Vec3::ZERO;
    for k in 0..h {
        for j in 0..w {
            sum += pipeline.trace_primary(CameraSample::at(j as f32, k as f32), &mut stats);
        }
    }
    std::hint::black_box(sum);
    stats
}

/// The median wall time of a whole render (the parallel render loop) with
/// `pipeline` on `threads` threads, and the ray statistics of one render.
fn time_render<A: Aggregate>(
    config: &Config,
    pipeline: &Pipeline<'_, A, PixelCenter, Phong>,
    threads: usize,
) -> Result<(f64, RayStats), String> {
    let options = RenderOptions { threads: Some(threads), ..RenderOptions::default() };
    let mut stats = RayStats::default();
    let seconds = median_seconds(config, || {
        let out = pipeline.render(&options)?;
        stats = out.stats;
        Ok(out.seconds)
    })?;
    Ok((seconds, stats))
}

/// A brute-force render time, or why there is none.
#[derive(Clone, Copy, Debug)]
enum Brute {
    /// Measured: seconds.
    Measured(f64),
    /// Skipped: the estimated seconds exceeded the budget.
    Skipped(f64),
}

/// One measured scene: a row of the table. Times on one thread are CPU seconds of
/// that thread; times on all threads are wall seconds.
struct Row {
    family: &'static str,
    size: String,
    primitives: usize,
    /// Primary rays per render.
    rays: u64,
    /// Fraction of primary rays that hit something.
    hit_fraction: f64,
    /// BVH build seconds on 1 thread, and on all threads.
    build: [f64; 2],
    bvh_nodes: usize,
    bvh_bytes: usize,
    /// Bytes of the scene description's geometry (objects and mesh arrays).
    scene_bytes: usize,
    /// BVH nodes visited per primary ray.
    nodes_per_ray: f64,
    /// Ray–primitive tests per primary ray, with the BVH.
    tests_per_ray: f64,
    /// BVH render seconds on 1 thread, and on all threads.
    bvh: [f64; 2],
    /// Brute-force render on 1 thread, and on all threads.
    brute: [Brute; 2],
}

/// Bytes of the scene's geometry: its objects, and the arrays of each mesh once.
fn scene_bytes(scene: &Scene) -> usize {
    let mut seen = HashSet::new();
    let meshes: usize = scene
        .objects
        .iter()
        .filter_map(|o| match &o.shape {
            Shape::Mesh(m) if seen.insert(Arc::as_ptr(m)) => Some(
                size_of_val(m.positions.as_slice())
                    + size_of_val(m.normals.as_slice())
                    + size_of_val(m.uvs.as_slice())
                    + size_of_val(m.triangles.as_slice())
                    + size_of_val(m.triangle_materials.as_slice()),
            ),
            _ => None,
        })
        .sum();
    size_of_val(scene.objects.as_slice()) + meshes
}

/// The highest resident memory of this process so far (Linux `VmHWM`), in MiB.
fn peak_memory_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = status.lines().find_map(|l| l.strip_prefix("VmHWM:")?.trim().strip_suffix("kB")?.trim().parse().ok());
    kib.map_or(0.0, |k: f64| k / 1024.0)
}

/// What brute force cost so far, per ray–primitive pair, to estimate the next render
/// before running it: the family's last measurement, or failing that the dearest of
/// any family's (on 1 thread, on all threads).
#[derive(Default)]
struct BruteCost {
    family: [Option<f64>; 2],
    dearest: [Option<f64>; 2],
}

/// Builds the BVH over `scene` and renders it with the BVH and with brute force,
/// on one thread and on all threads.
fn measure(
    config: &Config,
    one_thread: &rayon::ThreadPool,
    family: &'static str,
    size: String,
    scene: &Scene,
    brute_cost: &mut BruteCost,
) -> Result<Row, String> {
    let scene = a2_shading::prepare(scene, 1); // smooth normals where meshes ask for them
    let primitives = primitive_count(&scene);
    let all_threads = rayon::current_num_threads();
    let options = BvhOptions::default();

    // Build on one thread (inside the pool, so that the CPU time read is that of the
    // thread doing the work), then on all threads; drop each BVH before the next.
    let build_1 = one_thread.install(|| cpu_seconds_per_call(config, || drop(Bvh::new(&scene, &options))));
    let mut bvh = None;
    let build_n = median_seconds(config, || {
        bvh = None;
        let start = Instant::now();
        bvh = Some(Bvh::new(&scene, &options));
        Ok(start.elapsed().as_secs_f64())
    })?;
    let bvh = bvh.ok_or("no BVH was built")?;
    let summary = bvh.summary();

    // Render with the BVH: a2's pipeline with its aggregate swapped, as a3's is.
    let with_bvh = a2_shading::pipeline(&scene)?.with_aggregate(bvh);
    let mut stats = RayStats::default();
    let bvh_1 = cpu_seconds_per_call(config, || stats = trace_image(&with_bvh));
    let (bvh_n, _) = time_render(config, &with_bvh, all_threads)?;
    drop(with_bvh);
    let rays = stats.rays_primary.max(1);

    // Render with brute force, unless its estimated time is over the budget.
    let brute_force = a2_shading::pipeline(&scene)?;
    let pairs = rays as f64 * primitives as f64;
    let mut brute = [Brute::Skipped(f64::NAN); 2];
    for (k, slot) in brute.iter_mut().enumerate() {
        let cost = brute_cost.family[k].or(brute_cost.dearest[k]);
        let estimate = cost.map_or(0.0, |c| c * pairs);
        if estimate > config.brute_budget {
            *slot = Brute::Skipped(estimate);
            continue;
        }
        let (seconds, brute_stats) = if k == 0 {
            let mut s = RayStats::default();
            (cpu_seconds_per_call(config, || s = trace_image(&brute_force)), s)
        } else {
            time_render(config, &brute_force, all_threads)?
        };
        if brute_stats.hits_primary != stats.hits_primary {
            println!("  warning: brute force hit {} rays, the BVH {}", brute_stats.hits_primary, stats.hits_primary);
        }
        brute_cost.family[k] = Some(seconds / pairs);
        brute_cost.dearest[k] = Some(brute_cost.dearest[k].map_or(seconds / pairs, |d| d.max(seconds / pairs)));
        *slot = Brute::Measured(seconds);
    }

    Ok(Row {
        family,
        size,
        primitives,
        rays,
        hit_fraction: stats.hits_primary as f64 / rays as f64,
        build: [build_1, build_n],
        bvh_nodes: summary.nodes,
        bvh_bytes: summary.bytes,
        scene_bytes: scene_bytes(&scene),
        nodes_per_ray: stats.nodes_visited as f64 / rays as f64,
        tests_per_ray: stats.primitive_tests as f64 / rays as f64,
        bvh: [bvh_1, bvh_n],
        brute,
    })
}

// ---------------------------------------------------------------------------------
// Reporting: CSV, markdown, slopes
// ---------------------------------------------------------------------------------

/// `x` with three significant digits (no exponent), e.g. 0.00123, 12.3, 4560.
fn sig3(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.decimals$}")
}

/// Milliseconds, three significant digits.
fn ms(seconds: f64) -> String {
    sig3(seconds * 1e3)
}

/// Primary rays per second, in millions.
fn mrays(rays: u64, seconds: f64) -> f64 {
    rays as f64 / seconds / 1e6
}

fn write_csv(rows: &[Row], path: &Path) -> Result<(), String> {
    let mut csv = String::from(
        "family,size,primitives,rays,hit_fraction,build_1t_cpu_s,build_nt_wall_s,bvh_nodes,bvh_bytes,\
         bvh_bytes_per_primitive,scene_bytes_per_primitive,nodes_per_ray,tests_per_ray,\
         bvh_render_1t_cpu_s,bvh_render_nt_wall_s,bvh_mrays_1t,bvh_mrays_nt,\
         brute_render_1t_cpu_s,brute_render_nt_wall_s,brute_estimate_1t_s,brute_estimate_nt_s\n",
    );
    for r in rows {
        // A brute-force time goes in one column, or the estimate that skipped it in another.
        let cells = |b: Brute| match b {
            Brute::Measured(s) => (format!("{s:.6}"), String::new()),
            Brute::Skipped(e) => (String::new(), format!("{e:.1}")),
        };
        let ((b1, e1), (bn, en)) = (cells(r.brute[0]), cells(r.brute[1]));
        let _ = writeln!(
            csv,
            "{},{},{},{},{:.4},{:.6},{:.6},{},{},{:.1},{:.1},{:.2},{:.2},{:.6},{:.6},{:.3},{:.3},{b1},{bn},{e1},{en}",
            r.family,
            r.size,
            r.primitives,
            r.rays,
            r.hit_fraction,
            r.build[0],
            r.build[1],
            r.bvh_nodes,
            r.bvh_bytes,
            r.bvh_bytes as f64 / r.primitives as f64,
            r.scene_bytes as f64 / r.primitives as f64,
            r.nodes_per_ray,
            r.tests_per_ray,
            r.bvh[0],
            r.bvh[1],
            mrays(r.rays, r.bvh[0]),
            mrays(r.rays, r.bvh[1]),
        );
    }
    std::fs::write(path, csv).map_err(|e| format!("{}: {e}", path.display()))
}

/// The least-squares line y = a + b·x through `points` (x, y): its slope b and R², the
/// fraction of the variance of y that the line explains (1: every point on it).
/// `None` with fewer than 2 distinct x.
fn line_fit(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let n = points.len() as f64;
    let (mx, my) = points.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let syy: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    (points.len() >= 2 && sxx > 0.0).then(|| (sxy / sxx, if syy > 0.0 { sxy * sxy / (sxx * syy) } else { 1.0 }))
}

/// The points (N, y) with N ≥ [`FIT_FROM`], as (log₁₀ N, log₁₀ y) when `log_y`, else
/// (log₁₀ N, y).
fn log_points(points: &[(f64, f64)], log_y: bool) -> Vec<(f64, f64)> {
    let kept = points.iter().filter(|p| p.0 >= FIT_FROM && p.1 > 0.0);
    kept.map(|&(n, y)| (n.log10(), if log_y { y.log10() } else { y })).collect()
}

/// The slope of log y against log N: the exponent k of y ∝ Nᵏ. Linear growth gives 1;
/// logarithmic growth, y ∝ log N, gives a local slope of only 1/ln N (0.11 at
/// N = 10⁴, 0.06 at 10⁷) that shrinks as N grows.
fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    line_fit(&log_points(points, true)).map(|(slope, _)| slope)
}

/// How much y grows per tenfold N (the slope of y against log₁₀ N), and the R² of that
/// line: logarithmic growth is a straight line here, with R² near 1.
fn per_decade(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    line_fit(&log_points(points, false))
}

/// Slopes are fitted over scenes of at least this many primitives (below it, the
/// per-ray cost of shading and the camera hide the cost of finding the hit).
const FIT_FROM: f64 = 100.0;

/// The points (N, seconds) of one family for one measurement.
fn points(rows: &[Row], family: &str, value: impl Fn(&Row) -> Option<f64>) -> Vec<(f64, f64)> {
    rows.iter().filter(|r| r.family == family).filter_map(|r| Some((r.primitives as f64, value(r)?))).collect()
}

fn brute_seconds(b: Brute) -> Option<f64> {
    if let Brute::Measured(s) = b { Some(s) } else { None }
}

/// The fitted slopes as a markdown table, one row per family with two or more sizes
/// of at least [`FIT_FROM`] primitives. Times are the one-thread ones.
fn slope_table(rows: &[Row], family_names: &[&'static str]) -> String {
    let mut md = String::from(
        "| family | sizes | BVH render: log–log slope | BVH render: ms per decade (R²) \
         | BVH nodes/ray per decade (R²) | brute force: log–log slope (sizes) | BVH build: log–log slope |\n\
         |---|--:|--:|--:|--:|--:|--:|\n",
    );
    let slope_cell = |p: &[(f64, f64)]| log_log_slope(p).map_or("–".to_string(), |s| format!("{s:.2}"));
    let decade_cell = |p: &[(f64, f64)], scale: f64| {
        per_decade(p).map_or("–".to_string(), |(b, r2)| format!("{} ({r2:.2})", sig3(b * scale)))
    };
    for &f in family_names {
        let render = points(rows, f, |r| Some(r.bvh[0]));
        let sizes = log_points(&render, true).len();
        if sizes < 2 {
            continue;
        }
        let brute = points(rows, f, |r| brute_seconds(r.brute[0]));
        let _ = writeln!(
            md,
            "| {f} | {sizes} | {} | {} | {} | {} ({}) | {} |",
            slope_cell(&render),
            decade_cell(&render, 1e3),
            decade_cell(&points(rows, f, |r| Some(r.nodes_per_ray)), 1.0),
            slope_cell(&brute),
            log_points(&brute, true).len(),
            slope_cell(&points(rows, f, |r| Some(r.build[0]))),
        );
    }
    md
}

/// The results table: one row per scene.
fn markdown_table(rows: &[Row], threads: usize) -> String {
    let mut md = format!(
        "| family | size | primitives | build, 1 thread (ms) | build, {threads} threads (ms) | BVH B/prim \
         | scene B/prim | nodes/ray | tests/ray | BVH render, 1 thread (ms) | Mrays/s | BVH render, {threads} threads (ms) \
         | brute force, 1 thread (ms) | brute force, {threads} threads (ms) | BVH speed-up |\n\
         |---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n"
    );
    for r in rows {
        let speed_up = brute_seconds(r.brute[0]).map_or("–".to_string(), |b| format!("{}×", sig3(b / r.bvh[0])));
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.0} | {:.0} | {:.1} | {:.1} | {} | {:.2} | {} | {} | {} | {speed_up} |",
            r.family,
            r.size,
            r.primitives,
            ms(r.build[0]),
            ms(r.build[1]),
            r.bvh_bytes as f64 / r.primitives as f64,
            r.scene_bytes as f64 / r.primitives as f64,
            r.nodes_per_ray,
            r.tests_per_ray,
            ms(r.bvh[0]),
            mrays(r.rays, r.bvh[0]),
            ms(r.bvh[1]),
            brute_cell(r.brute[0]),
            brute_cell(r.brute[1]),
        );
    }
    md
}

/// A brute-force time in milliseconds, or the estimate (seconds) that skipped it.
fn brute_cell(b: Brute) -> String {
    match b {
        Brute::Measured(s) => ms(s),
        Brute::Skipped(e) => format!("skipped (est. {} s)", sig3(e)),
    }
}

/// The 1-, 5- and 15-minute load averages (Linux), to record how busy the machine was.
fn load_average() -> String {
    let text = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    text.split_whitespace().take(3).collect::<Vec<_>>().join(" ")
}

// ---------------------------------------------------------------------------------
// Main
// ---------------------------------------------------------------------------------

fn main() -> Result<(), String> {
    let config = Config::from_args()?;
    let start = Instant::now();
    let (threads, load_before) = (rayon::current_num_threads(), load_average());
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(|e| e.to_string())?;
    println!(
        "scaling: {0}×{0} primary rays, a2 Phong shading; 1 and {threads} threads; brute force up to ~{1} s; \
         load average {load_before}",
        config.size, config.brute_budget
    );
    let families = families(&config);
    let mut rows = Vec::new();
    let mut brute_cost = BruteCost::default();
    for family in &families {
        brute_cost.family = [None, None];
        for member in &family.members {
            let too_big = || println!("{:<12} {:<9} skipped: over --max-primitives", family.name, member.size);
            if member.primitives.is_some_and(|n| n > config.max_primitives) {
                too_big();
                continue;
            }
            let made = Instant::now();
            let scene = (member.make)()?;
            let seconds_make = made.elapsed().as_secs_f64();
            if primitive_count(&scene) > config.max_primitives {
                too_big();
                continue;
            }
            let row = measure(&config, &one_thread, family.name, member.size.clone(), &scene, &mut brute_cost)?;
            println!(
                "{:<12} {:<9} {:>9} prims: made {:.2} s; build {} / {} ms, {:.0} + {:.0} B/prim (BVH + scene); \
                 BVH {} / {} ms, {:.1} nodes/ray; brute {} / {} (ms)",
                row.family,
                row.size,
                row.primitives,
                seconds_make,
                ms(row.build[0]),
                ms(row.build[1]),
                row.bvh_bytes as f64 / row.primitives as f64,
                row.scene_bytes as f64 / row.primitives as f64,
                ms(row.bvh[0]),
                ms(row.bvh[1]),
                row.nodes_per_ray,
                brute_cell(row.brute[0]),
                brute_cell(row.brute[1]),
            );
            rows.push(row);
        }
    }

    std::fs::create_dir_all(&config.out_dir).map_err(|e| format!("{}: {e}", config.out_dir.display()))?;
    let names: Vec<&'static str> = families.iter().map(|f| f.name).collect();
    write_csv(&rows, &config.out_dir.join("scaling.csv"))?;
    let slopes = slope_table(&rows, &names);
    let md = format!(
        "{0}×{0} pixel-centre primary rays, a2's Phong shading (no shadow rays). \"1 thread\": CPU time of the \
         tracing thread, averaged over ≥ {1} s of repeats; \"{threads} threads\": wall time of the parallel render \
         loop (or build), median of up to {2} runs. Load average {load_before} before, {3} after; peak memory \
         {4:.0} MiB; {5:.0} s in all.\n\n{6}\nFits against log primitives (1 thread, scenes of ≥ {FIT_FROM} primitives; \
         a decade is a tenfold count):\n\n{slopes}",
        config.size,
        config.cpu_budget,
        config.max_runs,
        load_average(),
        peak_memory_mib(),
        start.elapsed().as_secs_f64(),
        markdown_table(&rows, threads),
    );
    std::fs::write(config.out_dir.join("scaling.md"), &md).map_err(|e| e.to_string())?;
    let svg = plot(&rows, &names, config.size);
    std::fs::write(config.out_dir.join("scaling.svg"), svg).map_err(|e| e.to_string())?;
    println!(
        "\n{slopes}\npeak memory {:.0} MiB, {:.0} s; wrote scaling.csv, scaling.md and scaling.svg to {}",
        peak_memory_mib(),
        start.elapsed().as_secs_f64(),
        config.out_dir.display()
    );
    Ok(())
}

// ---------------------------------------------------------------------------------
// The plot: a small SVG writer for log–log line charts
// ---------------------------------------------------------------------------------

/// One line of a chart: points (x, y), drawn in `color`, solid or dashed.
struct Series {
    color: &'static str,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

/// A log–log chart in the rectangle (left, top, width, height) of the page, spanning
/// the decades 10^x.0 … 10^x.1 across and 10^y.0 … 10^y.1 up.
struct Chart {
    left: f64,
    top: f64,
    width: f64,
    height: f64,
    x: (i32, i32),
    y: (i32, i32),
}

/// Colours of the families, in order (the "category10" palette).
const COLORS: [&str; 8] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"];

/// The decades (floor, ceil of log10) that contain every positive value.
fn decades(values: impl Iterator<Item = f64>) -> (i32, i32) {
    let (lo, hi) = values
        .filter(|v| *v > 0.0 && v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
    if lo > hi {
        return (0, 1);
    }
    let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (a, b.max(a + 1))
}

/// "10" with the exponent `k` as a superscript.
fn power_of_ten(k: i32) -> String {
    format!("10<tspan dy=\"-7\" font-size=\"9\">{k}</tspan>")
}

impl Chart {
    /// The page position of the data point (x, y).
    fn at(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = (x.log10() - f64::from(self.x.0)) / f64::from(self.x.1 - self.x.0);
        let fy = (y.log10() - f64::from(self.y.0)) / f64::from(self.y.1 - self.y.0);
        (self.left + fx * self.width, self.top + (1.0 - fy) * self.height)
    }

    /// Draws the frame, the decade grid with labels and minor ticks at 2…9, the
    /// title and axis labels, and the series.
    fn draw(&self, svg: &mut String, title: &str, x_label: &str, y_label: &str, series: &[Series]) {
        let (l, t, w, h) = (self.left, self.top, self.width, self.height);
        let _ = writeln!(svg, r##"<rect x="{l}" y="{t}" width="{w}" height="{h}" fill="none" stroke="#000"/>"##);
        for k in self.x.0..=self.x.1 {
            let (px, _) = self.at(10f64.powi(k), 1.0);
            let _ = writeln!(svg, r##"<line x1="{px:.1}" y1="{t}" x2="{px:.1}" y2="{}" stroke="#ddd"/>"##, t + h);
            let _ = writeln!(
                svg,
                r#"<text x="{px:.1}" y="{}" text-anchor="middle">{}</text>"#,
                t + h + 18.0,
                power_of_ten(k)
            );
            for m in 2..10 {
                let (px, _) = self.at(f64::from(m) * 10f64.powi(k), 1.0);
                if k < self.x.1 {
                    let _ = writeln!(
                        svg,
                        r##"<line x1="{px:.1}" y1="{}" x2="{px:.1}" y2="{}" stroke="#000"/>"##,
                        t + h,
                        t + h - 4.0
                    );
                }
            }
        }
        for k in self.y.0..=self.y.1 {
            let (_, py) = self.at(1.0, 10f64.powi(k));
            let _ = writeln!(svg, r##"<line x1="{l}" y1="{py:.1}" x2="{}" y2="{py:.1}" stroke="#ddd"/>"##, l + w);
            let _ = writeln!(
                svg,
                r#"<text x="{}" y="{:.1}" text-anchor="end">{}</text>"#,
                l - 6.0,
                py + 4.0,
                power_of_ten(k)
            );
            for m in 2..10 {
                let (_, py) = self.at(1.0, f64::from(m) * 10f64.powi(k));
                if k < self.y.1 {
                    let _ =
                        writeln!(svg, r##"<line x1="{l}" y1="{py:.1}" x2="{}" y2="{py:.1}" stroke="#000"/>"##, l + 4.0);
                }
            }
        }
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="{}" text-anchor="middle" font-weight="bold">{title}</text>"#,
            l + w / 2.0,
            t - 10.0
        );
        let _ =
            writeln!(svg, r#"<text x="{}" y="{}" text-anchor="middle">{x_label}</text>"#, l + w / 2.0, t + h + 38.0);
        let (yx, yy) = (l - 44.0, t + h / 2.0);
        let _ = writeln!(
            svg,
            r#"<text x="{yx}" y="{yy}" text-anchor="middle" transform="rotate(-90 {yx} {yy})">{y_label}</text>"#
        );
        for s in series {
            let path: Vec<String> = s
                .points
                .iter()
                .map(|&(x, y)| {
                    let (px, py) = self.at(x, y);
                    format!("{px:.1},{py:.1}")
                })
                .collect();
            let dash = if s.dashed { r#" stroke-dasharray="6 4""# } else { "" };
            let _ = writeln!(
                svg,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="1.8"{dash}/>"#,
                path.join(" "),
                s.color
            );
            for p in &path {
                let (px, py) = p.split_once(',').unwrap_or_default();
                let _ = writeln!(svg, r#"<circle cx="{px}" cy="{py}" r="2.5" fill="{}"/>"#, s.color);
            }
        }
    }
}

/// The SVG page: render time (1 thread) against primitives, BVH solid and brute
/// force dashed, one colour per family; beside it, the BVH build time; a legend.
fn plot(rows: &[Row], families: &[&'static str], size: u32) -> String {
    let mut render = Vec::new();
    let mut build = Vec::new();
    for (i, &f) in families.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        render.push(Series { color, dashed: false, points: points(rows, f, |r| Some(r.bvh[0])) });
        render.push(Series { color, dashed: true, points: points(rows, f, |r| brute_seconds(r.brute[0])) });
        build.push(Series { color, dashed: false, points: points(rows, f, |r| Some(r.build[0])) });
    }
    let x = decades(rows.iter().map(|r| r.primitives as f64));
    let all_points = |s: &[Series]| s.iter().flat_map(|s| s.points.iter().map(|p| p.1)).collect::<Vec<_>>();
    let (render_y, build_y) = (decades(all_points(&render).into_iter()), decades(all_points(&build).into_iter()));
    let (chart_w, chart_h, top) = (400.0, 340.0, 50.0);
    let left_chart = Chart { left: 70.0, top, width: chart_w, height: chart_h, x, y: render_y };
    let right_chart = Chart { left: 70.0 + chart_w + 90.0, top, width: chart_w, height: chart_h, x, y: build_y };
    let (page_w, page_h) = (right_chart.left + chart_w + 190.0, top + chart_h + 60.0);

    let mut svg = format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{page_w}" height="{page_h}" viewBox="0 0 {page_w} {page_h}" font-family="sans-serif" font-size="12">"#
    );
    svg.push('\n');
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="#fff"/>"##);
    left_chart.draw(&mut svg, &format!("render {size}×{size}, 1 thread (CPU time)"), "primitives", "seconds", &render);
    right_chart.draw(&mut svg, "BVH build, 1 thread (CPU time)", "primitives", "seconds", &build);

    // The legend: a colour per family, then the two line styles.
    let mut legend: Vec<(&str, bool, &str)> =
        families.iter().enumerate().map(|(i, f)| (COLORS[i % COLORS.len()], false, *f)).collect();
    legend.extend([("#000", false, "BVH"), ("#000", true, "brute force")]);
    let lx = right_chart.left + chart_w + 25.0;
    for (i, (color, dashed, label)) in legend.into_iter().enumerate() {
        let gap = if i >= families.len() { 10.0 } else { 0.0 }; // set the styles apart
        let ly = top + 10.0 + 20.0 * i as f64 + gap;
        let dash = if dashed { r#" stroke-dasharray="6 4""# } else { "" };
        let _ = writeln!(
            svg,
            r#"<line x1="{lx}" y1="{ly}" x2="{}" y2="{ly}" stroke="{color}" stroke-width="1.8"{dash}/>"#,
            lx + 28.0
        );
        let _ = writeln!(svg, r#"<text x="{}" y="{}">{label}</text>"#, lx + 34.0, ly + 4.0);
    }
    svg.push_str("</svg>\n");
    svg
}
