//! # Assignment 2: shading
//!
//! What this stage adds to a1-casting:
//! * [`phong`]: the course's Phong model — ambient, diffuse, specular — as DESIGN §5
//!   defines it, and the [`phong::Phong`] integrator;
//! * [`light`]: point, directional and spot lights, coloured, with attenuation;
//! * [`normals`]: smooth shading normals (area-weighted vertex normals) for meshes
//!   that ask for them;
//! * [`downsample`]: the course's pixel averaging (`--downsample K`).
//!
//! Intersection is a1's, unchanged: [`pipeline`] is a1's pipeline with the
//! integrator swapped.
//!
//! ## The handout
//!
//! The bodies that *are* this assignment are fenced by the comment lines
//! `// assignment: begin …` and `// assignment: end` (the convention is
//! `docs/handouts.md`'s). The student handout of this stage,
//! `cargo run --release -p tests --bin handout -- --stage a2 --out DIR`, replaces
//! each fenced body by `todo!("…")` and keeps the signatures and doc comments:
//! [`phong::ambient`], [`phong::direct`], [`light::point`], [`normals::vertex_normals`], [`downsample::downsample`].

pub mod downsample;
pub mod light;
pub mod normals;
pub mod phong;

use std::borrow::Cow;

use a1_casting::brute_force::BruteForce;
use common::cli::{Stage, StageOutput};
use common::render::{Pipeline, PixelCenter, Region, RenderOptions, RenderOutput};
use common::scene::Scene;
use common::scene::summary::Feature;
use common::suite::SuiteEntry;

use crate::phong::Phong;

/// The assignment-2 pipeline: a1's brute-force intersection and centre rays, with
/// Phong shading. Meshes that ask for smooth normals must have them: render through
/// [`render`], or prepare the scene with [`normals::with_smooth_normals`].
///
/// # Errors
/// When the scene's camera is impossible at its resolution.
pub fn pipeline(scene: &Scene) -> Result<Pipeline<'_, BruteForce<'_>, PixelCenter, Phong>, String> {
    Ok(a1_casting::pipeline(scene)?.with_integrator(Phong))
}

/// Renders `scene` with this stage, at `downsample`× the resolution in each
/// direction averaged back down (1: no averaging).
///
/// # Errors
/// As [`pipeline`], or if the render threads cannot start.
pub fn render(scene: &Scene, downsample: u32, opts: &RenderOptions) -> Result<RenderOutput, String> {
    let opts = prepare_options(scene, opts, downsample)?;
    let scene = prepare(scene, downsample);
    let mut out = pipeline(&scene)?.render(&opts)?;
    finish(&mut out, downsample);
    Ok(out)
}

/// What this stage needs of a scene before rendering, for this and later stages:
/// smooth normals where meshes ask for them, and the resolution multiplied by
/// `downsample` (borrowed unchanged when there is nothing to do).
#[must_use]
pub fn prepare(scene: &Scene, downsample: u32) -> Cow<'_, Scene> {
    let mut scene = normals::with_smooth_normals(scene);
    if downsample > 1 {
        let s = scene.to_mut();
        // Saturating: a size past u32 stays huge (and the render's memory check refuses
        // it with the size) instead of wrapping round to a small one.
        s.settings.width = s.settings.width.saturating_mul(downsample);
        s.settings.height = s.settings.height.saturating_mul(downsample);
    }
    scene
}

/// The render options for a [`prepare`]d scene: a `--region` of the output image
/// becomes the same region of the `downsample`× larger render (checked against
/// `scene`'s own size first, so that the message speaks of the output image).
///
/// # Errors
/// When the region does not lie inside the image.
pub fn prepare_options(scene: &Scene, opts: &RenderOptions, downsample: u32) -> Result<RenderOptions, String> {
    let mut opts = opts.clone();
    if let Some(region) = &mut opts.region {
        region.check(scene.settings.width, scene.settings.height)?;
        *region = region.scaled(downsample);
    }
    Ok(opts)
}

/// Averages a render of a [`prepare`]d scene back down by `downsample`.
pub fn finish(out: &mut RenderOutput, downsample: u32) {
    if downsample > 1 {
        out.image = downsample::downsample(&out.image, downsample);
        let r = out.region;
        out.region =
            Region { x0: r.x0 / downsample, y0: r.y0 / downsample, x1: r.x1 / downsample, y1: r.y1 / downsample };
        out.frame = (out.frame.0 / downsample, out.frame.1 / downsample);
    }
}

/// The flags this stage adds.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ShadingFlags {
    /// Render K×K rays per pixel on a K-times finer grid and average each K×K block
    /// (the course's pixel averaging). AOVs stay at the finer resolution.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=16))]
    pub downsample: u32,
}

/// This stage on the shared command line.
pub struct A2Shading;

impl Stage for A2Shading {
    type Flags = ShadingFlags;
    const IGNORES: &'static [Feature] =
        &[Feature::ThinLens, Feature::AreaLights, Feature::Reflection, Feature::Refraction, Feature::Textures];
    const SUITE: &'static [SuiteEntry] = &[
        SuiteEntry::DEFAULT_SCENE,
        SuiteEntry::new("a2_course", "scenes/a2-course.toml", (128, 128)),
        SuiteEntry::new("a2_course_downsample2", "scenes/a2-course.toml", (128, 128)).flags("--downsample 2"),
        SuiteEntry::new("cornell_box", "scenes/cornell-box.toml", (128, 128)),
        SuiteEntry::new("bunny200_smooth", "scenes/a2-bunny.toml", (96, 96)),
        SuiteEntry::new("spd_tetra_s3", "@shared/spd/tetra_s3.nff", (96, 96)),
        SuiteEntry::new("spd_rings_s1", "@shared/spd/rings_s1.nff", (96, 96)),
        SuiteEntry::new("spd_mount_s3", "@shared/spd/mount_s3.nff", (96, 96)),
        SuiteEntry::new("teapot_smf", "@shared/smf/teapot.smf", (96, 96)),
        SuiteEntry::new("spot_obj", "@shared/obj/spot/spot_triangulated.obj", (96, 96)),
    ];

    fn notes(scene: &Scene, _flags: &ShadingFlags) -> Vec<String> {
        if scene.lights.is_empty() {
            vec!["the scene has no lights: rendering ambient light only".into()]
        } else {
            Vec::new()
        }
    }

    fn render(scene: &Scene, flags: &ShadingFlags, opts: &RenderOptions) -> Result<StageOutput, String> {
        Ok(StageOutput { output: render(scene, flags.downsample, opts)?, seconds_build: 0.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suite_is_well_formed() {
        common::cli::check_suite::<A2Shading>().unwrap();
    }

    #[test]
    fn downsampling_a_huge_size_saturates_instead_of_wrapping() {
        let mut scene = common::scene::default_scene(&mut Vec::new()).unwrap();
        scene.settings.width = 300_000_000;
        let prepared = prepare(&scene, 16);
        assert_eq!(prepared.settings.width, u32::MAX, "the memory check then refuses it with this size");
        assert_eq!(prepared.settings.height, scene.settings.height * 16);
    }
}
