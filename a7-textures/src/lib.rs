//! # Assignment 7: texture mapping
//!
//! What this stage adds to a6-refract, following DESIGN §5 "Textures (a7)":
//! * [`srgb`]: the exact sRGB → linear decoding of 8- and 16-bit samples;
//! * [`load`]: texture files (PNG 8/16-bit grey/RGB/RGBA, EXR) decoded to linear once,
//!   with size limits checked before allocation;
//! * [`mipmap`]: the linear mip pyramid for any size, wrap modes, and the nearest,
//!   bilinear, trilinear and anisotropic lookups;
//! * [`noise`]: Perlin's improved noise, fBm and turbulence with the footprint's
//!   continuous octave clamp;
//! * [`procedural`]: marble, wood, checker3d and the uv checker;
//! * [`mapping`]: the sphere, cylinder, plane and mesh-uv mappings and their
//!   derivatives;
//! * [`differentials`]: ray differentials from the camera, transferred to hits and
//!   through mirror reflection and refraction: every sample's footprint;
//! * [`texture_set`]: a scene's textures loaded once and evaluated at a query;
//! * [`textured`]: the stage's optics — a6's glass with C, ks, kr and a bump read
//!   from textures, and each ray carrying its differential;
//! * [`options`]: `--texture-filter nearest|bilinear|trilinear|anisotropic`.
//!
//! The recursion, shadow rays, glass, sampling and intersection are the earlier
//! stages', unchanged: [`render`] is a6's render with [`textured::Textured`] as the
//! optics — and a scene without textures is a6's render exactly, with no
//! differentials and no lookups.
//!
//! ## The handout
//!
//! The bodies that *are* this assignment are fenced by the comment lines
//! `// assignment: begin …` and `// assignment: end` (the convention is
//! `docs/handouts.md`'s). The student handout of this stage,
//! `cargo run --release -p tests --bin handout -- --stage a7 --out DIR`, replaces
//! each fenced body by `todo!("…")` and keeps the signatures and doc comments:
//! [`srgb::srgb_to_linear`], [`mapping::sphere_uv`], [`mipmap::MipMap::bilinear`],
//! [`noise::noise`], [`procedural::marble`].

pub mod differentials;
pub mod load;
pub mod mapping;
pub mod mipmap;
pub mod noise;
pub mod options;
pub mod procedural;
pub mod srgb;
pub mod texture_set;
pub mod textured;

use a5_shadows_reflect::WhittedFlags;
use a6_refract::Glass;
use common::cli::{Stage, StageOutput};
use common::render::RenderOptions;
use common::scene::Scene;
use common::scene::summary::Feature;
use common::scene::texture::TextureFilter;
use common::suite::SuiteEntry;

use crate::options::TextureOptions;
use crate::texture_set::TextureSet;
use crate::textured::Textured;

/// How this stage renders: a5's options (through a6, which adds none) and the
/// texture filter.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Options {
    /// Sampling, acceleration, pixel averaging and the ray tree, as in a5 and a6.
    pub whitted: a5_shadows_reflect::Options,
    /// Filter every texture this way (`None`: each texture's own, else trilinear).
    pub texture_filter: Option<TextureFilter>,
}

impl Options {
    /// The defaults, with the scene's own ray-tree limits.
    #[must_use]
    pub fn for_scene(scene: &Scene) -> Self {
        Self { whitted: a5_shadows_reflect::Options::for_scene(scene), texture_filter: None }
    }
}

/// Whether any material of `scene` reads a texture.
#[must_use]
pub fn is_textured(scene: &Scene) -> bool {
    !scene.textures.is_empty() && scene.materials.iter().any(|m| !m.textures.is_empty())
}

/// Renders `scene` with this stage: a6's render with textured optics (a6's render
/// itself when nothing is textured).
///
/// # Errors
/// A texture that cannot be loaded (naming the file and where it was bound), or as
/// [`a6_refract::render`].
pub fn render(scene: &Scene, options: &Options, opts: &RenderOptions) -> Result<StageOutput, String> {
    if !is_textured(scene) {
        return a6_refract::render(scene, &options.whitted, opts);
    }
    let textures = TextureSet::new(scene, options.texture_filter).map_err(|e| e.to_string())?;
    let spacing = options.whitted.antialias.downsample as f32;
    a5_shadows_reflect::render_with(scene, &options.whitted, opts, |scene, camera| Textured {
        glass: Glass::new(scene),
        textures,
        camera: *camera,
        spacing,
    })
}

/// The flags of this stage: a6's (which are a5's) and the texture filter.
#[derive(clap::Args, Clone, Debug)]
pub struct TextureFlags {
    /// a5's and a6's flags.
    #[command(flatten)]
    pub whitted: WhittedFlags,
    /// The texture filter.
    #[command(flatten)]
    pub textures: TextureOptions,
}

/// This stage on the shared command line.
pub struct A7Textures;

impl Stage for A7Textures {
    type Flags = TextureFlags;
    const IGNORES: &'static [Feature] = &[];
    /// The textured scenes, unfiltered (`bilinear`: what graders compare with) at one
    /// centre sample, and the course scene with the course's adaptive supersampling.
    const SUITE: &'static [SuiteEntry] = &[
        SuiteEntry::new("whitted_1980", "scenes/whitted-1980.toml", (160, 120)).flags("--texture-filter bilinear"),
        SuiteEntry::new("a7_procedural", "scenes/a7-procedural.toml", (192, 120)).flags("--texture-filter bilinear"),
        SuiteEntry::new("a7_course", "scenes/a7-course.toml", (128, 128)).flags("--texture-filter bilinear"),
        SuiteEntry::new("a7_course_adaptive", "scenes/a7-course.toml", (128, 128))
            .flags("--adaptive 0.05 --texture-filter bilinear")
            .converged("--spp 256 --sampler jittered --texture-filter bilinear"),
    ];

    fn notes(scene: &Scene, flags: &TextureFlags) -> Vec<String> {
        a6_refract::A6Refract::notes(scene, &flags.whitted)
    }

    fn render(scene: &Scene, flags: &TextureFlags, opts: &RenderOptions) -> Result<StageOutput, String> {
        let texture_filter = flags.textures.texture_filter;
        a5_shadows_reflect::render_flags(scene, &flags.whitted, opts, |scene, whitted, opts| {
            render(scene, &Options { whitted: *whitted, texture_filter }, opts)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_is_well_formed() {
        use clap::CommandFactory;
        common::cli::Cli::<TextureFlags>::command().debug_assert();
    }

    #[test]
    fn the_suite_is_well_formed() {
        common::cli::check_suite::<A7Textures>().unwrap();
    }
}
