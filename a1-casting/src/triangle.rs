//! Ray/triangle intersection: the course's barycentric method, and the watertight
//! test the renderer uses.
//!
//! # The slides' method (barycentric coordinates by Cramer's rule)
//!
//! A point of the triangle (a, b, c) is P = a + β(b − a) + γ(c − a) with β ≥ 0,
//! γ ≥ 0, β + γ ≤ 1. Setting it equal to the ray o + t·d gives three linear
//! equations in (β, γ, t):
//!
//! ```text
//! [ (a−b)  (a−c)  d ] [β γ t]ᵀ = a − o
//! ```
//!
//! solved with Cramer's rule: each unknown is a ratio of 3×3 determinants, e.g.
//! β = |a−o, a−c, d| / |a−b, a−c, d|. [`intersect_cramer`] is that method with the
//! usual fixed epsilons, kept as the teaching baseline. It is correct in exact
//! arithmetic, but in floats each triangle computes its own rounded edge tests, so a
//! ray through an edge shared by two triangles can be rejected by both (5–10 % of
//! edge-aimed rays fall through), and a fixed `|det| < ε` erases small triangles.
//!
//! # The watertight test (Woop, Benthin, Wald, JCGT 2013)
//!
//! Translate the vertices by the ray origin, permute the axes so the direction's
//! largest component is z, and shear so the ray becomes the +z axis. What is left is
//! a 2-D test of the origin against three edge functions
//!
//! ```text
//! U = Cx·By − Cy·Bx,   V = Ax·Cy − Ay·Cx,   W = Bx·Ay − By·Ax
//! ```
//!
//! (hit when all have the same sign). A vertex's transformed coordinates depend only
//! on the vertex and the ray, so two triangles sharing an edge compute the same two
//! rounded products for it, in opposite order: one accepts, or the value is exactly
//! 0 and both do. No ray slips through. Exact zeros are recomputed in `f64`.

use common::math::{Vec3, gamma, max_abs_axis};
use common::ray::Ray;

/// What the watertight test needs of a ray, computed once per ray (and per object
/// space): the permutation and shear that turn it into the +z axis, stored as the
/// three rows of that linear map so that a vertex is transformed by three dot
/// products (`Ax = A·mx` equals `A[kx] − Sx·A[kz]` exactly: the other terms are
/// products with 1 and 0).
#[derive(Clone, Copy, Debug)]
pub struct TriangleRay {
    origin: Vec3,
    mx: Vec3,
    my: Vec3,
    mz: Vec3,
}

impl TriangleRay {
    /// Precomputes the permutation (kx, ky, kz) and shear (Sx, Sy, Sz) of `ray`.
    #[inline]
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        let kz = max_abs_axis(ray.dir);
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Swapping x and y for a negative z keeps the winding, hence the sign of det.
        if ray.dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let dz = ray.dir[kz];
        let (sx, sy, sz) = (ray.dir[kx] / dz, ray.dir[ky] / dz, 1.0 / dz);
        let e = |k: usize| Vec3::AXES[k];
        Self { origin: ray.origin, mx: e(kx) - sx * e(kz), my: e(ky) - sy * e(kz), mz: sz * e(kz) }
    }
}

/// A ray's hit on a triangle: t and the barycentric weights of the three vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    /// Ray parameter.
    pub t: f32,
    /// Weights (b0, b1, b2) of vertices (p0, p1, p2); they sum to 1.
    pub b: Vec3,
}

