//! From a surface point to texture coordinates (u, v), and from the point's screen
//! derivatives ∂p/∂x, ∂p/∂y to the derivatives of (u, v) that filtering needs
//! (DESIGN §5, textures.md §2).
//!
//! All of these work on q, the point in the texture's space (the object-space point
//! relative to the sphere's centre, through the texture's transform), and its
//! derivatives; each derivative is the chain rule ∂u/∂x = ∇u · ∂q/∂x.
//!
//! | mapping | (u, v) | ∇u, ∇v |
//! |---|---|---|
//! | spherical | u = ½ + atan2(q_x, q_z)/(2π), v = 1 − atan2(ρ, q_y)/π, ρ = √(q_x² + q_z²) | ∇u = (q_z, 0, −q_x)/(2πρ²); ∇v = −∇θ/π, ∇θ = (q_x q_y/ρ, −ρ, q_z q_y/ρ)/\|q\|² |
//! | cylindrical | u as spherical, v = q_y | ∇u as spherical, ∇v = (0, 1, 0) |
//! | planar | u = q_x, v = q_y | (1, 0, 0), (0, 1, 0) |
//! | uv (meshes) | Σ bᵢ·uvᵢ with the hit's barycentrics | through the barycentric differentials ([`mesh_uv_derivatives`]) |
//!
//! **Sphere map.** The +y pole is v = 1 (image row 0), the point facing +z is the
//! image centre (½, ½), +x is u = ¾ (east to the right seen from +z). atan2, not
//! acos: it is well conditioned at the poles and needs no clamp, and atan2(0, 0) = 0
//! in IEEE arithmetic, so the poles give (½, 1) and (½, 0), never NaN. The seam is
//! at −z, where u jumps from 1 to 0; with repeat in u the lookups on both sides
//! agree. Its derivatives are analytic, so they do not see the seam (finite
//! differences of u across it would be huge and blur a line of pixels). ∇u grows like
//! 1/ρ towards the poles — the map really is compressed there — and is 0 exactly on
//! the axis (ρ = 0), where it is undefined.

use common::math::{Vec2, Vec3};

/// Texture coordinates and their derivatives along the image's x and y (one pixel
/// step each).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvFootprint {
    /// (u, v).
    pub uv: Vec2,
    /// ∂(u, v)/∂x.
    pub duvdx: Vec2,
    /// ∂(u, v)/∂y.
    pub duvdy: Vec2,
}

impl UvFootprint {
    /// A point with no footprint.
    #[must_use]
    pub fn at(uv: Vec2) -> Self {
        Self { uv, duvdx: Vec2::ZERO, duvdy: Vec2::ZERO }
    }

    /// The same with every non-finite derivative component set to 0 and the rest
    /// clamped to ±10⁸ (pbrt-v4's rule), so a degenerate mapping never makes a NaN.
    #[must_use]
    pub fn sanitized(self) -> Self {
        let clean = |v: Vec2| v.to_array().map(|c| if c.is_finite() { c.clamp(-1e8, 1e8) } else { 0.0 }).into();
        Self { uv: self.uv, duvdx: clean(self.duvdx), duvdy: clean(self.duvdy) }
    }
}

const TAU: f32 = std::f32::consts::TAU;
const PI: f32 = std::f32::consts::PI;

/// The sphere map's (u, v) at q (module docs).
#[must_use]
pub fn sphere_uv(q: Vec3) -> Vec2 {
    // assignment: begin the sphere map
    let rho = (q.x * q.x + q.z * q.z).sqrt();
    Vec2::new(0.5 + q.x.atan2(q.z) / TAU, 1.0 - rho.atan2(q.y) / PI)
    // assignment: end
}

/// ∇u of the sphere (and cylinder) map: (q_z, 0, −q_x)/(2πρ²), 0 on the axis.
fn longitude_gradient(q: Vec3) -> Vec3 {
    let rho2 = q.x * q.x + q.z * q.z;
    if rho2 > 0.0 { Vec3::new(q.z, 0.0, -q.x) / (TAU * rho2) } else { Vec3::ZERO }
}

