//! The point lights a shading point sees: one for a point, spot or directional
//! light, n × n for an area light (soft shadows).
//!
//! # Area lights (whitted.md §5, option (b))
//!
//! An area light with `samples = n` is n² point lights spread over its shape, each
//! carrying 1/n² of its colour, with its own direction L, attenuation, highlight and
//! shadow ray:
//!
//! ```text
//! E_ab = (colour / n²) / (c0 + c1·d_ab + c2·d_ab²),    a, b = 0 … n−1
//! point_ab = shape(u, v),   u = (a + ξ₁)/n,  v = (b + ξ₂)/n      (stratified, jittered)
//! ```
//!
//! so as the light shrinks to a point its image becomes the point light's, and a
//! fraction of the samples in shadow is a fraction of the light in shadow (the
//! penumbra). `samples = 1` is the centre itself, unjittered: exactly the point light.
//!
//! `shape(u, v)` is `corner + u·edge1 + v·edge2` on a rectangle; on a disk, Shirley's
//! concentric map of (u, v) (strata stay strata, of equal area); a sphere is seen
//! from each point as its silhouette disk (through the centre, facing the point).
//!
//! # Where the jitter comes from (DESIGN §6)
//!
//! ξ₁, ξ₂ are a hash of (the shading point's seed, light, light sample): the seed
//! is [`shading_seed`], a hash of the ray that arrived at the point and its depth.
//! That ray is a pure function of the camera sample (pixel, sample index, lens) and of
//! the path above it, so the jitter is too: the image is the same for any thread
//! count and any order of work, and a4's shared adaptive corners stay pure functions
//! of their image-plane point.

use a2_shading::light::{self, LightSample};
use a4_antialias::hash::{hash, hash_all, unit_float};
use common::camera::concentric_disc;
use common::math::{Vec2, Vec3};
use common::ray::Ray;
use common::scene::{AreaShape, Light};

/// One point light as a shading point sees it: a2's [`LightSample`], and where the
/// light is (`None` for a directional light: infinitely far along −L).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightPoint {
    /// Direction, distance and E.
    pub sample: LightSample,
    /// The light's position, for the shadow ray's far end.
    pub position: Option<Vec3>,
}

/// The seed of every random number drawn at one shading point: a hash of the bits of
/// the `ray` that arrived there and of its `depth` in the ray tree.
///
/// Never inlined: inlined, the compiler hoists the hash out of the light loop and
/// computes it at every shading point, area lights or not (a hash of seven words
/// a hit: 2.5 % of a5's render on the point-lit bunny). A call is
/// made only where [`for_each`] asks for the seed.
#[inline(never)]
#[must_use]
pub fn shading_seed(ray: &Ray, depth: u32) -> u32 {
    let (o, d) = (ray.origin, ray.dir);
    hash_all(&[o.x.to_bits(), o.y.to_bits(), o.z.to_bits(), d.x.to_bits(), d.y.to_bits(), d.z.to_bits(), depth])
}

/// Calls `f` with every point light of `light` (index `index` in the scene) seen
/// from `p`, jittered from `seed()` ([`shading_seed`]; asked for only by area lights,
/// so that a scene without them never hashes). Points from which a light has no
/// direction (it sits on `p`, or `p` is outside a spot's cone) are skipped.
#[inline]
pub fn for_each<S: Fn() -> u32, F: FnMut(&LightPoint)>(light: &Light, index: u32, p: Vec3, seed: S, mut f: F) {
    match *light {
        Light::Area { shape, color, attenuation, samples } if samples > 1 => {
            let (n, seed) = (samples, seed());
            let share = color / (n * n) as f32;
            for a in 0..n {
                for b in 0..n {
                    let h = hash_all(&[seed, index, a * n + b]);
                    let uv = (Vec2::new(a as f32, b as f32) + Vec2::new(unit_float(h), unit_float(hash(h)))) / n as f32;
                    let position = point_on(&shape, uv, p);
                    if let Some(sample) = light::point(position, share, attenuation, p) {
                        f(&LightPoint { sample, position: Some(position) });
                    }
                }
            }
        }
        Light::Directional { .. } => {
            if let Some(sample) = light::sample(light, p) {
                f(&LightPoint { sample, position: None });
            }
        }
        Light::Point { position, .. } | Light::Spot { position, .. } => {
            if let Some(sample) = light::sample(light, p) {
                f(&LightPoint { sample, position: Some(position) });
            }
        }
        // One sample: the centre, as a point light (what a2 does with every area light).
        Light::Area { shape, .. } => {
            if let Some(sample) = light::sample(light, p) {
                f(&LightPoint { sample, position: Some(shape.center()) });
            }
        }
    }
}

