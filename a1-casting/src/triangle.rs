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

use common::math::{DVec3, Vec3, gamma, max_abs_axis};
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
    /// |d_kz|, to undo the z scaling in the error bound of t.
    dz_abs: f32,
}

impl TriangleRay {
    /// Precomputes the permutation (kx, ky, kz) and shear (Sx, Sy, Sz) of `ray`.
    #[inline]
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        Self::with_shear(ray, Shear::of(ray.dir))
    }

    /// The same, from the shear of `ray.dir` computed beforehand (by a caller that
    /// needs the shear itself too).
    #[inline]
    #[must_use]
    pub fn with_shear(ray: &Ray, shear: Shear) -> Self {
        let Shear { axes: [kx, ky, kz], sx, sy, sz } = shear;
        let e = |k: usize| Vec3::AXES[k];
        let dz_abs = ray.dir.to_array()[kz].abs();
        Self { origin: ray.origin, mx: e(kx) - sx * e(kz), my: e(ky) - sy * e(kz), mz: sz * e(kz), dz_abs }
    }
}

/// The permutation and shear that turn a direction into +z: the part of the
/// watertight test that depends on the ray alone. Every kernel that must agree with
/// this one bit for bit (a3's test of four triangles at once) takes it from here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shear {
    /// (kx, ky, kz): kz is the direction's largest component.
    pub axes: [usize; 3],
    /// Sx = d[kx] / d[kz].
    pub sx: f32,
    /// Sy = d[ky] / d[kz].
    pub sy: f32,
    /// Sz = 1 / d[kz].
    pub sz: f32,
}

