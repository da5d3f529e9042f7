//! The command line every stage shares (clap): `aN-name [SCENE] [options]` renders
//! (all of the image, or a `--region` of it: a tile), `aN-name compare A B` grades
//! one image against another, `assemble` stitches tiles, `suite` renders the
//! stage's assignment scenes and `grade` grades a class's suites. A stage adds its
//! own flags through [`Stage::Flags`] and its suite through [`Stage::SUITE`]; its
//! `main` is one line, [`main`].

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};
use serde::Serialize;

use crate::aov::AovSet;
use crate::compare;
use crate::grade::{self, GradingRule, Verdict};
use crate::image::{read_image, write_atomic};
use crate::render::{Region, RenderOptions, RenderOutput};
use crate::scene::summary::{Feature, SceneSummary, ignored_features};
use crate::scene::{self, Scene, SceneError};
use crate::stats::RayStats;
use crate::suite::{self, Grading, SuiteEntry, SuiteImage, SuiteJson};
use crate::tile::{self, TileInfo};

/// `println!` for a command's report on stdout. A reader that has gone away (`… |
/// head`) ends the printing, not the command: the rest is dropped quietly and the
/// command still finishes with its own exit status (a grade's verdict included).
macro_rules! say {
    ($($arg:tt)*) => { say_line(format_args!($($arg)*)) };
}

/// Set once stdout's reader has closed the pipe.
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn say_line(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    use std::sync::atomic::Ordering::Relaxed;
    if STDOUT_CLOSED.load(Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.write_all(b"\n")) {
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("warning: cannot write to stdout: {e}");
        }
        STDOUT_CLOSED.store(true, Relaxed);
    }
}

/// What a stage crate provides to the shared command line.
pub trait Stage {
    /// The stage's own flags (`NoFlags` if it has none).
    type Flags: Args;

    /// Scene features this stage renders without (reported once per render).
    const IGNORES: &'static [Feature];

