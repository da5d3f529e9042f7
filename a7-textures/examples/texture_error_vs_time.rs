//! Run time against error for textures: every texture filter at 1, 4 and 16
//! jittered samples per pixel and with adaptive supersampling, measured against a
//! converged reference (DESIGN §7, issue 13 item 7).
//!
//! ```text
//! cargo run --release -p a7-textures --example texture_error_vs_time -- [OUT_DIR] [--size 128] [--runs 3]
//! ```
//!
//! Two scenes: `scenes/a7-horizon.toml` (a checker texture on a plane to the
//! horizon: the high-frequency case, where one unfiltered sample a pixel aliases)
//! and `scenes/a7-course.toml` (the course scene: an Earth-mapped sphere, a marble
//! bunny, a wood teapot, a checker floor and a brick bump map; it needs
//! `../shared/scenes` and is skipped, with a note, without it). `--size` is the
//! width; the height keeps the scene's aspect.
//!
//! Every texture is filtered the same way in a render (`--texture-filter`):
//! nearest, bilinear (level 0 and every noise octave: unfiltered), trilinear,
//! anisotropic. Each filter is rendered with one centre sample a pixel (the setting
//! of textures.md's prototype and of the stage's filtering test), with 1, 4 and 16
//! jittered samples, and with adaptive supersampling (max level 2, several
//! tolerances), all with the box pixel filter, `--runs` times; the time is the median
//! wall time of the render loop (scene loading, texture decoding and mip building,
//! and the BVH build excluded).
//!
//! The reference is the box-filtered pixel integral of the *unfiltered* image:
//! `--reference-spp` (1024) jittered samples of the bilinear texture. A second one
//! with a quarter of the samples measures how far the reference itself is from
//! converged (see the markdown). Errors, RMSE over linear RGB and mean FLIP on the
//! 8-bit sRGB images, and the plot come from a4's benchmark machinery
//! (`a4-antialias/examples/bench/mod.rs`, included below as a module).
//!
//! It writes `OUT_DIR/texture-error-vs-time.csv`, `.md` and `.png`, and caches the
//! references there as EXR (delete them after changing a scene or the stage).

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
use common::scene::texture::TextureFilter;
use plotters::style::RGBColor;

/// The benchmarks' shared machinery, written once for a4's `error_vs_time`.
#[path = "../../a4-antialias/examples/bench/mod.rs"]
mod bench;

/// Command line of the benchmark.
#[derive(Parser)]
#[command(about = "a7's texture filters at several sample counts: run time against error")]
struct Args {
    /// Directory for the CSV, the markdown table, the plot and the cached references.
    #[arg(default_value = "target/texture-error-vs-time")]
    out: PathBuf,
    /// Size, reference, runs, threads, scenes.
    #[command(flatten)]
    flags: bench::Flags,
}

/// The filters, in legend order.
const FILTERS: [TextureFilter; 4] =
    [TextureFilter::Nearest, TextureFilter::Bilinear, TextureFilter::Trilinear, TextureFilter::Anisotropic];
/// Jittered samples per pixel.
const SPP: [u32; 3] = [1, 4, 16];
/// Adaptive supersampling: the tolerances (display units) at this maximum level.
const TOLERANCES: [f32; 3] = [0.1, 0.03, 0.01];
const MAX_LEVEL: u32 = 2;
/// textures.md §3.5 (numpy prototype, 1 spp): RMSE as a fraction of the unfiltered's.
const PROTOTYPE: [(TextureFilter, f64); 2] = [(TextureFilter::Trilinear, 0.34), (TextureFilter::Anisotropic, 0.08)];

/// One scene's measurements.
struct Measured {
    name: &'static str,
    width: u32,
    height: u32,
    rows: Vec<Row>,
    /// Seconds of the reference render (`None`: read from the cache).
    reference_seconds: Option<f64>,
    /// RMSE between the reference and the one with a quarter of its samples.
    reference_check: f64,
}

fn main() -> std::process::ExitCode {
    bench::main("texture_error_vs_time", || run(&Args::parse()))
}

