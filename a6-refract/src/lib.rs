//! # Assignment 6: refraction
//!
//! What this stage adds to a5-shadows-reflect:
//! * [`refract`]: Snell's law, with an explicit total-internal-reflection branch;
//! * [`fresnel`]: the exact unpolarised dielectric Fresnel term;
//! * [`glass`]: transparent surfaces in the recursion — + kt ⊙ trace(refracted ray),
//!   entering or leaving decided by the outward normal, total internal reflection,
//!   `fresnel` weights, Beer's law inside an absorbing medium;
//! * [`filtered_shadow`]: shadow rays through glass, dimmed by kt at each crossing;
//! * [`orientation`]: the check that closed transparent meshes face outward.
//!
//! The recursion, shadow rays, area lights, sampling and intersection are a5's and
//! earlier stages', unchanged: [`render`] is a5's render with [`glass::Glass`] as
//! the optics in place of a5's mirrors. Haines' `--spd` mode now counts refraction
//! rays too.
//!
//! ## The handout
//!
//! The bodies that *are* this assignment are fenced by the comment lines
//! `// assignment: begin …` and `// assignment: end` (the convention is
//! `docs/handouts.md`'s). The student handout of this stage,
//! `cargo run --release -p tests --bin handout -- --stage a6 --out DIR`, replaces
//! each fenced body by `todo!("…")` and keeps the signatures and doc comments:
//! [`refract::refract`], [`fresnel::fresnel_dielectric`], [`glass::relative_ior`], [`filtered_shadow::transmittance`].

pub mod filtered_shadow;
pub mod fresnel;
pub mod glass;
pub mod orientation;
pub mod refract;

use a5_shadows_reflect::{Options, WhittedFlags};
use common::cli::{Stage, StageOutput};
use common::render::RenderOptions;
use common::scene::Scene;
use common::scene::summary::Feature;
use common::suite::SuiteEntry;

pub use crate::glass::Glass;

/// Renders `scene` with this stage: a5's render with glass.
///
/// # Errors
/// As [`a5_shadows_reflect::render`].
pub fn render(scene: &Scene, options: &Options, opts: &RenderOptions) -> Result<StageOutput, String> {
    a5_shadows_reflect::render_with(scene, options, opts, |scene, _| Glass::new(scene))
}

/// This stage on the shared command line (a5's flags: it adds none).
pub struct A6Refract;

impl Stage for A6Refract {
    type Flags = WhittedFlags;
    const IGNORES: &'static [Feature] = &[Feature::Textures];
    const SUITE: &'static [SuiteEntry] = &[
        SuiteEntry::DEFAULT_SCENE,
        SuiteEntry::new("whitted_1980", "scenes/whitted-1980-polygons.toml", (160, 120)),
        SuiteEntry::new("a6_course", "scenes/a6-course.toml", (128, 128)),
        SuiteEntry::new("a6_course_adaptive", "scenes/a6-course.toml", (128, 128))
            .flags("--adaptive 0.05")
            .converged("--spp 256 --sampler jittered"),
        SuiteEntry::new("spd_mount_s1", "@shared/spd/mount_s1.nff", (128, 128)),
        SuiteEntry::new("spd_gears_s1", "@shared/spd/gears_s1.nff", (128, 128)),
    ];

    fn notes(scene: &Scene, flags: &WhittedFlags) -> Vec<String> {
        let mut notes = a5_shadows_reflect::A5ShadowsReflect::notes(scene, flags);
        notes.extend(orientation::inward_glass(scene));
        notes
    }

    fn render(scene: &Scene, flags: &WhittedFlags, opts: &RenderOptions) -> Result<StageOutput, String> {
        a5_shadows_reflect::render_flags(scene, flags, opts, render)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suite_is_well_formed() {
        common::cli::check_suite::<A6Refract>().unwrap();
    }
}
