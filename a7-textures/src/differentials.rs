//! Ray differentials (H. Igehy, "Tracing Ray Differentials", SIGGRAPH '99; as in
//! pbrt-v4): how a ray's origin O and unit direction D change from one pixel to the
//! next, and so how large a footprint each sample has on the surfaces it meets, also
//! after mirror reflection and refraction (textures.md §3.3).
//!
//! Differentials rather than ray cones: every secondary ray of a Whitted tracer is
//! specular, which is exactly what differentials transfer exactly (to first order),
//! spheres have an exact ∂N, they give the footprint's two axes (which anisotropic
//! filtering needs, and which made the largest measured difference, §3.5), and their
//! 12 floats a ray cost nothing that matters next to a CPU BVH traversal.
//!
//! # The formulas (one screen axis; the other is the same)
//!
//! Camera (DESIGN §4): the ray through image-plane point (j, k) has
//! r = P00 − O + j·Δj − k·Δk ([`Camera::plane_offset`]) and D = r/|r|, so with
//! ∂r = Δj (one column) or −Δk (one row down):
//!
//! ```text
//! ∂O = 0,   ∂D = ((r·r)·∂r − (r·∂r)·r) / |r|³
//! ```
//!
//! (a thin lens keeps its lens point fixed and aims at the focal-plane point
//! (f/d)·r, so ∂O = 0 and ∂D is the same with r ← (f/d)·r − lens offset, ∂r ← (f/d)·∂r).
//! The footprint is one pixel spacing whatever the supersampling level, so shared
//! corner samples stay pure functions of their image-plane point.
//!
//! Transfer to a hit at parameter t on a surface with unit normal N:
//!
//! ```text
//! ∂t = −((∂O + t·∂D)·N) / (D·N),    ∂P = (∂O + t·∂D) + ∂t·D
//! ```
//!
//! Mirror reflection R = D − 2(D·N)N, from the hit point (∂O′ = ∂P):
//!
//! ```text
//! ∂R = ∂D − 2[(D·N)·∂N + ∂(D·N)·N],    ∂(D·N) = ∂D·N + D·∂N
//! ```
//!
//! Refraction with N facing the incoming ray (N·D < 0) and η = ηₜ/ηᵢ (a6's
//! convention: the index entered over the index left), μ_r = 1/η:
//! T = μ_r·D − μ·N with μ = μ_r(D·N) − (T·N), T·N = −√(1 − μ_r²(1 − (D·N)²)), and
//!
//! ```text
//! ∂T = μ_r·∂D − (μ·∂N + ∂μ·N),    ∂μ = (μ_r − μ_r²(D·N)/(T·N))·∂(D·N)
//! ```
//!
//! ∂N is ∂P/r for a sphere of radius r (turned with N), 0 for a flat triangle, and
//! through the barycentric differentials for interpolated normals
//! ([`interpolated_normal_differential`]).

use common::camera::{Camera, CameraSample, concentric_disc};
use common::math::{Vec2, Vec3};
use common::ray::Ray;

/// A ray with its differentials along the image's x (one column right) and y (one
/// row down). `dir` is unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayDifferential {
    /// O.
    pub origin: Vec3,
    /// D, unit length.
    pub dir: Vec3,
    /// ∂O/∂x.
    pub dodx: Vec3,
    /// ∂O/∂y.
    pub dody: Vec3,
    /// ∂D/∂x.
    pub dddx: Vec3,
    /// ∂D/∂y.
    pub dddy: Vec3,
}

/// A hit point's screen derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitDifferential {
    /// ∂P/∂x.
    pub dpdx: Vec3,
    /// ∂P/∂y.
    pub dpdy: Vec3,
}

impl HitDifferential {
    /// No footprint.
    pub const ZERO: HitDifferential = HitDifferential { dpdx: Vec3::ZERO, dpdy: Vec3::ZERO };
}

/// The derivative of a normalised vector r/|r| along ∂r: ((r·r)∂r − (r·∂r)r)/|r|³.
#[inline]
fn normalized_derivative(r: Vec3, dr: Vec3) -> Vec3 {
    let rr = r.dot(r);
    (rr * dr - r.dot(dr) * r) / (rr * rr.sqrt())
}

/// `v` if every component is finite, else 0: a degenerate case never makes a NaN.
#[inline]
fn finite_or_zero(v: Vec3) -> Vec3 {
    if v.is_finite() { v } else { Vec3::ZERO }
}