/// The watertight test of the triangle (p0, p1, p2) against the precomputed ray,
/// for 0 < t < `t_max`. Degenerate (zero-area) triangles never hit.
#[inline(always)]
#[must_use]
pub fn intersect(p: [Vec3; 3], ray: &TriangleRay, t_max: f32) -> Option<TriangleHit> {
    // Vertices relative to the origin, permuted and sheared.
    let (a, b, c) = (p[0] - ray.origin, p[1] - ray.origin, p[2] - ray.origin);
    let (ax, ay) = (a.dot(ray.mx), a.dot(ray.my));
    let (bx, by) = (b.dot(ray.mx), b.dot(ray.my));
    let (cx, cy) = (c.dot(ray.mx), c.dot(ray.my));
    // Edge functions.
    let mut u = cx * by - cy * bx;
    let mut v = ax * cy - ay * cx;
    let mut w = bx * ay - by * ax;
    if u == 0.0 || v == 0.0 || w == 0.0 {
        // On an edge within f32 rounding: decide in f64 (exact for these products).
        let d =
            |x1: f32, y1: f32, x2: f32, y2: f32| (f64::from(x1) * f64::from(y1) - f64::from(x2) * f64::from(y2)) as f32;
        u = d(cx, by, cy, bx);
        v = d(ax, cy, ay, cx);
        w = d(bx, ay, by, ax);
    }
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    // Scaled t, compared without dividing: 0 < t_scaled/det < t_max.
    let (az, bz, cz) = (a.dot(ray.mz), b.dot(ray.mz), c.dot(ray.mz));
    let t_scaled = u * az + v * bz + w * cz;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    // Reject t that is not conservatively positive (pbrt-v4's bound on t's rounding
    // error): a ray starting on the triangle must not hit it again at t ≈ 0.
    let max_z = Vec3::new(az, bz, cz).abs().max_element();
    let max_x = Vec3::new(ax, bx, cx).abs().max_element();
    let max_y = Vec3::new(ay, by, cy).abs().max_element();
    let max_e = Vec3::new(u, v, w).abs().max_element();
    let delta_z = gamma(3) * max_z;
    let delta_x = gamma(5) * (max_x + max_z);
    let delta_y = gamma(5) * (max_y + max_z);
    let delta_e = 2.0 * (gamma(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
    let delta_t = 3.0 * (gamma(3) * max_e * max_z + delta_e * max_z + delta_z * max_e) * inv_det.abs();
    if t <= delta_t {
        return None;
    }
    Some(TriangleHit { t, b: Vec3::new(u, v, w) * inv_det })
}

/// The hit point from barycentrics, `b0·p0 + b1·p1 + b2·p2`, with its error bound
/// γ₇·(|b0·p0| + |b1·p1| + |b2·p2|) (valid for this way of computing it only).
#[inline]
#[must_use]
pub fn hit_point(p: [Vec3; 3], b: Vec3) -> (Vec3, Vec3) {
    let (q0, q1, q2) = (b.x * p[0], b.y * p[1], b.z * p[2]);
    (q0 + q1 + q2, gamma(7) * (q0.abs() + q1.abs() + q2.abs()))
}

/// The slides' Cramer's-rule test with fixed epsilons (`|det| < 1e-6` is parallel,
/// `t > 1e-4`). **Teaching baseline only, not on the render path**: it leaks rays
/// through shared edges and vanishes at small scales.
#[must_use]
pub fn intersect_cramer(p: [Vec3; 3], ray: &Ray, t_max: f32) -> Option<TriangleHit> {
    let det3 = |c0: Vec3, c1: Vec3, c2: Vec3| c0.dot(c1.cross(c2));
    let (ab, ac, ao) = (p[0] - p[1], p[0] - p[2], p[0] - ray.origin);
    let det = det3(ab, ac, ray.dir);
    if det.abs() < 1e-6 {
        return None;
    }
    let beta = det3(ao, ac, ray.dir) / det;
    let gamma_ = det3(ab, ao, ray.dir) / det;
    let t = det3(ab, ac, ao) / det;
    let inside = beta >= 0.0 && gamma_ >= 0.0 && beta + gamma_ <= 1.0;
    (inside && t > 1e-4 && t < t_max).then(|| TriangleHit { t, b: Vec3::new(1.0 - beta - gamma_, beta, gamma_) })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRI: [Vec3; 3] = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];

    fn hit(p: [Vec3; 3], ray: Ray) -> Option<TriangleHit> {
        intersect(p, &TriangleRay::new(&ray), f32::INFINITY)
    }

    #[test]
    fn hits_inside_with_barycentrics() {
        let h = hit(TRI, Ray::new(Vec3::new(0.25, 0.5, -2.0), Vec3::Z)).unwrap();
        assert!((h.t - 2.0).abs() < 1e-6);
        assert!((h.b - Vec3::new(0.25, 0.25, 0.5)).length() < 1e-6);
        // From behind too (two-sided), and with every axis as the dominant one.
        assert!(hit(TRI, Ray::new(Vec3::new(0.25, 0.25, 2.0), -Vec3::Z)).is_some());
        let tilted = [Vec3::new(0.0, -1.0, -1.0), Vec3::new(0.0, 1.0, -1.0), Vec3::new(0.0, 0.0, 1.0)];
        assert!(hit(tilted, Ray::new(Vec3::new(-3.0, 0.0, 0.0), Vec3::X)).is_some());
        assert!(hit(tilted, Ray::new(Vec3::new(3.0, 0.0, 0.0), -Vec3::X)).is_some());
    }

    #[test]
    fn misses_outside_behind_and_beyond() {
        assert!(hit(TRI, Ray::new(Vec3::new(0.75, 0.75, -2.0), Vec3::Z)).is_none());
        assert!(hit(TRI, Ray::new(Vec3::new(0.25, 0.25, 2.0), Vec3::Z)).is_none());
        let r = TriangleRay::new(&Ray::new(Vec3::new(0.25, 0.25, -2.0), Vec3::Z));
        assert!(intersect(TRI, &r, 1.5).is_none());
        // Parallel ray in the plane, and a degenerate triangle.
        assert!(hit(TRI, Ray::new(Vec3::new(-1.0, 0.25, 0.0), Vec3::X)).is_none());
        let flat = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert!(hit(flat, Ray::new(Vec3::new(0.5, 0.0, -1.0), Vec3::Z)).is_none());
    }

    #[test]
    fn a_ray_through_a_shared_edge_hits_one_of_the_two_triangles() {
        // A quad split along its diagonal; rays aimed exactly at diagonal points.
        let quad =
            [Vec3::new(0.1, 0.2, 0.3), Vec3::new(1.3, 0.1, 0.2), Vec3::new(1.2, 1.1, 0.1), Vec3::new(0.2, 1.3, 0.4)];
        let (t1, t2) = ([quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]);
        let origin = Vec3::new(0.37, 0.61, -1.7);
        let mut misses = 0;
        for i in 1..1000 {
            let s = i as f32 / 1000.0;
            let target = quad[0] + s * (quad[2] - quad[0]);
            let ray = Ray::new(origin, target - origin);
            if hit(t1, ray).is_none() && hit(t2, ray).is_none() {
                misses += 1;
            }
        }
        assert_eq!(misses, 0);
    }

    #[test]
    fn hit_point_is_on_the_triangle() {
        let h = hit(TRI, Ray::new(Vec3::new(0.2, 0.3, -1.0), Vec3::Z)).unwrap();
        let (p, err) = hit_point(TRI, h.b);
        assert!((p - Vec3::new(0.2, 0.3, 0.0)).length() < 1e-6);
        assert!(err.max_element() < 1e-6);
    }

    #[test]
    fn cramer_baseline_agrees_on_easy_rays() {
        let ray = Ray::new(Vec3::new(0.25, 0.5, -2.0), Vec3::Z);
        let c = intersect_cramer(TRI, &ray, f32::INFINITY).unwrap();
        assert!((c.t - 2.0).abs() < 1e-6 && (c.b - Vec3::new(0.25, 0.25, 0.5)).length() < 1e-6);
        // …but its fixed epsilon erases a triangle scaled down by 1e-4 (det ≈ 1e-8).
        let small = TRI.map(|v| v * 1e-4);
        let ray = Ray::new(Vec3::new(0.25e-4, 0.25e-4, -2e-3), Vec3::Z);
        assert!(intersect_cramer(small, &ray, f32::INFINITY).is_none());
        assert!(hit(small, ray).is_some());
    }
}
