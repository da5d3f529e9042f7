//! The machinery of the run-time-against-error benchmarks, written once and
//! included by each of them as a module:
//!
//! ```text
//! a4-antialias/examples/error_vs_time.rs          mod bench;
//! a7-textures/examples/texture_error_vs_time.rs   #[path = "../../a4-antialias/examples/bench/mod.rs"] mod bench;
//! ```
//!
//! (Cargo builds `examples/*.rs` and `examples/*/main.rs` as examples; this folder
//! has no `main.rs`, so it is no example of its own.) What is here: one measured
//! configuration ([`Row`]) and how it is measured (median wall time of a few
//! renders, RMSE and mean FLIP against a reference cached as EXR), convergence
//! slopes, the Pareto frontier, the CSV and the markdown table of the rows, and the
//! log–log plot of error against time. What is particular to a benchmark (its
//! scenes, its configurations, its verdicts, its prose) stays in the benchmark.

use std::fmt::Write as _;
use std::path::Path;
use std::process::ExitCode;

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use common::image::Image;
use common::render::RenderOutput;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The flags every benchmark takes; each adds its output directory (and the
/// `about` of its `--help`).
#[derive(clap::Args)]
pub struct Flags {
    /// Image width of every render (a4's scenes are rendered square, a7's keep their aspect).
    #[arg(long, default_value_t = 128)]
    pub size: u32,
    /// Jittered samples per pixel of the reference (a square).
    #[arg(long, default_value_t = 1024)]
    pub reference_spp: u32,
    /// Renders per configuration; the median time is reported.
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Render threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Only the scenes whose names contain this (e.g. `course`).
    #[arg(long)]
    pub only: Option<String>,
}

impl Flags {
    /// Checks the flags and makes the output directory `out`.
    pub fn check(&self, out: &Path) -> Result<(), String> {
        if !(2..=4096).contains(&self.size) || self.runs == 0 {
            return Err("--size must be in 2..=4096 and --runs at least 1".into());
        }
        SamplerKind::Jittered.check(self.reference_spp)?;
        std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))
    }

    /// Whether the scene `name` is to be measured (`--only`).
    pub fn wants(&self, name: &str) -> bool {
        self.only.as_ref().is_none_or(|o| name.contains(o.as_str()))
    }

    /// The threads the renders use.
    pub fn threads(&self) -> usize {
        self.threads.unwrap_or_else(rayon::current_num_threads)
    }
}

/// A benchmark's `main`: runs it, and reports its error headed by its `name`.
pub fn main(name: &str, run: impl FnOnce() -> Result<(), String>) -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: {e}");
            ExitCode::FAILURE
        }
    }
}

/// One measured configuration.
pub struct Row {
    /// Series name: a sampler, or `adaptive L2` / `adaptive L3` (the plot's colour).
    pub series: String,
    /// The setting within the series: `16 spp` or `tol 0.05`.
    pub setting: String,
    /// Samples per pixel of a uniform sampler.
    pub spp: Option<u32>,
    /// Adaptive tolerance and level.
    pub adaptive: Option<Adaptive>,
    /// Primary rays of the render.
    pub rays: u64,
    /// Primary rays per pixel.
    pub rays_per_pixel: f64,
    /// Median wall time of the renders (render loop only).
    pub seconds: f64,
    /// RMSE against the reference over linear RGB.
    pub rmse: f64,
    /// Mean FLIP against the reference on the 8-bit sRGB images.
    pub flip: f32,
}

/// `spp` samples a pixel from `kind`, box filter, pinhole.
pub fn uniform(kind: SamplerKind, spp: u32) -> Sampling {
    Sampling::Uniform(Supersampler { kind, spp, filter: Filter::new(FilterKind::Box), lens: false })
}

/// An option value's name on the command line: a sampler's (`jittered`,
/// `n-rooks`, …), a texture filter's (`trilinear`, …).
pub fn value_name<V: clap::ValueEnum + std::fmt::Debug>(value: V) -> String {
    value.to_possible_value().map_or_else(|| format!("{value:?}"), |v| v.get_name().to_string())
}