impl Shear {
    /// The shear of direction `dir`.
    #[inline]
    #[must_use]
    pub fn of(dir: Vec3) -> Self {
        let kz = max_abs_axis(dir);
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Components by index from an array: glam's `dir[k]` is a `match` on k, which
        // compiles to branches that mispredict on rays of every direction.
        let d = dir.to_array();
        // Swapping x and y for a negative z keeps the winding, hence the sign of det.
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let dz = d[kz];
        Self { axes: [kx, ky, kz], sx: d[kx] / dz, sy: d[ky] / dz, sz: 1.0 / dz }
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
    // assignment: begin watertight ray/triangle intersection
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
    // Scaled t, compared without dividing. A NaN (from a NaN or infinite ray, or a
    // NaN t_max) makes every comparison false, so each test from here on either
    // checks for it or is written as "go on only if", which a NaN fails.
    let det = u + v + w;
    if det == 0.0 || det.is_nan() {
        return None; // the ray lies in the triangle's plane, or a NaN ray
    }
    let (az, bz, cz) = (a.dot(ray.mz), b.dot(ray.mz), c.dot(ray.mz));
    let t_scaled = u * az + v * bz + w * cz;
    let within_t_max = if det > 0.0 { t_scaled <= t_max * det } else { t_scaled >= t_max * det };
    if !within_t_max {
        return None;
    }
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    // Where t > 0 is not certain, f32 does not decide: pbrt-v4's bound δt on t's
    // rounding error says when it is. Within ±δt of 0 the hit is decided again in
    // f64. That is where a ray starts on the triangle, which must not hit it again at
    // t ≈ 0, but also where f32 barycentrics are too coarse for t's sign: a 1 × 10⁻⁶
    // needle seen from 10⁻⁵ away has δt ≈ 10⁴ for a hit at t = 1.
    //
    // The sheared x = x₀ − Sx·z₀ is off by at most γ₅(|x₀| + |z₀|) with z₀ the
    // *unscaled* z (|Sx| ≤ 1). pbrt-v4 uses the scaled z (z₀/d_z) there, which equals
    // z₀ only for unit-length directions: for a short segment (a shadow ray of length
    // 1e-3) its bound is 1000× too large, for a long one 1000× too small. So
    // z₀ = z·|d_z| here.
    let max_z = Vec3::new(az, bz, cz).abs().max_element();
    let max_z_unscaled = max_z * ray.dz_abs;
    let max_x = Vec3::new(ax, bx, cx).abs().max_element();
    let max_y = Vec3::new(ay, by, cy).abs().max_element();
    let max_e = Vec3::new(u, v, w).abs().max_element();
    let delta_z = gamma(3) * max_z;
    let delta_x = gamma(5) * (max_x + max_z_unscaled);
    let delta_y = gamma(5) * (max_y + max_z_unscaled);
    let delta_e = 2.0 * (gamma(2) * max_x * max_y + delta_y * max_x + delta_x * max_y);
    let delta_t = 3.0 * (gamma(3) * max_e * max_z + delta_e * max_z + delta_z * max_e) * inv_det.abs();
    let hit = if t > delta_t {
        TriangleHit { t, b: Vec3::new(u, v, w) * inv_det }
    } else if t >= -delta_t {
        certify_in_f64(p[0], p[1], p[2], ray, t_max)? // rare, so cheap
    } else {
        return None; // certainly behind the origin
    };
    // A zero-area triangle can pass the 2-D test: its vertices are rounded into the
    // ray's frame one by one and need not stay collinear there. Only a candidate
    // hit gets this far, so the exact check costs nothing per test.
    if has_zero_area(p) {
        return None;
    }
    Some(hit)
    // assignment: end
}

/// The candidate hit of [`intersect`] recomputed in `f64` (same frame, same
/// formulas, f64's unit roundoff in the bound δt), for when the `f32` bound cannot
/// show that t > 0. Accepted only if t > δt in f64 and 0 < t ≤ `t_max` in f32.
///
/// (The vertices come one by one: an array argument of an out-of-line function
/// makes the caller keep `p` in memory on every test, not only in this rare case.)
#[cold]
#[inline(never)]
fn certify_in_f64(p0: Vec3, p1: Vec3, p2: Vec3, ray: &TriangleRay, t_max: f32) -> Option<TriangleHit> {
    let p = [p0, p1, p2];
    let gamma64 = |n: f64| {
        let nu = n * f64::EPSILON * 0.5;
        nu / (1.0 - nu)
    };
    let origin = ray.origin.as_dvec3();
    let (mx, my, mz) = (ray.mx.as_dvec3(), ray.my.as_dvec3(), ray.mz.as_dvec3());
    let q = p.map(|v| v.as_dvec3() - origin);
    let (x, y, z) = (q.map(|v| v.dot(mx)), q.map(|v| v.dot(my)), q.map(|v| v.dot(mz)));
    let e = DVec3::new(x[2] * y[1] - y[2] * x[1], x[0] * y[2] - y[0] * x[2], x[1] * y[0] - y[1] * x[0]);
    let det = e.x + e.y + e.z;
    if det == 0.0 {
        return None;
    }
    let t = e.dot(DVec3::from_array(z)) / det;
    let max_abs = |a: [f64; 3]| a[0].abs().max(a[1].abs()).max(a[2].abs());
    let (max_x, max_y, max_z, max_e) = (max_abs(x), max_abs(y), max_abs(z), max_abs(e.to_array()));
    let max_z_unscaled = max_z * f64::from(ray.dz_abs);
    let delta_z = gamma64(3.0) * max_z;
    let delta_x = gamma64(5.0) * (max_x + max_z_unscaled);
    let delta_y = gamma64(5.0) * (max_y + max_z_unscaled);
    let delta_e = 2.0 * (gamma64(2.0) * max_x * max_y + delta_y * max_x + delta_x * max_y);
    let delta_t = 3.0 * (gamma64(3.0) * max_e * max_z + delta_e * max_z + delta_z * max_e) / det.abs();
    let t32 = t as f32;
    (t > delta_t && t32 > 0.0 && t32 <= t_max).then(|| TriangleHit { t: t32, b: (e / det).as_vec3() })
}

/// Whether the triangle has exactly zero area (collinear or repeated vertices).
///
/// The edge vectors are formed in `f64`, where differences of `f32` coordinates are
/// exact (unless their magnitudes are 2²⁹ apart), and a cross-product component that
/// is exactly 0 is a difference of two equal products, which round equally: so
/// every zero-area triangle is caught. A non-zero one is reported only if its area
/// is below `f64` rounding, where no normal could be computed anyway.
#[inline]
#[must_use]
pub fn has_zero_area(p: [Vec3; 3]) -> bool {
    let [a, b, c] = p.map(Vec3::as_dvec3);
    (b - a).cross(c - a) == DVec3::ZERO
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
#[inline]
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
