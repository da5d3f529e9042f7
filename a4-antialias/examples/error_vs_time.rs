//! Run time against error: every a4 sampler and adaptive supersampling, measured
//! against a converged reference (DESIGN §7, issue 7 item 6).
//!
//! ```text
//! cargo run --release -p a4-antialias --example error_vs_time -- [OUT_DIR] [--size 128] [--runs 3]
//! ```
//!
//! For each scene (`scenes/a4-course.toml`, the course's assignment-4 scene, and
//! `scenes/a4-checker.toml`, a checkerboard to the horizon with thin geometry) it
//! renders a reference with 1024 jittered samples per pixel, then every sampler at
//! 1, 4, 16 and 64 samples per pixel and adaptive supersampling at several
//! tolerances and maximum levels 2 and 3, all with the box filter. Each
//! configuration is rendered `--runs` times; its time is the median wall time of
//! the render loop (BVH build excluded). Errors against the reference:
//!
//! ```text
//! RMSE = sqrt( Σ (test − reference)² / (3·W·H) )     over linear RGB channels
//! FLIP = mean of NVIDIA FLIP's per-pixel error        on the 8-bit sRGB images
//! ```
//!
//! and each sampler's convergence slope b is the least-squares fit of
//! log RMSE = a + b·log spp (b = −½ for independent random samples; stratified
//! samplers do better where the error comes from edges, ideally −¾).
//!
//! It writes `OUT_DIR/error-vs-time.csv`, `error-vs-time.md` (tables, slopes and
//! the adaptive-vs-jittered verdict) and `error-vs-time.png` (log–log error against
//! time, with the Pareto frontier: the configurations no other beats on both time
//! and error). The plot's labels are drawn with an 8×8 bitmap font, so the example
//! needs no font library.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use a4_antialias::samplers::SamplerKind;
use bench::{Row, Series, uniform, value_name};
use clap::Parser;
use common::image::Image;
use common::render::{RenderOptions, RenderOutput};
use common::scene::Scene;
use plotters::style::RGBColor;

/// The benchmarks' shared machinery (a7's texture benchmark includes it too).
mod bench;

/// Command line of the benchmark.
#[derive(Parser)]
#[command(about = "a4's samplers and adaptive supersampling: run time against error")]
struct Args {
    /// Directory for the CSV, the markdown table, the plot and the cached references.
    #[arg(default_value = "target/error-vs-time")]
    out: PathBuf,
    /// Size, reference, runs, threads, scenes.
    #[command(flatten)]
    flags: bench::Flags,
}

/// The samples-per-pixel counts of the uniform samplers.
const SPP: [u32; 4] = [1, 4, 16, 64];
/// The adaptive tolerances (display units) and maximum levels.
const TOLERANCES: [f32; 6] = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005];
const LEVELS: [u32; 2] = [2, 3];

fn main() -> std::process::ExitCode {
    bench::main("error_vs_time", || run(&Args::parse()))
}

fn run(args: &Args) -> Result<(), String> {
    args.flags.check(&args.out)?;
    let scenes_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut results = Vec::new();
    for name in ["a4-course", "a4-checker"] {
        if !args.flags.wants(name) {
            continue;
        }
        let path = scenes_dir.join(format!("{name}.toml"));
        let mut scene = common::scene::load(&path, &mut Vec::new()).map_err(|e| e.to_string())?;
        scene.settings.width = args.flags.size;
        scene.settings.height = args.flags.size;
        let rows = measure(name, &scene, args)?;
        results.push((name, rows));
    }
    let csv = bench::csv(&results, &[]);
    let md = markdown(&results, args);
    bench::publish(&args.out, "error-vs-time", (&csv, &md), &results, &series(), bench::Legend::BottomLeft)?;
    Ok(())
}

fn render(scene: &Scene, sampling: &Sampling, threads: Option<usize>) -> Result<RenderOutput, String> {
    let opts = RenderOptions { threads, ..Default::default() };
    Ok(a4_antialias::render(scene, &a4_antialias::Options { sampling: *sampling, ..Default::default() }, &opts)?.output)
}

/// The reference, cached as EXR in the output directory.
fn reference(name: &str, scene: &Scene, args: &Args) -> Result<Image, String> {
    let path = args.out.join(format!("reference-{name}-{}-{}spp.exr", args.flags.size, args.flags.reference_spp));
    let what = format!("{} jittered spp at {1}×{1}", args.flags.reference_spp, args.flags.size);
    bench::cached_reference(&path, name, &what, || {
        render(scene, &uniform(SamplerKind::Jittered, args.flags.reference_spp), args.flags.threads)
    })
}

fn measure(name: &str, scene: &Scene, args: &Args) -> Result<Vec<Row>, String> {
    let reference = reference(name, scene, args)?;
    let mut configs: Vec<(String, String, Sampling)> = Vec::new();
    for kind in SamplerKind::ALL {
        for spp in SPP {
            if kind.check(spp).is_ok() {
                configs.push((value_name(kind), format!("{spp} spp"), uniform(kind, spp)));
            }
        }
    }
    for max_level in LEVELS {
        for tolerance in TOLERANCES {
            configs.push((
                format!("adaptive L{max_level}"),
                format!("tol {tolerance}"),
                Sampling::Adaptive(Adaptive { tolerance, max_level }),
            ));
        }
    }
    configs
        .into_iter()
        .map(|(series, setting, sampling)| {
            bench::measure(name, series, setting, &sampling, args.flags.runs, &reference, |s| {
                render(scene, s, args.flags.threads)
            })
        })
        .collect()
}

