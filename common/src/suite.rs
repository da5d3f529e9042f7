//! Render suites: each stage's assignment scenes at fixed settings
//! (`aN-… suite --out DIR`), the directory a student hands in and a grader grades.
//!
//! A stage lists its suite in [`crate::cli::Stage::SUITE`]: for each image a name
//! (the file is `<name>.png`), a scene, a size, the stage's own flags written as on
//! the command line (parsed by the stage's clap flags, so a suite entry reads like a
//! command), and how the image is graded ([`Grading`]). `suite` renders them all and
//! writes `suite.json` ([`SuiteJson`]): per image its settings, times and ray
//! counts and the grading rule; for the whole suite the stage and its version.
//!
//! The instructor's run, `suite --out REF --reference`, also renders the converged
//! image of every supersampled entry (`REF/converged/<name>.exr`), measures the
//! reference solution's own error against it, and records the resulting limits in
//! `REF/suite.json`, so the grader (`grade --reference REF …`) and a student
//! checking their own work apply the same numbers (see [`crate::grade`]).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::grade::GradingRule;
use crate::stats::RayStats;

/// One image of a stage's render suite.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SuiteEntry {
    /// The image's name: it is written as `<name>.png`.
    pub name: &'static str,
    /// The scene: a path relative to the workspace root (`scenes/a4-course.toml`),
    /// `@shared/…` for the third-party scene folder, or `<default>` for the
    /// embedded default scene.
    pub scene: &'static str,
    /// The image size, width × height.
    pub size: (u32, u32),
    /// The stage's own flags, as on the command line (e.g. `--spp 16 --sampler jittered`).
    pub flags: &'static str,
    /// How the image is graded.
    pub grading: Grading,
}

impl SuiteEntry {
    /// Image `name`: `scene` at `size`, rendered with the stage's default flags and
    /// graded [`Grading::Exact`] (see [`SuiteEntry::flags`], [`SuiteEntry::converged`]).
    #[must_use]
    pub const fn new(name: &'static str, scene: &'static str, size: (u32, u32)) -> Self {
        Self { name, scene, size, flags: "", grading: Grading::Exact }
    }

    /// The embedded default scene at 160×120, graded exactly.
    pub const DEFAULT_SCENE: Self = Self::new("default", "<default>", (160, 120));

    /// The same image rendered with the stage's `flags` (as on the command line).
    #[must_use]
    pub const fn flags(self, flags: &'static str) -> Self {
        Self { flags, ..self }
    }

    /// The same image graded [`Grading::Converged`] against the image the stage's
    /// `flags` render.
    #[must_use]
    pub const fn converged(self, flags: &'static str) -> Self {
        Self { grading: Grading::Converged { flags }, ..self }
    }
}

/// How a suite image is graded (the numbers are [`crate::grade`]'s).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grading {
    /// The render is deterministic (one ray through each pixel centre, or a fixed
    /// pattern of them): a correct submission agrees with the reference to within
    /// one 8-bit level.
    Exact,
    /// The render is supersampled: a correct submission may use another correct
    /// sampler, so its error against a converged image (rendered with these flags)
    /// must be within a stated factor of the reference solution's own error, and
    /// its primary rays within a stated factor of the reference's.
    Converged {
        /// The stage's flags for the converged image (e.g. `--spp 1024 --sampler sobol`).
        flags: &'static str,
    },
}

/// `suite.json`: what a suite run rendered.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuiteJson {
    /// The stage that rendered it (its crate name).
    pub stage: String,
    /// The stage's version.
    pub version: String,
    /// Whether this is a reference run (`--reference`: converged images and the
    /// limits they give are recorded).
    pub reference: bool,
    /// Render threads.
    pub threads: usize,
    /// The images.
    pub images: Vec<SuiteImage>,
}

/// One image of `suite.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SuiteImage {
    /// The entry's name.
    pub name: String,
    /// The image file, relative to the suite directory.
    pub file: String,
    /// The scene, as the entry names it.
    pub scene: String,
    /// Width × height.
    pub size: [u32; 2],
    /// The stage's flags it was rendered with.
    pub flags: String,
    /// Seconds loading the scene.
    pub seconds_load: f64,
    /// Seconds building (e.g. the BVH).
    pub seconds_build: f64,
    /// Seconds rendering.
    pub seconds_render: f64,
    /// The render's ray counts.
    pub rays: RayStats,
    /// How it is graded (with the reference's limits in a reference run).
    pub grading: GradingRule,
}

impl SuiteJson {
    /// Reads `dir/suite.json`.
    ///
    /// # Errors
    /// If it is missing or malformed (the message names it).
    pub fn read(dir: &Path) -> Result<Self, String> {
        let path = dir.join("suite.json");
        let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: not a suite description: {e}", path.display()))
    }

    /// The image called `name`, if any.
    #[must_use]
    pub fn image(&self, name: &str) -> Option<&SuiteImage> {
        self.images.iter().find(|i| i.name == name)
    }
}

/// The workspace root the stage was built in (where `scenes/` is), or the current
/// directory if that is gone.
#[must_use]
pub fn default_root() -> PathBuf {
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    if built.join("scenes").is_dir() { built } else { PathBuf::from(".") }
}

/// Where a suite entry's scene file is (`None` for the embedded default scene).
///
/// # Errors
/// If the scene is in the third-party folder and that folder is not found.
pub fn scene_path(scene: &str, root: &Path) -> Result<Option<PathBuf>, String> {
    if scene == "<default>" {
        return Ok(None);
    }
    if let Some(rest) = scene.strip_prefix("@shared/") {
        let shared = crate::scene::locate_shared_scenes(root).map_err(|why| format!("{scene}: {why}"))?;
        return Ok(Some(shared.join(rest)));
    }
    Ok(Some(root.join(scene)))
}

/// Splits a suite entry's flags into arguments (on white space; suite flags need no quoting).
#[must_use]
pub fn split_flags(flags: &str) -> Vec<&str> {
    flags.split_whitespace().collect()
}
