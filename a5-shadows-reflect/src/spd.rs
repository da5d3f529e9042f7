//! Haines' SPD statistics mode (`--spd`): the testing procedure of the Standard
//! Procedural Databases' `Readme.txt` (whitted.md §2), so that ray counts compare
//! with other tracers'.
//!
//! * a 512 × 512 image, one eye ray through each of its 513 × 513 = 263,169 pixel
//!   corners, each pixel the mean of its four corners, no subdivision: a4's adaptive
//!   supersampling at level 0 (its corners are shared, so each is traced once);
//! * tree depth 5 counting the eye ray as 1 — our `max_depth` 4 — and no adaptive
//!   cut-off ([`RayTree::HAINES`]);
//! * every reflective or transmitting hit spawns a reflection ray, zero weight or
//!   not (rule 8), transmitters a refraction ray unless totally reflected (rule 9, a6);
//! * a shadow ray to every light the surface faces (rule 10), none from the background.
//!
//! The counts are `--stats`' and `--stats-json`'s: `rays_primary` (eye rays),
//! `hits_primary` (eye rays that hit), `rays_reflect`, `rays_refract`, `rays_shadow`.

use std::borrow::Cow;

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use common::scene::Scene;

use crate::Options;
use crate::ray_tree::RayTree;

/// The procedure's image size.
pub const SIZE: u32 = 512;

/// `options` changed to follow the procedure (acceleration kept).
#[must_use]
pub fn options(options: &Options) -> Options {
    let mut o = *options;
    o.antialias.downsample = 1;
    o.antialias.sampling = Sampling::Adaptive(Adaptive { tolerance: f32::INFINITY, max_level: 0 });
    o.tree = RayTree::HAINES;
    o
}

/// `scene` at the procedure's size.
#[must_use]
pub fn scene(scene: &Scene) -> Cow<'_, Scene> {
    if (scene.settings.width, scene.settings.height) == (SIZE, SIZE) {
        return Cow::Borrowed(scene);
    }
    let mut s = scene.clone();
    s.settings.width = SIZE;
    s.settings.height = SIZE;
    Cow::Owned(s)
}

/// What the mode changes about a scene, said once before the render.
#[must_use]
pub fn notes(scene: &Scene) -> Vec<String> {
    let (w, h) = (scene.settings.width, scene.settings.height);
    let mut notes = vec![format!(
        "Haines' statistics mode: {}² eye rays through the pixel corners, tree depth 5 (--max-depth 4), no weight cut-off",
        SIZE + 1
    )];
    if (w, h) != (SIZE, SIZE) {
        notes.push(format!("--spd renders {SIZE} × {SIZE}, the procedure's size, not the scene's {w} × {h}"));
    }
    notes
}
