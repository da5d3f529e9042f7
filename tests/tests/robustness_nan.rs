//! Invalid rays and NaN sources, robustness.md §7 tests T8 (a1's kernels) and T11
//! (the shading functions that exist so far: a2's `phong::local` and
//! `light::sample`; a6's refraction and Fresnel math is fuzzed in
//! `robustness_refraction.rs`). §4.3 and §5.2 list the NaN sources.
//!
//! * **T8.** Rays whose origin and direction components are drawn from {0, −0.0, ±1,
//!   0.5, ±∞, NaN, f32::MAX, 1e-30} (all 7⁶ combinations of a 7-value subset per
//!   kind), with `t_max` ∈ {NaN, −0.0, 0, 1, ∞, −∞}, through the sphere, cone and
//!   triangle kernels and brute force over a scene with every shape (and a
//!   transformed one). Threshold (Embree's `NaNTest`/`InfTest` intent): **no panic,
//!   0 NaN or infinite values in any hit**. Plus axis-aligned rays with ±0.0
//!   components: **100 % agreement** with an f64 reference where it is decisive, and
//!   bit-identical results for +0.0 and −0.0. (Embree's other criterion, invalid
//!   batches < 2.5× the time of valid ones, is a timing and so not a test here.)
//!   Negative control: the same triangle arithmetic with its range checks written as
//!   "reject if …" (as a1 had it before this suite): a NaN passes every such test and
//!   comes out as a NaN hit.
//! * **T11.** `light::sample` and `phong::local` on random and adversarial inputs
//!   (the light at the point and one ulp from it, points 10³⁰ away, N·L = 1 + ulp,
//!   V = −N, V = R, shininess 0, 0.5 and 1000, negative dots). Threshold **0
//!   non-finite outputs**. Negative control: the unclamped Phong lobe
//!   `(R·V)^n` with a non-integer n is NaN for R·V < 0.
//!
//!   Found by this suite and fixed in a2 ([`t11_light_beyond_1e19`]): a point light
//!   more than √f32::MAX ≈ 1.8·10¹⁹ away overflowed the distance to ∞, and the
//!   attenuation `c1·d` or `c2·d²` with c1 or c2 = 0 was then 0·∞ = NaN.

use std::sync::Arc;

use a1_casting::brute_force::BruteForce;
use a1_casting::cone::Cone;
use a1_casting::sphere::Sphere;
use a1_casting::triangle::{self, TriangleRay};
use a2_shading::light;
use a2_shading::phong;
use common::color::Rgb;
use common::math::{DMat4, DVec3, Vec3};
use common::ray::{Hit, Ray};
use common::render::Aggregate;
use common::scene::{Light, Material, Shape};
use common::stats::RayStats;
use common::transform::Transform;
use tests::stress::{Rng, object, scene_of};

// ---------------------------------------------------------------------------
// T8: zero, −0.0, infinite and NaN rays
// ---------------------------------------------------------------------------

const ORIGIN_VALUES: [f32; 7] = [0.0, -0.0, 1.0, -1.0, f32::INFINITY, f32::NAN, f32::MAX];
const DIR_VALUES: [f32; 7] = [0.0, -0.0, 1.0, 0.5, f32::NEG_INFINITY, f32::NAN, 1e-30];
const T_MAX_VALUES: [f32; 6] = [f32::NAN, -0.0, 0.0, 1.0, f32::INFINITY, f32::NEG_INFINITY];

fn all_rays() -> Vec<Ray> {
    let triples = |v: &[f32; 7]| {
        let mut out = Vec::new();
        for &x in v {
            for &y in v {
                for &z in v {
                    out.push(Vec3::new(x, y, z));
                }
            }
        }
        out
    };
    let (origins, dirs) = (triples(&ORIGIN_VALUES), triples(&DIR_VALUES));
    origins.iter().flat_map(|&o| dirs.iter().map(move |&d| Ray::new(o, d))).collect()
}

