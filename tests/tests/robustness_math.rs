//! Reference-math unit tests, robustness.md §7 test T12, for the pieces the tracer
//! has so far.
//!
//! * **Orthonormal basis** (glam's `any_orthonormal_pair`, Duff et al. 2017, which
//!   a1's cone uses for its angle coordinate): Duff's error metric (mean of the
//!   squared length and dot-product defects) **< 1e-10** for the axes, Duff's two
//!   bad vectors and 10⁴ random ones (pbrt-v4's `Vector.CoordinateSystem`).
//!   Negative control: Frisvad's 2012 basis, which Duff's bad vectors break.
//! * **Hit-point error bounds**, on which ray spawning (T5, T6) rests: for the
//!   triangle's barycentric point with γ₇·Σ|bᵢpᵢ|, the sphere's and the cone's
//!   reprojected points, the f64 distance from the surface is **within the bound
//!   projected on the normal** (Σ|nᵢ|·errᵢ), on 10⁴ hits per shape at scales 10⁻⁴…10⁴
//!   and translations up to 10⁵. Negative control: the same triangle bound on
//!   `o + t·d` fails (robustness.md measured 38 % self-hits from it).
//!
//! pbrt's `AngleBetween` and `DifferenceOfProducts` tests are not here: the tracer
//! has neither function (its triangle test recomputes exact zeros in f64 instead
//! of using an FMA-based difference of products).

use a1_casting::cone::Cone;
use a1_casting::sphere::Sphere;
use a1_casting::triangle::{self, TriangleRay};
use common::math::Vec3;
use common::ray::Ray;
use tests::stress::Rng;

/// Duff et al.'s footnote-1 error of a basis (pbrt-v4's test uses it too).
fn basis_error(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    ((a.length() - 1.0).powi(2)
        + (b.length() - 1.0).powi(2)
        + (c.length() - 1.0).powi(2)
        + a.dot(b).powi(2)
        + b.dot(c).powi(2)
        + c.dot(a).powi(2))
        / 6.0
}

/// **Negative control**: Frisvad's 2012 basis, with its cut-off at z = −0.9999999.
fn frisvad_basis(n: Vec3) -> (Vec3, Vec3) {
    if n.z < -0.999_999_9 {
        return (Vec3::new(0.0, -1.0, 0.0), Vec3::new(-1.0, 0.0, 0.0));
    }
    let a = 1.0 / (1.0 + n.z);
    let b = -n.x * n.y * a;
    (Vec3::new(1.0 - n.x * n.x * a, b, -n.x), Vec3::new(b, 1.0 - n.y * n.y * a, -n.y))
}

#[test]
fn t12_orthonormal_basis() {
    let duff_bad = [
        Vec3::new(0.000_385_273_16, 0.000_384_600_16, -(1.0 - f32::EPSILON)),
        Vec3::new(-0.000_198_135_81, -0.000_089_468_39, -(1.0 - f32::EPSILON)),
    ];
    let mut rng = Rng::new(120);
    let mut vectors: Vec<Vec3> = vec![Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z];
    vectors.extend(duff_bad);
    vectors.extend((0..10_000).map(|_| rng.unit_vector().as_vec3().normalize()));
    let mut worst: f64 = 0.0;
    for &v in &vectors {
        let (a, b) = v.any_orthonormal_pair();
        worst = worst.max(basis_error(v, a, b));
    }
    let naive_worst = duff_bad.iter().map(|&v| {
        let (a, b) = frisvad_basis(v);
        basis_error(v, a, b)
    });
    let naive_worst = naive_worst.fold(0.0, f64::max);
    eprintln!(
        "T12 orthonormal basis: worst error {worst:.2e}; negative control (Frisvad 2012) on Duff's vectors {naive_worst:.2e}"
    );
    assert!(worst < 1e-10, "T12: basis error {worst:e}");
    assert!(naive_worst > 1e-10, "T12: the negative control should fail on Duff's vectors");
}

/// Distance from `p` to the plane of `tri`, in f64 on the f32 vertices.
fn plane_distance(tri: [Vec3; 3], p: Vec3) -> f64 {
    let [a, b, c] = tri.map(Vec3::as_dvec3);
    let n = (b - a).cross(c - a).normalize();
    (p.as_dvec3() - a).dot(n).abs()
}

/// The bound projected on the normal: how far off the surface `err` allows.
fn normal_bound(n: Vec3, err: Vec3) -> f64 {
    n.abs().as_dvec3().dot(err.as_dvec3())
}

