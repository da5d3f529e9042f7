//! The course's Phong model (DESIGN §5), the local shading every later stage builds on.
//!
//! For a hit at P with unit shading normal N facing the viewer, V = −D (towards the
//! eye), and each light i seen along unit L_i with factor E_i:
//!
//! ```text
//! local = ka·Ia⊙C + Σ_i Vis_i · E_i ⊙ ( kd·C·max(0, N·L_i) + ks·Cs·max(0, R_i·V)^n )
//! R_i = 2(N·L_i)N − L_i        (L_i mirrored about N)
//! ```
//!
//! The specular term is 0 where N·L_i ≤ 0 (a light behind the surface gives no
//! highlight). In a2 every light is visible (Vis_i = 1); a5 supplies shadow rays.

use common::color::Rgb;
use common::math::Vec3;
use common::ray::{Hit, Ray};
use common::render::{Aggregate, Integrator, World};
use common::scene::Scene;
use common::stats::RayStats;

use crate::light::{self, LightSample};

/// The local colour at `hit` seen from direction `wo` (unit, from the surface towards
/// the viewer). `visibility` gives Vis_i for a light (and its sample): a colour, so a
/// later stage can dim light through glass; a2 passes `|_, _| Rgb::ONE`.
pub fn local<V: FnMut(usize, &LightSample) -> Rgb>(scene: &Scene, hit: &Hit, wo: Vec3, mut visibility: V) -> Rgb {
    let m = &scene.materials[hit.material as usize];
    let n = hit.shading_normal;
    let mut c = m.ka * scene.ambient * m.color;
    for (i, l) in scene.lights.iter().enumerate() {
        let Some(s) = light::sample(l, hit.point) else { continue };
        let n_dot_l = n.dot(s.direction);
        if n_dot_l <= 0.0 {
            continue;
        }
        let diffuse = m.kd * n_dot_l * m.color;
        let r = 2.0 * n_dot_l * n - s.direction;
        let specular = m.ks * r.dot(wo).max(0.0).powf(m.shininess) * m.specular_color;
        let contribution = s.irradiance * (diffuse + specular);
        if contribution != Rgb::ZERO {
            c += visibility(i, &s) * contribution;
        }
    }
    c
}

/// Assignment 2's integrator: Phong shading with every light visible; background B
/// on a miss.
#[derive(Clone, Copy, Debug, Default)]
pub struct Phong;

impl<A: Aggregate> Integrator<A> for Phong {
    #[inline]
    fn shade(&self, ray: &Ray, hit: Option<&Hit>, _depth: u32, world: &World<'_, A>, _stats: &mut RayStats) -> Rgb {
        match hit {
            Some(h) => local(world.scene, h, -ray.dir.normalize(), |_, _| Rgb::ONE),
            None => world.scene.background,
        }
    }
}
