//! Ray/cone intersection: truncated cones and cylinders (NFF's `c`), open or capped.
//!
//! Put the base rim's centre b at the origin of a frame whose unit axis a points to
//! the apex rim, h = |apex − b| away. A point P = b + v is on the side when its
//! distance from the axis equals the radius there, which changes linearly:
//!
//! ```text
//! |v − (v·a)a| = r(s),   s = v·a ∈ [0, h],   r(s) = r₀ + k·s,   k = (r₁ − r₀)/h
//! ```
//!
//! With the ray v(t) = w + t·d (w = o − b) split into parts along and across the
//! axis (w = wₐa + w⊥, d = dₐa + d⊥), squaring gives a quadratic A t² + B t + C = 0:
//!
//! ```text
//! A = d⊥·d⊥ − k²dₐ²
//! B = 2 (w⊥·d⊥ − k dₐ (r₀ + k wₐ))
//! C = w⊥·w⊥ − (r₀ + k wₐ)²
//! ```
//!
//! (for a cylinder k = 0 and this is the circle test in the plane across the axis).
//! Roots are taken with the stable pair q = −(B + sign(B)√Δ)/2, t = q/A, C/q, and a
//! root counts only where 0 ≤ s ≤ h. Caps are discs in the planes s = 0 and s = h.

use common::math::{Vec2, Vec3, gamma};
use common::ray::Ray;

use crate::sphere::SurfacePoint;

/// A truncated cone (a cylinder when the radii are equal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone {
    /// Centre of the base rim.
    pub base: Vec3,
    /// Base rim radius r₀ ≥ 0.
    pub base_radius: f32,
    /// Centre of the apex rim.
    pub apex: Vec3,
    /// Apex rim radius r₁ ≥ 0.
    pub apex_radius: f32,
    /// Closed by discs at both rims.
    pub capped: bool,
}

/// Which part of a cone a ray hit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConePart {
    /// The slanted (or straight) side.
    Side,
    /// The disc at the base rim.
    BaseCap,
    /// The disc at the apex rim.
    ApexCap,
}

impl Cone {
    /// The cone with these rims (the fields of a scene's `Shape::Cone`).
    #[inline]
    #[must_use]
    pub const fn new(base: Vec3, base_radius: f32, apex: Vec3, apex_radius: f32, capped: bool) -> Self {
        Self { base, base_radius, apex, apex_radius, capped }
    }

    /// The unit axis a (base to apex), the height h and the radius's slope k along it:
    /// r(s) = r₀ + k·s. The surface's u is measured around a in `a.any_orthonormal_pair()`.
    #[must_use]
    pub fn frame(&self) -> (Vec3, f32, f32) {
        let axis = self.apex - self.base;
        let h = axis.length();
        (axis / h, h, (self.apex_radius - self.base_radius) / h)
    }

