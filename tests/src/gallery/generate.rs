//! Rendering the gallery: every (scene, stage) pair and each scene's converged
//! reference, the comparisons, the images, and the three output files.

use std::path::{Path, PathBuf};
use std::time::Instant;

use common::aov::AovSet;
use common::compare;
use common::image::{Channel, Image};
use common::render::RenderOptions;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::cache::{Cache, CachedRender, Meta, code_identity, digest};
use super::false_color::{self, scale_of};
use super::scenes::{self, SceneSpec, Skipped};
use super::stages::{self, GALLERY_SAMPLING, STAGES};
use super::{AovImage, AovMax, Gallery, Generator, Render, SceneEntry, StageEntry, StageInfo, page};

/// What to make.
#[derive(Clone, Debug)]
pub struct Config {
    /// The workspace root (scenes, stage sources).
    pub root: PathBuf,
    /// The output folder.
    pub out: PathBuf,
    /// Image width of every render; heights keep each scene's aspect ratio.
    pub size: u32,
    /// The scenes.
    pub scenes: Vec<SceneSpec>,
    /// Scenes already known to be left out.
    pub skipped: Vec<Skipped>,
    /// Render threads (`None`: every core).
    pub threads: Option<usize>,
    /// Show the progress bar (on a terminal) and each stage's remarks as it renders.
    pub progress: bool,
    /// Reuse cached renders.
    pub use_cache: bool,
    /// The command line, for the page.
    pub command: String,
}

/// The AOVs every stage renders (counted by its sampler, so they cost next to nothing).
const AOVS: AovSet = AovSet { depth: false, normal: false, id: false, density: true, cost: true, tree: true };

/// One finished render, in memory.
struct Rendered {
    render: CachedRender,
    cached: bool,
}

/// Renders the gallery into `config.out` and returns what `gallery.json` holds.
///
/// # Errors
/// When the output cannot be written or a render fails.
pub fn generate(config: &Config) -> Result<Gallery, String> {
    let start = Instant::now();
    std::fs::create_dir_all(&config.out).map_err(|e| format!("{}: {e}", config.out.display()))?;
    let code = code_identity(&config.root);
    let cache = Cache::new(config.out.join("cache"));
    let threads = config.threads.unwrap_or_else(rayon::current_num_threads);

    let mut loaded = Vec::new();
    let mut skipped = config.skipped.clone();
    for spec in &config.scenes {
        match scenes::load(spec, config.size) {
            Ok(l) => loaded.push((spec, l)),
            Err(reason) => skipped.push(Skipped { scene: spec.name.clone(), reason }),
        }
    }
    let bar = progress_bar(config.progress, (loaded.len() * (STAGES.len() + 1)) as u64);
    for s in &skipped {
        say(&bar, format!("gallery: skipping {}: {}", s.scene, s.reason));
    }

    let (mut rendered, mut cached) = (0, 0);
    let mut entries = Vec::new();
    for (spec, l) in &loaded {
        for w in &l.warnings {
            say(&bar, format!("gallery: {}: warning: {w}", spec.name));
        }
        let opts = RenderOptions { threads: config.threads, aovs: AOVS, progress: false, ..Default::default() };
        let key_base = |stage: &str, sampling: &str| {
            let scene_debug = format!("{:?}", l.scene);
            digest(&[
                b"gallery-render-v1",
                env!("CARGO_PKG_VERSION").as_bytes(),
                code.hash.as_bytes(),
                &l.source,
                scene_debug.as_bytes(),
                stage.as_bytes(),
                sampling.as_bytes(),
                format!("{:?}", config.threads).as_bytes(),
            ])
        };

        bar.set_message(format!("{} · reference", spec.name));
        let reference_sampling = stages::reference_sampling();
        let last = &STAGES[STAGES.len() - 1];
        let key = key_base("reference", &format!("{reference_sampling:?}"));
        let reference = render_cached(&cache, &key, config.use_cache, || {
            let ro = RenderOptions { aovs: AovSet::default(), ..opts };
            (last.render)(&l.scene, &reference_sampling, &ro)
        })
        .map_err(|e| format!("{}: reference: {e}", spec.name))?;
        bar.inc(1);

        let mut renders = Vec::new();
        for row in &STAGES {
            bar.set_message(format!("{} · {}", spec.name, row.about.krate));
            let key = key_base(row.about.id, &format!("{GALLERY_SAMPLING:?}"));
            let r = render_cached(&cache, &key, config.use_cache, || (row.render)(&l.scene, &GALLERY_SAMPLING, &opts))
                .map_err(|e| format!("{} with {}: {e}", spec.name, row.about.krate))?;
            if !r.cached && config.progress {
                let (ignored, notes) = row.remarks(&l.scene);
                for line in ignored.iter().chain(&notes) {
                    say(&bar, format!("{}: {line}", spec.name));
                }
            }
            if r.render.meta.non_finite_samples > 0 {
                say(
                    &bar,
                    format!(
                        "gallery: {} with {}: {} NaN or infinite samples",
                        spec.name, row.about.krate, r.render.meta.non_finite_samples
                    ),
                );
            }
            renders.push(r);
            bar.inc(1);
        }
        for r in std::iter::once(&reference).chain(&renders) {
            if r.cached { cached += 1 } else { rendered += 1 }
        }
        entries.push(write_scene(config, spec, l, &reference, &renders)?);
    }
    bar.finish_and_clear();

    let gallery = Gallery {
        generator: Generator {
            command: config.command.clone(),
            version: env!("CARGO_PKG_VERSION").into(),
            commit: code.commit.clone(),
            size: config.size,
            threads,
            seconds: start.elapsed().as_secs_f64(),
            rendered,
            cached,
        },
        stages: STAGES.iter().map(stage_info).collect(),
        reference: stages::reference_description(),
        scenes: entries,
        skipped,
    };
    write_outputs(config, &gallery)?;
    Ok(gallery)
}

