//! Shadow rays through glass (DESIGN §5): a shadow ray is dimmed by kt at every
//! surface it crosses that has kt > 0, and stopped by any opaque one:
//!
//! ```text
//! Vis = Π_crossings kt_c      (0 as soon as a crossing is opaque)
//! ```
//!
//! so a glass sphere, crossed twice, passes kt², and nothing refracts or absorbs on
//! the way (a straight shadow ray has no well-defined Fresnel angle; whitted.md §7).
//!
//! The segment is walked from crossing to crossing with closest-hit queries, each
//! restarted off the surface it crossed. The first query is the any-hit one: most
//! shadow rays in a lit region are blocked by nothing, and those cost what they
//! cost in a5.

use a5_shadows_reflect::light_samples::LightPoint;
use a5_shadows_reflect::shadow::shadow_ray;
use common::color::Rgb;
use common::ray::Hit;
use common::render::{Aggregate, World};
use common::stats::RayStats;

/// The most surfaces one shadow ray is followed through; beyond that the light is
/// taken as blocked (a thousand panes of glass pass nothing one could see).
pub const MAX_CROSSINGS: u32 = 1000;

/// Vis of `light` from `hit`, dimmed by the transparent surfaces in between.
pub fn transmittance<A: Aggregate>(world: &World<'_, A>, hit: &Hit, light: &LightPoint, stats: &mut RayStats) -> Rgb {
    // assignment: begin a shadow ray through glass, dimmed by kt at each crossing
    let (ray, t_max) = shadow_ray(hit, light);
    if !world.aggregate.occluded(&ray, t_max, stats) {
        return Rgb::ONE;
    }
    let mut vis = Rgb::ONE;
    let (mut ray, mut t_max) = (ray, t_max);
    for _ in 0..MAX_CROSSINGS {
        let Some(crossing) = world.aggregate.intersect(&ray, t_max, stats) else { return vis };
        vis *= world.scene.materials[crossing.material as usize].kt;
        if vis == Rgb::ZERO {
            return Rgb::ZERO;
        }
        (ray, t_max) = shadow_ray(&crossing, light);
    }
    Rgb::ZERO
    // assignment: end
}