fn run(args: &Args) -> Result<(), String> {
    args.flags.check(&args.out)?;
    SamplerKind::Jittered
        .check(args.flags.reference_spp / 4)
        .map_err(|e| format!("a quarter of --reference-spp: {e}"))?;
    let scenes_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut measured = Vec::new();
    let mut skipped = Vec::new();
    for name in ["a7-horizon", "a7-course"] {
        if !args.flags.wants(name) {
            continue;
        }
        let path = scenes_dir.join(format!("{name}.toml"));
        let mut scene = match common::scene::load(&path, &mut Vec::new()) {
            Ok(scene) => scene,
            // The course scene's Earth, meshes and bricks are third-party data.
            Err(e) if common::scene::find_shared_scenes(&scenes_dir).is_none() => {
                eprintln!("{name}: skipped ({e})");
                skipped.push(format!("{name} (needs ../shared/scenes: {e})"));
                continue;
            }
            Err(e) => return Err(e.to_string()),
        };
        let (w, h) = (scene.settings.width, scene.settings.height);
        scene.settings.width = args.flags.size;
        scene.settings.height = ((f64::from(args.flags.size) * f64::from(h) / f64::from(w)).round() as u32).max(2);
        measured.push(measure(name, &scene, args)?);
    }
    let results: Vec<(&str, Vec<Row>)> = measured.iter_mut().map(|m| (m.name, std::mem::take(&mut m.rows))).collect();
    let filter_of = |r: &Row| r.series.split(' ').next().unwrap_or_default().to_string();
    let csv = bench::csv(&results, &[("filter", &filter_of)]);
    let md = markdown(&measured, &results, &skipped, args);
    bench::publish(&args.out, "texture-error-vs-time", (&csv, &md), &results, &series(), bench::Legend::TopRight)?;
    Ok(())
}

fn render(
    scene: &Scene,
    filter: TextureFilter,
    sampling: &Sampling,
    threads: Option<usize>,
) -> Result<RenderOutput, String> {
    let mut options = a7_textures::Options::for_scene(scene);
    options.whitted.antialias.sampling = *sampling;
    options.texture_filter = Some(filter);
    let opts = RenderOptions { threads, ..Default::default() };
    Ok(a7_textures::render(scene, &options, &opts)?.output)
}

/// The unfiltered (bilinear) image at `spp` jittered samples, cached as EXR in the
/// output directory; and its render time when it was rendered now.
fn reference(name: &str, scene: &Scene, spp: u32, args: &Args) -> Result<(Image, Option<f64>), String> {
    let (w, h) = (scene.settings.width, scene.settings.height);
    let path = args.out.join(format!("reference-{name}-{w}x{h}-{spp}spp.exr"));
    let what = format!("{spp} jittered spp of the bilinear texture at {w}×{h}");
    let mut seconds = None;
    let image = bench::cached_reference(&path, name, &what, || {
        let out = render(scene, TextureFilter::Bilinear, &uniform(SamplerKind::Jittered, spp), args.flags.threads)?;
        seconds = Some(out.seconds);
        Ok(out)
    })?;
    Ok((image, seconds))
}

fn measure(name: &'static str, scene: &Scene, args: &Args) -> Result<Measured, String> {
    let (quarter, _) = reference(name, scene, args.flags.reference_spp / 4, args)?;
    let (reference, reference_seconds) = reference(name, scene, args.flags.reference_spp, args)?;
    let reference_check = bench::rmse(&reference, &quarter);
    eprintln!(
        "{name}: RMSE between the {} and {}-spp references {reference_check:.5}",
        args.flags.reference_spp / 4,
        args.flags.reference_spp
    );
    let mut rows = Vec::new();
    for filter in FILTERS {
        let f = value_name(filter);
        let mut configs = vec![(format!("{f} centre"), "1 spp".to_string(), Sampling::default())];
        for spp in SPP {
            configs.push((f.clone(), format!("{spp} spp"), uniform(SamplerKind::Jittered, spp)));
        }
        for tolerance in TOLERANCES {
            configs.push((
                format!("{f} adaptive L{MAX_LEVEL}"),
                format!("tol {tolerance}"),
                Sampling::Adaptive(Adaptive { tolerance, max_level: MAX_LEVEL }),
            ));
        }
        for (series, setting, sampling) in configs {
            rows.push(bench::measure(name, series, setting, &sampling, args.flags.runs, &reference, |s| {
                render(scene, filter, s, args.flags.threads)
            })?);
        }
    }
    Ok(Measured {
        name,
        width: scene.settings.width,
        height: scene.settings.height,
        rows,
        reference_seconds,
        reference_check,
    })
}

/// The row of `series` at `setting`.
fn find<'r>(rows: &'r [Row], series: &str, setting: &str) -> Option<&'r Row> {
    rows.iter().find(|r| r.series == series && r.setting == setting)
}