impl RayDifferential {
    /// The camera ray of `sample` and its differentials (module docs).
    #[must_use]
    pub fn camera(camera: &Camera, sample: CameraSample) -> Self {
        let (dj, dk) = camera.pixel_steps();
        let r = camera.plane_offset(sample.x, sample.y);
        let lens = camera.lens();
        let ray = camera.sample_ray(sample);
        let (aim, scale) = if lens.is_pinhole() {
            (r, 1.0)
        } else {
            let [xv, yv, _] = camera.basis();
            let disc = concentric_disc(sample.lens) * (0.5 * lens.aperture);
            let scale = lens.focus_distance / camera.spec().distance;
            (r * scale - (disc.x * xv + disc.y * yv), scale)
        };
        Self {
            origin: ray.origin,
            dir: ray.dir,
            dodx: Vec3::ZERO,
            dody: Vec3::ZERO,
            dddx: normalized_derivative(aim, scale * dj),
            dddy: normalized_derivative(aim, scale * dk),
        }
    }

    /// The differentials of a camera `ray` that `camera` made ([`Camera::sample_ray`]),
    /// from the ray alone: the point it aims at lies on the image plane (pinhole) or
    /// the plane of focus (thin lens), whose distance along Zv is known, which gives
    /// back r (or (f/d)·r − lens offset) exactly enough to differentiate. `spacing`
    /// scales the pixel steps (a downsampled render's output pixel is `spacing` of
    /// the finer pixels it averages).
    #[must_use]
    pub fn of_camera_ray(camera: &Camera, ray: &Ray, spacing: f32) -> Self {
        let (dj, dk) = camera.pixel_steps();
        let zv = camera.basis()[2];
        let lens = camera.lens();
        let scale = if lens.is_pinhole() { 1.0 } else { lens.focus_distance / camera.spec().distance };
        let dir = ray.dir.normalize();
        let aim = dir * (scale * camera.spec().distance / dir.dot(zv));
        Self {
            origin: ray.origin,
            dir,
            dodx: Vec3::ZERO,
            dody: Vec3::ZERO,
            dddx: finite_or_zero(normalized_derivative(aim, scale * spacing * dj)),
            dddy: finite_or_zero(normalized_derivative(aim, scale * spacing * dk)),
        }
    }

    /// The ray itself.
    #[must_use]
    pub fn ray(&self) -> Ray {
        Ray::new(self.origin, self.dir)
    }

    /// The hit point's derivatives where this ray meets, at parameter `t`, a surface
    /// with unit normal `n` (either side): the transfer of the module docs. Zero
    /// where the ray runs along the surface (D·N = 0).
    #[must_use]
    pub fn at_hit(&self, t: f32, n: Vec3) -> HitDifferential {
        let d_n = self.dir.dot(n);
        let transfer = |dodx: Vec3, dddx: Vec3| {
            let dp = dodx + t * dddx;
            finite_or_zero(dp - (dp.dot(n) / d_n) * self.dir)
        };
        HitDifferential { dpdx: transfer(self.dodx, self.dddx), dpdy: transfer(self.dody, self.dddy) }
    }

    /// The mirror-reflected ray from hit point `p` with normal `n` (unit, either
    /// side), its derivatives `hit` and the normal's `dndx`, `dndy`.
    #[must_use]
    pub fn reflect(&self, p: Vec3, n: Vec3, hit: &HitDifferential, dndx: Vec3, dndy: Vec3) -> Self {
        let d = self.dir;
        Self {
            origin: p,
            dir: d - 2.0 * d.dot(n) * n,
            dodx: hit.dpdx,
            dody: hit.dpdy,
            dddx: finite_or_zero(reflect_differential(d, n, self.dddx, dndx)),
            dddy: finite_or_zero(reflect_differential(d, n, self.dddy, dndy)),
        }
    }

    /// The refracted ray from hit point `p` with unit normal `n` facing the incoming
    /// ray, its derivatives `hit`, the normal's `dndx`, `dndy` (turned with `n`), and
    /// the relative index `eta` = ηₜ/ηᵢ; `None` under total internal reflection. The
    /// direction is a6's [`refract`](a6_refract::refract::refract).
    #[must_use]
    pub fn refract(&self, p: Vec3, n: Vec3, hit: &HitDifferential, dndx: Vec3, dndy: Vec3, eta: f32) -> Option<Self> {
        let t = a6_refract::refract::refract(-self.dir, n, eta)?;
        Some(Self {
            origin: p,
            dir: t,
            dodx: hit.dpdx,
            dody: hit.dpdy,
            dddx: finite_or_zero(refract_differential(self.dir, n, t, eta, self.dddx, dndx)),
            dddy: finite_or_zero(refract_differential(self.dir, n, t, eta, self.dddy, dndy)),
        })
    }
}

