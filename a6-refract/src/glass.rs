//! a6's [`Optics`]: transparent surfaces that refract (Snell), reflect totally
//! inside, weight by Fresnel, and absorb inside (Beer); opaque ones as in a5.
//!
//! # Inside or outside (DESIGN §5)
//!
//! Every surface separates its material from air. Whether a ray enters or leaves is
//! the sign of D·N with the surface's *outward* geometric normal — [`Hit::front_face`]
//! — never the normal turned towards the ray for two-sided shading:
//!
//! ```text
//! entering (D·N_out < 0):  η_rel = η        leaving:  η_rel = 1/η
//! ```
//!
//! An object turned `inside_out` swaps the two, which is how the inner wall of a
//! hollow glass ball (glass outside it, air inside) gets the right η at each crossing.
//!
//! # Weights
//!
//! ```text
//! plain:    reflection kr,          transmission kt
//! fresnel:  reflection kr + kt·F,   transmission kt·(1 − F)      F exact, unpolarised
//! TIR:      reflection kr + kt,     no refracted ray              (F = 1: the same)
//! ```
//!
//! The refracted ray starts on the far side of the surface, the reflected one on the
//! near side ([`spawn_ray`] offsets to the side the direction leaves through).
//!
//! # Beer's law
//!
//! A ray that reaches a surface from inside it (`!front_face`) travelled through that
//! surface's material: its light is scaled by exp(−σ·d), d the length travelled.

use a5_shadows_reflect::light_samples::LightPoint;
use a5_shadows_reflect::mirror::{Mirrors, mirror_ray};
use a5_shadows_reflect::spawn::spawn_ray;
use a5_shadows_reflect::whitted::{Optics, Scattering, Secondary, Shading};
use common::color::Rgb;
use common::ray::{Hit, Ray};
use common::render::{Aggregate, World};
use common::scene::{Material, Scene};
use common::stats::RayStats;

use crate::filtered_shadow;
use crate::fresnel::fresnel_dielectric;
use crate::refract::refract;

/// a6's optics: a5's mirrors, plus glass.
#[derive(Clone, Copy, Debug, Default)]
pub struct Glass {
    /// Whether any material is transparent: if none, shadow rays stay on a5's
    /// any-hit query, which may stop at the first blocker.
    pub transparent_shadows: bool,
}

impl Glass {
    /// The optics for `scene`.
    #[must_use]
    pub fn new(scene: &Scene) -> Self {
        Self { transparent_shadows: scene.materials.iter().any(is_transparent) }
    }
}

/// kt > 0 in some channel.
#[inline]
#[must_use]
pub fn is_transparent(m: &Material) -> bool {
    m.kt.max_element() > 0.0
}

/// The relative index η_t/η_i of the crossing at `hit`: η entering, 1/η leaving.
/// An η ≤ 0 (or NaN) counts as 1, as DESIGN's NFF rule says.
#[inline]
#[must_use]
pub fn relative_ior(m: &Material, hit: &Hit) -> f32 {
    // assignment: begin η across the surface: entering or leaving by the outward normal
    let eta = if m.ior > 0.0 { m.ior } else { 1.0 };
    if hit.front_face { eta } else { 1.0 / eta }
    // assignment: end
}

/// What a6 changes is transmittance, scatter and along; the camera's rays and the
/// surfaces' shading are a5's.
impl Optics for Glass {
    type Footprint = ();

    #[inline]
    fn camera_footprint(&self, ray: &Ray) {
        Mirrors.camera_footprint(ray);
    }

    #[inline]
    fn surface(&self, scene: &Scene, ray: &Ray, hit: &Hit, footprint: &()) -> Shading {
        Mirrors.surface(scene, ray, hit, footprint)
    }

    #[inline]
    fn transmittance<A: Aggregate>(
        &self,
        world: &World<'_, A>,
        hit: &Hit,
        light: &LightPoint,
        stats: &mut RayStats,
    ) -> Rgb {
        if self.transparent_shadows {
            filtered_shadow::transmittance(world, hit, light, stats)
        } else {
            Mirrors.transmittance(world, hit, light, stats)
        }
    }

    fn scatter(
        &self,
        scene: &Scene,
        shading: &Shading,
        ray: &Ray,
        hit: &Hit,
        _footprint: &(),
        haines: bool,
    ) -> Scattering<()> {
        let m = &scene.materials[hit.material as usize];
        if !is_transparent(m) {
            return Mirrors.scatter(scene, shading, ray, hit, &(), haines);
        }
        let (kr, kt, n) = (shading.kr, m.kt, shading.normal);
        let wo = -ray.dir.normalize();
        let eta = relative_ior(m, hit);
        let Some(wt) = refract(wo, n, eta) else {
            // Total internal reflection: the transmitted light goes to the mirror ray.
            return Scattering { reflection: Some(mirror_ray(ray, hit, n, kr + kt, ())), refraction: None };
        };
        let (reflected, transmitted) = if m.fresnel {
            let f = fresnel_dielectric(n.dot(wo), eta);
            (kr + kt * f, kt * (1.0 - f))
        } else {
            (kr, kt)
        };
        // Haines spawns a reflection ray off every transmitter, weight zero or not.
        let reflection = (haines || reflected.max_element() > 0.0).then(|| mirror_ray(ray, hit, n, reflected, ()));
        let refraction = Some(Secondary { ray: spawn_ray(hit, wt), weight: transmitted, footprint: () });
        Scattering { reflection, refraction }
    }

    #[inline]
    fn along(&self, scene: &Scene, ray: &Ray, hit: &Hit) -> Rgb {
        let sigma = scene.materials[hit.material as usize].absorption;
        if hit.front_face || sigma == Rgb::ZERO {
            return Rgb::ONE;
        }
        let distance = hit.t * ray.dir.length();
        (-sigma * distance).exp()
    }
}