/// The headline: each filter's RMSE at one sample a pixel (centre and jittered) as
/// a fraction of the unfiltered (bilinear) one, beside textures.md's prototype.
fn benefit(results: &[(&str, Vec<Row>)]) -> String {
    let mut s = String::from(
        "| scene | filter | 1 spp centre: RMSE | × bilinear | 1 spp jittered: RMSE | × bilinear | textures.md (prototype, 1 spp) |\n\
         |---|---|---:|---:|---:|---:|---:|\n",
    );
    for (scene, rows) in results {
        let bilinear = value_name(TextureFilter::Bilinear);
        let (Some(bc), Some(bj)) = (find(rows, &format!("{bilinear} centre"), "1 spp"), find(rows, &bilinear, "1 spp"))
        else {
            continue;
        };
        for filter in FILTERS {
            let f = value_name(filter);
            let (Some(c), Some(j)) = (find(rows, &format!("{f} centre"), "1 spp"), find(rows, &f, "1 spp")) else {
                continue;
            };
            let prototype = PROTOTYPE.iter().find(|(p, _)| *p == filter).map_or_else(
                || if filter == TextureFilter::Bilinear { "1×".into() } else { "—".into() },
                |(_, x)| format!("{x:.2}×"),
            );
            let _ = writeln!(
                s,
                "| {scene} | {f} | {:.5} | {:.2}× | {:.5} | {:.2}× | {prototype} |",
                c.rmse,
                c.rmse / bc.rmse,
                j.rmse,
                j.rmse / bj.rmse
            );
        }
    }
    s
}