/// ∇θ of the angle θ = atan2(ρ, q_y) from +y: (q_x q_y/ρ, −ρ, q_z q_y/ρ)/|q|², and 0 on
/// the y axis (ρ = 0), where it is undefined.
fn colatitude_gradient(q: Vec3) -> Vec3 {
    let rho = (q.x * q.x + q.z * q.z).sqrt();
    let r2 = q.length_squared();
    if rho > 0.0 && r2 > 0.0 { Vec3::new(q.x * q.y / rho, -rho, q.z * q.y / rho) / r2 } else { Vec3::ZERO }
}

/// The sphere map at q with derivatives from ∂q/∂x, ∂q/∂y (module docs).
#[must_use]
pub fn spherical(q: Vec3, dqdx: Vec3, dqdy: Vec3) -> UvFootprint {
    let du = longitude_gradient(q);
    let dv = -colatitude_gradient(q) / PI;
    UvFootprint {
        uv: sphere_uv(q),
        duvdx: Vec2::new(du.dot(dqdx), dv.dot(dqdx)),
        duvdy: Vec2::new(du.dot(dqdy), dv.dot(dqdy)),
    }
    .sanitized()
}

/// The cylindrical map around the y axis: u as the sphere map's, v = q_y.
#[must_use]
pub fn cylindrical(q: Vec3, dqdx: Vec3, dqdy: Vec3) -> UvFootprint {
    let du = longitude_gradient(q);
    UvFootprint {
        uv: Vec2::new(0.5 + q.x.atan2(q.z) / TAU, q.y),
        duvdx: Vec2::new(du.dot(dqdx), dqdx.y),
        duvdy: Vec2::new(du.dot(dqdy), dqdy.y),
    }
    .sanitized()
}

/// The planar map: (u, v) = (q_x, q_y).
#[must_use]
pub fn planar(q: Vec3, dqdx: Vec3, dqdy: Vec3) -> UvFootprint {
    UvFootprint { uv: q.truncate(), duvdx: dqdx.truncate(), duvdy: dqdy.truncate() }.sanitized()
}

/// The gradients (∇u, ∇v) of a sphere's own (u, v) = (φ/2π, θ/π) (a1's: φ around y
/// from +z towards +x, θ from +y), what `mapping = "uv"` reads on a sphere, at
/// q = P − centre. u is the sphere map's u less ½ (mod 1), so ∇u is the same; v is
/// 1 − the sphere map's v, so ∇v is the negative of its (module docs).
#[must_use]
pub fn sphere_uv_gradients(q: Vec3) -> [Vec3; 2] {
    [longitude_gradient(q), colatitude_gradient(q) / PI]
}

/// The gradients (∇u, ∇v) of a cone's own (u, v) = (φ/2π, s/h) (a1's: φ the angle
/// around the unit axis `axis` in the frame `axis.any_orthonormal_pair()`, s the
/// height along it of the cone's `height`), at q = P − base. With (x, y) = (q·e₁, q·e₂)
/// and ρ² = x² + y², ∇φ = (x·e₂ − y·e₁)/ρ² and ∇s = axis. A cap's v is constant, and
/// so is s across the cap's plane. On the axis (ρ = 0), where φ is undefined, ∇u is 0.
#[must_use]
pub fn cone_uv_gradients(axis: Vec3, height: f32, q: Vec3) -> [Vec3; 2] {
    let (e1, e2) = axis.any_orthonormal_pair();
    let (x, y) = (q.dot(e1), q.dot(e2));
    let rho2 = x * x + y * y;
    let du = if rho2 > 0.0 { (x * e2 - y * e1) / (TAU * rho2) } else { Vec3::ZERO };
    [du, if height > 0.0 { axis / height } else { Vec3::ZERO }]
}

/// The derivatives (∂b₁, ∂b₂) of the barycentrics of triangle `p` along a
/// displacement `dp` in its plane: the least-squares solution of
/// dp = (p₁ − p₀)·∂b₁ + (p₂ − p₀)·∂b₂ (exact for dp in the plane), from the normal
/// equations; in `f64`, and (0, 0) for a triangle of zero area.
#[must_use]
pub fn barycentric_derivatives(p: [Vec3; 3], dp: Vec3) -> Vec2 {
    let (e1, e2) = ((p[1] - p[0]).as_dvec3(), (p[2] - p[0]).as_dvec3());
    let d = dp.as_dvec3();
    let (a, b, c) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let det = a * c - b * b;
    if det.is_nan() || det <= 0.0 || det.is_infinite() {
        return Vec2::ZERO;
    }
    let (r1, r2) = (e1.dot(d), e2.dot(d));
    Vec2::new(((c * r1 - b * r2) / det) as f32, ((a * r2 - b * r1) / det) as f32)
}

