//! Assignment 1's "shading": one flat colour per surface.
//!
//! ```text
//! pixel = C  (the hit material's colour)   on a hit
//! pixel = B  (the scene's background)      on a miss
//! ```

use common::color::Rgb;
use common::ray::{Hit, Ray};
use common::render::{Aggregate, Integrator, World};
use common::stats::RayStats;

/// The flat-colour integrator.
#[derive(Clone, Copy, Debug, Default)]
pub struct FlatColor;

impl<A: Aggregate> Integrator<A> for FlatColor {
    #[inline]
    fn shade(&self, _ray: &Ray, hit: Option<&Hit>, _depth: u32, world: &World<'_, A>, _stats: &mut RayStats) -> Rgb {
        // assignment: begin flat colour: C on a hit, B on a miss
        match hit {
            Some(h) => world.scene.materials[h.material as usize].color,
            None => world.scene.background,
        }
        // assignment: end
    }
}