fn finite_hit(h: &Hit) -> bool {
    h.t.is_finite()
        && h.t > 0.0
        && h.point.is_finite()
        && h.point_error.is_finite()
        && h.geometric_normal.is_finite()
        && h.shading_normal.is_finite()
        && h.uv.is_finite()
}

const TRI: [Vec3; 3] = [Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0)];

/// The watertight test of a1 with its range checks written "reject if …", as a1 had
/// them before this suite: the negative control of T8. NaN compares false with
/// everything, so it is never rejected.
fn watertight_reject_if(p: [Vec3; 3], ray: &Ray, t_max: f32) -> Option<f32> {
    let (a, b, c) = (p[0] - ray.origin, p[1] - ray.origin, p[2] - ray.origin);
    // Shear for a +z-major ray (enough for the control: the arithmetic is a1's).
    let (sx, sy, sz) = (ray.dir.x / ray.dir.z, ray.dir.y / ray.dir.z, 1.0 / ray.dir.z);
    let (ax, ay, bx, by, cx, cy) =
        (a.x - sx * a.z, a.y - sy * a.z, b.x - sx * b.z, b.y - sy * b.z, c.x - sx * c.z, c.y - sy * c.z);
    let (u, v, w) = (cx * by - cy * bx, ax * cy - ay * cx, bx * ay - by * ax);
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let t_scaled = (u * a.z + v * b.z + w * c.z) * sz;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
        return None;
    }
    Some(t_scaled / det)
}

#[test]
fn t8_invalid_rays_through_every_kernel() {
    let sphere = Sphere { center: Vec3::new(0.2, 0.1, 0.3), radius: 0.9 };
    let cone = Cone {
        base: Vec3::new(0.0, -1.0, 0.0),
        base_radius: 0.6,
        apex: Vec3::new(0.0, 1.0, 0.0),
        apex_radius: 0.2,
        capped: true,
    };
    let moved = Transform::new(
        DMat4::from_translation(DVec3::new(0.5, 0.0, -1.0))
            * DMat4::from_rotation_y(0.7)
            * DMat4::from_scale(DVec3::new(2.0, 0.5, 1.0)),
    )
    .unwrap();
    let mut objects = vec![
        object(Shape::Sphere { center: sphere.center, radius: sphere.radius }),
        object(Shape::Cone {
            base: cone.base,
            base_radius: cone.base_radius,
            apex: cone.apex,
            apex_radius: cone.apex_radius,
            capped: true,
        }),
        object(Shape::Triangle { vertices: TRI }),
        object(Shape::Mesh(Arc::new(common::scene::generate::icosphere(1)))),
        object(Shape::Sphere { center: Vec3::ZERO, radius: 1.0 }),
    ];
    objects[4].transform = Some(Box::new(moved));
    let scene = scene_of(objects);
    let bf = BruteForce::new(&scene);
    let mut stats = RayStats::default();
    let (mut checked, mut bad, mut naive_bad) = (0usize, Vec::new(), 0usize);
    for ray in all_rays() {
        for t_max in T_MAX_VALUES {
            checked += 1;
            let t_ok = |t: f32| t.is_finite() && t > 0.0;
            if let Some(t) = sphere.intersect(&ray, t_max).filter(|&t| !t_ok(t)) {
                bad.push(format!("sphere t={t} for {ray:?}, t_max {t_max}"));
            }
            // Roots may overflow to −∞ for an origin near f32::MAX, but never be NaN.
            if let Some((t0, t1)) = sphere.roots(&ray).filter(|r| r.0.is_nan() || r.1.is_nan()) {
                bad.push(format!("sphere roots {t0}, {t1} for {ray:?}"));
            }
            if let Some((t, part)) = cone.intersect(&ray, t_max) {
                let sp = cone.surface(&ray, t, part);
                if !(t_ok(t) && sp.point.is_finite() && sp.normal.is_finite() && sp.error.is_finite()) {
                    bad.push(format!("cone t={t} {sp:?} for {ray:?}, t_max {t_max}"));
                }
            }
            if let Some(h) =
                triangle::intersect(TRI, &TriangleRay::new(&ray), t_max).filter(|h| !(t_ok(h.t) && h.b.is_finite()))
            {
                bad.push(format!("triangle {h:?} for {ray:?}, t_max {t_max}"));
            }
            if let Some(h) = bf.intersect(&ray, t_max, &mut stats).filter(|h| !finite_hit(h)) {
                bad.push(format!("brute force {h:?} for {ray:?}, t_max {t_max}"));
            }
            let _ = bf.occluded(&ray, t_max, &mut stats);
            naive_bad += usize::from(watertight_reject_if(TRI, &ray, t_max).is_some_and(|t| !t_ok(t)));
        }
    }
    eprintln!(
        "T8: {checked} (ray, t_max) pairs through sphere, cone, triangle and brute force: {} non-finite hits; \
         negative control (reject-if range checks): {naive_bad} non-finite triangle hits",
        bad.len()
    );
    assert!(bad.is_empty(), "T8: non-finite hits, e.g. {:?}", &bad[..bad.len().min(5)]);
    assert!(naive_bad > 0, "T8: the negative control should return NaN hits");
}

