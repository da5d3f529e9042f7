//! The command line every stage shares (clap): `aN-name [SCENE] [options]` renders,
//! `aN-name compare A B` grades one image against another. A stage adds its own
//! flags through [`Stage::Flags`]; its `main` is one line, [`main`].

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use serde::Serialize;

use crate::aov::AovSet;
use crate::compare::{self, Tolerance};
use crate::image::{read_image, write_atomic};
use crate::render::{RenderOptions, RenderOutput};
use crate::scene::summary::{Feature, SceneSummary, ignored_features};
use crate::scene::{self, Scene, SceneError};
use crate::stats::RayStats;

/// What a stage crate provides to the shared command line.
pub trait Stage {
    /// The stage's own flags (`NoFlags` if it has none).
    type Flags: Args;

    /// Scene features this stage renders without (reported once per render).
    const IGNORES: &'static [Feature];

    /// Other remarks about how this stage renders `scene` (e.g. "no lights: ambient
    /// only"), printed once before the render.
    fn notes(_scene: &Scene, _flags: &Self::Flags) -> Vec<String> {
        Vec::new()
    }

    /// Renders `scene` with this stage. The returned build time is what the stage
    /// spent preparing (e.g. building a BVH) before the first ray.
    ///
    /// # Errors
    /// A message for the user (e.g. a feature this stage cannot render correctly).
    fn render(scene: &Scene, flags: &Self::Flags, opts: &RenderOptions) -> Result<StageOutput, String>;
}

/// A stage's render and the time it took to build its structures.
pub struct StageOutput {
    /// The render.
    pub output: RenderOutput,
    /// Seconds spent before tracing (acceleration structures etc.).
    pub seconds_build: f64,
}

/// For stages without flags of their own.
#[derive(Args, Clone, Debug, Default)]
pub struct NoFlags {}

/// The command line.
#[derive(Parser, Debug)]
#[command(version, about = "Render a scene with this stage of the teaching ray tracer, or compare two images.")]
#[command(args_conflicts_with_subcommands = true)]
pub struct Cli<F: Args> {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    render: RenderArgs,
    #[command(flatten)]
    stage: F,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print what a scene contains: primitives by kind, triangles, lights, materials
    /// by kind, bounds and camera.
    Info {
        /// The scene file.
        scene: PathBuf,
    },
    /// Compare image B against reference A: FLIP, PSNR, max difference and the number
    /// of pixels that differ by more than one 8-bit level.
    Compare {
        /// The reference image (PNG, EXR or PPM).
        reference: PathBuf,
        /// The image to check against it.
        test: PathBuf,
        /// Write a FLIP heat map (PNG) here.
        #[arg(long)]
        heatmap: Option<PathBuf>,
        /// Exit with status 1 unless B passes the grading tolerance (see README).
        #[arg(long)]
        grade: bool,
    },
}

/// Flags of a render.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene file: .toml (native), .nff (Haines' SPD), or an .obj/.smf model alone.
    /// Without one, the embedded default scene is rendered.
    pub scene: Option<PathBuf>,
    /// Output image; the extension picks the format: .png (sRGB 8-bit), .exr (linear float), .ppm (P6).
    #[arg(short, long, default_value = "render.png")]
    pub output: PathBuf,
    /// Image size WIDTHxHEIGHT, overriding the scene's resolution (e.g. 640x480).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Render threads (default: all cores). The image is identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Option<u32>,
    /// Also write AOVs as EXR beside the output: any of `depth,normal,id,density,cost,tree` → out.depth.exr, …
    #[arg(long, value_parser = AovSet::parse)]
    pub aov: Option<AovSet>,
    /// Print ray statistics after rendering.
    #[arg(long)]
    pub stats: bool,
    /// Write statistics as one JSON object to this file.
    #[arg(long)]
    pub stats_json: Option<PathBuf>,
    /// No progress bar, warnings or summary; errors are still printed.
    #[arg(short, long)]
    pub quiet: bool,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once(['x', 'X', '×']).ok_or_else(|| format!("`{s}` is not WIDTHxHEIGHT"))?;
    let num = |v: &str| v.trim().parse::<u32>().map_err(|_| format!("`{v}` in `{s}` is not a whole number"));
    let (w, h) = (num(w)?, num(h)?);
    if w < 2 || h < 2 {
        return Err(format!("size {w}x{h} is too small: at least 2x2"));
    }
    Ok((w, h))
}