/// The issue's "done when": the adaptive configurations that reach both errors of
/// 16-spp jittered with at most a third of its primary rays.
fn verdict(rows: &[Row]) -> String {
    let Some(j16) = rows.iter().find(|r| r.series == "jittered" && r.spp == Some(16)) else {
        return "no 16-spp jittered row".into();
    };
    let mut text = format!(
        "16-spp jittered: RMSE {:.5}, FLIP {:.4}, {} primary rays (a third: {}).\n\n",
        j16.rmse,
        j16.flip,
        j16.rays,
        j16.rays / 3
    );
    let winners: Vec<&Row> = rows
        .iter()
        .filter(|r| r.adaptive.is_some() && r.rmse <= j16.rmse && f64::from(r.flip) <= f64::from(j16.flip))
        .collect();
    let cheap: Vec<&&Row> = winners.iter().filter(|r| 3 * r.rays <= j16.rays).collect();
    if let Some(best) = cheap.iter().min_by_key(|r| r.rays) {
        let _ = writeln!(
            text,
            "**Met**: {} {} reaches it (RMSE {:.5}, FLIP {:.4}) with {} rays, {:.2} of jittered's ({} adaptive settings reach both errors, {} of them within a third of the rays).",
            best.series,
            best.setting,
            best.rmse,
            best.flip,
            best.rays,
            best.rays as f64 / j16.rays as f64,
            winners.len(),
            cheap.len()
        );
    } else if let Some(best) = winners.iter().min_by_key(|r| r.rays) {
        let _ = writeln!(
            text,
            "**Not met**: the cheapest adaptive setting with both errors at most jittered's is {} {} with {} rays, {:.2} of jittered's.",
            best.series,
            best.setting,
            best.rays,
            best.rays as f64 / j16.rays as f64
        );
    } else {
        let _ = writeln!(text, "**Not met**: no adaptive setting reaches both errors of 16-spp jittered.");
    }
    text
}

fn markdown(results: &[(&str, Vec<Row>)], args: &Args) -> String {
    let mut s = String::from("# Run time against error (a4-antialias)\n\n");
    let _ = writeln!(
        s,
        "Made by `cargo run --release -p a4-antialias --example error_vs_time -- --size {} --runs {}`: \
         {0}×{0} pixels, box filter, reference {} jittered samples per pixel, time = median of {1} renders \
         (render loop only, BVH build excluded) on {} threads. RMSE is over linear RGB, FLIP the mean of \
         NVIDIA FLIP on the 8-bit sRGB images. Rows marked ★ are on the Pareto frontier of time against RMSE.\n",
        args.flags.size,
        args.flags.runs,
        args.flags.reference_spp,
        args.flags.threads()
    );
    let _ = writeln!(
        s,
        "![RMSE (top) and FLIP (bottom) against time, log–log](error-vs-time.png)\n\n\
         `error-vs-time.png`: RMSE (top) and FLIP (bottom) against time, log–log, one colour per sampler \
         (legend in the plot; adaptive L2 and L3 are the max levels), the Pareto frontier in black.\n"
    );
    for (scene, rows) in results {
        let _ = writeln!(s, "## {scene}\n");
        s.push_str(&bench::table(rows));
        s.push_str("\nConvergence slopes (least squares of log RMSE against log spp, 1–64 spp):\n\n");
        s.push_str("| sampler | slope |\n|---|---:|\n");
        for (name, b) in bench::slopes(rows, &sampler_names()) {
            let _ = writeln!(s, "| {name} | {b:.3} |");
        }
        let _ = writeln!(s, "\n**Adaptive against 16-spp jittered.** {}", verdict(rows));
    }
    s
}

/// The samplers' names, in [`SamplerKind::ALL`]'s order.
fn sampler_names() -> Vec<String> {
    SamplerKind::ALL.iter().map(|&k| value_name(k)).collect()
}

/// The plotted series in legend order, with their colours.
fn series() -> Vec<Series> {
    const PALETTE: [RGBColor; 9] = [
        RGBColor(150, 150, 150), // regular
        RGBColor(214, 39, 40),   // random
        RGBColor(31, 119, 180),  // jittered
        RGBColor(255, 127, 14),  // n-rooks
        RGBColor(44, 160, 44),   // multi-jittered
        RGBColor(148, 103, 189), // hammersley
        RGBColor(140, 86, 75),   // sobol
        RGBColor(227, 119, 194), // adaptive L2
        RGBColor(23, 190, 207),  // adaptive L3
    ];
    let mut names = sampler_names();
    names.extend(LEVELS.iter().map(|l| format!("adaptive L{l}")));
    names.into_iter().zip(PALETTE).collect()
}
