//! The seven stages as the gallery calls them: **the one table** of per-stage render
//! calls and settings ([`STAGES`]).
//!
//! Every row names its `Stage` type (whose `IGNORES` and `notes` give the page's
//! "ignoring …" lines) and the call that renders with it: changing how the gallery
//! renders a stage is a change of that stage's row.

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use a5_shadows_reflect::RayTree;
use common::cli::{Stage, StageOutput};
use common::render::RenderOptions;
use common::scene::Scene;
use common::scene::summary::{Feature, SceneSummary, ignored_features};

/// How a stage of the table renders a scene: the scene, the sampling that a4 and
/// later stages use (earlier stages ignore it), and the render loop's options.
pub type RenderFn = fn(&Scene, &Sampling, &RenderOptions) -> Result<StageOutput, String>;

/// Which per-pixel count explains what a stage adds (drawn in false colour).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Explains {
    /// Nothing beyond the image (a1, a2).
    Image,
    /// The traversal work per pixel: a3's BVH.
    Cost,
    /// The primary rays per pixel: a4's adaptive supersampling.
    Density,
    /// The secondary rays per pixel: a5's and later stages' ray tree.
    Tree,
}

impl Explains {
    /// The AOV's name (`cost`, `density`, `tree`), or `None` for [`Explains::Image`].
    #[must_use]
    pub fn aov(self) -> Option<&'static str> {
        match self {
            Explains::Image => None,
            Explains::Cost => Some("cost"),
            Explains::Density => Some("density"),
            Explains::Tree => Some("tree"),
        }
    }
}

/// What the page says about a stage.
#[derive(Clone, Copy, Debug)]
pub struct About {
    /// Short id, `a1` … `a7`.
    pub id: &'static str,
    /// The crate, e.g. `a1-casting`.
    pub krate: &'static str,
    /// The assignment's name, e.g. `ray casting`.
    pub title: &'static str,
    /// One line: what the stage adds to the one before it.
    pub adds: &'static str,
    /// How the gallery renders with it.
    pub settings: &'static str,
    /// The AOV that shows what it adds.
    pub explains: Explains,
}

/// One stage of the gallery: what it is, what it ignores and how to render with it.
#[derive(Clone, Copy)]
pub struct StageRow {
    /// What the page says about it.
    pub about: About,
    /// Scene features it renders without (its `Stage::IGNORES`).
    pub ignores: &'static [Feature],
    /// Its `Stage::notes` on a scene, with its default flags.
    pub notes: fn(&Scene) -> Vec<String>,
    /// Renders a scene with it.
    pub render: RenderFn,
    /// The path of its `Stage` type, e.g. `a6_refract::A6Refract`.
    pub stage_type: fn() -> &'static str,
}

const fn row<S: Stage>(about: About, render: RenderFn) -> StageRow {
    StageRow { about, ignores: S::IGNORES, notes: notes::<S>, render, stage_type: std::any::type_name::<S> }
}

/// The stages, in order. **Edit a stage's row to change how the gallery renders it.**
pub const STAGES: [StageRow; 7] = [
    row::<a1_casting::A1Casting>(A1, |s, _, o| {
        Ok(StageOutput { output: a1_casting::render(s, o)?, seconds_build: 0.0 })
    }),
    row::<a2_shading::A2Shading>(A2, |s, _, o| {
        Ok(StageOutput { output: a2_shading::render(s, 1, o)?, seconds_build: 0.0 })
    }),
    row::<a3_accel::A3Accel>(A3, |s, _, o| a3_accel::render(s, 1, &a3_accel::AccelOptions::default(), o)),
    row::<a4_antialias::A4Antialias>(A4, |s, aa, o| a4_antialias::render(s, &antialias(aa), o)),
    row::<a5_shadows_reflect::A5ShadowsReflect>(A5, |s, aa, o| a5_shadows_reflect::render(s, &whitted(s, aa), o)),
    row::<a6_refract::A6Refract>(A6, |s, aa, o| a6_refract::render(s, &whitted(s, aa), o)),
    row::<a7_textures::A7Textures>(A7, |s, aa, o| {
        a7_textures::render(s, &a7_textures::Options { whitted: whitted(s, aa), texture_filter: None }, o)
    }),
];

