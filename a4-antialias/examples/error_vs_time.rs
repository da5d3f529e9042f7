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
use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use clap::Parser;
use common::image::Image;
use common::render::{RenderOptions, RenderOutput};
use common::scene::Scene;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Command line of the benchmark.
#[derive(Parser)]
#[command(about = "a4's samplers and adaptive supersampling: run time against error")]
struct Args {
    /// Directory for the CSV, the markdown table, the plot and the cached references.
    #[arg(default_value = "target/error-vs-time")]
    out: PathBuf,
    /// Image size (square) of every render.
    #[arg(long, default_value_t = 128)]
    size: u32,
    /// Jittered samples per pixel of the reference (a square).
    #[arg(long, default_value_t = 1024)]
    reference_spp: u32,
    /// Renders per configuration; the median time is reported.
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Render threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Only the scenes whose names contain this (e.g. `course`).
    #[arg(long)]
    only: Option<String>,
}

/// The samples-per-pixel counts of the uniform samplers.
const SPP: [u32; 4] = [1, 4, 16, 64];
/// The adaptive tolerances (display units) and maximum levels.
const TOLERANCES: [f32; 6] = [0.2, 0.1, 0.05, 0.02, 0.01, 0.005];
const LEVELS: [u32; 2] = [2, 3];

/// One measured configuration.
struct Row {
    /// Series name: a sampler, or `adaptive L2` / `adaptive L3`.
    series: String,
    /// The setting within the series: `16 spp` or `tol 0.05`.
    setting: String,
    /// Samples per pixel of a uniform sampler.
    spp: Option<u32>,
    /// Adaptive tolerance and level.
    adaptive: Option<Adaptive>,
    rays: u64,
    rays_per_pixel: f64,
    seconds: f64,
    rmse: f64,
    flip: f32,
}

