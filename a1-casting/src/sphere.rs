//! Ray/sphere intersection, free of catastrophic cancellation.
//!
//! # The slides' algebra
//!
//! A point P is on the sphere of centre c and radius r when |P − c|² = r². Put in
//! the ray P(t) = o + t·d and write f = o − c:
//!
//! ```text
//! (d·d) t² + 2 (f·d) t + (f·f − r²) = 0      i.e.  a t² + b t + c' = 0
//! t = (−b ± √(b² − 4ac')) / 2a
//! ```
//!
//! Taken literally this loses precision twice ([`intersect_naive`] is that version,
//! kept as the teaching baseline):
//! * `b² − 4ac'` subtracts two huge, nearly equal numbers when the sphere is small
//!   and far away (D/R = 1000 already costs ~4000 ulps; at 10⁴ rays miss);
//! * `−b ± √Δ` cancels for the root near 0 when the ray starts near the surface.
//!
//! # The robust form (Ray Tracing Gems, ch. 7)
//!
//! The discriminant is rewritten with l = f − ((f·d)/(d·d))·d, the vector from the
//! centre to the point of the ray line closest to it (|l| ≤ r for a hit):
//!
//! ```text
//! b² − 4ac' = 4a (r² − |l|²)
//! ```
//!
//! so the subtraction happens at the scale of r, not of |f|. The roots use the
//! stable pair q = −(b/2 + sign(b)·√(a·Δ')), t₀ = c'/q, t₁ = q/a, which never
//! subtracts nearly equal numbers.
//!
//! # Clear misses first
//!
//! l needs a division, and the hit-or-miss branch waits for it: in a loop over many
//! spheres (brute force) a mispredicted branch then costs the division's latency
//! too, which made the robust frame 3.5× slower than the naive one with the same
//! instruction count. So the slides' discriminant Δ' = (b/2)² − a·c', which needs no
//! division, first rejects the rays that clearly miss: those with
//! Δ' < −2⁻¹⁰·a·(f·f + r²). Its rounding error, and the robust form's, are a few ulps
//! of a·(f·f + r²), some 2¹⁰ times smaller than that margin, so a ray this rejects
//! is one the robust form rejects too: the results are unchanged, bit for bit;
//! rays near the silhouette (and NaN or infinite ones) go on to the robust form.
//! "A few ulps" needs normal numbers: a subnormal product's error is absolute
//! (2⁻¹⁴⁹), not relative. So the early-out is skipped unless a and f·f + r² are
//! both at least 2⁻⁶⁰ (then the margin is at least 2⁻¹³⁰, far above 2⁻¹⁴⁹); below
//! that — a direction shrunk by a transform of scale 10¹⁸, a sphere of radius
//! 10⁻¹⁸ around the origin — only the robust form decides.

use common::math::{Vec2, Vec3, gamma};
use common::ray::Ray;

/// The margin, relative to a·(f·f + r²), below which the slides' discriminant
/// proves a miss (2⁻¹⁰; see the module documentation).
const CLEAR_MISS: f32 = 1.0 / 1024.0;

/// The smallest a = d·d and f·f + r² for which the early-out is used (2⁻⁶⁰), so
/// that all its products are normal numbers.
const CLEAR_MISS_MIN: f32 = 1.0 / (1u64 << 60) as f32;

/// A sphere in the space its ray is given in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (> 0).
    pub radius: f32,
}

/// Where a ray meets a surface, before it is moved into world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The point.
    pub point: Vec3,
    /// Per-axis bound on its rounding error.
    pub error: Vec3,
    /// Unit outward normal.
    pub normal: Vec3,
    /// Surface coordinates.
    pub uv: Vec2,
}

impl Sphere {
    /// The nearest root t of the ray with 0 < t < `t_max`, if any (`ray.dir` need
    /// not be unit length).
    #[inline]
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<f32> {
        let (t0, t1) = self.roots(ray)?;
        if t0 > 0.0 && t0 < t_max {
            Some(t0)
        } else if t1 > 0.0 && t1 < t_max {
            Some(t1)
        } else {
            None
        }
    }