/// The point of `shape` at (u, v) ∈ [0, 1)², for a light seen from `p`.
#[must_use]
pub fn point_on(shape: &AreaShape, uv: Vec2, p: Vec3) -> Vec3 {
    match *shape {
        AreaShape::Rectangle { corner, edge1, edge2 } => corner + uv.x * edge1 + uv.y * edge2,
        AreaShape::Disk { center, normal, radius } => on_disk(center, normal, radius, uv),
        AreaShape::Sphere { center, radius } => {
            // The silhouette disk faces p; from the centre itself any disk will do.
            let facing = (p - center).try_normalize().unwrap_or(Vec3::Z);
            on_disk(center, facing, radius, uv)
        }
    }
}

fn on_disk(center: Vec3, normal: Vec3, radius: f32, uv: Vec2) -> Vec3 {
    let (t1, t2) = normal.any_orthonormal_pair();
    let d = concentric_disc(uv);
    center + radius * (d.x * t1 + d.y * t2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use common::color::Rgb;

    fn rectangle(samples: u32) -> Light {
        Light::Area {
            shape: AreaShape::Rectangle {
                corner: Vec3::new(-1.0, 4.0, -1.0),
                edge1: Vec3::new(2.0, 0.0, 0.0),
                edge2: Vec3::new(0.0, 0.0, 2.0),
            },
            color: Rgb::splat(2.0),
            attenuation: Vec3::X,
            samples,
        }
    }

    #[test]
    fn samples_stay_in_their_strata_and_share_the_colour() {
        let mut points = Vec::new();
        for_each(&rectangle(4), 0, Vec3::ZERO, || 7, |s| points.push(*s));
        assert_eq!(points.len(), 16);
        for (i, s) in points.iter().enumerate() {
            let q = s.position.unwrap();
            let (a, b) = ((i / 4) as f32, (i % 4) as f32);
            // Cell (a, b) spans x ∈ [−1 + a/2, −1 + (a+1)/2), z likewise.
            assert!(q.x >= -1.0 + a * 0.5 && q.x < -1.0 + (a + 1.0) * 0.5, "{q}");
            assert!(q.z >= -1.0 + b * 0.5 && q.z < -1.0 + (b + 1.0) * 0.5, "{q}");
            assert_eq!(q.y, 4.0);
            assert_eq!(s.sample.irradiance, Rgb::splat(2.0 / 16.0));
        }
        // Another seed, other jitter.
        let mut other = Vec::new();
        for_each(&rectangle(4), 0, Vec3::ZERO, || 8, |s| other.push(s.position.unwrap()));
        assert_ne!(other, points.iter().map(|s| s.position.unwrap()).collect::<Vec<_>>());
    }

    #[test]
    fn one_sample_is_the_point_light_at_the_centre() {
        let mut points = Vec::new();
        for_each(&rectangle(1), 0, Vec3::new(0.3, 0.0, 0.2), || 7, |s| points.push(*s));
        let point = Light::Point { position: Vec3::new(0.0, 4.0, 0.0), color: Rgb::splat(2.0), attenuation: Vec3::X };
        assert_eq!(points.len(), 1);
        assert_eq!(points[0].sample, light::sample(&point, Vec3::new(0.3, 0.0, 0.2)).unwrap());
        assert_eq!(points[0].position, Some(Vec3::new(0.0, 4.0, 0.0)));
    }

    #[test]
    fn disk_and_sphere_samples_lie_on_their_shapes() {
        let normal = Vec3::new(1.0, 2.0, 3.0).normalize();
        let disk = AreaShape::Disk { center: Vec3::ONE, normal, radius: 0.5 };
        let sphere = AreaShape::Sphere { center: Vec3::ONE, radius: 0.5 };
        let p = Vec3::new(5.0, 0.0, 0.0);
        for i in 0..100 {
            let uv = Vec2::new(unit_float(hash(i)), unit_float(hash(i + 1000)));
            let q = point_on(&disk, uv, p) - Vec3::ONE;
            assert!(q.dot(normal).abs() < 1e-6 && q.length() <= 0.5 + 1e-6);
            let q = point_on(&sphere, uv, p) - Vec3::ONE;
            assert!(q.dot((p - Vec3::ONE).normalize()).abs() < 1e-6 && q.length() <= 0.5 + 1e-6);
        }
    }
}