fn markdown(measured: &[Measured], results: &[(&str, Vec<Row>)], skipped: &[String], args: &Args) -> String {
    let mut s = String::from("# Run time against error for textures (a7-textures)\n\n");
    let threads = args.flags.threads();
    let sizes: Vec<String> = measured.iter().map(|m| format!("{} {}×{}", m.name, m.width, m.height)).collect();
    let _ = writeln!(
        s,
        "Made by `cargo run --release -p a7-textures --example texture_error_vs_time -- --size {} --runs {}`: \
         {}; box pixel filter; every texture of a render filtered alike (`--texture-filter`); time = median of \
         {1} renders (render loop only: scene loading, texture decoding and mip building, BVH build excluded) on \
         {threads} threads. RMSE is over linear RGB, FLIP the mean of NVIDIA FLIP on the 8-bit sRGB images. \
         Rows marked ★ are on the Pareto frontier of time against RMSE. Series: `F centre` is one sample at \
         each pixel's centre (as in textures.md's prototype and the stage's filtering test), `F` jittered \
         sampling, `F adaptive L{MAX_LEVEL}` adaptive supersampling at max level {MAX_LEVEL}; each sample's \
         footprint is one pixel spacing at every level.\n",
        args.flags.size,
        args.flags.runs,
        sizes.join(", ")
    );
    if !skipped.is_empty() {
        let _ = writeln!(s, "Skipped: {}.\n", skipped.join("; "));
    }
    let _ = writeln!(
        s,
        "**The reference** of each scene is {} jittered samples a pixel (a {}×{1} grid, one random point in \
         each cell) of the *unfiltered* texture (`bilinear`: level-0 texels, every noise octave), with the same \
         box pixel filter as every row. It converges to the box-filtered pixel integral of the unfiltered image: \
         jittered sampling is an unbiased estimate of that integral, its variance is at most random sampling's \
         (σ²/N) and falls faster (about N^-3/2) in pixels crossed by a few smooth edges; the pixels at the horizon, \
         where every cell holds many checks, are the slow ones, at about N^-1/2. To show it, each scene's \
         reference is compared with one of a quarter of the samples ({}): if the error falls as N^-1/2 the \
         reference's own RMSE is that figure over √5, at most; compare it with the smallest errors in the \
         tables.\n",
        args.flags.reference_spp,
        (f64::from(args.flags.reference_spp).sqrt()) as u32,
        args.flags.reference_spp / 4
    );
    s.push_str("| scene | reference RMSE against its quarter | ÷ √5 (the reference's own, at most) | reference time (s) | smallest RMSE in the table |\n");
    s.push_str("|---|---:|---:|---:|---:|\n");
    for (m, (_, rows)) in measured.iter().zip(results) {
        let smallest = rows.iter().map(|r| r.rmse).fold(f64::INFINITY, f64::min);
        let _ = writeln!(
            s,
            "| {} | {:.5} | {:.5} | {} | {smallest:.5} |",
            m.name,
            m.reference_check,
            m.reference_check / 5f64.sqrt(),
            m.reference_seconds.map_or_else(|| "cached".into(), |t| format!("{t:.1}"))
        );
    }
    let _ = writeln!(
        s,
        "\n## Filtering at one sample a pixel\n\n\
         The project's own figures against textures.md §3.5's numpy prototype (trilinear ≈ 0.34× and anisotropic \
         ≈ 0.08× the unfiltered RMSE at 1 spp; its scene is a 256² flat checker of its own, ours the two scenes \
         here, whose skies and, in the course scene, untextured and shaded parts dilute the ratios):\n"
    );
    s.push_str(&benefit(results));
    s.push_str(
        "\nWith one *jittered* sample the filters gain less than with the centre sample: each lookup's footprint \
         is centred on its sample, anywhere up to half a pixel from the centre of the pixel's box that the \
         reference integrates over, and the edges of geometry (the horizon line, the objects' outlines) are \
         point-sampled either way.\n",
    );
    let _ = writeln!(
        s,
        "\n![RMSE (top) and FLIP (bottom) against time, log–log](texture-error-vs-time.png)\n\n\
         `texture-error-vs-time.png`: RMSE (top) and FLIP (bottom) against time, log–log, one colour per filter \
         (light: centre sample; mid: jittered 1–16 spp; dark, large markers: adaptive), the Pareto frontier in black.\n\n\
         The filtered images converge, as samples are added, to the *filtered* image, which is blurrier than the \
         reference (the box integral of the unfiltered texture): trilinear and anisotropic buy a low error at \
         one sample and then level off, where the unfiltered filters keep falling towards the reference.\n"
    );
    for (scene, rows) in results {
        let _ = writeln!(s, "## {scene}\n");
        let same = |a: TextureFilter, b: TextureFilter| {
            let (a, b) = (value_name(a), value_name(b));
            let of = |f: &str| -> Vec<(u64, f64)> {
                rows.iter().filter(|r| r.series.split(' ').next() == Some(f)).map(|r| (r.rays, r.rmse)).collect()
            };
            of(&a) == of(&b)
        };
        if same(TextureFilter::Nearest, TextureFilter::Bilinear) {
            s.push_str(
                "Nearest and bilinear give the same images here (the same rays and errors): the scene's \
                 textures are procedural, evaluated at the point either way, with no texels to choose between.\n\n",
            );
        }
        s.push_str(&bench::table(rows));
        s.push_str("\nConvergence slopes (least squares of log RMSE against log spp, jittered 1–16 spp):\n\n");
        s.push_str("| filter | slope |\n|---|---:|\n");
        let names: Vec<String> = FILTERS.iter().map(|&f| value_name(f)).collect();
        for (name, b) in bench::slopes(rows, &names) {
            let _ = writeln!(s, "| {name} | {b:.3} |");
        }
        let front = bench::pareto(&rows.iter().collect::<Vec<_>>(), |r| r.rmse);
        let on: Vec<String> = front.iter().map(|&i| format!("{} {}", rows[i].series, rows[i].setting)).collect();
        let _ = writeln!(s, "\nPareto frontier (time against RMSE, fastest first): {}.\n", on.join(", "));
    }
    s
}

/// The plotted series in legend order: per filter its centre sample (light), its
/// jittered series and its adaptive one (dark).
fn series() -> Vec<Series> {
    const BASE: [(u8, u8, u8); 4] = [(120, 120, 120), (214, 39, 40), (31, 119, 180), (44, 160, 44)];
    let shade = |(r, g, b): (u8, u8, u8), t: f32| {
        let mix = |c: u8| {
            let c = f32::from(c);
            (if t >= 0.0 { c + t * (255.0 - c) } else { c * (1.0 + t) }).round() as u8
        };
        RGBColor(mix(r), mix(g), mix(b))
    };
    FILTERS
        .iter()
        .zip(BASE)
        .flat_map(|(&filter, base)| {
            let f = value_name(filter);
            [
                (format!("{f} centre"), shade(base, 0.5)),
                (f.clone(), shade(base, 0.0)),
                (format!("{f} adaptive L{MAX_LEVEL}"), shade(base, -0.45)),
            ]
        })
        .collect()
}
