//! # Assignment 5: shadows and reflections
//!
//! What this stage adds to a4-antialias, which makes the tracer a Whitted tracer:
//! * [`spawn`]: starting secondary rays off a surface by the hit point's error
//!   bound, never a fixed epsilon;
//! * [`shadow`]: shadow rays through the aggregate's any-hit query (ambient is never
//!   shadowed, and no shadow ray goes to a light behind the surface);
//! * [`mirror`]: recursive mirror reflection, + kr ⊙ trace(reflected ray);
//! * [`ray_tree`]: how deep the recursion goes — `max_depth` and Hall's adaptive
//!   cut-off `min_weight` — and Haines' counting rules (`--spd`);
//! * [`light_samples`]: area lights (rectangle, disk, sphere) as n × n stratified,
//!   jittered point lights: soft shadows;
//! * [`whitted`]: the recursion itself, generic over the [`whitted::Optics`] of a
//!   stage, so that a6 (glass) and a7 (textures) change what surfaces do and
//!   nothing else;
//! * [`spd`]: Haines' SPD statistics mode.
//!
//! Everything else is a4's, unchanged: [`render`] is a4's render (its BVH, samplers,
//! adaptive supersampling, thin lens) with the integrator swapped for
//! [`Whitted`]`<`[`Mirrors`]`>`.
//!
//! ## The handout
//!
//! The bodies that *are* this assignment are fenced by the comment lines
//! `// assignment: begin …` and `// assignment: end` (the convention is
//! `docs/handouts.md`'s). The student handout of this stage,
//! `cargo run --release -p tests --bin handout -- --stage a5 --out DIR`, replaces
//! each fenced body by `todo!("…")` and keeps the signatures and doc comments:
//! [`shadow::blocked`], [`mirror::reflect`], [`RayTree::spawns_at`] and [`RayTree::traces`], the recursion's `radiance` and `local` in [`whitted`].

pub mod light_samples;
pub mod mirror;
pub mod ray_tree;
pub mod shadow;
pub mod spawn;
pub mod spd;
pub mod whitted;

use a4_antialias::SamplingFlags;
use common::cli::{Stage, StageOutput};
use common::render::RenderOptions;
use common::scene::Scene;
use common::scene::summary::Feature;
use common::suite::SuiteEntry;

pub use crate::mirror::Mirrors;
pub use crate::ray_tree::RayTree;
pub use crate::whitted::Whitted;

/// How this stage renders: a4's options (and through them a3's and a2's), plus the
/// limits of the ray tree.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// Sampling, acceleration and pixel averaging, as in a4.
    pub antialias: a4_antialias::Options,
    /// How deep the ray tree grows.
    pub tree: RayTree,
}

impl Options {
    /// a4's defaults and the scene's own ray-tree limits.
    #[must_use]
    pub fn for_scene(scene: &Scene) -> Self {
        Self { antialias: a4_antialias::Options::default(), tree: RayTree::of(scene) }
    }
}

/// Renders `scene` with this stage: a4's render with the Whitted integrator.
///
/// # Errors
/// Impossible ray-tree limits, an impossible camera, or render threads that cannot start.
pub fn render(scene: &Scene, options: &Options, opts: &RenderOptions) -> Result<StageOutput, String> {
    render_with(scene, options, opts, |_, _| Mirrors)
}

/// [`render`] with other [`whitted::Optics`]: how a later stage changes what surfaces
/// do and keeps the recursion. `optics` is made for the scene as prepared (see
/// [`a4_antialias::render_with`]) and its camera.
///
/// # Errors
/// As [`render`].
pub fn render_with<O, F>(
    scene: &Scene,
    options: &Options,
    opts: &RenderOptions,
    optics: F,
) -> Result<StageOutput, String>
where
    O: whitted::Optics,
    F: FnOnce(&Scene, &common::camera::Camera) -> O,
{
    options.tree.check()?;
    let tree = options.tree;
    a4_antialias::render_with(scene, &options.antialias, opts, |scene, camera| Whitted {
        tree,
        optics: optics(scene, camera),
    })
}