    /// The stage's render suite: its assignment scenes at fixed settings, what
    /// `suite --out DIR` renders and `grade` grades (see [`crate::suite`]).
    const SUITE: &'static [SuiteEntry] = &[];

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
// `--adaptive -1` reaches the value parser (and its range message) instead of
// clap's "use '-- -1'" tip.
#[command(allow_negative_numbers = true)]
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
        /// Write a FLIP heat map here (.png, .exr or .ppm).
        #[arg(long)]
        heatmap: Option<PathBuf>,
        /// Grade B: by the rule that the suite.json beside A gives for it (a reference
        /// suite's), else exactly (no pixel off by more than one level). Exit status
        /// 0 PASS, 1 FAIL, 2 when the images cannot be compared (missing,
        /// unreadable, different sizes).
        #[arg(long)]
        grade: bool,
    },
    /// Stitch tiles rendered with --region (each with its `<stem>.tile.json`) into
    /// the whole image, checking that they cover it exactly once.
    Assemble {
        /// The whole image to write (.png, .exr or .ppm).
        #[arg(short, long)]
        output: PathBuf,
        /// The tile images.
        #[arg(required = true)]
        tiles: Vec<PathBuf>,
    },
    /// Render this stage's assignment suite: its scenes at fixed settings, as
    /// `<name>.png` plus suite.json (settings, times, ray counts, grading rules).
    Suite {
        /// The directory to write (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// The instructor's reference run: also render the converged image of every
        /// supersampled entry and record the grading limits it gives.
        #[arg(long)]
        reference: bool,
        /// Render threads (default: all cores). The images are identical for any count.
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
        threads: Option<u32>,
        /// The workspace root the suite's scene paths are relative to (default: the
        /// one this binary was built in).
        #[arg(long)]
        root: Option<PathBuf>,
        /// Render only the entries with these names (comma-separated).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Render every entry at this size instead of its own (a quick trial run;
        /// a grader compares only suites of the same sizes).
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
    },
    /// Grade submissions (suite directories) against a reference suite: writes
    /// grades.csv and report.html. Exit status 0 if every image of every submission
    /// passes, 1 if any fails, 2 on an error (e.g. an unreadable reference).
    Grade {
        /// The reference suite (written by `suite --reference`).
        #[arg(long)]
        reference: PathBuf,
        /// The submissions: one suite directory each, named after the student.
        #[arg(required = true)]
        submissions: Vec<PathBuf>,
        /// Where to write grades.csv, report.html and the report's images.
        #[arg(short, long, default_value = ".")]
        out: PathBuf,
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
    /// Render only the pixels X0 ≤ x < X1, Y0 ≤ y < Y1 of the image (a tile, exactly
    /// those pixels of the full render); writes `<stem>.tile.json` beside the output
    /// for `assemble`.
    #[arg(long, value_parser = Region::parse, value_name = "X0,Y0,X1,Y1")]
    pub region: Option<Region>,
    /// The most memory the render may use (e.g. 8G, 512MB, 1.5GiB; default: what the
    /// machine has). A render that needs more is refused before it starts.
    #[arg(long, value_parser = crate::memory::parse_bytes, value_name = "SIZE")]
    pub max_memory: Option<u64>,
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
    let cli = match Cli::<S::Flags>::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            if let Some(message) = second_scene(&e) {
                eprintln!("{name}: error: {message}");
                return ExitCode::from(2);
            }
            e.exit()
        }
    };
    exit_cleanly_on_interrupt(name);
    let graded = |result: Result<ExitCode, String>| match result {
        Ok(code) => Ok(code),
        Err(message) => {
            eprintln!("{name}: error: {message}");
            Ok(ExitCode::from(2))
        }
    };
    let result = match cli.command {
        Some(Command::Compare { reference, test, heatmap, grade: true }) => {
            graded(run_compare(&reference, &test, heatmap.as_deref(), true))
        }
        Some(Command::Compare { reference, test, heatmap, grade: false }) => {
            run_compare(&reference, &test, heatmap.as_deref(), false)
        }
        Some(Command::Info { scene }) => run_info(&scene),
        Some(Command::Assemble { output, tiles }) => run_assemble(name, &output, &tiles),
        Some(Command::Suite { out, reference, threads, root, only, size }) => {
            let root = root.unwrap_or_else(suite::default_root);
            run_suite::<S>(name, &out, reference, threads.map(|t| t as usize), &root, &only, size)
        }
        Some(Command::Grade { reference, submissions, out }) => graded(run_grade(name, &reference, &submissions, &out)),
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

/// What clap reports as "the subcommand 'x' cannot be used with '[SCENE]'" is a
/// second scene (or a stray word) after the first: say that instead.
fn second_scene(e: &clap::Error) -> Option<String> {
    let text = e.to_string();
    let rest = text.strip_prefix("error: the subcommand '")?;
    let (word, tail) = rest.split_once('\'')?;
    tail.starts_with(" cannot be used with '[SCENE]'").then(|| {
        format!(
            "`{word}`: a render takes one scene (the first argument); to compare two images use \
             `compare A B`, to render several scenes run once per scene"
        )
    })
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
    if let Some(path) = heatmap {
        crate::image::check_writable(path, &crate::image::IMAGE_FORMATS).map_err(|e| e.to_string())?;
    }
    let a = read_image(reference).map_err(|e| e.to_string())?;
    let b = read_image(test).map_err(|e| e.to_string())?;
    let c = compare::compare(&a, &b)?;
    say!("{c}");
    if let Some(path) = heatmap {
        compare::write_heatmap(&a, &b, path).map_err(|e| e.to_string())?;
        say!("heat map: {}", path.display());
    }
    if grade {
        let (g, rule) = grade::grade_files(reference, test)?;
        let reason = if g.reason.is_empty() { String::new() } else { format!(": {}", g.reason) };
        say!("{}{reason}", g.verdict);
        say!("(grading rule: {})", rule.describe());
        return Ok(if g.verdict == Verdict::Pass { ExitCode::SUCCESS } else { ExitCode::FAILURE });
    }
    Ok(ExitCode::SUCCESS)
}

fn run_assemble(name: &str, output: &Path, tiles: &[PathBuf]) -> Result<ExitCode, String> {
    let (image, info) = tile::assemble(tiles)?;
    image.save(output).map_err(|e| e.to_string())?;
    eprintln!(
        "{name}: {} tiles → {}×{} {} ({} of {})",
        tiles.len(),
        info.width,
        info.height,
        output.display(),
        info.stage,
        info.scene
    );
    Ok(ExitCode::SUCCESS)
}

/// A stage's flags alone, for parsing a suite entry's flags.
#[derive(Parser, Debug)]
#[command(no_binary_name = true)]
struct FlagsOnly<F: Args> {
    #[command(flatten)]
    flags: F,
}

/// Parses a suite entry's flags (as on the command line) with the stage's clap flags.
///
/// # Errors
/// clap's message (first line) when they do not parse.
pub fn parse_stage_flags<F: Args>(flags: &str) -> Result<F, String> {
    FlagsOnly::<F>::try_parse_from(suite::split_flags(flags)).map(|f| f.flags).map_err(|e| {
        let text = e.to_string();
        format!("flags `{flags}`: {}", text.lines().next().unwrap_or("do not parse").trim_start_matches("error: "))
    })
}

/// Checks a stage's [`Stage::SUITE`]: names unique and usable as file names, every
/// entry's flags (and its converged image's) parse with the stage's flags, sizes at
/// least 2 × 2. Each stage's unit tests call it.
///
/// # Errors
/// A message naming the entry and what is wrong.
pub fn check_suite<S: Stage>() -> Result<(), String> {
    for (i, e) in S::SUITE.iter().enumerate() {
        if e.name.is_empty() || !e.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
            return Err(format!("suite entry `{}`: a name is letters, digits, `_` and `-`", e.name));
        }
        if S::SUITE[..i].iter().any(|o| o.name == e.name) {
            return Err(format!("suite entry `{}` is listed twice", e.name));
        }
        if e.size.0 < 2 || e.size.1 < 2 {
            return Err(format!("suite entry `{}`: size {}×{} is under 2×2", e.name, e.size.0, e.size.1));
        }
        parse_stage_flags::<S::Flags>(e.flags).map_err(|m| format!("suite entry `{}`: {m}", e.name))?;
        if let Grading::Converged { flags } = e.grading {
            parse_stage_flags::<S::Flags>(flags).map_err(|m| format!("suite entry `{}` (converged): {m}", e.name))?;
            // The converged rule is calibrated for 16 spp and more, and adaptive (docs/grading.md).
            let words = suite::split_flags(e.flags);
            let spp = words.iter().position(|w| *w == "--spp").and_then(|i| words.get(i + 1)?.parse::<u32>().ok());
            if !words.contains(&"--adaptive") && spp.is_none_or(|n| n < 16) {
                return Err(format!(
                    "suite entry `{}`: the converged rule needs --adaptive or --spp 16 and more (docs/grading.md)",
                    e.name
                ));
            }
        }
    }
    Ok(())
}

