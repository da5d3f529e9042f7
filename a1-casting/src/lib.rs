//! # Assignment 1: ray casting
//!
//! What this stage adds to `common`:
//! * [`sphere`]: ray/sphere intersection without catastrophic cancellation;
//! * [`cone`]: truncated cones and cylinders, open (as NFF's) or capped;
//! * [`triangle`]: the course's barycentric (Cramer) method, and the watertight test
//!   the renderer uses;
//! * [`surface`]: turning the closest candidate into a full hit (normals, uv,
//!   transforms into world space);
//! * [`brute_force`]: the closest hit over all objects, by testing them all;
//! * [`flat`]: flat colour C on a hit, background B on a miss.
//!
//! Object transforms already work here: rays go to object space (keeping t),
//! normals come back by the inverse transpose.
//!
//! Start reading at [`pipeline`], which plugs these into the shared render loop.
//!
//! ## The handout
//!
//! The bodies that *are* this assignment are fenced by the comment lines
//! `// assignment: begin …` and `// assignment: end` (the convention is
//! `docs/handouts.md`'s). The student handout of this stage,
//! `cargo run --release -p tests --bin handout -- --stage a1 --out DIR`, replaces
//! each fenced body by `todo!("…")` and keeps the signatures and doc comments:
//! [`sphere::Sphere::roots`], [`triangle::intersect`], `BruteForce::find` ([`brute_force`]), `FlatColor::shade` ([`flat`]).

pub mod brute_force;
pub mod cone;
pub mod flat;
pub mod sphere;
pub mod surface;
pub mod triangle;

use common::camera::Camera;
use common::cli::{NoFlags, Stage, StageOutput};
use common::render::{Pipeline, PixelCenter, RenderOptions, RenderOutput, World};
use common::scene::Scene;
use common::scene::summary::Feature;
use common::suite::SuiteEntry;

use crate::brute_force::BruteForce;
use crate::flat::FlatColor;

/// The assignment-1 pipeline: brute-force intersection, one ray through each pixel
/// centre, flat colour.
///
/// # Errors
/// When the scene's camera is impossible at its resolution.
pub fn pipeline(scene: &Scene) -> Result<Pipeline<'_, BruteForce<'_>, PixelCenter, FlatColor>, String> {
    let camera = Camera::new(scene.camera, scene.settings.width, scene.settings.height)?;
    Ok(Pipeline {
        world: World { scene, aggregate: BruteForce::new(scene) },
        camera,
        sampler: PixelCenter,
        integrator: FlatColor,
    })
}

/// Renders `scene` with this stage.
///
/// # Errors
/// As [`pipeline`], or if the render threads cannot start.
pub fn render(scene: &Scene, opts: &RenderOptions) -> Result<RenderOutput, String> {
    pipeline(scene)?.render(opts)
}

/// This stage on the shared command line.
pub struct A1Casting;

impl Stage for A1Casting {
    type Flags = NoFlags;
    const IGNORES: &'static [Feature] = &Feature::ALL;
    const SUITE: &'static [SuiteEntry] = &[
        SuiteEntry::new("a1_course", "scenes/a1-course.toml", (128, 128)),
        SuiteEntry::DEFAULT_SCENE,
        SuiteEntry::new("spd_tetra_s3", "@shared/spd/tetra_s3.nff", (96, 96)),
        SuiteEntry::new("spd_rings_s1", "@shared/spd/rings_s1.nff", (96, 96)),
        SuiteEntry::new("spd_mount_s3", "@shared/spd/mount_s3.nff", (96, 96)),
    ];

    fn render(scene: &Scene, _flags: &NoFlags, opts: &RenderOptions) -> Result<StageOutput, String> {
        Ok(StageOutput { output: render(scene, opts)?, seconds_build: 0.0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suite_is_well_formed() {
        common::cli::check_suite::<A1Casting>().unwrap();
    }
}
