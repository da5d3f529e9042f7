//! The Whitted recursion: local shading with shadow rays, plus the light arriving
//! along the secondary rays a surface spawns (DESIGN §5):
//!
//! ```text
//! trace(ray, depth, w) = B                                   on a miss
//!                      = local + Σ_children  k_c ⊙ trace(ray_c, depth + 1, w ⊙ k_c)
//! local = ka·Ia⊙C + Σ_lights Σ_samples  Vis · E ⊙ ( kd·C·max(0, N·L) + ks·Cs·max(0, R·V)^n )
//! ```
//!
//! a5's only child is the mirror ray, k = kr; a6 adds the refracted ray (and Fresnel,
//! and glass that lets shadow rays through); a7 reads C, ks and kr from textures.
//! Those differences are the [`Optics`] a [`Whitted`] integrator is built with; the
//! recursion itself — shadow rays, the ray tree's limits ([`RayTree`]), the ray
//! counts — is written once, here.
//!
//! A shadow ray goes to each light sample where N·L > 0 (none where the light is
//! behind the surface, none for the ambient term, which is never shadowed) and
//! only where the sample's term is not zero.

use a2_shading::phong::{self, Coefficients};
use common::color::{Rgb, saturate};
use common::math::Vec3;
use common::ray::{Hit, Ray};
use common::render::{Aggregate, Integrator, World};
use common::scene::Scene;
use common::stats::RayStats;

use crate::light_samples::{self, LightPoint};
use crate::ray_tree::RayTree;

/// What shading needs to know about the surface at a hit, after the stage has looked
/// at its material (and, in a7, its textures).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// The Phong coefficients (C, ka, kd, ks, Cs, n).
    pub phong: Coefficients,
    /// Unit shading normal N, facing the incoming ray.
    pub normal: Vec3,
    /// Mirror reflection weight kr.
    pub kr: Rgb,
}

/// A child ray of the tree and what it is worth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Secondary<F> {
    /// The ray, started off the surface (see [`crate::spawn`]).
    pub ray: Ray,
    /// The factor k its light is multiplied by (kr for a mirror; Fresnel-weighted in a6).
    pub weight: Rgb,
    /// What the stage carries along rays (a7: the ray's footprint; `()` before).
    pub footprint: F,
}

/// The children a hit spawns: at most one reflected and one refracted ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scattering<F> {
    /// The mirror ray (counted in `rays_reflect`).
    pub reflection: Option<Secondary<F>>,
    /// The refracted ray (counted in `rays_refract`; a6 on).
    pub refraction: Option<Secondary<F>>,
}

impl<F> Scattering<F> {
    /// No children.
    pub const NONE: Self = Self { reflection: None, refraction: None };
}

/// What a stage's surfaces do to light: the plug point of the Whitted recursion.
/// a5 implements it with mirrors ([`crate::mirror::Mirrors`]), a6 with glass, a7
/// with textures on top of a6's glass.
pub trait Optics: Sync {
    /// What travels with each ray besides its weight (a7: a ray differential).
    type Footprint: Copy;

    /// The footprint of a camera ray.
    fn camera_footprint(&self, ray: &Ray) -> Self::Footprint;

    /// The surface at `hit`, reached along `ray`.
    fn surface(&self, scene: &Scene, ray: &Ray, hit: &Hit, footprint: &Self::Footprint) -> Shading;

    /// Vis of one light point seen from `hit`, as a colour (a5: 0 or 1; a6: dimmed
    /// by the glass the shadow ray crosses). The shadow ray is counted by the caller.
    fn transmittance<A: Aggregate>(
        &self,
        world: &World<'_, A>,
        hit: &Hit,
        light: &LightPoint,
        stats: &mut RayStats,
    ) -> Rgb;

    /// The children of a hit. `haines`: spawn what Haines' rules spawn even where the
    /// weight is zero (a reflection ray off every transmitter).
    fn scatter(
        &self,
        scene: &Scene,
        shading: &Shading,
        ray: &Ray,
        hit: &Hit,
        footprint: &Self::Footprint,
        haines: bool,
    ) -> Scattering<Self::Footprint>;

    /// The factor a ray's light picks up on its way from the surface it hit back to
    /// where it started (a6: Beer's law inside a medium; 1 before).
    fn along(&self, scene: &Scene, ray: &Ray, hit: &Hit) -> Rgb;
}

