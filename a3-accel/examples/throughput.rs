//! Single-thread ray throughput of the BVH on the Stanford bunny (69,451 triangles):
//! primary (camera, coherent) rays, random (incoherent) rays and shadow (any-hit)
//! rays, plus the build time and the bytes per triangle.
//!
//! ```sh
//! cargo run --release -p a3-accel --example throughput [-- path/to/mesh.obj]
//! ```
//!
//! Rays are generated up front so that only the queries are timed: `Bvh::nearest`
//! for closest hits (traversal and primitive tests, up to the hit's t, triangle and
//! barycentrics: what the peers below return), `occluded` for shadow rays, and, as
//! `ours+resolve`, the whole `Aggregate::intersect`, which adds a1's `resolve` of the
//! winner (point, normals, error bound). Each kind runs for at least a second of the thread's
//! CPU time (`/proc/thread-self/schedstat`, so that other processes on a shared
//! machine count less; wall time where that file is missing).
//!
//! The scene: the mesh alone, untransformed; the camera 2.5 bounding radii in front
//! of it, 45° wide, 1024 × 1024 (the model covers about a quarter of the pixels),
//! and once more from 1.3 radii ("close-up", where it fills most of the frame).
//! Random rays start on a sphere of two bounding radii and aim at random points of
//! the model's box. Shadow rays go to a point light, with `t_max` = 1 at the light,
//! from two kinds of origins: the close-up's primary hits in pixel order, as a5
//! will cast them ("shadow", coherent), and random points of random triangles
//! ("shadow-rnd", incoherent); both start 10⁻⁴ radii off the surface along the
//! normal (a fixed offset: this measures traversal, not a5's robust spawning).
//!
//! `SUBDIVIDE=2` splits every triangle into four at its edge midpoints, twice (the
//! bunny becomes 1,111,216 triangles of the same shape: the issue's "~1.3M-triangle
//! subdivided mesh"). Each kind is also traced on all threads (rayon, chunks of 256
//! rays), which gives the multi-thread speed-up (wall time: both cores must be idle
//! for it to mean anything).
//!
//! # Peers on the same rays
//!
//! obvhs (a dev-dependency: its CWBVH, `medium_build`, its Möller–Trumbore
//! triangles reordered to leaf order as its own examples do) traces the same rays in
//! the same process, interleaved with ours: `ROUNDS` rounds (default 3) of ours then
//! obvhs, each at least `MEASURE_SECONDS` (default 0.5) of thread CPU time, and the median of
//! each is printed with the ratio. Its closest-hit call returns t and the triangle,
//! as `Bvh::nearest` does (with the barycentrics). `PEERS=none` skips it.
//! Embree 4 runs from Python (`tests/benches/peers.sh`), on the rays this example
//! writes with `WRITE_RAYS=dir` (the mesh and one file per kind, little-endian
//! f32: origin, direction, t_max per ray).
//!
//! Every measurement is also printed as a line `RESULT kind tracer threads Mrays/s`
//! for scripts.
//!
//! # Knobs
//!
//! `LEAF=1,4` (leaf sizes, default 4), `RAYS=20000` (rays per kind, default 10⁶),
//! `ONLY_OURS=1` / `ONLY_PEER=1` (measure one tracer), `ONE_PASS=1` (a single pass of each kind, for callgrind: see
//! `tests/benches/traversal_callgrind.sh`; closest hits through the whole call, or
//! `Bvh::nearest` with `NEAREST=1`), `ONLY=primary,close-up,random,shadow,shadow-rnd`
//! (any of them), `THREADS=0` to skip the
//! all-thread runs, `SERVE=1` to build and write the rays and then measure one round
//! whenever asked on stdin (`Tracers::serve`; `tests/benches/peers.py` and `ab.py`),
//! `NODE_TEST=sse` to test nodes with the baseline's SSE where the processor has AVX
//! (`BvhOptions::avx`; the hits are the same).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use a3_accel::{Bvh, BvhOptions};
use common::camera::{Camera, CameraSpec};
use common::glam::Vec3A;
use common::math::Vec3;
use common::ray::Ray;
use common::render::Aggregate;
use common::scene::{self, Material, Object, RenderSettings, Scene, Shape};
use common::stats::RayStats;
use obvhs::cwbvh::CwBvh;
use obvhs::rt_triangle::RtTriangle;

