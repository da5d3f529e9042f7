//! # Assignment 3: acceleration
//!
//! What this stage adds to a2-shading:
//! * [`aabb`]: bounding boxes and the robust ray/box slab test;
//! * [`primitive`]: the flattened list of everything a ray can be tested against;
//! * [`build`]: the binned surface-area-heuristic (SAH) build, in parallel;
//! * [`wide`]: the 8-wide node layout traversal uses (four boxes per SIMD test, two tests a node);
//! * [`node_test`]: the same node test with AVX, eight boxes in one register, where the
//!   processor has it (chosen at run time, without `unsafe`);
//! * [`triangle4`]: a1's watertight triangle test on four triangles at once, bit for bit;
//! * [`closest`]: keeping the closest hit so that it is *exactly* brute force's;
//! * [`prefetch`]: asking for a met child's cache lines before traversal reads them;
//! * [`phong4`]: a2's Phong for four camera rays at once, bit for bit, so that the
//!   render's shading keeps up with its traversal;
//! * [`bvh`]: the two-level BVH — instancing of shared and transformed meshes,
//!   ordered traversal, any-hit queries for shadow rays, ray statistics.
//!
//! Shading is a2's, unchanged in its results: [`pipeline`] is a2's pipeline with the
//! brute-force aggregate swapped for the BVH, and a2's Phong shading the camera rays
//! four at a time ([`phong4::Phong4`]). `--accel none` renders with a1's brute force
//! and a2's Phong one ray at a time, and the two give the same image, pixel for pixel,
//! for any `--leaf-size`.
//!
//! ## The handout
//!
//! The bodies that *are* this assignment are fenced by the comment lines
//! `// assignment: begin …` and `// assignment: end` (the convention is
//! `docs/handouts.md`'s). The student handout of this stage,
//! `cargo run --release -p tests --bin handout -- --stage a3 --out DIR`, replaces
//! each fenced body by `todo!("…")` and keeps the signatures and doc comments:
//! [`aabb::Aabb::hit`], the binned SAH split in [`build`].

pub mod aabb;
pub mod build;
pub mod bvh;
pub mod closest;
pub mod node_test;
pub mod phong4;
pub mod prefetch;
pub mod primitive;
#[cfg(test)]
mod test_rng;
pub mod triangle4;
pub mod wide;

use std::time::Instant;

use a2_shading::ShadingFlags;
use common::cli::{Stage, StageOutput};
use common::render::{Pipeline, PixelCenter, RenderOptions};
use common::scene::Scene;
use common::scene::summary::Feature;
use common::suite::SuiteEntry;

pub use crate::bvh::{Bvh, BvhOptions};
use crate::phong4::Phong4;

/// The assignment-3 pipeline: a2's (centre rays, Phong shading, here four rays at a
/// time: [`Phong4`]) with a BVH built over the scene. Meshes that ask for smooth normals must have them: render
/// through [`render`], or prepare the scene with
/// [`a2_shading::normals::with_smooth_normals`].
///
/// # Errors
/// When the scene's camera is impossible at its resolution.
pub fn pipeline<'s>(
    scene: &'s Scene,
    options: &BvhOptions,
) -> Result<Pipeline<'s, Bvh<'s>, PixelCenter, Phong4>, String> {
    Ok(a2_shading::pipeline(scene)?.with_aggregate(Bvh::new(scene, options)).with_integrator(Phong4))
}

/// Which acceleration structure intersects the scene.
#[derive(clap::ValueEnum, Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AccelKind {
    /// a1's brute force: every ray tests every primitive (for comparison).
    None,
    /// The BVH of this stage.
    #[default]
    Bvh,
}

/// How [`render`] intersects the scene.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AccelOptions {
    /// BVH or brute force.
    pub kind: AccelKind,
    /// How the BVH is built (unused by brute force).
    pub bvh: BvhOptions,
}

/// Renders `scene` with this stage, at `downsample`× the resolution in each
/// direction averaged back down (1: no averaging), as a2 does. The build time is
/// that of the BVH (0 for brute force).
///
/// # Errors
/// As [`pipeline`], or if the render threads cannot start.
pub fn render(
    scene: &Scene,
    downsample: u32,
    accel: &AccelOptions,
    opts: &RenderOptions,
) -> Result<StageOutput, String> {
    if accel.kind == AccelKind::None {
        return Ok(StageOutput { output: a2_shading::render(scene, downsample, opts)?, seconds_build: 0.0 });
    }
    let opts = a2_shading::prepare_options(scene, opts, downsample)?;
    let scene = a2_shading::prepare(scene, downsample);
    let start = Instant::now();
    let pipeline = pipeline(&scene, &accel.bvh)?;
    let seconds_build = start.elapsed().as_secs_f64();
    let mut output = pipeline.render(&opts)?;
    a2_shading::finish(&mut output, downsample);
    Ok(StageOutput { output, seconds_build })
}

/// The flags this stage adds: a2's, plus the choice of acceleration structure.
#[derive(clap::Args, Clone, Debug)]
pub struct AccelFlags {
    /// a2's flags.
    #[command(flatten)]
    pub shading: ShadingFlags,
    /// Acceleration structure: `bvh`, or `none` for a1's brute force (same image, slower).
    #[arg(long, value_enum, default_value_t = AccelKind::Bvh)]
    pub accel: AccelKind,
    /// Most primitives in one BVH leaf.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u16).range(1..=255))]
    pub leaf_size: u16,
}

impl Default for AccelFlags {
    fn default() -> Self {
        Self { shading: ShadingFlags { downsample: 1 }, accel: AccelKind::Bvh, leaf_size: 4 }
    }
}

impl AccelFlags {
    /// The [`AccelOptions`] these flags ask for.
    #[must_use]
    pub fn options(&self) -> AccelOptions {
        AccelOptions {
            kind: self.accel,
            bvh: BvhOptions { leaf_size: usize::from(self.leaf_size.max(1)), ..BvhOptions::default() },
        }
    }
}

/// This stage on the shared command line.
pub struct A3Accel;

impl Stage for A3Accel {
    type Flags = AccelFlags;
    const IGNORES: &'static [Feature] = a2_shading::A2Shading::IGNORES;
    const SUITE: &'static [SuiteEntry] = &[
        SuiteEntry::new("a2_course_bvh", "scenes/a2-course.toml", (128, 128)),
        SuiteEntry::new("a2_course_brute_force", "scenes/a2-course.toml", (128, 128)).flags("--accel none"),
        SuiteEntry::new("a2_course_leaf1", "scenes/a2-course.toml", (128, 128)).flags("--leaf-size 1"),
        SuiteEntry::new("a2_course_downsample2", "scenes/a2-course.toml", (128, 128)).flags("--downsample 2"),
        SuiteEntry::new("cornell_box", "scenes/cornell-box.toml", (128, 128)),
        SuiteEntry::DEFAULT_SCENE,
        SuiteEntry::new("spd_mount_s3", "@shared/spd/mount_s3.nff", (96, 96)),
    ];

    fn notes(scene: &Scene, flags: &AccelFlags) -> Vec<String> {
        a2_shading::A2Shading::notes(scene, &flags.shading)
    }

    fn render(scene: &Scene, flags: &AccelFlags, opts: &RenderOptions) -> Result<StageOutput, String> {
        render(scene, flags.shading.downsample, &flags.options(), opts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_is_well_formed() {
        use clap::CommandFactory;
        common::cli::Cli::<AccelFlags>::command().debug_assert();
    }

    #[test]
    fn the_suite_is_well_formed() {
        common::cli::check_suite::<A3Accel>().unwrap();
    }
}