/// ∂R of the mirror direction R = D − 2(D·N)N: ∂D − 2[(D·N)∂N + ∂(D·N)N].
#[must_use]
pub fn reflect_differential(d: Vec3, n: Vec3, dd: Vec3, dn: Vec3) -> Vec3 {
    let d_dn = dd.dot(n) + d.dot(dn);
    dd - 2.0 * (d.dot(n) * dn + d_dn * n)
}

/// ∂T of the refracted direction `t` of `d` through the surface with unit normal `n`
/// facing the incoming ray and relative index `eta` = ηₜ/ηᵢ (module docs).
#[must_use]
pub fn refract_differential(d: Vec3, n: Vec3, t: Vec3, eta: f32, dd: Vec3, dn: Vec3) -> Vec3 {
    let mu_r = 1.0 / eta;
    let (d_n, t_n) = (d.dot(n), t.dot(n));
    let mu = mu_r * d_n - t_n;
    let d_dn = dd.dot(n) + d.dot(dn);
    let d_mu = (mu_r - mu_r * mu_r * d_n / t_n) * d_dn;
    mu_r * dd - (mu * dn + d_mu * n)
}

/// ∂N of a sphere's unit outward normal (P − c)/r along ∂P: ∂P/r (negate it when the
/// normal is negated).
#[must_use]
pub fn sphere_normal_differential(dp: Vec3, radius: f32) -> Vec3 {
    dp / radius
}