/// One suite entry rendered: the image, its record in suite.json.
fn render_entry<S: Stage>(
    entry: &SuiteEntry,
    flags: &str,
    root: &Path,
    threads: Option<usize>,
    size: (u32, u32),
) -> Result<(RenderOutput, SuiteImage), String> {
    let parsed: S::Flags = parse_stage_flags(flags).map_err(|m| format!("suite entry {}: {m}", entry.name))?;
    let t_load = Instant::now();
    let path = suite::scene_path(entry.scene, root)?;
    let scene = load_scene(path.as_deref(), Some(size), &mut Vec::new()).map_err(|e| e.to_string())?;
    let seconds_load = t_load.elapsed().as_secs_f64();
    let opts = RenderOptions { threads, ..Default::default() };
    let StageOutput { output, seconds_build } = S::render(&scene, &parsed, &opts)?;
    let record = SuiteImage {
        name: entry.name.into(),
        file: format!("{}.png", entry.name),
        scene: entry.scene.into(),
        size: [size.0, size.1],
        flags: entry.flags.into(),
        seconds_load,
        seconds_build,
        seconds_render: output.seconds,
        rays: output.stats,
        grading: match entry.grading {
            Grading::Exact => GradingRule::exact(),
            Grading::Converged { flags } => GradingRule::converged(flags),
        },
    };
    Ok((output, record))
}

