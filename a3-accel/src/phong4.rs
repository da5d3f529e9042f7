//! a2's Phong integrator, four camera rays at a time: what the frame loop of a BVH
//! render spends outside the traversal is mostly the shading of its hits, and one
//! hit's Phong is a chain of divisions, square roots and a power, each waiting on the
//! one before (about 200 cycles on Zen 3). Four hits in the four lanes of a `Vec4`
//! go through the chain together.
//!
//! Bit for bit [`Phong`]: every lane performs the operations of `phong::local`,
//! `light::sample` and `phong::direct`, in their order (IEEE arithmetic and square
//! roots are correctly rounded in a lane as in a scalar register), and what is not
//! lane arithmetic (the power, f32's `max`) is done lane by lane with the same calls.
//! Nothing here is a formula of its own: read a2's `phong.rs` and `light.rs` for them.
//! `tests::four_hits_shade_as_one_at_a_time` holds the two to the bit.

use a2_shading::phong::{Coefficients, Phong};
use common::color::Rgb;
use common::glam::BVec4A;
use common::math::{Vec3, Vec4};
use common::ray::{Hit, Ray};
use common::render::{Aggregate, Integrator, World};
use common::scene::{Light, Scene};
use common::stats::RayStats;

/// [`Phong`], with camera rays shaded four at a time ([`Integrator::shade4`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Phong4;

impl<A: Aggregate> Integrator<A> for Phong4 {
    #[inline]
    fn shade(&self, ray: &Ray, hit: Option<&Hit>, depth: u32, world: &World<'_, A>, stats: &mut RayStats) -> Rgb {
        Phong.shade(ray, hit, depth, world, stats)
    }

    const SHADES_FOUR: bool = true;

    // Inlined into the frame loop: most groups of four miss, and the colours stay in
    // registers.
    #[inline(always)]
    fn shade4(&self, rays: [&Ray; 4], hits: [Option<&Hit>; 4], world: &World<'_, A>, stats: &mut RayStats) -> [Rgb; 4] {
        // One hit or none: nothing to overlap.
        let Some(first) = hits.iter().flatten().next() else { return [world.scene.background; 4] };
        if hits.iter().flatten().count() < 2 {
            return std::array::from_fn(|i| Phong.shade(rays[i], hits[i], 0, world, stats));
        }
        // A miss's lane computes the first hit again, and is then given the background.
        let lanes = each(hits, |h| h.unwrap_or(first));
        // Three whole registers back (an array of four colours would be stored in
        // pieces that a colour's load straddles: a failed store forward).
        let colours = local4(world.scene, each(rays, |r| r.dir), lanes);
        std::array::from_fn(|i| if hits[i].is_some() { colours.lane(i) } else { world.scene.background })
    }
}

/// `[f(a₀), f(a₁), f(a₂), f(a₃)]`, inlined (`<[T; 4]>::map` was left out of line).
#[inline(always)]
fn each<T: Copy, U>(a: [T; 4], f: impl Fn(T) -> U) -> [U; 4] {
    [f(a[0]), f(a[1]), f(a[2]), f(a[3])]
}

/// Three coordinates of four points or vectors, one `Vec4` each.
#[derive(Clone, Copy)]
struct Lanes3 {
    x: Vec4,
    y: Vec4,
    z: Vec4,
}

impl Lanes3 {
    #[inline(always)]
    fn gather(v: [Vec3; 4]) -> Self {
        Self {
            x: Vec4::new(v[0].x, v[1].x, v[2].x, v[3].x),
            y: Vec4::new(v[0].y, v[1].y, v[2].y, v[3].y),
            z: Vec4::new(v[0].z, v[1].z, v[2].z, v[3].z),
        }
    }

    #[inline(always)]
    fn splat(v: Vec3) -> Self {
        Self { x: Vec4::splat(v.x), y: Vec4::splat(v.y), z: Vec4::splat(v.z) }
    }

    /// `Vec3::dot`: (x·x' + y·y') + z·z'.
    #[inline(always)]
    fn dot(self, o: Self) -> Vec4 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    #[inline(always)]
    fn map(self, f: impl Fn(Vec4) -> Vec4) -> Self {
        Self { x: f(self.x), y: f(self.y), z: f(self.z) }
    }

    #[inline(always)]
    fn zip(self, o: Self, f: impl Fn(Vec4, Vec4) -> Vec4) -> Self {
        Self { x: f(self.x, o.x), y: f(self.y, o.y), z: f(self.z, o.z) }
    }

    #[inline(always)]
    fn lane(self, i: usize) -> Vec3 {
        Vec3::new(self.x[i], self.y[i], self.z[i])
    }
}

/// `light::LightSample` in four lanes, with the lanes it exists in.
struct LightSamples {
    direction: Lanes3,
    irradiance: Lanes3,
    exists: BVec4A,
}

