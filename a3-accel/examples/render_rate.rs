//! The whole render against the raw traversal of the same rays (issue 15, item 2):
//! how close a3's render loop comes to the rate at which its BVH alone answers the
//! render's own camera rays.
//!
//! ```sh
//! cargo run --release -p a3-accel --example render_rate [-- mesh.obj] # default: the Stanford bunny
//! ```
//!
//! The scene is the model alone as the command line loads it (default camera and
//! light), 1024 × 1024 (`SIZE=512` for another), one thread. Each round times
//! * `traversal`: `Bvh::intersect` on the render's camera rays, generated up front
//!   (the full `Aggregate` call, a1's resolve of the hit included),
//! * `camera`: the same with each ray made just before it is traced (the cost of
//!   making the rays), and
//! * `render`: `Pipeline::render` (what `seconds_render` reports: camera rays,
//!   traversal, Phong, the frame loop, the progress bar hidden), then the same with
//!   `--aov depth` and with `--aov depth,normal,id` recorded,
//!
//! interleaved (the three renders take turns to go first), `ROUNDS` rounds (default
//! 5). It prints the median times, and the ratios (the render's primary-ray rate over
//! the traversal's, an AOV render's time over the plain render's) as the median and
//! range of the ratios *within* each round: a round takes about a second, and this
//! machine's speed changes by up to a third from one phase of a few seconds to the
//! next. `ONLY=traversal|camera|render|depth|aovs` runs one of them (for a profiler).
//! With `PERF_CTL_FIFO` and `PERF_ACK_FIFO` set (the FIFOs of `perf record -D -1
//! --control fifo:CTL,ACK`, as `tests/benches/render_split.sh` runs it), perf samples
//! only the plain renders: not the mesh's loading, the BVH's build or the other parts.

use std::path::PathBuf;
use std::time::Instant;

use a3_accel::BvhOptions;
use common::aov::AovSet;
use common::render::{Aggregate, RenderOptions};
use common::stats::RayStats;

/// `perf record`'s switch, when the example runs under it with control FIFOs: events
/// are enabled around the plain renders only.
struct PerfControl(Option<(std::fs::File, std::io::BufReader<std::fs::File>)>);

impl PerfControl {
    fn from_env() -> Result<Self, String> {
        let (Ok(ctl), Ok(ack)) = (std::env::var("PERF_CTL_FIFO"), std::env::var("PERF_ACK_FIFO")) else {
            return Ok(Self(None));
        };
        let open = |path: &str, write: bool| {
            std::fs::OpenOptions::new().write(write).read(!write).open(path).map_err(|e| format!("{path}: {e}"))
        };
        Ok(Self(Some((open(&ctl, true)?, std::io::BufReader::new(open(&ack, false)?)))))
    }

    /// Sends `command` (`enable` or `disable`) and waits for perf's `ack`.
    fn send(&mut self, command: &str) -> Result<(), String> {
        use std::io::{BufRead, Write};
        let Some((ctl, ack)) = &mut self.0 else { return Ok(()) };
        writeln!(ctl, "{command}").map_err(|e| format!("perf control: {e}"))?;
        let mut reply = String::new();
        ack.read_line(&mut reply).map_err(|e| format!("perf control: {e}"))?;
        Ok(())
    }
}

/// The median and the range of `f(a, b)` over the rounds, `a` and `b` of the same
/// round, with `digits` decimals.
fn paired(a: &[f64], b: &[f64], digits: usize, f: impl Fn(f64, f64) -> f64) -> String {
    let v: Vec<f64> = a.iter().zip(b).map(|(&a, &b)| f(a, b)).collect();
    let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
    format!("{:.digits$} ({lo:.digits$} to {hi:.digits$})", median(&v))
}

fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), String> {
    let path = std::env::args().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/scenes/obj/bunny/stanford-bunny.obj"),
        PathBuf::from,
    );
    let size: u32 = std::env::var("SIZE").ok().and_then(|s| s.parse().ok()).unwrap_or(1024);
    let rounds: usize = std::env::var("ROUNDS").ok().and_then(|s| s.parse().ok()).unwrap_or(5);
    let mut warnings = Vec::new();
    let mut scene = common::scene::load(&path, &mut warnings).map_err(|e| e.to_string())?;
    scene.settings.width = size;
    scene.settings.height = size;
    let scene = a2_shading::prepare(&scene, 1);
    let pipeline = a3_accel::pipeline(&scene, &BvhOptions::default())?;
    let rays: Vec<_> = (0..size)
        .flat_map(|k| (0..size).map(move |j| (j, k)))
        .map(|(j, k)| pipeline.camera.ray(j as f32, k as f32))
        .collect();
    let plain = RenderOptions { threads: Some(1), ..RenderOptions::default() };
    let depth = AovSet { depth: true, ..AovSet::default() };
    let with_depth = RenderOptions { aovs: depth, ..plain.clone() };
    let aovs = AovSet { depth: true, normal: true, id: true, ..AovSet::default() };
    let with_aovs = RenderOptions { aovs, ..plain.clone() };

    let (mut traversal, mut with_camera, mut render, mut render_depth, mut render_aovs) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let only = std::env::var("ONLY").unwrap_or_default();
    let runs = |part: &str| only.is_empty() || only == part;
    let mut hits = 0usize;
    let mut perf = PerfControl::from_env()?;
    for round in 0..rounds {
        if runs("traversal") {
            let start = Instant::now();
            let mut stats = RayStats::default();
            let hit =
                |r: &&common::ray::Ray| pipeline.world.aggregate.intersect(r, f32::INFINITY, &mut stats).is_some();
            hits = rays.iter().filter(hit).count();
            traversal.push(start.elapsed().as_secs_f64());
        }
        if runs("camera") {
            // The same traversal with each camera ray generated just before it is
            // traced, as the render does: the difference is the ray generation's cost.
            let start = Instant::now();
            let mut stats = RayStats::default();
            let mut n = 0;
            for k in 0..size {
                for j in 0..size {
                    let r = pipeline.camera.ray(j as f32, k as f32);
                    n += usize::from(pipeline.world.aggregate.intersect(&r, f32::INFINITY, &mut stats).is_some());
                }
            }
            assert!(!runs("traversal") || n == hits, "the same rays hit");
            with_camera.push(start.elapsed().as_secs_f64());
        }
        // Rotate which render goes first, so that none always follows another.
        for turn in 0..3 {
            match (round + turn) % 3 {
                0 if runs("render") => {
                    perf.send("enable")?;
                    render.push(pipeline.render(&plain)?.seconds);
                    perf.send("disable")?;
                }
                1 if runs("depth") => render_depth.push(pipeline.render(&with_depth)?.seconds),
                2 if runs("aovs") => render_aovs.push(pipeline.render(&with_aovs)?.seconds),
                _ => {}
            }
        }
    }
    if !only.is_empty() {
        let times = [traversal, with_camera, render, render_depth, render_aovs].concat();
        println!("{only}: {:.3} s, median of {rounds} rounds", median(&times));
        return Ok(());
    }
    let n = rays.len() as f64;
    let (t, c, r) = (median(&traversal), median(&with_camera), median(&render));
    let (d, a) = (median(&render_depth), median(&render_aovs));
    println!(
        "{}: {size}×{size}, {} of {} rays hit, one thread, medians of {rounds} rounds",
        path.display(),
        hits,
        rays.len()
    );
    println!("(ratios: the median, and the range, of the ratios within each round: this machine's speed");
    println!(" changes by up to a third from one phase of a few seconds to the next, and a round takes one)");
    println!("traversal alone      {:.3} s  {:.2} Mrays/s", t, n / t / 1e6);
    let rate = |times: &[f64]| paired(&traversal, times, 3, |t, x| t / x);
    println!(
        "traversal + camera   {:.3} s  {:.2} Mrays/s  {} × the traversal's rate",
        c,
        n / c / 1e6,
        rate(&with_camera)
    );
    println!("render               {:.3} s  {:.2} Mrays/s  {} × the traversal's rate", r, n / r / 1e6, rate(&render));
    for (aovs, s, times) in [("depth", d, &render_depth), ("depth,normal,id", a, &render_aovs)] {
        println!(
            "render --aov {aovs}  {:.3} s  {:.2} Mrays/s  {} × the traversal's rate, {} % time against the render",
            s,
            n / s / 1e6,
            rate(times),
            paired(&render, times, 1, |r, x| (x / r - 1.0) * 100.0),
        );
    }
    Ok(())
}