#[test]
fn t12_hit_point_error_bounds_hold() {
    let mut rng = Rng::new(121);
    let (mut tri_out, mut naive_out, mut sphere_out, mut cone_out, mut n) = (0, 0, 0, 0, 0);
    while n < 10_000 {
        let scale = rng.log_uniform(-4.0, 4.0);
        let offset = rng.unit_vector() * rng.log_uniform(-2.0, 5.0);
        let origin = (offset + rng.unit_vector() * scale * rng.log_uniform(0.5, 2.5)).as_vec3();
        // A random triangle around `offset`.
        let tri = [0; 3].map(|_| (offset + rng.in_ball(scale)).as_vec3());
        if triangle::has_zero_area(tri) {
            continue;
        }
        let target = (offset + rng.in_ball(0.2 * scale)).as_vec3();
        let ray = Ray::new(origin, target - origin);
        if let Some(h) = triangle::intersect(tri, &TriangleRay::new(&ray), f32::INFINITY) {
            n += 1;
            let (p, err) = triangle::hit_point(tri, h.b);
            let normal = (tri[1] - tri[0]).cross(tri[2] - tri[0]).normalize();
            tri_out += usize::from(plane_distance(tri, p) > normal_bound(normal, err));
            // The same bound on p = o + t·d: not valid for that point.
            naive_out += usize::from(plane_distance(tri, ray.at(h.t)) > normal_bound(normal, err));
        }
        // A sphere and a capped cone of the same size there.
        let sphere = Sphere { center: offset.as_vec3(), radius: scale as f32 };
        let dir = ((offset + rng.in_ball(0.9 * scale)).as_vec3() - origin).normalize();
        let ray = Ray::new(origin, dir);
        if let Some(t) = sphere.intersect(&ray, f32::INFINITY) {
            let sp = sphere.surface(&ray, t);
            let off = ((sp.point.as_dvec3() - sphere.center.as_dvec3()).length() - f64::from(sphere.radius)).abs();
            sphere_out += usize::from(off > normal_bound(sp.normal, sp.error));
        }
        let axis = rng.unit_vector();
        let cone = Cone {
            base: (offset - axis * 0.5 * scale).as_vec3(),
            base_radius: (0.5 * scale) as f32,
            apex: (offset + axis * 0.5 * scale).as_vec3(),
            apex_radius: (0.2 * scale) as f32,
            capped: true,
        };
        if let Some((t, part)) = cone.intersect(&ray, f32::INFINITY) {
            let sp = cone.surface(&ray, t, part);
            cone_out += usize::from(cone_surface_distance(&cone, sp.point) > normal_bound(sp.normal, sp.error));
        }
    }
    eprintln!(
        "T12 error bounds over {n} triangle hits and as many sphere/cone rays: outside the bound: triangle \
         {tri_out}, sphere {sphere_out}, cone {cone_out}; negative control (o + t·d with the triangle bound) {naive_out}"
    );
    assert_eq!((tri_out, sphere_out, cone_out), (0, 0, 0), "T12: hit points outside their error bounds");
    assert!(naive_out > 0, "T12: the negative control should leave its bound");
}

/// Distance in f64 from `p` to the nearest part of the capped cone's surface (side
/// or cap), for a point known to be close to it.
fn cone_surface_distance(cone: &Cone, p: Vec3) -> f64 {
    let (base, apex) = (cone.base.as_dvec3(), cone.apex.as_dvec3());
    let h = (apex - base).length();
    let a = (apex - base) / h;
    let v = p.as_dvec3() - base;
    let s = v.dot(a);
    let radial = (v - s * a).length();
    let (r0, r1) = (f64::from(cone.base_radius), f64::from(cone.apex_radius));
    let k = (r1 - r0) / h;
    // Side: distance across the slanted line, measured along its normal.
    let side = ((radial - (r0 + k * s)) / (1.0 + k * k).sqrt()).abs();
    let caps = if radial <= r0.max(r1) { s.abs().min((s - h).abs()) } else { f64::INFINITY };
    side.min(caps)
}

/// Power-of-two scaling is exact, so the bounds scale with the scene (no absolute
/// constant hides in them): a hit and its bound at 2^k are exactly 2^k times the
/// ones at scale 1.
#[test]
fn t12_bounds_scale_exactly_with_powers_of_two() {
    let mut rng = Rng::new(122);
    for _ in 0..1000 {
        let tri = [0; 3].map(|_| rng.in_ball(1.0).as_vec3());
        let origin = (rng.unit_vector() * 5.0).as_vec3();
        let ray = Ray::new(origin, rng.in_ball(0.2).as_vec3() - origin);
        let Some(h) = triangle::intersect(tri, &TriangleRay::new(&ray), f32::INFINITY) else { continue };
        let (p, err) = triangle::hit_point(tri, h.b);
        for k in [-20, 20] {
            let s = 2f32.powi(k);
            let scaled = Ray::new(ray.origin * s, ray.dir * s);
            let hs = triangle::intersect(tri.map(|v| v * s), &TriangleRay::new(&scaled), f32::INFINITY).unwrap();
            assert_eq!(hs, h, "t and b are scale-free");
            assert_eq!(triangle::hit_point(tri.map(|v| v * s), hs.b), (p * s, err * s));
        }
    }
    // Negative control: the slides' Cramer test, whose fixed `|det| < 1e-6` is
    // not scale-free: the same hit is found at scale 1 and lost at 2⁻²⁰.
    let tri = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(1.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];
    let ray = Ray::new(Vec3::new(0.0, 0.0, -1.0), Vec3::Z);
    let s = 2f32.powi(-20);
    assert!(triangle::intersect_cramer(tri, &ray, f32::INFINITY).is_some());
    assert!(
        triangle::intersect_cramer(tri.map(|v| v * s), &Ray::new(ray.origin * s, ray.dir * s), f32::INFINITY).is_none()
    );
}