    /// Both roots, ordered (t₀ ≤ t₁), of a ray that meets the sphere's surface.
    #[inline]
    #[must_use]
    pub fn roots(&self, ray: &Ray) -> Option<(f32, f32)> {
        // assignment: begin ray/sphere intersection: both roots, ordered, without catastrophic cancellation
        let f = ray.origin - self.center;
        let d = ray.dir;
        let a = d.dot(d);
        let half_b = f.dot(d);
        let (ff, rr) = (f.dot(f), self.radius * self.radius);
        let c = ff - rr;
        // A clear miss, decided without dividing (see the module documentation).
        let normal_range = a >= CLEAR_MISS_MIN && ff + rr >= CLEAR_MISS_MIN;
        if normal_range && half_b * half_b - a * c < -CLEAR_MISS * a * (ff + rr) {
            return None;
        }
        // Δ/4a = r² − |l|², with l the closest-approach vector. (pbrt-v4 writes it
        // (r − |l|)(r + |l|); that costs a square root more and measured no better
        // in the T4 sweep: both are within 2.6 scaled ulps.)
        let l = f - (half_b / a) * d;
        let disc = self.radius * self.radius - l.dot(l);
        // A zero, infinite or NaN ray gives a NaN, which every comparison calls
        // false: test for it explicitly.
        if disc < 0.0 || disc.is_nan() {
            return None;
        }
        let q = -(half_b + (a * disc).sqrt().copysign(half_b));
        let (t0, t1) = if q == 0.0 {
            // Only when f·d = 0 and the ray grazes: a double root.
            let t = (-c / a).max(0.0).sqrt();
            (-t, t)
        } else {
            (c / q, q / a)
        };
        Some(if t0 <= t1 { (t0, t1) } else { (t1, t0) })
        // assignment: end
    }

    /// The surface point of the hit at parameter `t`: reprojected onto the sphere
    /// (so it is as accurate as the centre and radius allow), with its error bound
    /// γ₅·(|c| + r) per axis.
    #[must_use]
    pub fn surface(&self, ray: &Ray, t: f32) -> SurfacePoint {
        let mut v = ray.at(t) - self.center;
        let len = v.length();
        if len > 0.0 {
            v *= self.radius / len;
        } else {
            v = Vec3::new(0.0, self.radius, 0.0);
        }
        let normal = v / self.radius;
        // θ from +y (0 at the top), φ around y from +z towards +x.
        let theta = normal.y.clamp(-1.0, 1.0).acos();
        let mut phi = normal.x.atan2(normal.z);
        if phi < 0.0 {
            phi += std::f32::consts::TAU;
        }
        SurfacePoint {
            point: self.center + v,
            error: gamma(5) * (self.center.abs() + Vec3::splat(self.radius)),
            normal,
            uv: Vec2::new(phi / std::f32::consts::TAU, theta / std::f32::consts::PI),
        }
    }
}