/// The body of every stage's `main`: parse the command line and run it.
/// `name` is the stage's crate name (`env!("CARGO_PKG_NAME")`).
#[must_use]
pub fn main<S: Stage>(name: &str) -> ExitCode {
    let cli = Cli::<S::Flags>::parse();
    exit_cleanly_on_interrupt(name);
    let result = match cli.command {
        Some(Command::Compare { reference, test, heatmap, grade }) => {
            run_compare(&reference, &test, heatmap.as_deref(), grade)
        }
        Some(Command::Info { scene }) => run_info(&scene),
        None => run_render::<S>(name, &cli.render, &cli.stage),
    };
    match result {
        Ok(code) => code,
        Err(message) => {
            eprintln!("{name}: error: {message}");
            ExitCode::FAILURE
        }
    }
}

/// On SIGINT or SIGTERM: remove the temporary file of a write in progress (an
/// existing output stays as it was), say so, and exit with 130 (128 + SIGINT).
fn exit_cleanly_on_interrupt(name: &str) {
    let owned = name.to_string();
    let installed = ctrlc::set_handler(move || {
        crate::image::remove_unfinished_writes();
        eprintln!("{owned}: interrupted; no half-written file is left");
        std::process::exit(130);
    });
    if let Err(e) = installed {
        eprintln!("{name}: warning: cannot catch interrupts ({e}); an interrupted write may leave a temporary file");
    }
}

fn run_compare(reference: &Path, test: &Path, heatmap: Option<&Path>, grade: bool) -> Result<ExitCode, String> {
    let a = read_image(reference).map_err(|e| e.to_string())?;
    let b = read_image(test).map_err(|e| e.to_string())?;
    let c = compare::compare(&a, &b)?;
    println!("{c}");
    if let Some(path) = heatmap {
        compare::write_heatmap(&a, &b, path).map_err(|e| e.to_string())?;
        println!("heat map: {}", path.display());
    }
    if grade {
        let pass = Tolerance::GRADING.accepts(&c);
        let t = Tolerance::GRADING;
        println!(
            "{} (grading tolerance: mean FLIP ≤ {}, at most {}% of pixels off by more than 1 level)",
            if pass { "PASS" } else { "FAIL" },
            t.max_flip_mean,
            t.max_fraction_over_one_level * 100.0
        );
        return Ok(if pass { ExitCode::SUCCESS } else { ExitCode::FAILURE });
    }
    Ok(ExitCode::SUCCESS)
}

fn run_info(path: &Path) -> Result<ExitCode, String> {
    let mut warnings = Vec::new();
    let scene = scene::load(path, &mut warnings).map_err(|e| e.to_string())?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let c = &scene.camera;
    println!("scene        {}", path.display());
    println!("image        {} × {}", scene.settings.width, scene.settings.height);
    println!(
        "camera       eye {:?}, view {:?}, up {:?}, fov {}°",
        c.eye.to_array(),
        c.view.to_array(),
        c.up.to_array(),
        c.fov_degrees
    );
    let lens = scene.settings.lens;
    if !lens.is_pinhole() {
        println!("lens         aperture {}, focus distance {}", lens.aperture, lens.focus_distance);
    }
    println!("{}", SceneSummary::of(&scene));
    Ok(ExitCode::SUCCESS)
}

/// The facts `--stats-json` writes; scripts and benchmarks read them.
#[derive(Serialize)]
struct StatsJson<'a> {
    stage: &'a str,
    scene: String,
    width: u32,
    height: u32,
    threads: usize,
    seconds_load: f64,
    seconds_build: f64,
    seconds_render: f64,
    mrays_per_second: f64,
    #[serde(flatten)]
    rays: RayStats,
}

