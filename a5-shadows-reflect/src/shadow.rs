//! Shadow rays: is anything between a surface point and a light?
//!
//! The ray starts off the surface by the hit point's error bound ([`crate::spawn`]:
//! no epsilon) and ends just short of the light, and asks the aggregate's any-hit
//! query, which may stop at the first blocker it finds (a3's BVH does).

use common::ray::{Hit, Ray};
use common::render::{Aggregate, World};
use common::stats::RayStats;

use crate::light_samples::LightPoint;
use crate::spawn::{spawn_ray, spawn_ray_to};

/// The shadow ray from `hit` towards `light` and its `t_max`: a segment to a light at
/// a position, a ray to infinity along L for a directional light.
#[inline]
#[must_use]
pub fn shadow_ray(hit: &Hit, light: &LightPoint) -> (Ray, f32) {
    match light.position {
        Some(p) => spawn_ray_to(hit, p),
        None => (spawn_ray(hit, light.sample.direction), f32::INFINITY),
    }
}

/// Whether something blocks the light from `hit` (a5: every surface is opaque to
/// shadow rays).
#[inline]
pub fn blocked<A: Aggregate>(world: &World<'_, A>, hit: &Hit, light: &LightPoint, stats: &mut RayStats) -> bool {
    // assignment: begin whether anything lies between the hit and the light
    let (ray, t_max) = shadow_ray(hit, light);
    world.aggregate.occluded(&ray, t_max, stats)
    // assignment: end
}