    /// The nearest hit with 0 < t < `t_max`: its t and the part hit.
    ///
    /// The quadratic's coefficients cancel like the slides' sphere quadratic when
    /// the origin is far away (C ≈ |w|² − r², huge and nearly equal terms): at 20
    /// sizes away it already invents hits beside the cone and loses hits next to a
    /// rim. So a distant origin is first moved along the ray to the point closest to
    /// the cone's centre (Wald, "Improving Numerical Precision in Intersection
    /// Programs", Ray Tracing Gems II ch. 34), the quadratic is solved from there,
    /// and t is shifted back. Origins within two bounding radii stay where they are:
    /// there is nothing to gain, and a spawned ray must be judged from its own origin.
    #[must_use]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, ConePart)> {
        let (a, h, k) = self.frame();
        let to_middle = (self.base + 0.5 * h * a) - ray.origin;
        let reach = (0.5 * h).hypot(self.base_radius.max(self.apex_radius));
        let shift = if to_middle.length_squared() > 4.0 * reach * reach {
            to_middle.dot(ray.dir) / ray.dir.dot(ray.dir)
        } else {
            0.0
        };
        let w = ray.at(shift) - self.base;
        let (wa, da) = (w.dot(a), ray.dir.dot(a));
        let (wp, dp) = (w - wa * a, ray.dir - da * a);
        let r_at_origin = self.base_radius + k * wa;
        let qa = dp.dot(dp) - k * k * da * da;
        let qb = 2.0 * (wp.dot(dp) - k * da * r_at_origin);
        let qc = wp.dot(wp) - r_at_origin * r_at_origin;
        let mut best: Option<(f32, ConePart)> = None;
        let mut consider = |t: f32, part: ConePart| {
            let t = shift + t;
            if t > 0.0 && t < best.map_or(t_max, |b| b.0) {
                best = Some((t, part));
            }
        };
        let on_side = |t: f32| (0.0..=h).contains(&(wa + t * da));
        if qa != 0.0 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc >= 0.0 {
                let q = -0.5 * (qb + disc.sqrt().copysign(qb));
                for t in [q / qa, if q == 0.0 { f32::NAN } else { qc / q }] {
                    if on_side(t) {
                        consider(t, ConePart::Side);
                    }
                }
            }
        } else if qb != 0.0 {
            // The ray runs parallel to a side line: one crossing.
            let t = -qc / qb;
            if on_side(t) {
                consider(t, ConePart::Side);
            }
        }
        if self.capped && da != 0.0 {
            for (s, r, part) in [(0.0, self.base_radius, ConePart::BaseCap), (h, self.apex_radius, ConePart::ApexCap)] {
                let t = (s - wa) / da;
                let across = wp + t * dp;
                if across.dot(across) <= r * r {
                    consider(t, part);
                }
            }
        }
        best
    }

    /// The surface point at parameter `t` on `part`, with its outward normal and
    /// uv = (angle around the axis / 2π, s / h).
    ///
    /// `o + t·d` is not used as it is: t carries the rounding error of the quadratic,
    /// which grows with the distance of the ray origin (a camera 20 sizes away puts
    /// the point ~10⁻⁵ sizes off the surface), and no bound on `o + t·d` alone covers
    /// that. The point is reprojected instead, like a1's sphere: onto the side at the
    /// same height s and angle, radius r(s), or into the cap's plane. Its error bound
    /// is then only that of the short sum `base + s·a + r·radial`.
    #[must_use]
    pub fn surface(&self, ray: &Ray, t: f32, part: ConePart) -> SurfacePoint {
        let (a, h, k) = self.frame();
        let v0 = ray.at(t) - self.base;
        let s0 = v0.dot(a);
        let across = v0 - s0 * a;
        let radial = across.try_normalize().unwrap_or_else(|| a.any_orthonormal_vector());
        let (v, s, normal) = match part {
            ConePart::Side => {
                let s = s0.clamp(0.0, h);
                (s * a + (self.base_radius + k * s) * radial, s, (radial - k * a).normalize())
            }
            ConePart::BaseCap => (across, 0.0, -a),
            ConePart::ApexCap => (across + h * a, h, a),
        };
        let point = self.base + v;
        // Angle of the radial direction in a fixed frame around the axis.
        let (e1, e2) = a.any_orthonormal_pair();
        let mut phi = radial.dot(e2).atan2(radial.dot(e1));
        if phi < 0.0 {
            phi += std::f32::consts::TAU;
        }
        // Rounding of a (γ₃), of r(s) and the radial length, of the products and of
        // the three-term sum: within γ₇ of the magnitudes summed.
        let error = gamma(7) * (self.base.abs() + (s * a).abs() + (v - s * a).abs());
        SurfacePoint { point, error, normal, uv: Vec2::new(phi / std::f32::consts::TAU, (s / h).clamp(0.0, 1.0)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder(capped: bool) -> Cone {
        Cone { base: Vec3::ZERO, base_radius: 1.0, apex: Vec3::new(0.0, 0.0, 2.0), apex_radius: 1.0, capped }
    }

    #[test]
    fn open_cylinder_side_and_inside() {
        let c = cylinder(false);
        let ray = Ray::new(Vec3::new(-5.0, 0.0, 1.0), Vec3::X);
        assert_eq!(c.intersect(&ray, f32::INFINITY), Some((4.0, ConePart::Side)));
        let sp = c.surface(&ray, 4.0, ConePart::Side);
        assert!((sp.normal - -Vec3::X).length() < 1e-6 && (sp.point - Vec3::new(-1.0, 0.0, 1.0)).length() < 1e-6);
        // Straight down the open tube: no hit; beside it, past its ends: no hit.
        assert_eq!(c.intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z), f32::INFINITY), None);
        assert_eq!(c.intersect(&Ray::new(Vec3::new(-5.0, 0.0, 3.0), Vec3::X), f32::INFINITY), None);
        // From inside, the far wall.
        let inside = Ray::new(Vec3::new(0.0, 0.0, 1.0), Vec3::X);
        assert_eq!(c.intersect(&inside, f32::INFINITY), Some((1.0, ConePart::Side)));
    }

    #[test]
    fn caps_close_the_tube() {
        let c = cylinder(true);
        let down = Ray::new(Vec3::new(0.2, 0.3, 5.0), -Vec3::Z);
        assert_eq!(c.intersect(&down, f32::INFINITY), Some((3.0, ConePart::ApexCap)));
        assert_eq!(c.surface(&down, 3.0, ConePart::ApexCap).normal, Vec3::Z);
        let up = Ray::new(Vec3::new(0.2, 0.3, -5.0), Vec3::Z);
        assert_eq!(c.intersect(&up, f32::INFINITY), Some((5.0, ConePart::BaseCap)));
    }

    #[test]
    fn cone_slope_and_normal() {
        // Radius 1 at z=0 shrinking to 0 at z=1: the side is the line x = 1 − z.
        let c = Cone { base: Vec3::ZERO, base_radius: 1.0, apex: Vec3::Z, apex_radius: 0.0, capped: false };
        let ray = Ray::new(Vec3::new(-3.0, 0.0, 0.5), Vec3::X);
        let (t, part) = c.intersect(&ray, f32::INFINITY).unwrap();
        assert!((t - 2.5).abs() < 1e-6 && part == ConePart::Side);
        let n = c.surface(&ray, t, part).normal;
        assert!((n - Vec3::new(-1.0, 0.0, 1.0).normalize()).length() < 1e-6, "{n:?}");
        // The other nappe (above the apex) is not part of the cone.
        assert_eq!(c.intersect(&Ray::new(Vec3::new(-3.0, 0.0, 1.5), Vec3::X), f32::INFINITY), None);
        // A ray parallel to one side line (the one from (−1, 0, 0) to the apex, so
        // A = 0 and the quadratic is linear) crosses the opposite side once: from
        // (−0.5, 0, −0.5) it passes under the open base into the cone and leaves
        // through the side at (0.5, 0, 0.5), where the outward normal is (1, 0, 1)/√2.
        // Exactly parallel (direction (1, 0, 1): A is exactly 0) and normalised (A
        // a rounding error away from 0, so the quadratic's far root is huge): the same hit.
        let exit = Vec3::new(0.5, 0.0, 0.5);
        for (dir, t_exit) in [(Vec3::new(1.0, 0.0, 1.0), 1.0), (Vec3::new(1.0, 0.0, 1.0).normalize(), 2f32.sqrt())] {
            let along = Ray::new(Vec3::new(-0.5, 0.0, -0.5), dir);
            let (t, part) = c.intersect(&along, f32::INFINITY).expect("the ray crosses the side");
            assert!((t - t_exit).abs() < 1e-5 && part == ConePart::Side, "{dir:?}: t = {t}, {part:?}");
            let sp = c.surface(&along, t, part);
            assert!((sp.point - exit).length() < 1e-5, "{dir:?}: {:?}", sp.point);
            assert!((sp.normal - Vec3::new(1.0, 0.0, 1.0).normalize()).length() < 1e-5, "{dir:?}: {:?}", sp.normal);
            // Started 1.2 higher, it meets that side's line only beyond the apex, at
            // (−0.1, 0, 1.1) on the other nappe, which is not part of the cone: no hit.
            let above = Ray::new(Vec3::new(-0.5, 0.0, 0.7), dir);
            assert_eq!(c.intersect(&above, f32::INFINITY), None, "{dir:?}");
        }
    }
}