/// A hash of `i` to [0, 1): random numbers as a pure function of an index.
fn hash01(i: u64) -> f32 {
    let mut x = i.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x2545_f491_4f6c_dd1d;
    x ^= x >> 33;
    x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
    x ^= x >> 33;
    (x >> 40) as f32 / (1u64 << 24) as f32
}

fn hash_vec(i: u64) -> Vec3 {
    Vec3::new(hash01(3 * i), hash01(3 * i + 1), hash01(3 * i + 2))
}

/// One measurement: throughput, fraction of rays that hit, and per-ray work.
#[derive(Clone, Copy)]
struct Measured {
    mrays: f64,
    hit_fraction: f64,
    nodes_per_ray: f64,
    tests_per_ray: f64,
}

impl Measured {
    const NONE: Self = Self { mrays: 0.0, hit_fraction: 0.0, nodes_per_ray: 0.0, tests_per_ray: 0.0 };
}

/// Nanoseconds this thread has spent on a CPU (Linux `schedstat`), if available:
/// on a shared machine this is steadier than wall time, which counts the time other
/// processes hold the core.
fn thread_cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// `NEAREST=1`: a single pass (`ONE_PASS=1`) of closest-hit rays measures
/// `Bvh::nearest`, not the whole call.
fn nearest_only() -> bool {
    std::env::var_os("NEAREST").is_some()
}

fn one_pass() -> bool {
    std::env::var_os("ONE_PASS").is_some()
}

fn serve() -> bool {
    std::env::var_os("SERVE").is_some()
}

/// Splits every triangle of `mesh` into four at its edge midpoints (positions only;
/// shared edges get one midpoint, so the mesh stays closed).
fn subdivide(mesh: &common::scene::Mesh) -> common::scene::Mesh {
    let mut positions = mesh.positions.clone();
    let mut midpoints = std::collections::HashMap::new();
    let mut midpoint = |a: u32, b: u32| {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
            positions.push(0.5 * (positions[a as usize] + positions[b as usize]));
            (positions.len() - 1) as u32
        })
    };
    let mut triangles = Vec::with_capacity(mesh.triangles.len() * 4);
    for &[a, b, c] in &mesh.triangles {
        let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    common::scene::Mesh {
        positions,
        normals: Vec::new(),
        uvs: Vec::new(),
        triangles,
        triangle_materials: Vec::new(),
        ..mesh.clone()
    }
}

/// Mrays/s of `f` over `rays` on all of rayon's threads (wall time, at least
/// `seconds`).
fn measure_parallel(rays: &[Ray], seconds: f64, f: impl Fn(&Ray, &mut RayStats) -> bool + Sync) -> f64 {
    use rayon::prelude::*;
    let start = Instant::now();
    let mut traced = 0u64;
    while traced == 0 || start.elapsed().as_secs_f64() < seconds {
        let hits: u64 = rays
            .par_chunks(256)
            .map(|chunk| {
                let mut stats = RayStats::default();
                chunk.iter().map(|r| u64::from(f(r, &mut stats))).sum::<u64>()
            })
            .sum();
        std::hint::black_box(hits);
        traced += rays.len() as u64;
    }
    traced as f64 / start.elapsed().as_secs_f64() / 1e6
}