fn run_suite<S: Stage>(
    name: &str,
    out: &Path,
    reference: bool,
    threads: Option<usize>,
    root: &Path,
    only: &[String],
    size: Option<(u32, u32)>,
) -> Result<ExitCode, String> {
    if S::SUITE.is_empty() {
        return Err(format!("{name} has no render suite yet"));
    }
    for o in only {
        if !S::SUITE.iter().any(|e| e.name == o) {
            let names: Vec<&str> = S::SUITE.iter().map(|e| e.name).collect();
            return Err(format!("--only: {name}'s suite has no image `{o}` (it has {})", names.join(", ")));
        }
    }
    let entries: Vec<&SuiteEntry> =
        S::SUITE.iter().filter(|e| only.is_empty() || only.iter().any(|o| o == e.name)).collect();
    let mkdir = |d: &Path| std::fs::create_dir_all(d).map_err(|e| format!("{}: cannot create: {e}", d.display()));
    mkdir(out)?;
    let bar = indicatif::ProgressBar::new(entries.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} images {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut images = Vec::new();
    let mut failed = Vec::new();
    let mut used_threads = 0;
    for entry in entries {
        bar.set_message(entry.name);
        let size = size.unwrap_or(entry.size);
        let rendered = render_entry::<S>(entry, entry.flags, root, threads, size).and_then(|(output, mut record)| {
            used_threads = output.threads;
            output.image.write_png(out.join(&record.file)).map_err(|e| e.to_string())?;
            if let (true, GradingRule::Converged(rule)) = (reference, &mut record.grading) {
                let (converged, _) = render_entry::<S>(entry, &rule.converged_flags, root, threads, size)?;
                mkdir(&out.join("converged"))?;
                let file = format!("converged/{}.exr", entry.name);
                converged.image.write_exr(out.join(&file)).map_err(|e| e.to_string())?;
                // The reference's error as a grader will measure it: on the PNG's 8 bits.
                let written = crate::image::Image::from_srgb8(
                    output.image.width(),
                    output.image.height(),
                    &output.image.to_srgb8(),
                );
                let e = grade::converged_error(&written, &converged.image)?;
                rule.set_reference(file, e, output.stats.rays_primary);
            }
            Ok(record)
        });
        match rendered {
            Ok(record) => images.push(record),
            Err(m) => {
                bar.suspend(|| eprintln!("{name}: suite image {}: {m}", entry.name));
                failed.push(entry.name);
            }
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let json = SuiteJson {
        stage: name.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        reference,
        threads: used_threads,
        images,
    };
    let path = out.join("suite.json");
    let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())? + "\n";
    write_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
    eprintln!("{name}: {} suite images → {}", json.images.len(), out.display());
    if failed.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Err(format!("{} of the suite's images could not be rendered: {}", failed.len(), failed.join(", ")))
    }
}

fn run_grade(name: &str, reference: &Path, submissions: &[PathBuf], out: &Path) -> Result<ExitCode, String> {
    let grades = grade::grade_class(reference, submissions, out, true)?;
    let fails = grades.rows.iter().filter(|r| r.grade.verdict == Verdict::Fail).count();
    eprintln!(
        "{name}: {} submissions, {} images graded: {} PASS, {fails} FAIL → {}, {}",
        submissions.len(),
        grades.rows.len(),
        grades.rows.len() - fails,
        out.join("grades.csv").display(),
        out.join("report.html").display()
    );
    Ok(if grades.all_pass() { ExitCode::SUCCESS } else { ExitCode::FAILURE })
}

fn run_info(path: &Path) -> Result<ExitCode, String> {
    let mut warnings = Vec::new();
    let scene = scene::load(path, &mut warnings).map_err(|e| e.to_string())?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let c = &scene.camera;
    say!("scene        {}", path.display());
    say!("image        {} × {}", scene.settings.width, scene.settings.height);
    say!(
        "camera       eye {:?}, view {:?}, up {:?}, fov {}°",
        c.eye.to_array(),
        c.view.to_array(),
        c.up.to_array(),
        c.fov_degrees
    );
    let lens = scene.settings.lens;
    if !lens.is_pinhole() {
        say!("lens         aperture {}, focus distance {}", lens.aperture, lens.focus_distance);
    }
    say!("{}", SceneSummary::of(&scene));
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
    // The outputs first: a bad -o or --stats-json must not throw a finished render away.
    crate::image::check_writable(&args.output, &crate::image::IMAGE_FORMATS).map_err(|e| e.to_string())?;
    if let Some(json) = &args.stats_json {
        crate::image::check_writable(json, &[]).map_err(|e| e.to_string())?;
    }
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
        region: args.region,
        max_memory: args.max_memory,
    };
    let StageOutput { output, seconds_build } = S::render(&scene, flags, &opts)?;
    output.image.save(&args.output).map_err(|e| e.to_string())?;
    if args.region.is_some() {
        let r = output.region;
        let info = TileInfo {
            region: [r.x0, r.y0, r.x1, r.y1],
            width: output.frame.0,
            height: output.frame.1,
            stage: name.into(),
            scene: args.scene.as_ref().map_or_else(|| "<default>".into(), |p| p.display().to_string()),
        };
        tile::write_sidecar(&args.output, &info)?;
    }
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
        say!("{name} statistics");
        say!("  image            {w} × {h}, {} threads", output.threads);
        say!("  load / build     {seconds_load:.3} s / {seconds_build:.3} s");
        say!("  render           {:.3} s, {mrays:.2} Mrays/s", output.seconds);
        say!("  primary rays     {} ({} hit)", s.rays_primary, s.hits_primary);
        say!("  shadow rays      {}", s.rays_shadow);
        say!("  reflection rays  {}", s.rays_reflect);
        say!("  refraction rays  {}", s.rays_refract);
        say!("  primitive tests  {}", s.primitive_tests);
        say!("  nodes visited    {}", s.nodes_visited);
        say!("  non-finite       {}", s.non_finite_samples);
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