/// Loads the scene a render names (or the embedded default), applying `--size`.
///
/// # Errors
/// The scene's [`SceneError`], or an impossible camera at the new size.
pub fn load_scene(
    path: Option<&Path>,
    size: Option<(u32, u32)>,
    warnings: &mut Vec<String>,
) -> Result<Scene, SceneError> {
    let mut scene = match path {
        Some(p) => scene::load(p, warnings)?,
        None => scene::default_scene(warnings)?,
    };
    if let Some((w, h)) = size {
        scene.settings.width = w;
        scene.settings.height = h;
    }
    crate::camera::Camera::new(scene.camera, scene.settings.width, scene.settings.height)
        .map_err(|m| SceneError::general(format!("camera: {m}")))?;
    Ok(scene)
}

fn run_render<S: Stage>(name: &str, args: &RenderArgs, flags: &S::Flags) -> Result<ExitCode, String> {
    let t_load = Instant::now();
    let mut warnings = Vec::new();
    let scene = load_scene(args.scene.as_deref(), args.size, &mut warnings).map_err(|e| e.to_string())?;
    let seconds_load = t_load.elapsed().as_secs_f64();
    if !args.quiet {
        for w in &warnings {
            eprintln!("{name}: warning: {w}");
        }
        for line in ignored_features(name, &SceneSummary::of(&scene), S::IGNORES) {
            eprintln!("{line}");
        }
        for note in S::notes(&scene, flags) {
            eprintln!("{name}: {note}");
        }
    }
    let opts = RenderOptions {
        threads: args.threads.map(|t| t as usize),
        aovs: args.aov.unwrap_or_default(),
        progress: !args.quiet,
    };
    let StageOutput { output, seconds_build } = S::render(&scene, flags, &opts)?;
    output.image.save(&args.output).map_err(|e| e.to_string())?;
    let aov_files = output.aovs.write_beside(&args.output).map_err(|e| e.to_string())?;

    let (w, h) = (output.image.width(), output.image.height());
    let s = output.stats;
    let mrays = s.rays_total() as f64 / output.seconds.max(1e-9) / 1e6;
    if let Some(path) = &args.stats_json {
        let json = StatsJson {
            stage: name,
            scene: args.scene.as_ref().map_or_else(|| "<default>".into(), |p| p.display().to_string()),
            width: w,
            height: h,
            threads: output.threads,
            seconds_load,
            seconds_build,
            seconds_render: output.seconds,
            mrays_per_second: mrays,
            rays: s,
        };
        let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n";
        write_atomic(path, text.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if args.stats {
        println!("{name} statistics");
        println!("  image            {w} × {h}, {} threads", output.threads);
        println!("  load / build     {seconds_load:.3} s / {seconds_build:.3} s");
        println!("  render           {:.3} s, {mrays:.2} Mrays/s", output.seconds);
        println!("  primary rays     {} ({} hit)", s.rays_primary, s.hits_primary);
        println!("  shadow rays      {}", s.rays_shadow);
        println!("  reflection rays  {}", s.rays_reflect);
        println!("  refraction rays  {}", s.rays_refract);
        println!("  primitive tests  {}", s.primitive_tests);
        println!("  nodes visited    {}", s.nodes_visited);
        println!("  non-finite       {}", s.non_finite_samples);
    }
    if s.non_finite_samples > 0 {
        eprintln!("{name}: warning: {} samples were NaN or infinite (written as black)", s.non_finite_samples);
    }
    if !args.quiet {
        let extra = if aov_files.is_empty() {
            String::new()
        } else {
            format!(" (+ {})", aov_files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))
        };
        eprintln!(
            "{name}: {w}×{h}, {} primary rays, {:.3} s, {mrays:.2} Mrays/s → {}{extra}",
            s.rays_primary,
            output.seconds,
            args.output.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert!(parse_size("640").is_err());
        assert!(parse_size("0x10").unwrap_err().contains("too small"));
        assert!(parse_size("ax10").is_err());
    }

    #[test]
    fn the_command_line_is_well_formed() {
        use clap::CommandFactory;
        Cli::<NoFlags>::command().debug_assert();
    }
}