/// ∂N of the interpolated, normalised vertex normal n = Σ bᵢ·nᵢ at barycentrics `b`
/// (b₀, b₁, b₂) along barycentric derivatives `db` = (∂b₁, ∂b₂) (∂b₀ = −∂b₁ − ∂b₂;
/// from [`crate::mapping::barycentric_derivatives`]):
/// ∂n = Σ ∂bᵢ·nᵢ, ∂(n/|n|) = (∂n − (n̂·∂n)·n̂)/|n|.
#[must_use]
pub fn interpolated_normal_differential(normals: [Vec3; 3], b: Vec3, db: Vec2) -> Vec3 {
    let n = b.x * normals[0] + b.y * normals[1] + b.z * normals[2];
    let dn = (-db.x - db.y) * normals[0] + db.x * normals[1] + db.y * normals[2];
    let len = n.length();
    let unit = n / len;
    finite_or_zero((dn - unit.dot(dn) * unit) / len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use common::camera::{CameraSpec, ThinLens};
    use common::math::DVec3;

    fn camera() -> Camera {
        let spec = CameraSpec {
            eye: Vec3::new(0.3, 1.0, 2.0),
            view: Vec3::new(-0.1, -0.4, -1.0),
            up: Vec3::Y,
            fov_degrees: 50.0,
            distance: 1.0,
        };
        Camera::new(spec, 64, 48).unwrap()
    }

    fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).length() <= tol * (1.0 + b.length())
    }

    /// Where the ray o + t·d meets the plane n·x = c, in f64.
    fn plane_hit(o: DVec3, d: DVec3, n: DVec3, c: f64) -> DVec3 {
        o + ((c - n.dot(o)) / n.dot(d)) * d
    }

    #[test]
    fn camera_differentials_are_the_neighbouring_rays() {
        for lens in [ThinLens::PINHOLE, ThinLens { aperture: 0.2, focus_distance: 3.0 }] {
            let cam = camera().with_lens(lens).unwrap();
            for (x, y) in [(0.0, 0.0), (31.5, 20.25), (63.0, 47.0)] {
                let s = CameraSample { x, y, lens: Vec2::new(0.3, 0.8) };
                let rd = RayDifferential::camera(&cam, s);
                assert_eq!(rd.ray(), cam.sample_ray(s));
                let h = 1e-2;
                let at = |dx: f32, dy: f32| cam.sample_ray(CameraSample { x: x + dx, y: y + dy, ..s });
                let fd_x = (at(h, 0.0).dir - at(-h, 0.0).dir) / (2.0 * h);
                let fd_y = (at(0.0, h).dir - at(0.0, -h).dir) / (2.0 * h);
                assert!(close(rd.dddx, fd_x, 1e-3) && close(rd.dddy, fd_y, 1e-3), "{rd:?} {fd_x} {fd_y}");
                assert_eq!((rd.dodx, rd.dody), (Vec3::ZERO, Vec3::ZERO), "the lens point is held");
                assert!(at(h, 0.0).origin == rd.origin);
                // The same, rebuilt from the ray alone (as a7's integrator does).
                let again = RayDifferential::of_camera_ray(&cam, &rd.ray(), 1.0);
                assert!(close(again.dddx, rd.dddx, 1e-5) && close(again.dddy, rd.dddy, 1e-5), "{again:?}");
                let twice = RayDifferential::of_camera_ray(&cam, &rd.ray(), 2.0);
                assert!(close(twice.dddx, 2.0 * rd.dddx, 1e-5), "spacing scales the steps");
            }
        }
    }

    #[test]
    fn the_transfer_is_the_neighbouring_rays_hits() {
        let cam = camera();
        let (n, c) = (DVec3::new(0.0, 1.0, 0.2).normalize(), -0.5);
        for (x, y) in [(10.0, 30.0), (40.0, 44.0)] {
            let s = CameraSample::at(x, y);
            let rd = RayDifferential::camera(&cam, s);
            let hit = |dx: f32, dy: f32| {
                let r = cam.ray(x + dx, y + dy);
                plane_hit(r.origin.as_dvec3(), r.dir.as_dvec3(), n, c)
            };
            let p = hit(0.0, 0.0);
            let t = ((p - rd.origin.as_dvec3()).length()) as f32;
            let d = rd.at_hit(t, n.as_vec3());
            let h = 1e-2;
            let fd_x = ((hit(h, 0.0) - hit(-h, 0.0)) / (2.0 * f64::from(h))).as_vec3();
            let fd_y = ((hit(0.0, h) - hit(0.0, -h)) / (2.0 * f64::from(h))).as_vec3();
            assert!(close(d.dpdx, fd_x, 1e-3) && close(d.dpdy, fd_y, 1e-3), "{d:?} {fd_x} {fd_y}");
            assert!(d.dpdx.dot(n.as_vec3()).abs() < 1e-6, "in the plane");
        }
        let grazing = RayDifferential { dir: Vec3::X, ..RayDifferential::camera(&cam, CameraSample::at(1.0, 1.0)) };
        assert_eq!(grazing.at_hit(2.0, Vec3::Y), HitDifferential::ZERO, "D·N = 0: no NaN");
    }

    /// Mirrors a point or vector through the plane z = 0.
    fn mirror(v: Vec3) -> Vec3 {
        Vec3::new(v.x, v.y, -v.z)
    }

    #[test]
    fn through_a_flat_mirror_the_footprint_is_the_unfolded_views() {
        // The mirror z = 0 faces the camera; the reflected rays go on to the plane z = 1.5.
        let spec = CameraSpec {
            eye: Vec3::new(0.2, 0.3, 3.0),
            view: Vec3::new(0.1, -0.2, -1.0),
            up: Vec3::Y,
            fov_degrees: 40.0,
            distance: 1.0,
        };
        let cam = Camera::new(spec, 32, 32).unwrap();
        for (x, y) in [(3.0, 4.0), (16.0, 16.0), (28.5, 30.0)] {
            let rd = RayDifferential::camera(&cam, CameraSample::at(x, y));
            let n = Vec3::Z;
            let t1 = -rd.origin.z / rd.dir.z;
            let p1 = rd.origin + t1 * rd.dir;
            let h1 = rd.at_hit(t1, n);
            let reflected = rd.reflect(p1, n, &h1, Vec3::ZERO, Vec3::ZERO);
            let t2 = (1.5 - reflected.origin.z) / reflected.dir.z;
            let folded = reflected.at_hit(t2, n);
            // The unfolded view: the same ray going straight on through the mirror to
            // the mirror image of the target plane, z = −1.5.
            let unfolded = rd;
            let t = (-1.5 - unfolded.origin.z) / unfolded.dir.z;
            assert!((t - (t1 + t2)).abs() < 1e-5 * t, "the same path length");
            let straight = unfolded.at_hit(t, n);
            assert!(close(folded.dpdx, mirror(straight.dpdx), 1e-5), "{folded:?} {straight:?}");
            assert!(close(folded.dpdy, mirror(straight.dpdy), 1e-5), "{folded:?} {straight:?}");
        }
    }

    #[test]
    fn a_convex_mirror_spreads_the_footprint() {
        // The same ray reflected by a flat mirror and by a unit sphere touching it at
        // the same point: the sphere's ∂N widens the reflected footprint.
        let cam = Camera::new(
            CameraSpec { eye: Vec3::new(0.0, 0.0, 3.0), view: -Vec3::Z, up: Vec3::Y, fov_degrees: 30.0, distance: 1.0 },
            64,
            64,
        )
        .unwrap();
        let rd = RayDifferential::camera(&cam, CameraSample::at(31.5, 31.5));
        let (p, n) = (Vec3::new(rd.dir.x / rd.dir.z * -3.0, rd.dir.y / rd.dir.z * -3.0, 0.0), Vec3::Z);
        let t = (p - rd.origin).length();
        let h = rd.at_hit(t, n);
        let flat = rd.reflect(p, n, &h, Vec3::ZERO, Vec3::ZERO);
        let ball =
            rd.reflect(p, n, &h, sphere_normal_differential(h.dpdx, 1.0), sphere_normal_differential(h.dpdy, 1.0));
        let (a, b) = (flat.at_hit(2.0, Vec3::Z), ball.at_hit(2.0, Vec3::Z));
        assert!(b.dpdx.length() > 2.0 * a.dpdx.length(), "{a:?} {b:?}");
    }

    #[test]
    fn reflection_and_refraction_differentials_match_finite_differences() {
        // Directions D(s) = normalize(D + s·E) and normals N(s) = normalize(N + s·F).
        let (d0, e) = (Vec3::new(0.3, -0.8, -0.5).normalize(), Vec3::new(0.2, 0.1, -0.3));
        let (n0, f) = (Vec3::new(-0.1, 0.9, 0.2).normalize(), Vec3::new(0.05, 0.0, -0.1));
        let d = |s: f32| (d0 + s * e).normalize();
        let n = |s: f32| (n0 + s * f).normalize();
        let dd = normalized_derivative(d0, e);
        let dn = normalized_derivative(n0, f);
        let h = 1e-3;
        let reflect = |s: f32| d(s) - 2.0 * d(s).dot(n(s)) * n(s);
        let fd = (reflect(h) - reflect(-h)) / (2.0 * h);
        assert!(close(reflect_differential(d0, n0, dd, dn), fd, 1e-3), "{fd}");
        for eta in [1.5f32, 1.0 / 1.33, 1.0] {
            let refract = |s: f32| a6_refract::refract::refract(-d(s), n(s), eta).unwrap();
            let fd = (refract(h) - refract(-h)) / (2.0 * h);
            let t = refract(0.0);
            assert!(close(refract_differential(d0, n0, t, eta, dd, dn), fd, 1e-3), "η {eta}: {fd}");
        }
        // And through the ray: origins follow the hit, TIR is None.
        let rd = RayDifferential { origin: Vec3::ZERO, dir: d0, dodx: Vec3::X, dody: Vec3::Y, dddx: dd, dddy: dd };
        let hit = HitDifferential { dpdx: Vec3::X, dpdy: Vec3::Z };
        let out = rd.refract(Vec3::ONE, n0, &hit, dn, dn, 1.5).unwrap();
        assert_eq!((out.origin, out.dodx, out.dody), (Vec3::ONE, Vec3::X, Vec3::Z));
        let grazing = RayDifferential { dir: Vec3::new(1.0, -0.05, 0.0).normalize(), ..rd };
        assert!(grazing.refract(Vec3::ZERO, Vec3::Y, &hit, Vec3::ZERO, Vec3::ZERO, 1.0 / 1.5).is_none());
    }

    #[test]
    fn interpolated_normals_differentiate_through_the_barycentrics() {
        let normals = [Vec3::new(0.0, 0.0, 1.0), Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.0, 0.6, 0.8)];
        let b = Vec3::new(0.5, 0.3, 0.2);
        let db = Vec2::new(0.1, -0.05);
        let at = |s: f32| {
            let (b1, b2) = (b.y + s * db.x, b.z + s * db.y);
            ((1.0 - b1 - b2) * normals[0] + b1 * normals[1] + b2 * normals[2]).normalize()
        };
        let h = 1e-3;
        let fd = (at(h) - at(-h)) / (2.0 * h);
        assert!(close(interpolated_normal_differential(normals, b, db), fd, 1e-3), "{fd}");
        assert_eq!(sphere_normal_differential(Vec3::new(2.0, 0.0, 0.0), 4.0), Vec3::new(0.5, 0.0, 0.0));
    }
}