/// The f64 reference of a ray against the unit triangle and a sphere: t, or `None`.
fn reference_triangle_t(ray: &Ray) -> Option<f64> {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    if d.z == 0.0 {
        return None;
    }
    let t = -o.z / d.z;
    let p = o + t * d;
    (t > 0.0 && p.x > 0.0 && p.y > 0.0 && p.x + p.y < 1.0).then_some(t)
}

#[test]
fn t8_axis_aligned_rays_with_signed_zeros() {
    let mut rng = Rng::new(80);
    let sphere = Sphere { center: Vec3::new(0.3, -0.2, 0.1), radius: 0.7 };
    let (mut decisive, mut disagree, mut sign_differs) = (0, 0, 0);
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    for _ in 0..20_000 {
        let o = rng.in_cube(2.0).as_vec3();
        let axis = axes[rng.below(3)] * if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
        // The same direction with +0.0 and with −0.0 in its zero components.
        let pos = axis.map(|c| if c == 0.0 { 0.0 } else { c });
        let neg = axis.map(|c| if c == 0.0 { -0.0 } else { c });
        let (rp, rn) = (Ray::new(o, pos), Ray::new(o, neg));
        let tri = |r: &Ray| triangle::intersect(TRI, &TriangleRay::new(r), f32::INFINITY);
        if tri(&rp) != tri(&rn) || sphere.intersect(&rp, f32::INFINITY) != sphere.intersect(&rn, f32::INFINITY) {
            sign_differs += 1;
        }
        // Against the f64 reference, away from the triangle's edges and the
        // sphere's silhouette (where f32 rounding decides).
        let (od, dd) = (rp.origin.as_dvec3(), rp.dir.as_dvec3());
        let p = od + dd * (-od.z / dd.z);
        let near_edge = dd.z != 0.0 && [p.x, p.y, 1.0 - p.x - p.y].iter().any(|e| e.abs() < 1e-5);
        if !near_edge {
            decisive += 1;
            let got = tri(&rp).map(|h| f64::from(h.t));
            let want = reference_triangle_t(&rp);
            let agree = match (got, want) {
                (Some(a), Some(b)) => (a - b).abs() <= 1e-6 * b.max(1.0),
                (None, None) => true,
                _ => false,
            };
            disagree += usize::from(!agree);
        }
        let f = (rp.origin - sphere.center).as_dvec3();
        let l = f - f.dot(dd) * dd;
        let margin = (l.length() - f64::from(sphere.radius)).abs();
        if margin > 1e-5 {
            decisive += 1;
            let b = f.dot(dd);
            let disc = b * b - (f.dot(f) - f64::from(sphere.radius).powi(2));
            let want = (disc >= 0.0)
                .then(|| [-b - disc.sqrt(), -b + disc.sqrt()])
                .and_then(|r| r.into_iter().find(|&t| t > 0.0));
            let got = sphere.intersect(&rp, f32::INFINITY).map(f64::from);
            disagree += usize::from(match (got, want) {
                (Some(a), Some(b)) => (a - b).abs() > 1e-5 * b.max(1.0),
                (None, None) => false,
                _ => true,
            });
        }
    }
    // Rays from exactly a vertex or an edge point, along the axes, ±0.0.
    for o in
        [Vec3::new(0.0, 0.0, -1.0), Vec3::new(-0.0, -0.0, -1.0), Vec3::new(0.5, 0.0, -1.0), Vec3::new(0.5, 0.5, -1.0)]
    {
        let (a, b) = (Ray::new(o, Vec3::new(0.0, 0.0, 1.0)), Ray::new(o, Vec3::new(-0.0, -0.0, 1.0)));
        let (ha, hb) = (
            triangle::intersect(TRI, &TriangleRay::new(&a), 2.0),
            triangle::intersect(TRI, &TriangleRay::new(&b), 2.0),
        );
        assert_eq!(ha, hb, "T8: +0.0 and −0.0 directions from {o} disagree");
        let h = ha.unwrap_or_else(|| panic!("T8: the ray from {o} along +z through a vertex or an edge missed"));
        assert!(h.t == 1.0 && h.b.is_finite(), "T8: {h:?}");
    }
    eprintln!(
        "T8 axis-aligned: {decisive} decisive cases, {disagree} disagree with f64; {sign_differs} differ by the sign of 0"
    );
    assert_eq!((disagree, sign_differs), (0, 0), "T8: axis-aligned rays");
}

