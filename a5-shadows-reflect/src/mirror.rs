//! Mirror reflection, and a5's [`Optics`]: opaque surfaces, some of them mirrors.
//!
//! The mirror direction of the incoming ray D about the unit shading normal N
//! (facing the ray, so V = −D̂ and N·V > 0):
//!
//! ```text
//! R = 2(N·V)N − V          (unit, since V and N are)
//! ```
//!
//! The reflected ray starts at the hit, offset to the side R leaves through
//! ([`spawn_ray`]), and its light is weighted by kr.

use common::color::Rgb;
use common::math::Vec3;
use common::ray::{Hit, Ray};
use common::render::{Aggregate, World};
use common::scene::Scene;
use common::stats::RayStats;

use crate::light_samples::LightPoint;
use crate::shadow;
use crate::spawn::spawn_ray;
use crate::whitted::{Optics, Scattering, Secondary, Shading};

/// The mirror direction of `wo` (unit, pointing away from the surface, towards
/// where the ray came from) about the unit normal `n`: `2(n·wo)n − wo`.
#[inline]
#[must_use]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    // assignment: begin the mirror direction
    2.0 * n.dot(wo) * n - wo
    // assignment: end
}

/// The mirror ray of `ray` at `hit` about `normal`, weighted by `weight`.
#[inline]
#[must_use]
pub fn mirror_ray<F>(ray: &Ray, hit: &Hit, normal: Vec3, weight: Rgb, footprint: F) -> Secondary<F> {
    let wo = -ray.dir.normalize();
    Secondary { ray: spawn_ray(hit, reflect(wo, normal)), weight, footprint }
}

/// The surface at `hit` as its material describes it, untextured: the shading a5
/// and a6 use.
#[inline]
#[must_use]
pub fn material_shading(scene: &Scene, hit: &Hit) -> Shading {
    let m = &scene.materials[hit.material as usize];
    Shading { phong: a2_shading::phong::Coefficients::of(m), normal: hit.shading_normal, kr: m.kr }
}

/// a5's optics: every surface opaque, mirrors where kr > 0.
#[derive(Clone, Copy, Debug, Default)]
pub struct Mirrors;

impl Optics for Mirrors {
    type Footprint = ();

    #[inline]
    fn camera_footprint(&self, _ray: &Ray) {}

    #[inline]
    fn surface(&self, scene: &Scene, _ray: &Ray, hit: &Hit, _footprint: &()) -> Shading {
        material_shading(scene, hit)
    }

    #[inline]
    fn transmittance<A: Aggregate>(
        &self,
        world: &World<'_, A>,
        hit: &Hit,
        light: &LightPoint,
        stats: &mut RayStats,
    ) -> Rgb {
        if shadow::blocked(world, hit, light, stats) { Rgb::ZERO } else { Rgb::ONE }
    }

    /// A mirror ray where kr > 0; with `haines`, also off transmitting surfaces
    /// (SPD rule 8), whose kr may be 0.
    #[inline]
    fn scatter(
        &self,
        scene: &Scene,
        shading: &Shading,
        ray: &Ray,
        hit: &Hit,
        _footprint: &(),
        haines: bool,
    ) -> Scattering<()> {
        let reflective = shading.kr.max_element() > 0.0;
        let transmitting = haines && scene.materials[hit.material as usize].kt.max_element() > 0.0;
        if !(reflective || transmitting) {
            return Scattering::NONE;
        }
        Scattering { reflection: Some(mirror_ray(ray, hit, shading.normal, shading.kr, ())), refraction: None }
    }

    #[inline]
    fn along(&self, _scene: &Scene, _ray: &Ray, _hit: &Hit) -> Rgb {
        Rgb::ONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mirror_direction_keeps_the_angle() {
        let wo = Vec3::new(0.6, 0.8, 0.0);
        assert_eq!(reflect(wo, Vec3::Y), Vec3::new(-0.6, 0.8, 0.0));
        assert_eq!(reflect(Vec3::Y, Vec3::Y), Vec3::Y);
    }
}