fn main() -> std::process::ExitCode {
    match run(&Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error_vs_time: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), String> {
    if !(2..=4096).contains(&args.size) || args.runs == 0 {
        return Err("--size must be in 2..=4096 and --runs at least 1".into());
    }
    SamplerKind::Jittered.check(args.reference_spp)?;
    std::fs::create_dir_all(&args.out).map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let scenes_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut results = Vec::new();
    for name in ["a4-course", "a4-checker"] {
        if args.only.as_ref().is_some_and(|o| !name.contains(o.as_str())) {
            continue;
        }
        let path = scenes_dir.join(format!("{name}.toml"));
        let mut scene = common::scene::load(&path, &mut Vec::new()).map_err(|e| e.to_string())?;
        scene.settings.width = args.size;
        scene.settings.height = args.size;
        let rows = measure(name, &scene, args)?;
        results.push((name, rows));
    }
    let csv = csv(&results);
    let md = markdown(&results, args);
    let write = |file: &str, text: &str| {
        let path = args.out.join(file);
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    write("error-vs-time.csv", &csv)?;
    write("error-vs-time.md", &md)?;
    plot(&results, &args.out.join("error-vs-time.png"))?;
    println!("{md}");
    eprintln!("wrote {}/error-vs-time.{{csv,md,png}}", args.out.display());
    Ok(())
}

fn uniform(kind: SamplerKind, spp: u32) -> Sampling {
    Sampling::Uniform(Supersampler { kind, spp, filter: Filter::new(FilterKind::Box), lens: false })
}

fn render(scene: &Scene, sampling: &Sampling, threads: Option<usize>) -> Result<RenderOutput, String> {
    let opts = RenderOptions { threads, ..Default::default() };
    Ok(a4_antialias::render(scene, &a4_antialias::Options { sampling: *sampling, ..Default::default() }, &opts)?.output)
}

/// The reference, cached as EXR in the output directory (it is the slow part).
fn reference(name: &str, scene: &Scene, args: &Args) -> Result<Image, String> {
    let path = args.out.join(format!("reference-{name}-{}-{}spp.exr", args.size, args.reference_spp));
    if let Ok(image) = common::image::read_image(&path) {
        eprintln!("{name}: reference from {}", path.display());
        return Ok(image);
    }
    eprintln!("{name}: rendering the reference ({} jittered spp at {0}×{0})…", args.reference_spp);
    let out = render(scene, &uniform(SamplerKind::Jittered, args.reference_spp), args.threads)?;
    eprintln!("{name}: reference took {:.1} s", out.seconds);
    out.image.write_exr(&path).map_err(|e| e.to_string())?;
    Ok(out.image)
}

/// RMSE over the linear RGB channels of all pixels.
fn rmse(reference: &Image, test: &Image) -> f64 {
    let sum: f64 = reference
        .pixels()
        .iter()
        .zip(test.pixels())
        .map(|(a, b)| {
            let d = (*a - *b).as_dvec3();
            d.dot(d)
        })
        .sum();
    (sum / (3.0 * reference.pixels().len() as f64)).sqrt()
}

fn measure(name: &str, scene: &Scene, args: &Args) -> Result<Vec<Row>, String> {
    let reference = reference(name, scene, args)?;
    let mut configs: Vec<(String, String, Sampling)> = Vec::new();
    for kind in SamplerKind::ALL {
        for spp in SPP {
            if kind.check(spp).is_ok() {
                configs.push((sampler_name(kind), format!("{spp} spp"), uniform(kind, spp)));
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
    let pixels = f64::from(args.size) * f64::from(args.size);
    let mut rows = Vec::new();
    for (series, setting, sampling) in configs {
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..args.runs {
            let out = render(scene, &sampling, args.threads)?;
            times.push(out.seconds);
            last = Some(out);
        }
        let out = last.expect("at least one run");
        times.sort_by(f64::total_cmp);
        let comparison = common::compare::compare(&reference, &out.image)?;
        let row = Row {
            series,
            setting,
            spp: match sampling {
                Sampling::Uniform(s) => Some(s.spp),
                Sampling::Adaptive(_) => None,
            },
            adaptive: match sampling {
                Sampling::Adaptive(a) => Some(a),
                Sampling::Uniform(_) => None,
            },
            rays: out.stats.rays_primary,
            rays_per_pixel: out.stats.rays_primary as f64 / pixels,
            seconds: times[times.len() / 2],
            rmse: rmse(&reference, &out.image),
            flip: comparison.flip_mean,
        };
        eprintln!(
            "{name}: {:<15} {:<9} {:>9} rays {:>8.4} s  RMSE {:.5}  FLIP {:.4}",
            row.series, row.setting, row.rays, row.seconds, row.rmse, row.flip
        );
        rows.push(row);
    }
    Ok(rows)
}

fn sampler_name(kind: SamplerKind) -> String {
    use clap::ValueEnum;
    kind.to_possible_value().map_or_else(|| format!("{kind:?}"), |v| v.get_name().to_string())
}

/// The slope b of the least-squares line log y = a + b·log x.
fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let cov: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let var: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    cov / var
}

/// Each uniform sampler's convergence slope in RMSE against spp.
fn slopes(rows: &[Row]) -> Vec<(String, f64)> {
    SamplerKind::ALL
        .iter()
        .map(|&k| sampler_name(k))
        .filter_map(|name| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.series == name && r.rmse > 0.0)
                .filter_map(|r| Some((f64::from(r.spp?), r.rmse)))
                .collect();
            (pts.len() >= 2).then(|| (name, slope(&pts)))
        })
        .collect()
}

/// Indices of the rows on the Pareto frontier of (time, error): sorted by time,
/// each has less error than every faster one.
fn pareto(rows: &[&Row], error: impl Fn(&Row) -> f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| rows[a].seconds.total_cmp(&rows[b].seconds));
    let mut best = f64::INFINITY;
    order
        .into_iter()
        .filter(|&i| {
            let keep = error(rows[i]) < best;
            best = best.min(error(rows[i]));
            keep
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

fn csv(results: &[(&str, Vec<Row>)]) -> String {
    let mut s =
        String::from("scene,series,setting,spp,tolerance,max_level,primary_rays,rays_per_pixel,seconds,rmse,flip\n");
    for (scene, rows) in results {
        for r in rows {
            let opt = |v: Option<String>| v.unwrap_or_default();
            let _ = writeln!(
                s,
                "{scene},{},{},{},{},{},{},{:.4},{:.6},{:.6},{:.6}",
                r.series,
                r.setting,
                opt(r.spp.map(|n| n.to_string())),
                opt(r.adaptive.map(|a| a.tolerance.to_string())),
                opt(r.adaptive.map(|a| a.max_level.to_string())),
                r.rays,
                r.rays_per_pixel,
                r.seconds,
                r.rmse,
                r.flip
            );
        }
    }
    s
}

fn markdown(results: &[(&str, Vec<Row>)], args: &Args) -> String {
    let mut s = String::from("# Run time against error (a4-antialias)\n\n");
    let _ = writeln!(
        s,
        "Made by `cargo run --release -p a4-antialias --example error_vs_time -- --size {} --runs {}`: \
         {0}×{0} pixels, box filter, reference {} jittered samples per pixel, time = median of {1} renders \
         (render loop only, BVH build excluded) on {} threads. RMSE is over linear RGB, FLIP the mean of \
         NVIDIA FLIP on the 8-bit sRGB images. Rows marked ★ are on the Pareto frontier of time against RMSE.\n",
        args.size,
        args.runs,
        args.reference_spp,
        args.threads.unwrap_or_else(rayon::current_num_threads)
    );
    let _ = writeln!(
        s,
        "![RMSE (top) and FLIP (bottom) against time, log–log](error-vs-time.png)\n\n\
         `error-vs-time.png`: RMSE (top) and FLIP (bottom) against time, log–log, one colour per sampler \
         (legend in the plot; adaptive L2 and L3 are the max levels), the Pareto frontier in black.\n"
    );
    for (scene, rows) in results {
        let _ = writeln!(s, "## {scene}\n");
        let front = pareto(&rows.iter().collect::<Vec<_>>(), |r| r.rmse);
        s.push_str("| series | setting | primary rays | rays/pixel | time (ms) | RMSE | FLIP | |\n");
        s.push_str("|---|---|---:|---:|---:|---:|---:|---|\n");
        for (i, r) in rows.iter().enumerate() {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.2} | {:.1} | {:.5} | {:.4} | {} |",
                r.series,
                r.setting,
                r.rays,
                r.rays_per_pixel,
                r.seconds * 1e3,
                r.rmse,
                r.flip,
                if front.contains(&i) { "★" } else { "" }
            );
        }
        s.push_str("\nConvergence slopes (least squares of log RMSE against log spp, 1–64 spp):\n\n");
        s.push_str("| sampler | slope |\n|---|---:|\n");
        for (name, b) in slopes(rows) {
            let _ = writeln!(s, "| {name} | {b:.3} |");
        }
        let _ = writeln!(s, "\n**Adaptive against 16-spp jittered.** {}", verdict(rows));
    }
    s
}

// ---------------------------------------------------------------------------
// The plot: a grid of log–log panels, rows = metric, columns = scene.

const PANEL: (u32, u32) = (720, 480);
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

fn plot(results: &[(&str, Vec<Row>)], path: &Path) -> Result<(), String> {
    let (w, h) = (PANEL.0 * results.len().max(1) as u32, PANEL.1 * 2);
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        let columns = root.split_evenly((2, results.len().max(1)));
        for (c, (scene, rows)) in results.iter().enumerate() {
            panel(&columns[c], scene, "RMSE", rows, |r| r.rmse)?;
            panel(&columns[results.len() + c], scene, "FLIP", rows, |r| f64::from(r.flip))?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    let image = Image::from_srgb8(w, h, &buffer);
    image.write_png(path).map_err(|e| e.to_string())
}

/// The series names in plotting order, with their colours.
fn series_names() -> Vec<String> {
    let mut names: Vec<String> = SamplerKind::ALL.iter().map(|&k| sampler_name(k)).collect();
    names.extend(LEVELS.iter().map(|l| format!("adaptive L{l}")));
    names
}

/// Decades (and 2, 5 between them) covering [lo, hi].
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut t = Vec::new();
    let mut decade = 10f64.powf(lo.log10().floor());
    while decade <= hi {
        for m in [1.0, 2.0, 5.0] {
            let v = decade * m;
            if v >= lo && v <= hi {
                t.push(v);
            }
        }
        decade *= 10.0;
    }
    t
}

fn tick_label(v: f64) -> String {
    if v >= 1.0 { format!("{v:.0}") } else { format!("{v}").chars().take(8).collect() }
}

type Area<'a> = DrawingArea<BitMapBackend<'a>, Shift>;

fn panel(area: &Area<'_>, scene: &str, metric: &str, rows: &[Row], error: impl Fn(&Row) -> f64) -> Result<(), String> {
    // A configuration identical to the reference has error 0, which a log axis cannot show.
    let rows: Vec<&Row> = rows.iter().filter(|r| error(r) > 0.0).collect();
    let e = |r: &Row| error(r);
    let (t0, t1) = rows.iter().fold((f64::INFINITY, 0f64), |(a, b), r| (a.min(r.seconds), b.max(r.seconds)));
    let (e0, e1) = rows.iter().fold((f64::INFINITY, 0f64), |(a, b), r| (a.min(e(r)), b.max(e(r))));
    let (t0, t1, e0, e1) = (t0 / 1.3, t1 * 1.3, e0 / 1.3, e1 * 1.3);
    let mut chart = ChartBuilder::on(area)
        .margin_top(52)
        .margin_left(90)
        .margin_right(20)
        .margin_bottom(50)
        .build_cartesian_2d((t0..t1).log_scale(), (e0..e1).log_scale())
        .map_err(|e| e.to_string())?;
    // Chart coordinates → pixels of this panel (the chart reports the whole image's).
    let (ox, oy) = area.get_base_pixel();
    let px = |chart: &ChartContext<'_, BitMapBackend<'_>, _>, p: (f64, f64)| {
        let (x, y) = chart.backend_coord(&p);
        (x - ox, y - oy)
    };
    let grey = RGBColor(225, 225, 225);
    let axis = RGBColor(60, 60, 60);
    // Grid lines and tick labels at 1, 2, 5 × powers of ten.
    for t in ticks(t0, t1) {
        chart.draw_series(LineSeries::new([(t, e0), (t, e1)], grey)).map_err(|e| e.to_string())?;
        let (x, y) = px(&chart, (t, e0));
        let label = tick_label(t);
        text(area, &label, (x - 4 * label.len() as i32, y + 6), 1, &axis);
    }
    for v in ticks(e0, e1) {
        chart.draw_series(LineSeries::new([(t0, v), (t1, v)], grey)).map_err(|e| e.to_string())?;
        let (x, y) = px(&chart, (t0, v));
        let label = tick_label(v);
        text(area, &label, (x - 8 * label.len() as i32 - 4, y - 4), 1, &axis);
    }
    // Axes frame.
    let frame = [(t0, e0), (t1, e0), (t1, e1), (t0, e1), (t0, e0)];
    chart.draw_series(LineSeries::new(frame, axis)).map_err(|e| e.to_string())?;
    // Pareto frontier (a staircase through the frontier points), under the series.
    let front = pareto(&rows, e);
    let mut stairs = Vec::new();
    for (n, &i) in front.iter().enumerate() {
        if n > 0 {
            stairs.push((rows[i].seconds, e(rows[front[n - 1]])));
        }
        stairs.push((rows[i].seconds, e(rows[i])));
    }
    chart.draw_series(LineSeries::new(stairs, BLACK.stroke_width(3))).map_err(|e| e.to_string())?;
    // One polyline with markers per series.
    for (name, colour) in series_names().iter().zip(PALETTE) {
        // In order of cost (primary rays), which is the order of spp or of falling tolerance.
        let mut series: Vec<&&Row> = rows.iter().filter(|r| &r.series == name).collect();
        series.sort_by_key(|r| r.rays);
        let pts: Vec<(f64, f64)> = series.iter().map(|r| (r.seconds, e(r))).collect();
        chart.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2))).map_err(|e| e.to_string())?;
        // Markers: small squares for the uniform samplers, larger ones for adaptive.
        let square = name.starts_with("adaptive");
        chart
            .draw_series(pts.iter().map(|&p| {
                let shape = if square { (-4, -4) } else { (-3, -3) };
                EmptyElement::at(p) + Rectangle::new([shape, (-shape.0, -shape.1)], colour.filled())
            }))
            .map_err(|e| e.to_string())?;
    }
    // Titles and legend.
    text(area, &format!("{scene}: {metric} against time"), (90, 12), 2, &BLACK);
    let (_, bottom) = px(&chart, (t0, e0));
    text(area, "render time (s), log", (PANEL.0 as i32 / 2 - 80, bottom + 24), 1, &axis);
    text(area, &format!("{metric}, log"), (8, 36), 1, &axis);
    // The legend goes bottom left: fast *and* accurate is where no configuration is.
    let (left, bottom) = px(&chart, (t0, e0));
    let (x, top) = (left + 10, bottom - 14 * (PALETTE.len() as i32 + 1) - 6);
    for (n, (name, colour)) in series_names().iter().zip(PALETTE).enumerate() {
        let y = top + 14 * n as i32;
        area.draw(&Rectangle::new([(x, y), (x + 10, y + 8)], colour.filled())).map_err(|e| e.to_string())?;
        text(area, name, (x + 16, y), 1, &BLACK);
    }
    let y = top + 14 * PALETTE.len() as i32;
    area.draw(&Rectangle::new([(x, y + 3), (x + 10, y + 5)], BLACK.filled())).map_err(|e| e.to_string())?;
    text(area, "Pareto frontier", (x + 16, y), 1, &BLACK);
    Ok(())
}

/// Draws `s` with the public-domain 8×8 bitmap font (font8x8), each font pixel a
/// `scale` × `scale` square, its top-left corner at `at` (pixels of `area`).
fn text(area: &Area<'_>, s: &str, at: (i32, i32), scale: i32, colour: &RGBColor) {
    use font8x8::UnicodeFonts;
    for (n, c) in s.chars().enumerate() {
        let Some(glyph) = font8x8::BASIC_FONTS.get(c) else { continue };
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    let x = at.0 + (n as i32 * 8 + col) * scale;
                    let y = at.1 + row as i32 * scale;
                    for (dx, dy) in (0..scale).flat_map(|dx| (0..scale).map(move |dy| (dx, dy))) {
                        // A pixel outside the area is clipped; nothing to report.
                        let _ = area.draw_pixel((x + dx, y + dy), colour);
                    }
                }
            }
        }
    }
}