/// The reference, cached as EXR at `path` (it is the slow part): read from there
/// when it exists, else rendered by `render` and written there.
pub fn cached_reference(
    path: &Path,
    name: &str,
    what: &str,
    render: impl FnOnce() -> Result<RenderOutput, String>,
) -> Result<Image, String> {
    if let Ok(image) = common::image::read_image(path) {
        eprintln!("{name}: reference from {}", path.display());
        return Ok(image);
    }
    eprintln!("{name}: rendering the reference ({what})…");
    let out = render()?;
    eprintln!("{name}: reference took {:.1} s", out.seconds);
    out.image.write_exr(path).map_err(|e| e.to_string())?;
    Ok(out.image)
}

/// RMSE over the linear RGB channels of all pixels.
pub fn rmse(reference: &Image, test: &Image) -> f64 {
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

/// Renders `sampling` `runs` times with `render` and measures the last image
/// against `reference`; the time is the median of the runs. Prints a line of
/// progress headed `name`.
pub fn measure(
    name: &str,
    series: String,
    setting: String,
    sampling: &Sampling,
    runs: usize,
    reference: &Image,
    render: impl Fn(&Sampling) -> Result<RenderOutput, String>,
) -> Result<Row, String> {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs.max(1) {
        let out = render(sampling)?;
        times.push(out.seconds);
        last = Some(out);
    }
    let out = last.expect("at least one run");
    times.sort_by(f64::total_cmp);
    let comparison = common::compare::compare(reference, &out.image)?;
    let pixels = f64::from(reference.width()) * f64::from(reference.height());
    let row = Row {
        series,
        setting,
        spp: match sampling {
            Sampling::Uniform(s) => Some(s.spp),
            Sampling::Adaptive(_) => None,
        },
        adaptive: match sampling {
            Sampling::Adaptive(a) => Some(*a),
            Sampling::Uniform(_) => None,
        },
        rays: out.stats.rays_primary,
        rays_per_pixel: out.stats.rays_primary as f64 / pixels,
        seconds: times[times.len() / 2],
        rmse: rmse(reference, &out.image),
        flip: comparison.flip_mean,
    };
    eprintln!(
        "{name}: {:<15} {:<9} {:>9} rays {:>8.4} s  RMSE {:.5}  FLIP {:.4}",
        row.series, row.setting, row.rays, row.seconds, row.rmse, row.flip
    );
    Ok(row)
}

/// The slope b of the least-squares line log y = a + b·log x.
pub fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|&(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let cov: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let var: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    cov / var
}

/// The convergence slope in RMSE against spp of each of the `series` (those with
/// at least two uniform rows of nonzero error).
pub fn slopes(rows: &[Row], series: &[String]) -> Vec<(String, f64)> {
    series
        .iter()
        .filter_map(|name| {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| &r.series == name && r.rmse > 0.0)
                .filter_map(|r| Some((f64::from(r.spp?), r.rmse)))
                .collect();
            (pts.len() >= 2).then(|| (name.clone(), slope(&pts)))
        })
        .collect()
}