/// Prints a line above the progress bar, or plainly when there is no bar.
fn say(bar: &ProgressBar, line: String) {
    if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) }
}

fn progress_bar(show: bool, len: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(
        Some(len),
        if show { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() },
    );
    bar.set_style(
        ProgressStyle::with_template("{prefix}[{elapsed_precise}] {bar:30.cyan/blue} {pos}/{len} renders  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix("gallery ");
    bar
}

fn render_cached(
    cache: &Cache,
    key: &str,
    use_cache: bool,
    render: impl FnOnce() -> Result<common::cli::StageOutput, String>,
) -> Result<Rendered, String> {
    if let Some(render) = cache.get(key).filter(|_| use_cache) {
        return Ok(Rendered { render, cached: true });
    }
    let out = render()?;
    let o = out.output;
    let s = o.stats;
    let render = CachedRender {
        image: o.image,
        cost: o.aovs.cost,
        density: o.aovs.density,
        tree: o.aovs.tree,
        meta: Meta {
            seconds_render: o.seconds,
            seconds_build: out.seconds_build,
            threads: o.threads,
            rays_primary: s.rays_primary,
            hits_primary: s.hits_primary,
            rays_shadow: s.rays_shadow,
            rays_reflect: s.rays_reflect,
            rays_refract: s.rays_refract,
            nodes_visited: s.nodes_visited,
            primitive_tests: s.primitive_tests,
            non_finite_samples: s.non_finite_samples,
        },
    };
    cache.put(key, &render)?;
    Ok(Rendered { render, cached: false })
}

fn stage_info(row: &stages::StageRow) -> StageInfo {
    let a = row.about;
    StageInfo {
        id: a.id.into(),
        krate: a.krate.into(),
        title: a.title.into(),
        adds: a.adds.into(),
        settings: a.settings.into(),
        explains: a.explains.aov().map(Into::into),
        doc: format!("{}/src/lib.rs", a.krate),
        renders_as: row.renders_as(),
    }
}

fn record(image: String, r: &Rendered) -> Render {
    let m = &r.render.meta;
    Render {
        image,
        seconds_render: m.seconds_render,
        seconds_build: m.seconds_build,
        rays_primary: m.rays_primary,
        hits_primary: m.hits_primary,
        rays_shadow: m.rays_shadow,
        rays_reflect: m.rays_reflect,
        rays_refract: m.rays_refract,
        rays_total: m.rays_primary + m.rays_shadow + m.rays_reflect + m.rays_refract,
        work: m.nodes_visited + m.primitive_tests,
        threads: m.threads,
        cached: r.cached,
    }
}

/// Root-mean-square difference of the linear RGB channels.
#[must_use]
pub fn rmse(reference: &Image, test: &Image) -> f32 {
    let n = reference.pixels().len().max(1) * 3;
    let sum: f64 =
        reference.pixels().iter().zip(test.pixels()).map(|(a, b)| f64::from((*a - *b).length_squared())).sum();
    (sum / n as f64).sqrt() as f32
}

fn write_png(dir: &Path, name: &str, image: &Image) -> Result<(), String> {
    image.write_png(dir.join(name)).map_err(|e| e.to_string())
}

/// Compares, draws and writes one scene's images, returning its entry.
fn write_scene(
    config: &Config,
    spec: &SceneSpec,
    l: &scenes::Loaded,
    reference: &Rendered,
    renders: &[Rendered],
) -> Result<SceneEntry, String> {
    let dir = config.out.join(&spec.name);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let rel = |file: &str| format!("{}/{file}", spec.name);
    let reference_image = &reference.render.image;
    write_png(&dir, "reference.png", reference_image)?;

    let max_of = |get: fn(&CachedRender) -> &Option<Channel>| {
        renders
            .iter()
            .filter_map(|r| get(&r.render).as_ref())
            .flat_map(|c| c.pixels().iter().copied())
            .fold(0.0f32, f32::max)
    };
    let aov_max = AovMax { cost: max_of(|r| &r.cost), density: max_of(|r| &r.density), tree: max_of(|r| &r.tree) };

    let mut stages_out = Vec::new();
    for (i, (row, r)) in STAGES.iter().zip(renders).enumerate() {
        let id = row.about.id;
        let image = &r.render.image;
        write_png(&dir, &format!("{id}.png"), image)?;
        let (error, error_map) = compare::compare_with_heatmap(reference_image, image)?;
        write_png(&dir, &format!("{id}.error.png"), &error_map)?;
        let (change_flip, change_pixels, change_map) = if i == 0 {
            (None, None, None)
        } else {
            let (c, map) = compare::compare_with_heatmap(&renders[i - 1].render.image, image)?;
            write_png(&dir, &format!("{id}.change.png"), &map)?;
            (Some(c.flip_mean), Some(c.pixels_over_one_level), Some(rel(&format!("{id}.change.png"))))
        };
        let mut aovs = Vec::new();
        for (name, channel, max) in [
            ("cost", &r.render.cost, aov_max.cost),
            ("density", &r.render.density, aov_max.density),
            ("tree", &r.render.tree, aov_max.tree),
        ] {
            let Some(c) = channel else { continue };
            let file = format!("{id}.{name}.png");
            write_png(&dir, &file, &false_color::draw(c, max, scale_of(name)))?;
            let px = c.pixels();
            aovs.push(AovImage {
                name: name.into(),
                image: rel(&file),
                mean: px.iter().sum::<f32>() / px.len().max(1) as f32,
                max: px.iter().copied().fold(0.0, f32::max),
            });
        }
        let (ignored, notes) = row.remarks(&l.scene);
        stages_out.push(StageEntry {
            stage: id.into(),
            render: record(rel(&format!("{id}.png")), r),
            flip_mean: error.flip_mean,
            rmse: rmse(reference_image, image),
            psnr: error.psnr.is_finite().then_some(error.psnr),
            error_map: rel(&format!("{id}.error.png")),
            change_flip,
            change_pixels,
            change_map,
            aovs,
            ignored,
            notes,
        });
    }
    Ok(SceneEntry {
        name: spec.name.clone(),
        file: spec.file.as_ref().map(|f| display_path(&config.root, f)),
        width: l.scene.settings.width,
        height: l.scene.settings.height,
        warnings: l.warnings.clone(),
        reference: record(rel("reference.png"), reference),
        stages: stages_out,
        aov_max,
    })
}

/// `path` relative to the workspace `root` when it is inside it (or beside it, as
/// `../shared/…`), else as given.
fn display_path(root: &Path, path: &Path) -> String {
    let (Ok(root), Ok(path)) = (root.canonicalize(), path.canonicalize()) else {
        return path.display().to_string();
    };
    relative(&root, &path).unwrap_or_else(|| path.display().to_string())
}

/// The relative path from folder `from` to `to` (both absolute), with `/` separators.
#[must_use]
pub fn relative(from: &Path, to: &Path) -> Option<String> {
    let a: Vec<_> = from.components().collect();
    let b: Vec<_> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        return None;
    }
    let mut parts: Vec<String> = std::iter::repeat_n("..".to_string(), a.len() - common).collect();
    parts.extend(b[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    Some(if parts.is_empty() { ".".into() } else { parts.join("/") })
}

fn write_outputs(config: &Config, gallery: &Gallery) -> Result<(), String> {
    let write = |name: &str, bytes: &[u8]| {
        common::image::write_atomic(config.out.join(name), bytes).map_err(|e| format!("{name}: {e}"))
    };
    let json = serde_json::to_string_pretty(gallery).map_err(|e| e.to_string())?;
    write("gallery.json", json.as_bytes())?;
    let links = page::Links::new(&config.root, &config.out);
    std::fs::create_dir_all(config.out.join("src")).map_err(|e| format!("src/: {e}"))?;
    for st in &gallery.stages {
        let source = std::fs::read_to_string(config.root.join(&st.doc)).map_err(|e| format!("{}: {e}", st.doc))?;
        write(&page::source_page_path(st), page::source_page(st, &source, &links).as_bytes())?;
    }
    write("index.html", page::html(gallery, &links, &config.root).as_bytes())?;
    write("gallery.md", page::markdown(gallery, &links.prefix).as_bytes())?;
    Ok(())
}