const A1: About = About {
    id: "a1",
    krate: "a1-casting",
    title: "ray casting",
    adds: "rays from the course's camera, closest hit over spheres, cones and triangles (brute force), flat colour",
    settings: "one ray through each pixel centre, brute force",
    explains: Explains::Image,
};
const A2: About = About {
    id: "a2",
    krate: "a2-shading",
    title: "shading",
    adds: "Phong shading: ambient, diffuse and specular from point, directional and spot lights; smooth mesh normals",
    settings: "one ray per pixel centre (no --downsample), brute force",
    explains: Explains::Image,
};
const A3: About = About {
    id: "a3",
    krate: "a3-accel",
    title: "acceleration",
    adds: "a binned-SAH BVH with 8-wide nodes and instancing: the same image as a2, pixel for pixel, for less work",
    settings: "BVH, leaf size 4; one ray per pixel centre",
    explains: Explains::Cost,
};
const A4: About = About {
    id: "a4",
    krate: "a4-antialias",
    title: "anti-aliasing",
    adds: "supersampling: samplers, reconstruction filters and the course's adaptive supersampling",
    settings: "adaptive supersampling, 2 levels, tolerance 0.05 (corners first; at most 5 × 5 points a pixel)",
    explains: Explains::Density,
};
const A5: About = About {
    id: "a5",
    krate: "a5-shadows-reflect",
    title: "shadows and reflections",
    adds: "the Whitted recursion: shadow rays, recursive mirror reflection, soft shadows from area lights",
    settings: "a4's sampling; the scene's max_depth and min_weight (default 5 and 1e-4)",
    explains: Explains::Tree,
};
const A6: About = About {
    id: "a6",
    krate: "a6-refract",
    title: "refraction",
    adds: "glass: Snell refraction, total internal reflection, Fresnel weights, Beer's law, shadows dimmed by kt",
    settings: "as a5",
    explains: Explains::Tree,
};
const A7: About = About {
    id: "a7",
    krate: "a7-textures",
    title: "textures",
    adds: "filtered image textures (footprints from ray differentials) and 3D solid Perlin textures, bump maps",
    settings: "as a5, textures filtered trilinearly (each texture's own filter where it names one)",
    explains: Explains::Tree,
};

/// The gallery's sampling for a4 and later stages: the course's 2-level adaptive
/// supersampling at tolerance 0.05.
pub const GALLERY_SAMPLING: Sampling = Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 });

/// Samples per pixel of the converged reference (a square: 8 × 8 jittered).
pub const REFERENCE_SPP: u32 = 64;

/// The converged reference's sampling: [`REFERENCE_SPP`] jittered samples per pixel,
/// box filter (the mean over the pixel's footprint, which adaptive supersampling
/// estimates too), rendered by the last stage.
#[must_use]
pub fn reference_sampling() -> Sampling {
    Sampling::Uniform(Supersampler {
        kind: SamplerKind::Jittered,
        spp: REFERENCE_SPP,
        filter: Filter::new(FilterKind::Box),
        lens: false,
    })
}

/// How the page describes the converged reference.
#[must_use]
pub fn reference_description() -> String {
    let last = STAGES[STAGES.len() - 1].about;
    format!(
        "{} ({}) with {REFERENCE_SPP} jittered samples per pixel (8 × 8 strata), box filter, the scene's ray-tree limits",
        last.id, last.krate
    )
}

/// a4's options in the gallery: a3's BVH, no pixel averaging, the given sampling.
#[must_use]
pub fn antialias(sampling: &Sampling) -> a4_antialias::Options {
    a4_antialias::Options { sampling: *sampling, ..Default::default() }
}

/// a5's (and a6's) options in the gallery: [`antialias`] and the scene's ray-tree limits.
#[must_use]
pub fn whitted(scene: &Scene, sampling: &Sampling) -> a5_shadows_reflect::Options {
    a5_shadows_reflect::Options { antialias: antialias(sampling), tree: RayTree::of(scene) }
}

/// A stage's `notes` with the flags its command line has by default.
fn notes<S: Stage>(scene: &Scene) -> Vec<String> {
    use clap::{Args, FromArgMatches};
    let command = S::Flags::augment_args(clap::Command::new("gallery"));
    match command.try_get_matches_from(["gallery"]).map(|m| S::Flags::from_arg_matches(&m)) {
        Ok(Ok(flags)) => S::notes(scene, &flags),
        _ => Vec::new(),
    }
}

impl StageRow {
    /// The crate whose `Stage` this row renders with when it is not the row's own
    /// (a7 re-exports a6 until it is built): e.g. `Some("a6-refract")`.
    #[must_use]
    pub fn renders_as(&self) -> Option<String> {
        let krate = (self.stage_type)().split("::").next().unwrap_or("").replace('_', "-");
        (krate != self.about.krate).then_some(krate)
    }

    /// The "ignoring …" lines this stage prints for `scene`, then its other notes.
    #[must_use]
    pub fn remarks(&self, scene: &Scene) -> (Vec<String>, Vec<String>) {
        let ignored = ignored_features(self.about.krate, &SceneSummary::of(scene), self.ignores);
        (ignored, (self.notes)(scene))
    }
}

/// The stage crates' source folders and the table itself: what the render cache's
/// key hashes, so that a change to any of them renders anew.
pub const RENDER_SOURCES: [&str; 10] = [
    "common",
    "a1-casting",
    "a2-shading",
    "a3-accel",
    "a4-antialias",
    "a5-shadows-reflect",
    "a6-refract",
    "a7-textures",
    "tests/src/gallery/stages.rs",
    "Cargo.lock",
];
