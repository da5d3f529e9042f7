//! # Assignment 4: anti-aliasing
//!
//! What this stage adds to a3-accel:
//! * [`samplers`]: where a pixel's samples go — regular, random, jittered, n-rooks,
//!   multi-jittered, Hammersley, scrambled Sobol′ — each deterministic per pixel;
//! * [`filter`]: box, tent, Gaussian and Mitchell–Netravali reconstruction filters;
//! * [`supersample`]: n filtered samples per pixel (a per-pixel sampler);
//! * [`adaptive`]: the course's adaptive supersampling, which shares corners and
//!   edge points between neighbours and never traces a point twice;
//! * [`hash`]: the per-(pixel, sample, purpose) hashing all randomness comes from;
//! * the thin-lens camera (depth of field): the scene's `aperture` and
//!   `focus_distance` ([`common::camera::ThinLens`]), which needs the lens points
//!   the samplers above provide; aperture 0 is the pinhole exactly.
//!
//! Intersection (a3's BVH) and shading (a2's Phong) are unchanged: [`render`] is
//! a3's pipeline with the sampler swapped. One regular sample with the box filter
//! is a3's image exactly.
//!
//! ## The handout
//!
//! The bodies that *are* this assignment are fenced by the comment lines
//! `// assignment: begin …` and `// assignment: end` (the convention is
//! `docs/handouts.md`'s). The student handout of this stage,
//! `cargo run --release -p tests --bin handout -- --stage a4 --out DIR`, replaces
//! each fenced body by `todo!("…")` and keeps the signatures and doc comments:
//! [`samplers::SamplerKind::sample`], the filters' weights in [`filter`], `Supersampler::sample_pixel` ([`supersample`]), the adaptive sampler's split test, square colour and `render_region` ([`adaptive`]).

pub mod adaptive;
pub mod filter;
pub mod hash;
pub mod samplers;
pub mod supersample;

use std::time::Instant;

use a1_casting::brute_force::BruteForce;
use a2_shading::phong::Phong;
use a3_accel::{AccelFlags, AccelKind, AccelOptions, Bvh};
use common::camera::{Camera, ThinLens};
use common::cli::{Stage, StageOutput};
use common::render::{Aggregate, Integrator, Pipeline, PixelCenter, RenderOptions, RenderOutput};
use common::scene::Scene;
use common::scene::summary::Feature;
use common::suite::SuiteEntry;

use crate::adaptive::Adaptive;
use crate::filter::{Filter, FilterKind};
use crate::samplers::SamplerKind;
use crate::supersample::Supersampler;

/// How pixels are sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampling {
    /// A fixed number of filtered samples per pixel.
    Uniform(Supersampler),
    /// The course's adaptive supersampling.
    Adaptive(Adaptive),
}

impl Default for Sampling {
    /// One regular (centre) sample, box filter: a3's image.
    fn default() -> Self {
        Sampling::Uniform(Supersampler {
            kind: SamplerKind::Regular,
            spp: 1,
            filter: Filter::new(FilterKind::Box),
            lens: false,
        })
    }
}

/// How this stage renders: a2's pixel averaging and a3's acceleration, plus the
/// sampling this stage adds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// a2's `--downsample` factor (1: none).
    pub downsample: u32,
    /// a3's acceleration structure.
    pub accel: AccelOptions,
    /// How pixels are sampled.
    pub sampling: Sampling,
}

impl Default for Options {
    /// a3's defaults with one centre sample per pixel: a3's image.
    fn default() -> Self {
        Self { downsample: 1, accel: AccelOptions::default(), sampling: Sampling::default() }
    }
}

/// Renders `scene` with this stage: a3's intersection, a2's shading, the scene's lens
/// (`scene.settings.lens`) and the chosen sampling.
///
/// # Errors
/// When the camera is impossible or the render threads cannot start.
pub fn render(scene: &Scene, options: &Options, opts: &RenderOptions) -> Result<StageOutput, String> {
    render_with(scene, options, opts, |_, _| Phong)
}