/// Runs `f` over `rays` repeatedly for at least `seconds` of this thread's CPU
/// time (one pass with `ONE_PASS`: callgrind collects inside this function).
#[inline(never)]
fn measure(rays: &[Ray], seconds: f64, mut f: impl FnMut(&Ray, &mut RayStats) -> bool) -> Measured {
    let (wall, cpu) = (Instant::now(), thread_cpu_ns());
    let elapsed = || match (cpu, thread_cpu_ns()) {
        (Some(a), Some(b)) => (b - a) as f64 * 1e-9,
        _ => wall.elapsed().as_secs_f64(),
    };
    let (mut traced, mut hits) = (0u64, 0u64);
    let mut stats = RayStats::default();
    let min_seconds = if one_pass() { 0.0 } else { seconds };
    while traced == 0 || elapsed() < min_seconds {
        for r in rays {
            hits += u64::from(f(r, &mut stats));
        }
        traced += rays.len() as u64;
    }
    let n = traced as f64;
    Measured {
        mrays: n / elapsed() / 1e6,
        hit_fraction: hits as f64 / n,
        nodes_per_ray: stats.nodes_visited as f64 / n,
        tests_per_ray: stats.primitive_tests as f64 / n,
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { 0.0 } else { v[v.len() / 2] }
}

/// What a kind of ray asks: the closest hit, or whether anything lies before `t_max`.
#[derive(Clone, Copy, PartialEq)]
enum Query {
    Closest,
    Any(f32),
}

/// obvhs's CWBVH over the same triangles, theirs in leaf order (as its examples
/// lay them out for speed).
struct Obvhs {
    bvh: CwBvh,
    triangles: Vec<RtTriangle>,
}

impl Obvhs {
    fn new(mesh: &common::scene::Mesh) -> Self {
        let v = |i: u32| {
            let p = mesh.positions[i as usize];
            Vec3A::new(p.x, p.y, p.z)
        };
        let tris: Vec<obvhs::triangle::Triangle> = mesh
            .triangles
            .iter()
            .map(|&[a, b, c]| obvhs::triangle::Triangle { v0: v(a), v1: v(b), v2: v(c) })
            .collect();
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &tris,
            obvhs::BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let triangles = bvh.primitive_indices.iter().map(|&i| RtTriangle::from(&tris[i as usize])).collect();
        Self { bvh, triangles }
    }

    #[inline(always)]
    fn trace(&self, r: &Ray, query: Query) -> bool {
        let o = Vec3A::new(r.origin.x, r.origin.y, r.origin.z);
        let d = Vec3A::new(r.dir.x, r.dir.y, r.dir.z);
        match query {
            Query::Closest => {
                let mut hit = obvhs::ray::RayHit::none();
                self.bvh
                    .ray_traverse(obvhs::ray::Ray::new_inf(o, d), &mut hit, |ray, id| self.triangles[id].intersect(ray))
            }
            Query::Any(t_max) => !self
                .bvh
                .ray_traverse_miss(obvhs::ray::Ray::new(o, d, 0.0, t_max), |ray, id| self.triangles[id].intersect(ray)),
        }
    }
}

/// The tracers measured on the same rays: ours and, unless `PEERS=none`, obvhs.
struct Tracers<'a> {
    bvh: &'a Bvh<'a>,
    peer: Option<&'a Obvhs>,
}

/// One round of a kind of ray: ours, then ours with a1's resolve (closest hits only),
/// then obvhs (where it runs), one after the other.
struct Round {
    /// Ours (for several threads only `mrays` is measured).
    ours: Measured,
    resolved: Option<f64>,
    theirs: Option<f64>,
}