/// `phong::local(scene, hit_i, −dir_i.normalize(), |_, _| Rgb::ONE)` for four hits.
fn local4(scene: &Scene, dirs: [Vec3; 4], hits: [&Hit; 4]) -> Lanes3 {
    // `Phong::shade`'s wo = −D.normalize(): D·(1/|D|), negated.
    let d = Lanes3::gather(dirs);
    let recip_length = Vec4::ONE / d.dot(d).sqrt();
    let wo = d.map(|c| -(c * recip_length));
    let c = each(hits, |h| Coefficients::of(&scene.materials[h.material as usize]));
    let lanes = |f: fn(&Coefficients) -> f32| Vec4::new(f(&c[0]), f(&c[1]), f(&c[2]), f(&c[3]));
    let (ka, kd, ks) = (lanes(|c| c.ka), lanes(|c| c.kd), lanes(|c| c.ks));
    let colour = Lanes3::gather(each(c, |c| c.color));
    let specular_colour = Lanes3::gather(each(c, |c| c.specular_color));
    let p = Lanes3::gather(each(hits, |h| h.point));
    let n = Lanes3::gather(each(hits, |h| h.shading_normal));
    // `phong::ambient`: (ka·Ia)⊙C.
    let mut sum = Lanes3::splat(scene.ambient).map(|a| ka * a).zip(colour, |a, c| a * c);
    for light in &scene.lights {
        let s = sample4(light, p);
        // `phong::direct`, where the sample exists and N·L ≤ 0 is false.
        let n_dot_l = n.dot(s.direction);
        let lit = s.exists & !n_dot_l.cmple(Vec4::ZERO);
        let diffuse = colour.map(|c| kd * n_dot_l * c);
        let r = n.map(|n| 2.0 * n_dot_l * n).zip(s.direction, |a, l| a - l);
        let r_dot_v = r.dot(wo);
        let mut power = Vec4::ZERO;
        for i in 0..4 {
            if lit.test(i) && c[i].ks != 0.0 {
                power[i] = r_dot_v[i].max(0.0).powf(c[i].shininess);
            }
        }
        let no_highlight = ks.cmpeq(Vec4::ZERO);
        let specular = specular_colour.map(|sc| Vec4::select(no_highlight, Vec4::ZERO, ks * power * sc));
        let term = s.irradiance.zip(diffuse.zip(specular, |d, sp| d + sp), |e, t| e * t);
        // `Some(term) if term != Rgb::ZERO`: added where some channel is not 0 (NaN included).
        let nonzero = term.x.cmpne(Vec4::ZERO) | term.y.cmpne(Vec4::ZERO) | term.z.cmpne(Vec4::ZERO);
        let add = lit & nonzero;
        sum = sum.zip(term, |s, t| Vec4::select(add, s + t, s));
    }
    sum
}

/// `light::sample(light, p_i)` for four points.
fn sample4(light: &Light, p: Lanes3) -> LightSamples {
    match *light {
        Light::Directional { direction, color } => LightSamples {
            direction: Lanes3::splat(-direction),
            irradiance: Lanes3::splat(color),
            exists: BVec4A::splat(true),
        },
        Light::Point { position, color, attenuation } => point4(position, color, attenuation, p),
        Light::Area { shape, color, attenuation, .. } => point4(shape.center(), color, attenuation, p),
        Light::Spot { position, direction, cone_angle, falloff, color, attenuation } => {
            let mut s = point4(position, color, attenuation, p);
            let cos_phi = Lanes3::splat(direction).dot(s.direction.map(|c| -c));
            let cone = Vec4::splat(cone_angle.cos());
            s.exists &= !(cos_phi.cmplt(cone) | cos_phi.cmple(Vec4::ZERO));
            let mut fade = Vec4::ONE;
            for i in 0..4 {
                if s.exists.test(i) {
                    fade[i] = cos_phi[i].powf(falloff);
                }
            }
            s.irradiance = s.irradiance.map(|e| e * fade);
            s
        }
    }
}