/// [`render`] with another integrator: how a later stage swaps in its shading and
/// keeps everything else (a3's BVH or brute force, this stage's samplers and lens,
/// a2's pixel averaging). `integrator` is made for the scene as prepared (smooth
/// normals, the downsampled resolution) and its camera.
///
/// # Errors
/// As [`render`].
pub fn render_with<I, F>(
    scene: &Scene,
    options: &Options,
    opts: &RenderOptions,
    integrator: F,
) -> Result<StageOutput, String>
where
    F: FnOnce(&Scene, &Camera) -> I,
    I: for<'s> Integrator<BruteForce<'s>> + for<'s> Integrator<Bvh<'s>>,
{
    let opts = &a2_shading::prepare_options(scene, opts, options.downsample)?;
    let scene = a2_shading::prepare(scene, options.downsample);
    let start = Instant::now();
    let mut output = match options.accel.kind {
        AccelKind::None => {
            let p = a2_shading::pipeline(&scene)?.with_lens(scene.settings.lens)?;
            let i = integrator(&scene, &p.camera);
            sample(p.with_integrator(i), &options.sampling, opts)?
        }
        AccelKind::Bvh => {
            let p = a3_accel::pipeline(&scene, &options.accel.bvh)?.with_lens(scene.settings.lens)?;
            let i = integrator(&scene, &p.camera);
            sample(p.with_integrator(i), &options.sampling, opts)?
        }
    };
    let seconds_build = (start.elapsed().as_secs_f64() - output.seconds).max(0.0);
    a2_shading::finish(&mut output, options.downsample);
    Ok(StageOutput { output, seconds_build })
}

/// Renders `p` with the sampler `sampling` asks for in place of its own.
fn sample<A: Aggregate, S, I: Integrator<A>>(
    p: Pipeline<'_, A, S, I>,
    sampling: &Sampling,
    opts: &RenderOptions,
) -> Result<RenderOutput, String> {
    match *sampling {
        Sampling::Uniform(s) if s.is_pixel_centre() => p.with_sampler(PixelCenter).render(opts),
        Sampling::Uniform(s) => {
            // Lens points are drawn only for a camera that uses them.
            let lens = !p.camera.lens().is_pinhole();
            p.with_sampler(Supersampler { lens, ..s }).render(opts)
        }
        Sampling::Adaptive(s) => p.with_sampler(s).render(opts),
    }
}

/// The flags this stage adds: a3's, plus the sampler, its sample count and filter,
/// and adaptive supersampling.
#[derive(clap::Args, Clone, Debug)]
pub struct SamplingFlags {
    /// a3's (and a2's) flags.
    #[command(flatten)]
    pub accel: AccelFlags,
    /// Samples per pixel (regular and jittered need a square number).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=65536), conflicts_with = "adaptive")]
    pub spp: u32,
    /// Where in the pixel the samples go.
    #[arg(long, value_enum, default_value_t = SamplerKind::Regular, conflicts_with = "adaptive")]
    pub sampler: SamplerKind,
    /// Reconstruction filter.
    #[arg(long, value_enum, default_value_t = FilterKind::Box, conflicts_with = "adaptive")]
    pub filter: FilterKind,
    /// Filter radius in pixels (default: the filter's own: box 0.5, tent 1, gaussian 1.5, mitchell 2).
    #[arg(long, conflicts_with = "adaptive")]
    pub filter_radius: Option<f32>,
    /// Adaptive supersampling with this colour tolerance (e.g. 0.05): corners first,
    /// splitting squares whose corners differ by more (instead of --spp, --sampler and
    /// --filter, which it cannot be combined with).
    #[arg(long)]
    pub adaptive: Option<f32>,
    /// Most times adaptive supersampling splits a square (2: up to 5×5 points a pixel);
    /// only with --adaptive.
    #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u32).range(0..=i64::from(adaptive::MAX_LEVEL)), requires = "adaptive")]
    pub max_level: u32,
    /// Thin-lens aperture (lens diameter, scene units), overriding the scene's; 0 is the pinhole.
    #[arg(long)]
    pub aperture: Option<f32>,
    /// Distance of the plane of focus along the view, overriding the scene's (whose
    /// default is the distance to its `look_at` point, else 1).
    #[arg(long)]
    pub focus_distance: Option<f32>,
}

impl SamplingFlags {
    /// The [`Sampling`] these flags ask for.
    ///
    /// # Errors
    /// A sample count the sampler cannot place, or a bad radius or tolerance.
    pub fn sampling(&self) -> Result<Sampling, String> {
        if let Some(tolerance) = self.adaptive {
            if !(tolerance >= 0.0 && tolerance.is_finite()) {
                return Err(format!("--adaptive tolerance must be a number ≥ 0, not {tolerance}"));
            }
            return Ok(Sampling::Adaptive(Adaptive { tolerance, max_level: self.max_level }));
        }
        self.sampler.check(self.spp)?;
        let mut filter = Filter::new(self.filter);
        if let Some(r) = self.filter_radius {
            if !(r > 0.0 && r <= 8.0) {
                return Err(format!("--filter-radius must be in (0, 8] pixels, not {r}"));
            }
            filter.radius = r;
        }
        Ok(Sampling::Uniform(Supersampler { kind: self.sampler, spp: self.spp, filter, lens: false }))
    }