impl Tracers<'_> {
    /// The peers' work: the closest hit's t and triangle, or whether the ray is blocked.
    fn ours(&self, r: &Ray, query: Query, s: &mut RayStats) -> bool {
        match query {
            Query::Closest => self.bvh.nearest(r, f32::INFINITY, s).is_some(),
            Query::Any(t_max) => self.bvh.occluded(r, t_max, s),
        }
    }

    /// The whole `Aggregate` call of a closest hit, with a1's resolve of the hit.
    fn resolved(&self, r: &Ray, s: &mut RayStats) -> bool {
        self.bvh.intersect(r, f32::INFINITY, s).is_some()
    }

    /// One round on `threads` threads: this thread's CPU time for one, rayon's pool
    /// and wall time for more (`ONLY_OURS=1` / `ONLY_PEER=1` leave one side out).
    fn round(&self, rays: &[Ray], query: Query, threads: usize, seconds: f64) -> Round {
        let ours_too = std::env::var_os("ONLY_PEER").is_none();
        let ours = if ours_too { timed(rays, threads, seconds, |r, s| self.ours(r, query, s)) } else { Measured::NONE };
        let resolved = (ours_too && query == Query::Closest)
            .then(|| timed(rays, threads, seconds, |r, s| self.resolved(r, s)).mrays);
        let peer = self.peer.filter(|_| std::env::var_os("ONLY_OURS").is_none());
        let theirs = peer.map(|p| timed(rays, threads, seconds, |r, _| p.trace(r, query)).mrays);
        Round { ours, resolved, theirs }
    }

    /// `SERVE=1`: measures one round whenever a line `kind threads` arrives on stdin,
    /// and answers with its `RESULT` lines (on one thread also `HIT kind fraction`)
    /// and a line `END`, until stdin closes. So a driver (`tests/benches/peers.py`,
    /// `ab.py`) can alternate our rounds with Embree's, or with another build's, a
    /// second apart: this machine's speed changes by up to a third from one few-second
    /// phase to the next, and only measurements that close together compare.
    fn serve(&self, kinds: &[(&str, &[Ray], Query, &str)], seconds: f64) -> Result<(), String> {
        use std::io::{BufRead, Write};
        println!("READY");
        let mut out = std::io::stdout().lock();
        for line in std::io::stdin().lock().lines() {
            let line = line.map_err(|e| e.to_string())?;
            let mut words = line.split_whitespace();
            let (Some(kind), Some(threads)) = (words.next(), words.next().and_then(|t| t.parse::<usize>().ok())) else {
                return Err(format!("SERVE: expected `kind threads`, got {line:?}"));
            };
            let Some(&(_, rays, query, _)) = kinds.iter().find(|k| k.0 == kind) else {
                return Err(format!("SERVE: unknown kind {kind:?}"));
            };
            let threads = threads.clamp(1, rayon::current_num_threads());
            let r = self.round(rays, query, threads, seconds);
            let mut say = |tracer: &str, mrays: f64| writeln!(out, "RESULT {kind} {tracer} {threads} {mrays:.3}");
            say("ours", r.ours.mrays).map_err(|e| e.to_string())?;
            for (tracer, m) in [("ours+resolve", r.resolved), ("obvhs", r.theirs)] {
                if let Some(m) = m {
                    say(tracer, m).map_err(|e| e.to_string())?;
                }
            }
            if threads == 1 {
                writeln!(out, "HIT {kind} {:.4}", r.ours.hit_fraction).map_err(|e| e.to_string())?;
            }
            writeln!(out, "END").and_then(|()| out.flush()).map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

/// [`measure`] on one thread, [`measure_parallel`] on more (only the rate).
fn timed(rays: &[Ray], threads: usize, seconds: f64, f: impl Fn(&Ray, &mut RayStats) -> bool + Sync) -> Measured {
    if threads == 1 {
        measure(rays, seconds, f)
    } else {
        Measured { mrays: measure_parallel(rays, seconds, f), ..Measured::NONE }
    }
}

/// The median of the rounds' values that exist.
fn median_of(rounds: &[Round], value: impl Fn(&Round) -> Option<f64>) -> Option<f64> {
    let v: Vec<f64> = rounds.iter().filter_map(value).collect();
    (!v.is_empty()).then(|| median(v))
}

/// Writes `values` as little-endian f32 to `path`.
fn write_f32(path: &Path, values: impl Iterator<Item = f32>) -> Result<(), String> {
    let bytes: Vec<u8> = values.flat_map(f32::to_le_bytes).collect();
    std::fs::write(path, bytes).map_err(|e| format!("{}: {e}", path.display()))
}

fn main() -> Result<(), String> {
    let path = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| {
        let shared = scene::find_shared_scenes(std::path::Path::new(env!("CARGO_MANIFEST_DIR")));
        shared.unwrap_or_default().join("obj/bunny/stanford-bunny.obj")
    });
    let model = scene::obj::load(&path, &mut Vec::new()).map_err(|e| e.to_string())?;
    let mut mesh = model.mesh;
    for _ in 0..env_or("SUBDIVIDE", 0) {
        mesh = subdivide(&mesh);
    }
    let triangles = mesh.triangles.len();
    let (lo, hi) = mesh.bounds();
    let (center, radius) = ((lo + hi) * 0.5, (hi - lo).length() * 0.5);
    let spec = CameraSpec {
        eye: center + Vec3::new(0.0, 0.0, 2.5 * radius),
        view: -Vec3::Z,
        up: Vec3::Y,
        fov_degrees: 45.0,
        distance: 1.0,
    };
    let (w, h) = (1024, 1024);
    let scene = Scene {
        source: None,
        camera: spec,
        settings: RenderSettings { width: w, height: h, ..Default::default() },
        background: Vec3::ZERO,
        ambient: Vec3::ONE,
        materials: vec![Material::default()],
        lights: Vec::new(),
        objects: vec![Object {
            name: None,
            shape: Shape::Mesh(Arc::new(mesh.clone())),
            material: 0,
            transform: None,
            inside_out: false,
        }],
        textures: Vec::new(),
    };
    println!("mesh {} ({triangles} triangles)", path.display());

    let leaf_sizes: Vec<usize> = match std::env::var("LEAF") {
        Ok(v) => v.split(',').filter_map(|x| x.parse().ok()).collect(),
        Err(_) => vec![4],
    };
    let count: usize = env_or("RAYS", 1_000_000);
    let (rounds, seconds) = (env_or("ROUNDS", 3usize).max(1), env_or("MEASURE_SECONDS", 0.5f64));
    let threads = env_or("THREADS", 1usize) != 0 && !one_pass();
    let only: Vec<String> =
        std::env::var("ONLY").map(|v| v.split(',').map(str::to_owned).collect()).unwrap_or_default();
    let wanted = |kind: &str| only.is_empty() || only.iter().any(|o| o == kind);
    let peer = (std::env::var("PEERS").as_deref() != Ok("none")).then(|| {
        let start = Instant::now();
        let p = Obvhs::new(&mesh);
        println!("obvhs: CWBVH built in {:.3} s, {} nodes", start.elapsed().as_secs_f64(), p.bvh.nodes.len());
        p
    });
    for leaf_size in leaf_sizes {
        let options = BvhOptions { leaf_size, avx: std::env::var("NODE_TEST").as_deref() != Ok("sse") };
        let start = Instant::now();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(|e| e.to_string())?;
        let bvh = one.install(|| Bvh::new(&scene, &options));
        let build_1 = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let bvh_n = Bvh::new(&scene, &options);
        let build_n = start.elapsed().as_secs_f64();
        drop(bvh_n);
        let summary = bvh.summary();

        // Primary rays: every pixel of the camera, in scan order.
        let camera = Camera::new(spec, w, h)?;
        let primary: Vec<Ray> = (0..w * h)
            .step_by((w * h) as usize / count.min((w * h) as usize))
            .map(|i| camera.ray((i % w) as f32, (i / w) as f32))
            .collect();
        // The same, closer (1.3 radii): the model fills most of the frame.
        let close = Camera::new(CameraSpec { eye: center + Vec3::new(0.0, 0.0, 1.3 * radius), ..spec }, w, h)?;
        let primary_close: Vec<Ray> = (0..w * h)
            .step_by((w * h) as usize / count.min((w * h) as usize))
            .map(|i| close.ray((i % w) as f32, (i / w) as f32))
            .collect();
        // Random rays: from points around the model towards points inside its box.
        let random: Vec<Ray> = (0..count as u64)
            .map(|i| {
                let o = center + (hash_vec(2 * i) * 2.0 - 1.0).normalize_or(Vec3::X) * 2.0 * radius;
                let target = lo + hash_vec(2 * i + 1) * (hi - lo);
                Ray::new(o, (target - o).normalize())
            })
            .collect();
        // Shadow rays towards a light: from the close-up's hits, in pixel order...
        let light = center + Vec3::new(1.0, 2.0, 1.5) * radius * 2.0;
        let to_light = |p: Vec3, n: Vec3| {
            let n = if n.dot(light - p) < 0.0 { -n } else { n };
            let origin = p + n * (1e-4 * radius);
            Ray::new(origin, light - origin)
        };
        let mut stats = RayStats::default();
        let shadow: Vec<Ray> = primary_close
            .iter()
            .filter_map(|r| bvh.intersect(r, f32::INFINITY, &mut stats))
            .map(|hit| to_light(hit.point, hit.geometric_normal))
            .collect();
        // ... and from random points on random triangles.
        let shadow_random: Vec<Ray> = (0..count as u64)
            .map(|i| {
                let t = mesh.triangles[(hash01(3 * i) * triangles as f32) as usize % triangles];
                let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
                let (mut u, mut v) = (hash01(3 * i + 1), hash01(3 * i + 2));
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                to_light(a + u * (b - a) + v * (c - a), (b - a).cross(c - a).normalize_or(Vec3::Y))
            })
            .collect();

        println!(
            "leaf size {leaf_size}: build {build_1:.3} s on 1 thread, {build_n:.3} s on {}; {} wide nodes, {:.1} bytes/triangle; nodes tested with {}",
            rayon::current_num_threads(),
            summary.nodes,
            summary.bytes as f64 / triangles as f64,
            bvh.node_test()
        );
        let kinds: [(&str, &[Ray], Query, &str); 5] = [
            ("primary", &primary, Query::Closest, "hit"),
            ("close-up", &primary_close, Query::Closest, "hit"),
            ("random", &random, Query::Closest, "hit"),
            ("shadow", &shadow, Query::Any(1.0), "blocked"),
            ("shadow-rnd", &shadow_random, Query::Any(1.0), "blocked"),
        ];
        if let Some(dir) = std::env::var("WRITE_RAYS").ok().filter(|d| !d.is_empty()) {
            let dir = PathBuf::from(dir);
            std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            write_f32(&dir.join("vertices.f32"), mesh.positions.iter().flat_map(|p| p.to_array()))?;
            let indices: Vec<u8> = mesh.triangles.iter().flatten().flat_map(|i| i.to_le_bytes()).collect();
            std::fs::write(dir.join("indices.u32"), indices).map_err(|e| e.to_string())?;
            for (kind, rays, query, _) in &kinds {
                let t_max = match query {
                    Query::Closest => f32::INFINITY,
                    Query::Any(t) => *t,
                };
                let values = rays.iter().flat_map(|r| [r.origin.to_array(), r.dir.to_array(), [t_max, 0.0, 0.0]]);
                let values = values.flatten().enumerate().filter(|(i, _)| i % 9 < 7).map(|(_, x)| x);
                write_f32(&dir.join(format!("{kind}.f32")), values)?;
            }
            println!("rays written to {}", dir.display());
        }
        if one_pass() && nearest_only() {
            println!("one pass of Bvh::nearest (NEAREST=1) for closest hits");
        }
        let n_threads = rayon::current_num_threads();
        let tracers = Tracers { bvh: &bvh, peer: peer.as_ref() };
        if serve() {
            return tracers.serve(&kinds, seconds);
        }
        for (kind, rays, query, hit_word) in kinds {
            if !wanted(kind) {
                continue;
            }
            if one_pass() {
                // Each tracer once (callgrind collects all of `measure`: the scripts leave
                // the other tracer out). A closest hit counts the whole call, as it always
                // has, or `nearest` with NEAREST=1.
                let mut m = Measured::NONE;
                if std::env::var_os("ONLY_PEER").is_none() {
                    m = if query == Query::Closest && !nearest_only() {
                        measure(rays, 0.0, |r, s| tracers.resolved(r, s))
                    } else {
                        measure(rays, 0.0, |r, s| tracers.ours(r, query, s))
                    };
                }
                if let Some(p) = tracers.peer.filter(|_| std::env::var_os("ONLY_OURS").is_none()) {
                    measure(rays, 0.0, |r, _| p.trace(r, query));
                }
                println!("  {kind:<10} one pass ({:4.1}% {hit_word}; {} rays)", 100.0 * m.hit_fraction, rays.len());
                continue;
            }
            let one: Vec<Round> = (0..rounds).map(|_| tracers.round(rays, query, 1, seconds)).collect();
            let m = one[0].ours;
            let ours_1 = median(one.iter().map(|r| r.ours.mrays).collect());
            println!(
                "  {kind:<10} {ours_1:6.2} Mrays/s  ({:4.1}% {hit_word}; {:5.1} nodes, {:5.1} primitive tests per ray; {} rays)",
                100.0 * m.hit_fraction,
                m.nodes_per_ray,
                m.tests_per_ray,
                rays.len(),
            );
            println!("RESULT {kind} ours 1 {ours_1:.3}");
            if let Some(resolved_1) = median_of(&one, |r| r.resolved) {
                println!("  {:<10} {resolved_1:6.2} Mrays/s with a1's resolve of the hit", "");
                println!("RESULT {kind} ours+resolve 1 {resolved_1:.3}");
            }
            if let Some(theirs_1) = median_of(&one, |r| r.theirs) {
                println!("  {:<10} {theirs_1:6.2} Mrays/s obvhs (ours / obvhs {:.2})", "", ours_1 / theirs_1);
                println!("RESULT {kind} obvhs 1 {theirs_1:.3}");
            }
            if threads {
                let all: Vec<Round> = (0..rounds).map(|_| tracers.round(rays, query, n_threads, seconds)).collect();
                let ours_n = median(all.iter().map(|r| r.ours.mrays).collect());
                if let Some(resolved_n) = median_of(&all, |r| r.resolved) {
                    println!("RESULT {kind} ours+resolve {n_threads} {resolved_n:.3}");
                }
                print!("  {:<10} {ours_n:6.2} Mrays/s on {n_threads} threads ({:.2}×)", "", ours_n / ours_1);
                if let Some(theirs_n) = median_of(&all, |r| r.theirs) {
                    println!("; obvhs {theirs_n:6.2} (ours / obvhs {:.2})", ours_n / theirs_n);
                    println!("RESULT {kind} obvhs {n_threads} {theirs_n:.3}");
                } else {
                    println!();
                }
                println!("RESULT {kind} ours {n_threads} {ours_n:.3}");
            }
        }
    }
    Ok(())
}