// ---------------------------------------------------------------------------
// T11: NaN fuzz of the shading functions
// ---------------------------------------------------------------------------

/// The next float above `x` (one ulp further from 0 for positive x).
fn up(x: f32) -> f32 {
    f32::from_bits(x.to_bits() + 1)
}

fn adversarial_lights(p: Vec3, rng: &mut Rng) -> Vec<Light> {
    let color = Rgb::new(1.0, 0.5, 0.25);
    let mut lights = Vec::new();
    for position in [
        p,
        Vec3::new(up(p.x), p.y, p.z),
        p + rng.unit_vector().as_vec3(),
        // Far, but with |p − light|² still finite (see t11_light_beyond_1e19 below).
        p + rng.unit_vector().as_vec3() * 1e18,
        p + rng.unit_vector().as_vec3() * 1e-3,
    ] {
        for attenuation in [Vec3::X, Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 0.5, 0.25)] {
            lights.push(Light::Point { position, color, attenuation });
            lights.push(Light::Spot {
                position,
                direction: rng.unit_vector().as_vec3(),
                cone_angle: rng.range(0.01, std::f64::consts::FRAC_PI_2) as f32,
                falloff: [0.0, 0.5, 2.0, 50.0][rng.below(4)],
                color,
                attenuation,
            });
        }
    }
    lights.push(Light::Directional { direction: rng.unit_vector().as_vec3(), color });
    lights
}

/// The naive Phong lobe without the clamp: `(R·V)^n`.
fn phong_lobe_naive(r: Vec3, v: Vec3, n: f32) -> f32 {
    r.dot(v).powf(n)
}