    /// The [`Options`] these flags ask for.
    ///
    /// # Errors
    /// As [`SamplingFlags::sampling`].
    pub fn options(&self) -> Result<Options, String> {
        Ok(Options {
            downsample: self.accel.shading.downsample,
            accel: self.accel.options(),
            sampling: self.sampling()?,
        })
    }

    /// Calls `f` with `scene`, or with a copy whose lens has `--aperture` and
    /// `--focus-distance` applied when they change it.
    ///
    /// # Errors
    /// An impossible lens, or `f`'s error.
    pub fn with_lens<T>(&self, scene: &Scene, f: impl FnOnce(&Scene) -> Result<T, String>) -> Result<T, String> {
        let lens = self.lens(scene)?;
        if lens == scene.settings.lens {
            f(scene)
        } else {
            let mut scene = scene.clone();
            scene.settings.lens = lens;
            f(&scene)
        }
    }

    /// The scene's lens with `--aperture` and `--focus-distance` applied.
    ///
    /// # Errors
    /// When the resulting lens is impossible.
    pub fn lens(&self, scene: &Scene) -> Result<ThinLens, String> {
        let mut lens = scene.settings.lens;
        lens.aperture = self.aperture.unwrap_or(lens.aperture);
        lens.focus_distance = self.focus_distance.unwrap_or(lens.focus_distance);
        lens.check().map_err(|m| format!("--aperture/--focus-distance: {m}"))?;
        Ok(lens)
    }
}

/// This stage on the shared command line.
pub struct A4Antialias;

impl Stage for A4Antialias {
    type Flags = SamplingFlags;
    const IGNORES: &'static [Feature] =
        &[Feature::AreaLights, Feature::Reflection, Feature::Refraction, Feature::Textures];
    const SUITE: &'static [SuiteEntry] = &[
        SuiteEntry::new("a4_course_none", "scenes/a4-course.toml", (128, 128)),
        SuiteEntry::new("a4_course_uniform2x2", "scenes/a4-course.toml", (128, 128)).flags("--spp 4 --sampler regular"),
        SuiteEntry::new("a4_course_adaptive", "scenes/a4-course.toml", (128, 128))
            .flags("--adaptive 0.05 --max-level 2")
            .converged("--spp 1024 --sampler jittered"),
        SuiteEntry::new("a4_course_jittered16", "scenes/a4-course.toml", (128, 128))
            .flags("--spp 16 --sampler jittered")
            .converged("--spp 1024 --sampler jittered"),
        SuiteEntry::new("a4_checker_adaptive", "scenes/a4-checker.toml", (128, 128))
            .flags("--adaptive 0.05 --max-level 2")
            .converged("--spp 1024 --sampler jittered"),
    ];

    fn notes(scene: &Scene, flags: &SamplingFlags) -> Vec<String> {
        let mut notes = a3_accel::A3Accel::notes(scene, &flags.accel);
        let one_central_ray = flags.adaptive.is_none() && flags.spp == 1 && flags.sampler == SamplerKind::Regular;
        if flags.focus_distance.is_some() && flags.lens(scene).is_ok_and(|l| l.is_pinhole()) {
            notes.push("--focus-distance has no effect without an aperture (a pinhole is in focus everywhere)".into());
        }
        if flags.lens(scene).is_ok_and(|l| !l.is_pinhole()) && one_central_ray {
            notes.push(
                "one regular sample per pixel goes through the lens centre, so the thin lens shows no blur (use --spp)"
                    .into(),
            );
        }
        notes
    }

    fn render(scene: &Scene, flags: &SamplingFlags, opts: &RenderOptions) -> Result<StageOutput, String> {
        let options = flags.options()?;
        flags.with_lens(scene, |scene| render(scene, &options, opts))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_is_well_formed() {
        use clap::CommandFactory;
        common::cli::Cli::<SamplingFlags>::command().debug_assert();
    }

    #[test]
    fn the_suite_is_well_formed() {
        common::cli::check_suite::<A4Antialias>().unwrap();
    }
}