/// The Whitted integrator of a stage: its [`Optics`] inside the ray tree's limits.
#[derive(Clone, Copy, Debug)]
pub struct Whitted<O> {
    /// How deep the tree grows.
    pub tree: RayTree,
    /// What surfaces do.
    pub optics: O,
}

/// Where a ray is in the tree.
#[derive(Clone, Copy, Debug)]
struct Node<F> {
    depth: u32,
    /// The product of the factors from the camera down to this ray.
    weight: Rgb,
    footprint: F,
}

impl<A: Aggregate, O: Optics> Integrator<A> for Whitted<O> {
    #[inline]
    fn shade(&self, ray: &Ray, hit: Option<&Hit>, depth: u32, world: &World<'_, A>, stats: &mut RayStats) -> Rgb {
        // A camera inside a medium sees through it (a6: Beer's law) like any ray.
        let along = hit.map_or(Rgb::ONE, |h| self.optics.along(world.scene, ray, h));
        let node = Node { depth, weight: along, footprint: self.optics.camera_footprint(ray) };
        along * self.radiance(ray, hit, &node, world, stats)
    }
}

impl<O: Optics> Whitted<O> {
    /// The light arriving along `ray`, whose closest hit is `hit`, saturated at
    /// `f32::MAX` ([`common::color::saturate`]) so that a zero weight above never
    /// meets an infinity.
    fn radiance<A: Aggregate>(
        &self,
        ray: &Ray,
        hit: Option<&Hit>,
        node: &Node<O::Footprint>,
        world: &World<'_, A>,
        stats: &mut RayStats,
    ) -> Rgb {
        // assignment: begin the Whitted recursion: local colour plus the traced children
        let Some(hit) = hit else { return world.scene.background };
        let shading = self.optics.surface(world.scene, ray, hit, &node.footprint);
        let mut color = saturate(self.local(&shading, ray, hit, node.depth, world, stats));
        if !self.tree.spawns_at(node.depth) {
            return color;
        }
        let children = self.optics.scatter(world.scene, &shading, ray, hit, &node.footprint, self.tree.haines);
        let traced = |c: &Secondary<O::Footprint>| self.tree.traces(node.weight * c.weight);
        if let Some(child) = children.reflection.filter(traced) {
            stats.rays_reflect += 1;
            color += self.child(&child, node, world, stats);
        }
        if let Some(child) = children.refraction.filter(traced) {
            stats.rays_refract += 1;
            color += self.child(&child, node, world, stats);
        }
        saturate(color)
        // assignment: end
    }

    /// k ⊙ (what the child ray brings back, times what it picks up on the way).
    fn child<A: Aggregate>(
        &self,
        child: &Secondary<O::Footprint>,
        parent: &Node<O::Footprint>,
        world: &World<'_, A>,
        stats: &mut RayStats,
    ) -> Rgb {
        let hit = world.intersect(&child.ray, stats);
        let along = hit.as_ref().map_or(Rgb::ONE, |h| self.optics.along(world.scene, &child.ray, h));
        let factor = child.weight * along;
        let node = Node { depth: parent.depth + 1, weight: parent.weight * factor, footprint: child.footprint };
        factor * self.radiance(&child.ray, hit.as_ref(), &node, world, stats)
    }

    /// Ambient plus every light sample's direct term, each times its shadow ray's Vis.
    fn local<A: Aggregate>(
        &self,
        shading: &Shading,
        ray: &Ray,
        hit: &Hit,
        depth: u32,
        world: &World<'_, A>,
        stats: &mut RayStats,
    ) -> Rgb {
        // assignment: begin ambient plus each light sample's direct term times its shadow ray's visibility
        let scene = world.scene;
        let mut color = phong::ambient(scene, &shading.phong);
        if scene.lights.is_empty() {
            return color;
        }
        let wo = -ray.dir.normalize();
        let seed = || light_samples::shading_seed(ray, depth);
        for (i, light) in scene.lights.iter().enumerate() {
            light_samples::for_each(light, i as u32, hit.point, seed, |point| {
                let Some(term) = phong::direct(&shading.phong, shading.normal, wo, &point.sample) else { return };
                // A term that is zero needs no shadow ray, but Haines counts one anyway.
                if term == Rgb::ZERO && !self.tree.haines {
                    return;
                }
                stats.rays_shadow += 1;
                color += self.optics.transmittance(world, hit, point, stats) * term;
            });
        }
        color
        // assignment: end
    }
}