/// `light::point(position, color, attenuation, p_i)` for four points: the direction
/// from the vector scaled by its largest coordinate m, the distance m·|scaled|.
fn point4(position: Vec3, color: Rgb, attenuation: Vec3, p: Lanes3) -> LightSamples {
    let to_light = Lanes3::splat(position).zip(p, |l, p| l - p);
    // `max_element`: max(max(x, y), z), with glam's max(a, b) = if a > b { a } else { b }.
    let max = |a: Vec4, b: Vec4| Vec4::select(a.cmpgt(b), a, b);
    let m = max(max(to_light.x.abs(), to_light.y.abs()), to_light.z.abs());
    // Not NaN, not ≤ 0, not ∞.
    let exists = m.cmpgt(Vec4::ZERO) & m.cmplt(Vec4::INFINITY);
    let scaled = to_light.map(|c| c / m);
    let length = scaled.dot(scaled).sqrt();
    let distance = m * length;
    let term = |c: f32, d: Vec4| if c == 0.0 { Vec4::ZERO } else { c * d };
    let falloff = attenuation.x + term(attenuation.y, distance) + term(attenuation.z, distance * distance);
    LightSamples {
        direction: scaled.map(|c| c / length),
        irradiance: Lanes3::splat(color).map(|c| c / falloff),
        exists,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;
    use common::scene::{AreaShape, Material};

    /// Four hits shaded together give each the bits `Phong` gives it alone, over
    /// random points, normals, view directions, materials (with and without a
    /// highlight, integer and fractional exponents) and every kind of light
    /// (attenuated or not, behind the surface, on the point, spot cones), with NaN
    /// and infinite coordinates and zero vectors among them, and misses in between.
    #[test]
    fn four_hits_shade_as_one_at_a_time() {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let v = |rng: &mut Rng, scale: f32| rng.vec(scale);
        let mut bits_checked = 0;
        let mut scene = common::scene::default_scene(&mut Vec::new()).unwrap();
        for round in 0..3000 {
            scene.ambient = Rgb::new(0.2, 0.1, 0.3) * (round % 3) as f32;
            scene.background = Rgb::new(0.1, 0.2, 0.3);
            scene.materials = (0..3)
                .map(|k| Material {
                    color: v(&mut rng, 2.0).abs(),
                    ka: rng.unit(),
                    kd: rng.unit(),
                    ks: if k == 0 { 0.0 } else { rng.unit() },
                    specular_color: v(&mut rng, 2.0).abs(),
                    shininess: if k == 1 { (1 + round % 40) as f32 } else { 100.0 * rng.unit() },
                    ..Material::default()
                })
                .collect();
            let attenuation =
                [Vec3::X, Vec3::new(1.0, 0.5, 0.0), Vec3::new(0.5, 0.0, 0.25), Vec3::new(0.0, 1.0, 1.0)][round % 4];
            let position = v(&mut rng, 4.0);
            scene.lights = vec![
                Light::Point { position, color: Rgb::new(1.0, 0.8, 0.6), attenuation },
                Light::Directional { direction: v(&mut rng, 1.0).normalize(), color: Rgb::splat(0.7) },
                Light::Spot {
                    position: v(&mut rng, 4.0),
                    direction: v(&mut rng, 1.0).normalize(),
                    cone_angle: 0.3 + rng.unit(),
                    falloff: [0.0, 1.5, 8.0][round % 3],
                    color: Rgb::ONE,
                    attenuation,
                },
                Light::Area {
                    shape: AreaShape::Sphere { center: v(&mut rng, 4.0), radius: 0.5 },
                    color: Rgb::splat(0.5),
                    attenuation,
                    samples: 1,
                },
            ];
            let hits: [Hit; 4] = std::array::from_fn(|i| {
                let mut point = v(&mut rng, 4.0);
                match (round + i) % 29 {
                    0 => point = position,   // the point light on the point
                    1 => point.y = f32::NAN, // a broken hit
                    2 => point.x = f32::INFINITY,
                    _ => {}
                }
                Hit {
                    t: 1.0,
                    point,
                    point_error: Vec3::ZERO,
                    geometric_normal: Vec3::Z,
                    shading_normal: if (round + i) % 31 == 0 { Vec3::ZERO } else { v(&mut rng, 1.0).normalize() },
                    front_face: true,
                    uv: common::math::Vec2::ZERO,
                    object: 0,
                    primitive: 0,
                    material: ((round + i) % 3) as u32,
                }
            });
            let rays: [Ray; 4] = std::array::from_fn(|i| Ray::new(Vec3::ZERO, v(&mut rng, 1.0 + i as f32)));
            let miss = round % 5; // 0..=3 misses that lane, 4 misses none
            let hit_refs: [Option<&Hit>; 4] = std::array::from_fn(|i| (i != miss).then_some(&hits[i]));
            let world = World { scene: &scene, aggregate: a1_casting::brute_force::BruteForce::new(&scene) };
            let mut stats = RayStats::default();
            let four = Phong4.shade4(rays.each_ref(), hit_refs, &world, &mut stats);
            for i in 0..4 {
                let one = Phong.shade(&rays[i], hit_refs[i], 0, &world, &mut stats);
                let bits = |c: Rgb| c.to_array().map(f32::to_bits);
                assert_eq!(bits(four[i]), bits(one), "round {round}, lane {i}: {:?} against {:?}", four[i], one);
                bits_checked += 1;
            }
            assert_eq!(stats, RayStats::default(), "Phong traces no rays");
        }
        assert_eq!(bits_checked, 12_000);
    }
}