/// The slides' quadratic, `(−b ± √(b² − 4ac)) / 2a`, with a fixed `t > 1e-4`.
///
/// **Teaching baseline only, not on the render path**: it shows how precision is
/// lost for small, distant spheres and for ray origins near the surface.
#[must_use]
#[inline]
pub fn intersect_naive(sphere: &Sphere, ray: &Ray, t_max: f32) -> Option<f32> {
    let f = ray.origin - sphere.center;
    let a = ray.dir.dot(ray.dir);
    let b = 2.0 * f.dot(ray.dir);
    let c = f.dot(f) - sphere.radius * sphere.radius;
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    [(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)].into_iter().find(|&t| t > 1e-4 && t < t_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The early-out must not reject hits when a = d·d is subnormal: a direction
    /// of length 2⁻⁷² (what a transform of scale 5·10²¹ makes of a unit one). With
    /// the early-out applied there, every one of these hits was lost.
    #[test]
    fn tiny_directions_keep_their_hits() {
        let sphere = unit();
        let origin = Vec3::new(0.0, 0.37, -3.0);
        let tiny = 1.0 / (1u128 << 72) as f32;
        let (mut unit_hits, mut tiny_hits) = (0, 0);
        for i in 0..200 {
            for j in 0..200 {
                let d = Vec3::new(i as f32 / 200.0 - 0.5, j as f32 / 200.0 - 0.6, 1.0);
                unit_hits += usize::from(sphere.intersect(&Ray::new(origin, d), f32::INFINITY).is_some());
                tiny_hits += usize::from(sphere.intersect(&Ray::new(origin, d * tiny), f32::INFINITY).is_some());
            }
        }
        assert!(unit_hits > 5000, "{unit_hits}");
        assert!(tiny_hits * 100 >= unit_hits * 99, "{tiny_hits} of {unit_hits} hits kept");
    }

    fn unit() -> Sphere {
        Sphere { center: Vec3::ZERO, radius: 1.0 }
    }

    #[test]
    fn hits_front_then_back() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, -3.0), Vec3::Z);
        assert_eq!(unit().roots(&ray), Some((2.0, 4.0)));
        assert_eq!(unit().intersect(&ray, f32::INFINITY), Some(2.0));
        assert_eq!(unit().intersect(&ray, 1.5), None);
        // From inside, the far root.
        let inside = Ray::new(Vec3::ZERO, Vec3::Z);
        assert_eq!(unit().intersect(&inside, f32::INFINITY), Some(1.0));
        // Behind the ray: no hit.
        let away = Ray::new(Vec3::new(0.0, 0.0, 3.0), Vec3::Z);
        assert_eq!(unit().intersect(&away, f32::INFINITY), None);
    }

    #[test]
    fn misses_and_non_unit_directions() {
        let ray = Ray::new(Vec3::new(0.0, 1.5, -3.0), Vec3::Z);
        assert_eq!(unit().intersect(&ray, f32::INFINITY), None);
        // t is in units of the given direction: doubling it halves t.
        let ray = Ray::new(Vec3::new(0.0, 0.0, -3.0), Vec3::Z * 2.0);
        assert_eq!(unit().intersect(&ray, f32::INFINITY), Some(1.0));
    }

    #[test]
    fn small_distant_sphere_stays_accurate() {
        // D/R = 1e4: the naive form loses ~4000 ulps here; the robust form a few.
        let s = Sphere { center: Vec3::new(0.0, 0.0, 1000.0), radius: 0.1 };
        let target = Vec3::new(0.03, 0.04, 1000.0);
        let ray = Ray::new(Vec3::ZERO, target.normalize());
        let t = s.intersect(&ray, f32::INFINITY).unwrap();
        // Reference in f64 on the same f32 inputs.
        let (o, d, c) = (ray.origin.as_dvec3(), ray.dir.as_dvec3(), s.center.as_dvec3());
        let f = o - c;
        let (a, b, cc) = (d.dot(d), f.dot(d), f.dot(f) - 0.1f64 * 0.1);
        let t_ref = (-b - (b * b - a * cc).sqrt()) / a;
        let ulps = (f64::from(t) - t_ref).abs() / (f64::from(f32::EPSILON) * 1000.1);
        assert!(ulps < 4.0, "error {ulps} scaled ulps");
    }

    #[test]
    fn surface_is_on_the_sphere_with_outward_normal() {
        let s = Sphere { center: Vec3::new(1.0, 2.0, 3.0), radius: 2.0 };
        let ray = Ray::new(Vec3::new(1.0, 2.0, -10.0), Vec3::Z);
        let t = s.intersect(&ray, f32::INFINITY).unwrap();
        let sp = s.surface(&ray, t);
        assert!(((sp.point - s.center).length() - 2.0).abs() < 1e-6);
        assert!((sp.normal - Vec3::NEG_Z).length() < 1e-6);
        assert!(sp.error.min_element() > 0.0);
    }
}