/// The uv derivatives of a mesh triangle with vertices `p` and texture coordinates
/// `uv` for the point derivatives ∂p/∂x, ∂p/∂y (in the triangle's space):
/// ∂uv = (uv₁ − uv₀)·∂b₁ + (uv₂ − uv₀)·∂b₂. A triangle of zero uv area has zero
/// derivatives, and so is looked up at level 0.
#[must_use]
pub fn mesh_uv_derivatives(p: [Vec3; 3], uv: [Vec2; 3], dpdx: Vec3, dpdy: Vec3) -> (Vec2, Vec2) {
    let (du1, du2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let along = |dp: Vec3| {
        let db = barycentric_derivatives(p, dp);
        du1 * db.x + du2 * db.y
    };
    (along(dpdx), along(dpdy))
}

/// The mesh-uv footprint: `uv` (the hit's interpolated texture coordinates) with the
/// derivatives of [`mesh_uv_derivatives`].
#[must_use]
pub fn mesh_uv(uv: Vec2, p: [Vec3; 3], uvs: [Vec2; 3], dpdx: Vec3, dpdy: Vec3) -> UvFootprint {
    let (duvdx, duvdy) = mesh_uv_derivatives(p, uvs, dpdx, dpdy);
    UvFootprint { uv, duvdx, duvdy }.sanitized()
}

#[cfg(test)]
mod tests {
    use super::*;
    use a1_casting::cone::{Cone, ConePart};
    use a1_casting::sphere::Sphere;
    use common::math::DVec3;
    use common::ray::Ray;

    /// The (u, v) a1 gives the point `p` of a surface (`surface(ray, t)` with the ray
    /// starting at p and t = 0), against its gradients: ∇u·d and ∇v·d match central
    /// differences of a1's (u, v) along tangent steps d, away from the seam u = 0.
    fn check_gradients(uv_at: impl Fn(Vec3) -> Vec2, gradients: [Vec3; 2], p: Vec3, tangents: [Vec3; 2]) {
        let h = 1e-3;
        for d in tangents {
            let (a, b) = (uv_at(p + h * d), uv_at(p - h * d));
            let numeric = (a - b) / (2.0 * h);
            let analytic = Vec2::new(gradients[0].dot(d), gradients[1].dot(d));
            assert!((numeric - analytic).abs().max_element() < 2e-3, "at {p:?} along {d:?}: {numeric:?} {analytic:?}");
        }
    }

    #[test]
    fn a_spheres_own_uv_has_the_gradients_given() {
        let (center, radius) = (Vec3::new(0.5, -1.0, 2.0), 1.5);
        let sphere = Sphere { center, radius };
        let uv_at = |p: Vec3| sphere.surface(&Ray::new(p, Vec3::X), 0.0).uv;
        for (theta, phi) in [(0.4f32, 0.7f32), (1.5, 2.0), (2.6, 4.0), (1.0, 5.5)] {
            let n = Vec3::new(theta.sin() * phi.sin(), theta.cos(), theta.sin() * phi.cos());
            let (t1, t2) = n.any_orthonormal_pair();
            check_gradients(uv_at, sphere_uv_gradients(radius * n), center + radius * n, [t1, t2]);
        }
    }

    #[test]
    fn a_cones_own_uv_has_the_gradients_given() {
        let cone = Cone::new(Vec3::new(0.2, -0.5, 0.1), 1.0, Vec3::new(0.6, 1.5, -0.4), 0.4, true);
        let (axis, height, slope) = cone.frame();
        let (e1, e2) = axis.any_orthonormal_pair();
        for (s, phi) in [(0.3f32, 0.5f32), (1.1, 2.5), (1.8, 4.2)] {
            let radial = phi.cos() * e1 + phi.sin() * e2;
            let tangent = -phi.sin() * e1 + phi.cos() * e2;
            // The side: the tangent around, and along the slant.
            let p = cone.base + s * axis + (cone.base_radius + slope * s) * radial;
            let uv_at = |q: Vec3| cone.surface(&Ray::new(q, axis), 0.0, ConePart::Side).uv;
            let slant = (axis + slope * radial).normalize();
            check_gradients(uv_at, cone_uv_gradients(axis, height, p - cone.base), p, [tangent, slant]);
            // The base cap: around and outwards, v constant.
            let p = cone.base + 0.5 * radial;
            let uv_at = |q: Vec3| cone.surface(&Ray::new(q, axis), 0.0, ConePart::BaseCap).uv;
            check_gradients(uv_at, cone_uv_gradients(axis, height, p - cone.base), p, [tangent, radial]);
        }
    }

    /// The sphere map in f64, to test the f32 one against.
    fn sphere_uv_f64(q: DVec3) -> (f64, f64) {
        let rho = (q.x * q.x + q.z * q.z).sqrt();
        (0.5 + q.x.atan2(q.z) / std::f64::consts::TAU, 1.0 - rho.atan2(q.y) / std::f64::consts::PI)
    }

    #[test]
    fn the_six_axis_points() {
        assert_eq!(sphere_uv(Vec3::Z), Vec2::new(0.5, 0.5), "+z faces the viewer: lon 0, lat 0");
        assert_eq!(sphere_uv(Vec3::X), Vec2::new(0.75, 0.5), "+x is 90°E, on the right");
        assert_eq!(sphere_uv(-Vec3::X), Vec2::new(0.25, 0.5));
        assert_eq!(sphere_uv(Vec3::Y), Vec2::new(0.5, 1.0), "+y pole: v = 1, image row 0");
        assert_eq!(sphere_uv(Vec3::new(0.0, -1.0, 0.0)), Vec2::new(0.5, 0.0));
        assert_eq!(sphere_uv(-Vec3::Y).y, 0.0, "(−0, −1, −0): u is atan2(−0, −0), v still 0");
        let back = sphere_uv(-Vec3::Z);
        assert!((back.x == 1.0 || back.x == 0.0) && back.y == 0.5, "{back}");
        assert_eq!(sphere_uv(Vec3::new(-0.0, 0.0, -1.0)).x, 0.0, "the sign of zero picks the side");
    }

    #[test]
    fn no_nan_at_the_poles_or_the_centre() {
        for q in [Vec3::Y, -Vec3::Y, Vec3::new(0.0, 2.0, -0.0), Vec3::ZERO, Vec3::new(1e-30, 1.0, 0.0)] {
            let f = spherical(q, Vec3::new(0.01, 0.02, 0.03), Vec3::new(-0.03, 0.0, 0.01));
            assert!(f.uv.is_finite() && f.duvdx.is_finite() && f.duvdy.is_finite(), "{q}: {f:?}");
            let c = cylindrical(q, Vec3::X, Vec3::Z);
            assert!(c.uv.is_finite() && c.duvdx.is_finite() && c.duvdy.is_finite(), "{q}: {c:?}");
        }
    }

    #[test]
    fn the_sphere_map_matches_f64_and_its_gradients_match_differences() {
        for k in 0..2000 {
            let t = k as f64 * 0.618_033_988_75;
            let q = DVec3::new((t * 7.1).sin(), (t * 3.3).cos() * 0.9, (t * 5.7).cos()) * (0.5 + (t % 1.0));
            let uv = sphere_uv(q.as_vec3());
            let (u, v) = sphere_uv_f64(q.as_vec3().as_dvec3());
            assert!((f64::from(uv.x) - u).abs() < 1e-6 && (f64::from(uv.y) - v).abs() < 1e-6, "{q}");
            // Analytic derivatives against central differences in f64, away from seam and poles.
            let rho = (q.x * q.x + q.z * q.z).sqrt();
            if rho < 0.2 * q.length() || (q.z < 0.0 && q.x.abs() < 0.1) {
                continue;
            }
            let d = DVec3::new(0.3, -0.2, 0.5) * 1e-2;
            let h = 1e-4;
            let (u1, v1) = sphere_uv_f64(q.as_vec3().as_dvec3() + h * d);
            let (u0, v0) = sphere_uv_f64(q.as_vec3().as_dvec3() - h * d);
            let f = spherical(q.as_vec3(), d.as_vec3(), Vec3::ZERO);
            let (du, dv) = ((u1 - u0) / (2.0 * h), (v1 - v0) / (2.0 * h));
            assert!((f64::from(f.duvdx.x) - du).abs() < 1e-5 * (1.0 + du.abs()), "{q}: {} vs {du}", f.duvdx.x);
            assert!((f64::from(f.duvdx.y) - dv).abs() < 1e-5 * (1.0 + dv.abs()), "{q}: {} vs {dv}", f.duvdx.y);
        }
    }

    #[test]
    fn the_seam_is_continuous_under_repeat_and_its_derivatives_do_not_see_it() {
        // Either side of −z: u → 1 and u → 0, which repeat makes the same place.
        let eps = 1e-4;
        let (left, right) = (sphere_uv(Vec3::new(-eps, 0.3, -1.0)), sphere_uv(Vec3::new(eps, 0.3, -1.0)));
        assert!(left.x < 0.001 && right.x > 0.999, "{left} {right}");
        assert!((left.x + 1.0 - right.x).abs() < 1e-4 && left.y == right.y);
        let d = Vec3::new(0.01, 0.0, 0.0);
        let (a, b) = (spherical(Vec3::new(-eps, 0.3, -1.0), d, d), spherical(Vec3::new(eps, 0.3, -1.0), d, d));
        assert!((a.duvdx - b.duvdx).abs().max_element() < 1e-6, "{a:?} {b:?}");
        assert!(a.duvdx.x.abs() < 0.01, "a small footprint, not a huge one: {a:?}");
    }

    #[test]
    fn planar_and_cylindrical() {
        let f = planar(Vec3::new(0.25, -2.0, 7.0), Vec3::new(1.0, 2.0, 3.0), Vec3::new(-1.0, 0.5, 0.0));
        assert_eq!(
            f,
            UvFootprint { uv: Vec2::new(0.25, -2.0), duvdx: Vec2::new(1.0, 2.0), duvdy: Vec2::new(-1.0, 0.5) }
        );
        let c = cylindrical(Vec3::new(1.0, 3.5, 0.0), Vec3::new(0.0, 0.5, 0.1), Vec3::Y);
        assert_eq!(c.uv, Vec2::new(0.75, 3.5));
        assert_eq!(c.duvdx, Vec2::new(-0.1 / TAU, 0.5));
        assert_eq!(c.duvdy, Vec2::new(0.0, 1.0));
    }

    #[test]
    fn mesh_uv_derivatives_follow_the_parameterisation() {
        // A right triangle in the z = 1 plane, uv = 2·(x, y) + (0.5, 0).
        let p = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 0.0, 1.0), Vec3::new(0.0, 1.0, 1.0)];
        let uv = [Vec2::new(0.5, 0.0), Vec2::new(2.5, 0.0), Vec2::new(0.5, 2.0)];
        let (dx, dy) = mesh_uv_derivatives(p, uv, Vec3::new(0.25, 0.0, 0.0), Vec3::new(0.125, 0.5, 0.0));
        assert_eq!((dx, dy), (Vec2::new(0.5, 0.0), Vec2::new(0.25, 1.0)));
        // A displacement off the plane counts only its in-plane part (least squares).
        let (dz, _) = mesh_uv_derivatives(p, uv, Vec3::new(0.25, 0.0, 3.0), Vec3::ZERO);
        assert_eq!(dz, Vec2::new(0.5, 0.0));
        // Degenerate triangles: no NaN, zero derivatives.
        let flat = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        assert_eq!(mesh_uv_derivatives(flat, uv, Vec3::X, Vec3::Y), (Vec2::ZERO, Vec2::ZERO));
        assert_eq!(mesh_uv_derivatives(p, [Vec2::ONE; 3], Vec3::X, Vec3::Y), (Vec2::ZERO, Vec2::ZERO));
        let f = mesh_uv(Vec2::splat(0.7), p, uv, Vec3::splat(f32::NAN), Vec3::X);
        assert_eq!((f.uv, f.duvdx, f.duvdy), (Vec2::splat(0.7), Vec2::ZERO, Vec2::new(2.0, 0.0)));
    }
}
