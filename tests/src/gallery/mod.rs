//! The evolution gallery: every scene through every stage, with cost and error, as a
//! static web page (issue 14).
//!
//! `cargo run --release -p tests --bin gallery -- --out target/gallery` renders each
//! scene with a1 … a7 ([`stages::STAGES`], the one table of per-stage calls) and a
//! converged reference (the last stage with many samples), compares each render with
//! the reference (mean FLIP, RMSE) and with the stage before it (a FLIP heat map of
//! what the stage changed), draws the AOVs that explain each stage in false colour, and
//! writes `index.html` (works from `file://`, no network), `gallery.json` (every
//! number) and `gallery.md` (the table, for the README). Renders are cached under
//! `OUT/cache/`, keyed by the scene, the stage, its options and the code that renders.
//!
//! * [`scenes`]: which scenes, loaded at the gallery's size;
//! * [`stages`]: the stage table and the gallery's settings;
//! * [`cache`]: the render cache and its key;
//! * [`generate`]: the renders, comparisons and images;
//! * [`false_color`]: AOVs as viewable images;
//! * [`page`]: `index.html`, `gallery.md` and the numbers' formatting;
//! * [`browser`]: headless Chromium over the DevTools protocol (for the browser test
//!   and the README's screenshot).

pub mod browser;
pub mod cache;
pub mod false_color;
pub mod generate;
pub mod page;
pub mod scenes;
pub mod stages;

use serde::{Deserialize, Serialize};

pub use scenes::Skipped;

/// Everything `gallery.json` holds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Gallery {
    /// How, when and by what code it was made.
    pub generator: Generator,
    /// The stages, in order (the columns).
    pub stages: Vec<StageInfo>,
    /// How the converged reference is rendered.
    pub reference: String,
    /// One entry a scene (the rows).
    pub scenes: Vec<SceneEntry>,
    /// Scenes asked for but left out, and why.
    pub skipped: Vec<Skipped>,
}

/// The run that made the gallery.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Generator {
    /// The command line.
    pub command: String,
    /// The workspace's version (`Cargo.toml`).
    pub version: String,
    /// The git commit of the code (with `+dirty` when the render sources had changes).
    pub commit: String,
    /// Image width of every render (heights keep each scene's aspect ratio).
    pub size: u32,
    /// Render threads.
    pub threads: usize,
    /// Wall time of the whole run, seconds.
    pub seconds: f64,
    /// Renders made in this run, and those taken from the cache.
    pub rendered: usize,
    /// Renders taken from the cache.
    pub cached: usize,
}

/// A stage column.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StageInfo {
    /// `a1` … `a7`.
    pub id: String,
    /// The crate, e.g. `a1-casting`.
    pub krate: String,
    /// The assignment, e.g. `ray casting`.
    pub title: String,
    /// What it adds, in one line.
    pub adds: String,
    /// How the gallery renders with it.
    pub settings: String,
    /// The AOV that explains it (`cost`, `density`, `tree`), if any.
    pub explains: Option<String>,
    /// Its documentation: the module docs of its `src/lib.rs`, relative to the workspace.
    pub doc: String,
    /// The crate whose stage it still renders with, when not its own (a7 re-exports
    /// a6 until it is built).
    pub renders_as: Option<String>,
}

/// A scene row.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneEntry {
    /// Short name.
    pub name: String,
    /// The scene file, relative to the workspace where it is inside it (`None`: the embedded default).
    pub file: Option<String>,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// What the loader warned about.
    pub warnings: Vec<String>,
    /// The converged reference.
    pub reference: Render,
    /// One entry a stage, in the order of [`Gallery::stages`].
    pub stages: Vec<StageEntry>,
    /// The largest value of each AOV over the scene's stages (the false colours' scale).
    pub aov_max: AovMax,
}

/// The scale of the false-colour AOV images of a scene.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct AovMax {
    /// Largest traversal work (nodes + primitive tests) of a pixel.
    pub cost: f32,
    /// Largest primary rays of a pixel.
    pub density: f32,
    /// Largest secondary rays of a pixel.
    pub tree: f32,
}

/// What one render did and cost.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Render {
    /// The image, relative to the gallery folder.
    pub image: String,
    /// Seconds tracing.
    pub seconds_render: f64,
    /// Seconds building before the first ray (a3's BVH).
    pub seconds_build: f64,
    /// Camera rays.
    pub rays_primary: u64,
    /// Camera rays that hit.
    pub hits_primary: u64,
    /// Shadow rays.
    pub rays_shadow: u64,
    /// Reflection rays.
    pub rays_reflect: u64,
    /// Refraction rays.
    pub rays_refract: u64,
    /// All rays.
    pub rays_total: u64,
    /// Nodes visited plus primitives tested.
    pub work: u64,
    /// Render threads.
    pub threads: usize,
    /// Taken from the cache (its times are those of the run that rendered it).
    pub cached: bool,
}

/// One (scene, stage) cell.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StageEntry {
    /// `a1` … `a7`.
    pub stage: String,
    /// The render and its statistics.
    pub render: Render,
    /// Mean FLIP against the converged reference.
    pub flip_mean: f32,
    /// RMSE of linear RGB against the converged reference.
    pub rmse: f32,
    /// PSNR (dB, 8-bit sRGB) against the converged reference; `None` when identical.
    pub psnr: Option<f32>,
    /// FLIP heat map against the converged reference.
    pub error_map: String,
    /// Mean FLIP against the previous stage (`None` for the first).
    pub change_flip: Option<f32>,
    /// Pixels that differ from the previous stage's by more than one 8-bit level.
    pub change_pixels: Option<usize>,
    /// FLIP heat map of what this stage changed against the previous one.
    pub change_map: Option<String>,
    /// AOV images (false colour), by name.
    pub aovs: Vec<AovImage>,
    /// The stage's "ignoring …" lines for this scene.
    pub ignored: Vec<String>,
    /// The stage's other remarks on this scene.
    pub notes: Vec<String>,
}

/// An AOV drawn in false colour.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AovImage {
    /// `cost`, `density` or `tree`.
    pub name: String,
    /// The PNG, relative to the gallery folder.
    pub image: String,
    /// The mean over the pixels.
    pub mean: f32,
    /// The largest pixel value.
    pub max: f32,
}

impl Gallery {
    /// The stage entry of `scene` and `stage`.
    #[must_use]
    pub fn cell(&self, scene: &str, stage: &str) -> Option<&StageEntry> {
        self.scenes.iter().find(|s| s.name == scene)?.stages.iter().find(|e| e.stage == stage)
    }
}