/// The flags this stage adds: a4's, plus the limits of the ray tree and Haines'
/// statistics mode.
#[derive(clap::Args, Clone, Debug)]
pub struct WhittedFlags {
    /// a4's (and a3's and a2's) flags.
    #[command(flatten)]
    pub sampling: SamplingFlags,
    /// Deepest level of the ray tree: camera rays have depth 0 and a ray at this depth
    /// spawns no reflection ray (default: the scene's `[render] max_depth`, else 5).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=i64::from(ray_tree::MAX_DEPTH)))]
    pub max_depth: Option<u32>,
    /// Reflection rays whose weight (the largest RGB component of the product of the
    /// kr factors down the tree) is below this are not traced (default: the scene's
    /// `[render] min_weight`, else 1e-4; 0 turns the cut-off off).
    #[arg(long)]
    pub min_weight: Option<f32>,
    /// Haines' SPD statistics mode: 512 × 512, one ray through each of the 513 × 513
    /// pixel corners (a pixel is the mean of its four), tree depth 5 counting the eye
    /// ray (--max-depth 4), no weight cut-off; the ray counts go to --stats.
    #[arg(long, conflicts_with_all = ["max_depth", "min_weight", "spp", "adaptive", "downsample"])]
    pub spd: bool,
}

impl WhittedFlags {
    /// The [`Options`] these flags ask for on `scene`.
    ///
    /// # Errors
    /// Bad sampling flags or ray-tree limits.
    pub fn options(&self, scene: &Scene) -> Result<Options, String> {
        let mut tree = RayTree::of(scene);
        tree.max_depth = self.max_depth.unwrap_or(tree.max_depth);
        tree.min_weight = self.min_weight.unwrap_or(tree.min_weight);
        tree.check().map_err(|m| format!("--max-depth/--min-weight: {m}"))?;
        let options = Options { antialias: self.sampling.options()?, tree };
        Ok(if self.spd { spd::options(&options) } else { options })
    }
}

/// This stage on the shared command line.
pub struct A5ShadowsReflect;

impl Stage for A5ShadowsReflect {
    type Flags = WhittedFlags;
    const IGNORES: &'static [Feature] = &[Feature::Refraction, Feature::Textures];
    const SUITE: &'static [SuiteEntry] = &[
        SuiteEntry::DEFAULT_SCENE,
        SuiteEntry::new("a5_course_jittered16", "scenes/a5-course.toml", (128, 128))
            .flags("--spp 16 --sampler jittered")
            .converged("--spp 256 --sampler jittered"),
        SuiteEntry::new("a5_course_adaptive", "scenes/a5-course.toml", (128, 128))
            .flags("--adaptive 0.05")
            .converged("--spp 256 --sampler jittered"),
        SuiteEntry::new("spd_balls_s1", "@shared/spd/balls_s1.nff", (128, 128)),
        SuiteEntry::new("spd_rings_s1", "@shared/spd/rings_s1.nff", (128, 128)),
    ];

    fn notes(scene: &Scene, flags: &WhittedFlags) -> Vec<String> {
        let mut notes = a4_antialias::A4Antialias::notes(scene, &flags.sampling);
        if flags.spd {
            notes.extend(spd::notes(scene));
        }
        notes
    }

    fn render(scene: &Scene, flags: &WhittedFlags, opts: &RenderOptions) -> Result<StageOutput, String> {
        render_flags(scene, flags, opts, render)
    }
}

/// Runs a stage's `render` as these flags ask: the options they give, Haines' size
/// in `--spd` mode, and the lens of `--aperture`/`--focus-distance` (a6 and a7 take
/// a5's flags and so share this).
///
/// # Errors
/// Bad flags, or `render`'s error.
pub fn render_flags<R>(
    scene: &Scene,
    flags: &WhittedFlags,
    opts: &RenderOptions,
    render: R,
) -> Result<StageOutput, String>
where
    R: FnOnce(&Scene, &Options, &RenderOptions) -> Result<StageOutput, String>,
{
    let options = flags.options(scene)?;
    let scene = if flags.spd { spd::scene(scene) } else { std::borrow::Cow::Borrowed(scene) };
    flags.sampling.with_lens(&scene, |scene| render(scene, &options, opts))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_is_well_formed() {
        use clap::CommandFactory;
        common::cli::Cli::<WhittedFlags>::command().debug_assert();
    }

    #[test]
    fn the_suite_is_well_formed() {
        common::cli::check_suite::<A5ShadowsReflect>().unwrap();
    }
}