#[test]
fn t11_shading_functions_never_return_nan() {
    let mut rng = Rng::new(110);
    let (mut evaluated, mut non_finite, mut naive_nan) = (0usize, Vec::new(), 0usize);
    for i in 0..400 {
        let p = (rng.unit_vector() * rng.log_uniform(-3.0, 3.0)).as_vec3();
        let n = rng.unit_vector().as_vec3();
        let lights = adversarial_lights(p, &mut rng);
        for l in &lights {
            evaluated += 1;
            if let Some(s) = light::sample(l, p) {
                if !(s.direction.is_finite() && s.distance > 0.0 && !s.distance.is_nan() && s.irradiance.is_finite()) {
                    non_finite.push(format!("light::sample {l:?} at {p}: {s:?}"));
                }
            }
        }
        let mut scene = scene_of(vec![object(Shape::Sphere { center: Vec3::ZERO, radius: 1.0 })]);
        scene.lights = lights;
        scene.materials = [0.0, 0.5, 1.0, 32.5, 1000.0]
            .iter()
            .map(|&shininess| Material { ks: 0.8, kd: 0.6, ka: 0.1, shininess, ..Material::default() })
            .collect();
        // Viewing directions: random, along ±N, 1 ulp longer than unit, and the
        // mirror direction of a light (R = V exactly).
        let mirror = lights_mirror(&scene.lights[2], p, n);
        for wo in [rng.unit_vector().as_vec3(), n, -n, n * up(1.0), mirror] {
            for material in 0..scene.materials.len() as u32 {
                let hit = Hit {
                    t: 1.0,
                    point: p,
                    point_error: Vec3::ZERO,
                    geometric_normal: n,
                    shading_normal: n,
                    front_face: true,
                    uv: Default::default(),
                    object: 0,
                    primitive: 0,
                    material,
                };
                evaluated += 1;
                let c = phong::local(&scene, &hit, wo, |_, _| Rgb::ONE);
                if !c.is_finite() {
                    non_finite.push(format!("phong::local material {material} at {p}, n {n}, wo {wo}: {c}"));
                }
                if i == 0 && material == 3 {
                    // Negative control: the unclamped lobe on the same inputs.
                    for l in &scene.lights {
                        if let Some(s) = light::sample(l, p) {
                            let r = 2.0 * n.dot(s.direction) * n - s.direction;
                            naive_nan += usize::from(phong_lobe_naive(r, wo, 32.5).is_nan());
                        }
                    }
                }
            }
        }
    }
    eprintln!(
        "T11: {evaluated} evaluations of light::sample and phong::local, {} non-finite; negative control \
         (unclamped (R·V)^32.5): {naive_nan} NaN",
        non_finite.len()
    );
    assert!(non_finite.is_empty(), "T11: {:?}", &non_finite[..non_finite.len().min(5)]);
    assert!(naive_nan > 0, "T11: the negative control should produce NaN");
}

/// The direction R of `light` mirrored about `n` at `p` (where the highlight peaks).
fn lights_mirror(light: &Light, p: Vec3, n: Vec3) -> Vec3 {
    light::sample(light, p).map_or(n, |s| 2.0 * n.dot(s.direction) * n - s.direction)
}

/// A point light so far away that |L − P|² overflows f32: a2 scales before squaring,
/// so the distance stays finite, the direction unit, and no 0·∞ appears.
#[test]
fn t11_light_beyond_1e19() {
    let light = Light::Point { position: Vec3::new(0.0, 0.0, 1e20), color: Rgb::ONE, attenuation: Vec3::X };
    let s = light::sample(&light, Vec3::ZERO).expect("the light is not at the point");
    assert!(s.irradiance.is_finite() && s.direction.is_finite(), "{s:?}");
    assert_eq!((s.direction, s.distance, s.irradiance), (Vec3::Z, 1e20, Rgb::ONE));
    let quadratic =
        Light::Point { position: Vec3::new(0.0, 3e38, 3e38), color: Rgb::ONE, attenuation: Vec3::new(1.0, 0.0, 1.0) };
    let s = light::sample(&quadratic, Vec3::ZERO).unwrap();
    assert!(s.irradiance.is_finite() && (s.direction.length() - 1.0).abs() < 1e-6, "{s:?}");
}
