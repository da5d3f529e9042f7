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
//! The two parts are separate functions, [`ambient`] and [`direct`] (one light
//! sample's term), so that a later stage can sum the lights its own way (a5: many
//! samples per area light, each with its shadow ray).

use common::color::Rgb;
use common::math::Vec3;
use common::ray::{Hit, Ray};
use common::render::{Aggregate, Integrator, World};
use common::scene::{Material, Scene};
use common::stats::RayStats;

use crate::light::{self, LightSample};

/// The coefficients of the Phong model at one surface point: a material's, or (a7)
/// with some of them read from textures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// Surface colour C.
    pub color: Rgb,
    /// Ambient coefficient ka.
    pub ka: f32,
    /// Diffuse coefficient kd.
    pub kd: f32,
    /// Specular coefficient ks.
    pub ks: f32,
    /// Specular colour Cs.
    pub specular_color: Rgb,
    /// Phong exponent n.
    pub shininess: f32,
}

impl Coefficients {
    /// The material's own coefficients.
    #[inline]
    #[must_use]
    pub fn of(m: &Material) -> Self {
        Self { color: m.color, ka: m.ka, kd: m.kd, ks: m.ks, specular_color: m.specular_color, shininess: m.shininess }
    }
}

/// The ambient term ka·Ia⊙C (never shadowed).
#[inline]
#[must_use]
pub fn ambient(scene: &Scene, c: &Coefficients) -> Rgb {
    // assignment: begin the ambient term ka·Ia⊙C
    c.ka * scene.ambient * c.color
    // assignment: end
}

/// One light sample's term E ⊙ (kd·C·(N·L) + ks·Cs·max(0, R·V)^n) at a point with unit
/// shading normal `n` seen from `wo` (unit, towards the viewer); `None` where
/// N·L ≤ 0: the light is behind the surface, and (a5) no shadow ray is cast.
#[inline]
#[must_use]
pub fn direct(c: &Coefficients, n: Vec3, wo: Vec3, s: &LightSample) -> Option<Rgb> {
    // assignment: begin one light's diffuse and specular Phong term
    let n_dot_l = n.dot(s.direction);
    if n_dot_l <= 0.0 {
        return None;
    }
    let diffuse = c.kd * n_dot_l * c.color;
    // Without a highlight (ks = 0, the default material) the power is not taken: it
    // costs more than the rest of the term.
    let specular = if c.ks == 0.0 {
        Rgb::ZERO
    } else {
        let r = 2.0 * n_dot_l * n - s.direction;
        c.ks * r.dot(wo).max(0.0).powf(c.shininess) * c.specular_color
    };
    Some(s.irradiance * (diffuse + specular))
    // assignment: end
}

/// The local colour at `hit` seen from direction `wo` (unit, from the surface towards
/// the viewer), one sample per light. `visibility` gives Vis_i for a light (and its
/// sample): a colour, so a later stage can dim light through glass; a2 passes
/// `|_, _| Rgb::ONE`. It is not asked where a light's term is zero.
pub fn local<V: FnMut(usize, &LightSample) -> Rgb>(scene: &Scene, hit: &Hit, wo: Vec3, mut visibility: V) -> Rgb {
    let c = Coefficients::of(&scene.materials[hit.material as usize]);
    let mut sum = ambient(scene, &c);
    for (i, l) in scene.lights.iter().enumerate() {
        let Some(s) = light::sample(l, hit.point) else { continue };
        match direct(&c, hit.shading_normal, wo, &s) {
            Some(term) if term != Rgb::ZERO => sum += visibility(i, &s) * term,
            _ => {}
        }
    }
    sum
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A material without a highlight skips the power, and its term is still the whole
    /// formula's bit for bit: there ks·Cs·max(0, R·V)^n is +0, which adds nothing.
    #[test]
    fn without_a_highlight_the_term_is_the_whole_formula_bit_for_bit() {
        let c = Coefficients {
            color: Rgb::new(0.9, 0.5, 0.2),
            ka: 0.1,
            kd: 0.7,
            ks: 0.0,
            specular_color: Rgb::new(1.0, 0.8, 0.6),
            shininess: 20.0,
        };
        let unit = |i: u32, f: f32| {
            let (a, b) = (i as f32 * f, i as f32 * f * 0.37);
            Vec3::new(a.cos() * b.sin(), a.sin() * b.sin(), b.cos()).normalize()
        };
        let mut lit = 0;
        for i in 0..2000 {
            let (n, wo, l) = (unit(i, 0.61), unit(i, 1.37), unit(i, 2.91));
            let s = LightSample { direction: l, distance: 1.0, irradiance: Rgb::new(0.7, 1.3, 2.0) };
            let n_dot_l = n.dot(l);
            let whole = (n_dot_l > 0.0).then(|| {
                let r = 2.0 * n_dot_l * n - l;
                s.irradiance
                    * (c.kd * n_dot_l * c.color + c.ks * r.dot(wo).max(0.0).powf(c.shininess) * c.specular_color)
            });
            let bits = |x: Option<Rgb>| x.map(|x| x.to_array().map(f32::to_bits));
            assert_eq!(bits(direct(&c, n, wo, &s)), bits(whole), "{n:?} {wo:?} {l:?}");
            lit += usize::from(whole.is_some());
        }
        assert!(lit > 500, "{lit} of the 2000 lights are in front of the surface");
    }
}