/// Indices of the rows on the Pareto frontier of (time, error): sorted by time,
/// each has less error than every faster one.
pub fn pareto(rows: &[&Row], error: impl Fn(&Row) -> f64) -> Vec<usize> {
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

/// An extra CSV column, after `scene`: its name and its value for a row.
pub type Column<'a> = (&'a str, &'a dyn Fn(&Row) -> String);

/// All rows as CSV, one line a row, headed by the scene and the `extra` columns.
pub fn csv(results: &[(&str, Vec<Row>)], extra: &[Column<'_>]) -> String {
    let mut s = String::from("scene,");
    for (name, _) in extra {
        let _ = write!(s, "{name},");
    }
    s.push_str("series,setting,spp,tolerance,max_level,primary_rays,rays_per_pixel,seconds,rmse,flip\n");
    for (scene, rows) in results {
        for r in rows {
            let opt = |v: Option<String>| v.unwrap_or_default();
            let _ = write!(s, "{scene},");
            for (_, value) in extra {
                let _ = write!(s, "{},", value(r));
            }
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{:.4},{:.6},{:.6},{:.6}",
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

/// One scene's rows as a markdown table, the Pareto frontier of time against RMSE
/// marked ★.
pub fn table(rows: &[Row]) -> String {
    let mut s = String::new();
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
    s
}

/// Writes a benchmark's results into `out`: `STEM.csv`, `STEM.md` and the plot
/// `STEM.png` (see [`plot`]); prints the markdown and says where they went.
pub fn publish(
    out: &Path,
    stem: &str,
    (csv, md): (&str, &str),
    results: &[(&str, Vec<Row>)],
    series: &[Series],
    legend: Legend,
) -> Result<(), String> {
    for (ext, text) in [("csv", csv), ("md", md)] {
        let path = out.join(format!("{stem}.{ext}"));
        std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    plot(results, series, legend, &out.join(format!("{stem}.png")))?;
    println!("{md}");
    eprintln!("wrote {}/{stem}.{{csv,md,png}}", out.display());
    Ok(())
}

// ---------------------------------------------------------------------------
// The plot: a grid of log–log panels, rows = metric, columns = scene.

const PANEL: (u32, u32) = (720, 480);

/// A plotted series: its name (a [`Row::series`]) and its colour, in legend order.
/// Series whose names contain `adaptive` get larger markers.
pub type Series = (String, RGBColor);

/// Where a panel's legend goes: where no configuration is (fast *and* accurate,
/// bottom left, for samplers that converge; slow *and* inaccurate, top right, for
/// many series that level off).
#[derive(Clone, Copy, PartialEq, Eq)]
#[allow(dead_code, reason = "each benchmark that includes this module names one corner")]
pub enum Legend {
    /// Bottom left of each panel.
    BottomLeft,
    /// Top right of each panel.
    TopRight,
}

/// Writes the PNG at `path`: RMSE (top row) and FLIP (bottom row) against time,
/// log–log, one column a scene, one polyline a series, the Pareto frontier in black.
pub fn plot(results: &[(&str, Vec<Row>)], series: &[Series], legend: Legend, path: &Path) -> Result<(), String> {
    let (w, h) = (PANEL.0 * results.len().max(1) as u32, PANEL.1 * 2);
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        let columns = root.split_evenly((2, results.len().max(1)));
        for (c, (scene, rows)) in results.iter().enumerate() {
            panel(&columns[c], (scene, "RMSE"), rows, series, legend, |r| r.rmse)?;
            panel(&columns[results.len() + c], (scene, "FLIP"), rows, series, legend, |r| f64::from(r.flip))?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    let image = Image::from_srgb8(w, h, &buffer);
    image.write_png(path).map_err(|e| e.to_string())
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

fn panel(
    area: &Area<'_>,
    (scene, metric): (&str, &str),
    rows: &[Row],
    series: &[Series],
    legend: Legend,
    error: impl Fn(&Row) -> f64,
) -> Result<(), String> {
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
    for (name, colour) in series {
        // In order of cost (primary rays), which is the order of spp or of falling tolerance.
        let mut points: Vec<&&Row> = rows.iter().filter(|r| &r.series == name).collect();
        points.sort_by_key(|r| r.rays);
        let pts: Vec<(f64, f64)> = points.iter().map(|r| (r.seconds, e(r))).collect();
        chart.draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2))).map_err(|e| e.to_string())?;
        // Markers: small squares for the uniform samplers, larger ones for adaptive.
        let square = name.contains("adaptive");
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
    let (left, bottom) = px(&chart, (t0, e0));
    let (right, top) = px(&chart, (t1, e1));
    let (x, top) = match legend {
        Legend::BottomLeft => (left + 10, bottom - 14 * (series.len() as i32 + 1) - 6),
        Legend::TopRight => {
            (right - 10 - 16 - 8 * series.iter().map(|(n, _)| n.len() as i32).max().unwrap_or(0), top + 8)
        }
    };
    for (n, (name, colour)) in series.iter().enumerate() {
        let y = top + 14 * n as i32;
        area.draw(&Rectangle::new([(x, y), (x + 10, y + 8)], colour.filled())).map_err(|e| e.to_string())?;
        text(area, name, (x + 16, y), 1, &BLACK);
    }
    let y = top + 14 * series.len() as i32;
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
