//! The course's pinhole camera, exactly as the lecture defines it.
//!
//! Given eye O, view direction Zv, up Vup, image-plane distance d, horizontal view
//! angle θ and a resolution hres × vres:
//!
//! ```text
//! Xv = normalize(Zv × Vup)      Yv = normalize(Xv × Zv)      Zv = normalize(Zv)
//! sj = 2 d tan(θ/2)             sk = sj · vres / hres
//! P00 = O + d·Zv − (sj/2)·Xv + (sk/2)·Yv                       (top-left pixel centre)
//! dir(j, k) = normalize( P00 + sj·(j/(hres−1))·Xv − sk·(k/(vres−1))·Yv − O )
//! ```
//!
//! j counts columns from the left and k rows from the top; θ spans the *centres*
//! of the leftmost and rightmost columns (as NFF's `angle` does). In a right-handed
//! world, Zv = −z with Vup = +y gives Xv = +x, so images are not mirrored.
//!
//! ## The thin lens (depth of field)
//!
//! A [`ThinLens`] of diameter A focused at distance f replaces the pinhole O by a
//! disc of radius A/2 around it, in the plane spanned by Xv and Yv. With
//! p = P00 − O + j·sj/(hres−1)·Xv − k·sk/(vres−1)·Yv the pinhole's (unnormalised)
//! direction, whose component along Zv is exactly d:
//!
//! ```text
//! F = O + (f/d)·p                          the point where the pinhole ray meets the plane of focus
//! L = O + (A/2)·(u·Xv + v·Yv)              a point on the lens, (u, v) in the unit disc
//! ray: origin L, direction normalize(F − L) = normalize((f/d)·p − (A/2)·(u·Xv + v·Yv))
//! ```
//!
//! Every lens point's ray through pixel (j, k) meets the pinhole's at F, so points
//! on the plane of focus (distance f along Zv) are sharp and everything else is
//! blurred, the more the further it is from that plane. (u, v) comes from a lens
//! sample in [0, 1)² by Shirley and Chiu's concentric map, which keeps strata
//! compact. With A = 0 the camera *is* the pinhole: [`Camera::sample_ray`] then
//! returns exactly [`Camera::ray`].

use crate::math::{DVec3, Vec2, Vec3, Vec4};
use crate::ray::Ray;

/// How the camera is placed: the inputs of the lecture's formulas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSpec {
    /// Eye point O.
    pub eye: Vec3,
    /// View direction Zv (any length but zero).
    pub view: Vec3,
    /// Up vector Vup (must not be parallel to Zv).
    pub up: Vec3,
    /// Horizontal view angle θ in degrees, in (0, 180).
    pub fov_degrees: f32,
    /// Image-plane distance d (> 0); it only scales the directions.
    pub distance: f32,
}

/// A thin lens: the camera option that adds depth of field (see the module docs).
/// The default, aperture 0, is the pinhole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// Diameter A of the lens in scene units (≥ 0; 0 is the pinhole).
    pub aperture: f32,
    /// Distance f from the eye to the plane of focus, along Zv (> 0).
    pub focus_distance: f32,
}

impl ThinLens {
    /// The pinhole: no aperture, so nothing is out of focus.
    pub const PINHOLE: ThinLens = ThinLens { aperture: 0.0, focus_distance: 1.0 };

    /// Whether this lens is the pinhole (aperture 0).
    #[must_use]
    pub fn is_pinhole(&self) -> bool {
        self.aperture == 0.0
    }

    /// Checks the lens.
    ///
    /// # Errors
    /// A message when the aperture is negative or not finite, or the focus distance
    /// is not positive and finite.
    pub fn check(&self) -> Result<(), String> {
        if !(self.aperture >= 0.0 && self.aperture.is_finite()) {
            return Err(format!("lens aperture {} must be a finite number ≥ 0", self.aperture));
        }
        if !(self.focus_distance > 0.0 && self.focus_distance.is_finite()) {
            return Err(format!("focus distance {} must be a finite number > 0", self.focus_distance));
        }
        Ok(())
    }
}

impl Default for ThinLens {
    fn default() -> Self {
        Self::PINHOLE
    }
}

/// One camera sample: an image-plane point (x, y) in pixel units (integers are pixel
/// centres, as in [`Camera::ray`]) and a point on the lens in [0, 1)², which only a
/// thin-lens camera uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSample {
    /// Image-plane column, in pixels.
    pub x: f32,
    /// Image-plane row (downwards), in pixels.
    pub y: f32,
    /// Lens sample in [0, 1)²; (½, ½) is the lens centre.
    pub lens: Vec2,
}

impl CameraSample {
    /// The sample at image-plane point (x, y) through the centre of the lens.
    #[inline]
    #[must_use]
    pub fn at(x: f32, y: f32) -> Self {
        Self { x, y, lens: Vec2::splat(0.5) }
    }
}

/// Shirley and Chiu's concentric map from the unit square [0, 1)² onto the unit
/// disc: squares around the centre become rings, so nearby samples stay nearby
/// and a stratified pattern stays stratified. (½, ½) maps to the centre.
///
/// ```text
/// (a, b) = 2·(u, v) − 1;   |a| > |b|: r = a, φ = (π/4)·b/a;   else: r = b, φ = π/2 − (π/4)·a/b
/// disc point = r·(cos φ, sin φ)
/// ```
#[must_use]
pub fn concentric_disc(u: Vec2) -> Vec2 {
    let (a, b) = (2.0 * u.x - 1.0, 2.0 * u.y - 1.0);
    if a == 0.0 && b == 0.0 {
        return Vec2::ZERO;
    }
    let quarter = std::f32::consts::FRAC_PI_4;
    let (r, phi) = if a.abs() > b.abs() { (a, quarter * (b / a)) } else { (b, 2.0 * quarter - quarter * (a / b)) };
    r * Vec2::new(phi.cos(), phi.sin())
}

/// A camera ready to generate rays for one resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    spec: CameraSpec,
    lens: ThinLens,
    width: u32,
    height: u32,
    /// P00 − O, computed without forming P00 (no cancellation when O is far away).
    p00_from_eye: Vec3,
    /// Image-plane step from one column to the next: sj/(hres−1)·Xv.
    step_j: Vec3,
    /// Image-plane step from one row to the next (downwards): sk/(vres−1)·Yv.
    step_k: Vec3,
    basis: [Vec3; 3],
}

impl Camera {
    /// Builds the camera of `spec` for a `width` × `height` image.
    ///
    /// # Errors
    /// A message saying what is impossible: a resolution under 2 in either direction,
    /// a zero-length or non-finite view direction, an up vector parallel to it, an
    /// angle outside (0°, 180°) or a distance that is not positive.
    pub fn new(spec: CameraSpec, width: u32, height: u32) -> Result<Self, String> {
        if width < 2 || height < 2 {
            return Err(format!(
                "resolution {width}×{height} is too small: the camera needs at least 2 pixels in each direction"
            ));
        }
        let finite = |v: Vec3| v.is_finite();
        if !finite(spec.eye) || !finite(spec.view) || !finite(spec.up) {
            return Err("camera eye, view direction and up vector must be finite".into());
        }
        if !(spec.fov_degrees > 0.0 && spec.fov_degrees < 180.0) {
            return Err(format!("view angle {}° is outside (0°, 180°)", spec.fov_degrees));
        }
        if !(spec.distance > 0.0 && spec.distance.is_finite()) {
            return Err(format!("image-plane distance {} must be positive", spec.distance));
        }
        // Set-up in f64: it runs once, and keeps the basis accurate for any scale.
        let view = spec.view.as_dvec3();
        if view.length_squared() == 0.0 {
            return Err("the view direction has zero length".into());
        }
        let zv = view.normalize();
        let up = spec.up.as_dvec3();
        let cross = zv.cross(up);
        if up.length_squared() == 0.0 || cross.length() <= 1e-9 * up.length() {
            return Err(format!(
                "the up vector {:?} is parallel to the view direction {:?}",
                spec.up.to_array(),
                spec.view.to_array()
            ));
        }
        let xv = cross.normalize();
        let yv = xv.cross(zv).normalize();
        let d = f64::from(spec.distance);
        let sj = 2.0 * d * (f64::from(spec.fov_degrees).to_radians() * 0.5).tan();
        let sk = sj * f64::from(height) / f64::from(width);
        let p00_from_eye: DVec3 = d * zv - (sj / 2.0) * xv + (sk / 2.0) * yv;
        Ok(Self {
            spec,
            lens: ThinLens::PINHOLE,
            width,
            height,
            p00_from_eye: p00_from_eye.as_vec3(),
            step_j: (sj / f64::from(width - 1) * xv).as_vec3(),
            step_k: (sk / f64::from(height - 1) * yv).as_vec3(),
            basis: [xv.as_vec3(), yv.as_vec3(), zv.as_vec3()],
        })
    }

    /// The same camera with a thin lens (aperture 0 keeps the pinhole).
    ///
    /// # Errors
    /// When [`ThinLens::check`] rejects the lens.
    pub fn with_lens(self, lens: ThinLens) -> Result<Self, String> {
        lens.check()?;
        Ok(Self { lens, ..self })
    }

    /// The camera's lens ([`ThinLens::PINHOLE`] unless [`Camera::with_lens`] set one).
    #[must_use]
    pub fn lens(&self) -> &ThinLens {
        &self.lens
    }

    /// Image width (hres).
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height (vres).
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The inputs this camera was built from.
    #[must_use]
    pub fn spec(&self) -> &CameraSpec {
        &self.spec
    }

    /// The camera frame (Xv, Yv, Zv): right, up, forward; unit length.
    #[must_use]
    pub fn basis(&self) -> [Vec3; 3] {
        self.basis
    }

    /// P00, the centre of the top-left pixel on the image plane.
    #[must_use]
    pub fn p00(&self) -> Vec3 {
        self.spec.eye + self.p00_from_eye
    }

    /// The vector from the eye to image-plane point (j, k) in pixel units, not
    /// normalised: `P00 − O + j·sj/(hres−1)·Xv − k·sk/(vres−1)·Yv`.
    #[inline]
    #[must_use]
    pub fn plane_offset(&self, j: f32, k: f32) -> Vec3 {
        self.p00_from_eye + j * self.step_j - k * self.step_k
    }

    /// How [`Camera::plane_offset`] changes from one column to the next and from one
    /// row to the next (downwards): `(sj/(hres−1)·Xv, −sk/(vres−1)·Yv)`. These are
    /// the screen derivatives ray differentials start from (a7).
    #[must_use]
    pub fn pixel_steps(&self) -> (Vec3, Vec3) {
        (self.step_j, -self.step_k)
    }

    /// The ray through image-plane point (j, k) in pixel units: integers are pixel
    /// centres, j grows to the right and k downwards. The direction is unit length:
    /// `normalize(P00 − O + j·sj/(hres−1)·Xv − k·sk/(vres−1)·Yv)`.
    #[inline]
    #[must_use]
    pub fn ray(&self, j: f32, k: f32) -> Ray {
        let dir = self.p00_from_eye + j * self.step_j - k * self.step_k;
        Ray::new(self.spec.eye, dir.normalize())
    }

    /// The rays through the centres of pixels `j`, `j+1`, `j+2` and `j+3` of row `k`:
    /// bit for bit [`Camera::ray`]'s, made four at a time, one SIMD lane a ray, with
    /// the same operations in the same order, so one square root and one division
    /// serve four rays. `None` for a thin lens, whose centre rays are
    /// [`Camera::sample_ray`]'s.
    ///
    /// Made one at a time, a ray was 45 of the frame loop's 110 instructions for a
    /// pixel whose ray misses everything (docs/speed.md).
    #[inline(always)]
    #[must_use]
    pub fn centre_rays4(&self, j: u32, k: u32) -> Option<[Ray; 4]> {
        if !self.lens.is_pinhole() {
            return None;
        }
        // Each column converted on its own, as `j as f32` is (j + 1.0 rounds
        // differently past 2²⁴).
        let j = Vec4::new(j as f32, (j + 1) as f32, (j + 2) as f32, (j + 3) as f32);
        let k = k as f32;
        let (p, sj, sk) = (self.p00_from_eye, self.step_j, k * self.step_k);
        // p00 + j·step_j − k·step_k and its length, as `Vec3`'s operators and
        // `normalize` evaluate them: ((x·x + y·y) + z·z), then 1/√.
        let x = (Vec4::splat(p.x) + j * sj.x) - Vec4::splat(sk.x);
        let y = (Vec4::splat(p.y) + j * sj.y) - Vec4::splat(sk.y);
        let z = (Vec4::splat(p.z) + j * sj.z) - Vec4::splat(sk.z);
        let recip_length = (x * x + y * y + z * z).sqrt().recip();
        let [x, y, z] = [x, y, z].map(|c| (c * recip_length).to_array());
        Some(std::array::from_fn(|i| Ray::new(self.spec.eye, Vec3::new(x[i], y[i], z[i]))))
    }

    /// The ray of camera sample `s`: the pinhole ray [`Camera::ray`] exactly when the
    /// aperture is 0, else the thin-lens ray from lens point L towards the point F
    /// of the plane of focus (module docs):
    /// origin `O + (A/2)·(u·Xv + v·Yv)`, direction `normalize((f/d)·p − (A/2)·(u·Xv + v·Yv))`.
    #[inline(always)]
    #[must_use]
    pub fn sample_ray(&self, s: CameraSample) -> Ray {
        if self.lens.is_pinhole() {
            return self.ray(s.x, s.y);
        }
        let p = self.p00_from_eye + s.x * self.step_j - s.y * self.step_k;
        let disc = concentric_disc(s.lens) * (0.5 * self.lens.aperture);
        let [xv, yv, _] = self.basis;
        let on_lens = disc.x * xv + disc.y * yv;
        let to_focus = p * (self.lens.focus_distance / self.spec.distance);
        Ray::new(self.spec.eye + on_lens, (to_focus - on_lens).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The course's assignment-1 set-up.
    fn a1_spec() -> CameraSpec {
        CameraSpec {
            eye: Vec3::new(3.0, 0.0, 0.0),
            view: Vec3::new(-1.0, 0.0, 0.0),
            up: Vec3::Y,
            fov_degrees: 56.0,
            distance: 1.0,
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-6
    }

    #[test]
    fn p00_and_basis_on_the_assignment_1_setup() {
        let cam = Camera::new(a1_spec(), 512, 512).unwrap();
        let [xv, yv, zv] = cam.basis();
        // Zv × Vup = (−1,0,0) × (0,1,0) = (0,0,−1): screen-right is −z, i.e. "z to the left".
        assert!(close(xv, Vec3::new(0.0, 0.0, -1.0)));
        assert!(close(yv, Vec3::Y));
        assert!(close(zv, Vec3::new(-1.0, 0.0, 0.0)));
        let half = (28f32).to_radians().tan(); // sj/2 = sk/2 = tan 28°
        assert!(close(cam.p00(), Vec3::new(2.0, half, half)));
    }

    #[test]
    fn the_four_corner_rays() {
        let cam = Camera::new(a1_spec(), 512, 384).unwrap();
        let t = (28f32).to_radians().tan();
        let tv = t * 384.0 / 512.0;
        let expect = |y: f32, z: f32| Vec3::new(-1.0, y, z).normalize();
        assert!(close(cam.ray(0.0, 0.0).dir, expect(tv, t))); // top-left
        assert!(close(cam.ray(511.0, 0.0).dir, expect(tv, -t))); // top-right
        assert!(close(cam.ray(0.0, 383.0).dir, expect(-tv, t))); // bottom-left
        assert!(close(cam.ray(511.0, 383.0).dir, expect(-tv, -t))); // bottom-right
        // θ spans the outermost pixel centres exactly.
        let (l, r) = (cam.ray(0.0, 191.5).dir, cam.ray(511.0, 191.5).dir);
        assert!((l.angle_between(r).to_degrees() - 56.0).abs() < 1e-4);
        assert_eq!(cam.ray(3.0, 7.0).origin, Vec3::new(3.0, 0.0, 0.0));
    }

    #[test]
    fn sphere_at_positive_z_lands_in_the_left_half() {
        let cam = Camera::new(a1_spec(), 512, 512).unwrap();
        let [xv, _, zv] = cam.basis();
        // Project the centre (0,0,1) onto the image: its column is left of the middle.
        let to_centre = Vec3::new(0.0, 0.0, 1.0) - cam.spec().eye;
        let right = to_centre.dot(xv) / to_centre.dot(zv);
        assert!(right < 0.0, "z=+1 must appear on the left, got screen x {right}");
        // …and the ray through the middle of the left half points at it.
        let dir = cam.ray(511.0 * 0.25, 255.5).dir;
        assert!(dir.z > 0.0);
    }

    #[test]
    fn looking_down_minus_z_is_not_mirrored() {
        let spec = CameraSpec { eye: Vec3::ZERO, view: -Vec3::Z, ..a1_spec() };
        let cam = Camera::new(spec, 4, 4).unwrap();
        assert!(close(cam.basis()[0], Vec3::X));
        assert!(cam.ray(3.0, 1.5).dir.x > 0.0);
    }

    /// Lens samples spread over the square, corners, centre and edges included.
    fn lens_samples() -> Vec<Vec2> {
        let mut v: Vec<Vec2> = (0..64).map(|i| Vec2::new((i % 8) as f32 / 8.0, (i / 8) as f32 / 8.0)).collect();
        v.extend([Vec2::splat(0.5), Vec2::new(0.999, 0.001), Vec2::new(0.3, 0.95)]);
        v
    }

    #[test]
    fn zero_aperture_is_the_pinhole_bit_for_bit() {
        let pinhole = Camera::new(a1_spec(), 97, 61).unwrap();
        let lens = ThinLens { aperture: 0.0, focus_distance: 3.7 };
        let zero = pinhole.with_lens(lens).unwrap();
        for (i, l) in lens_samples().into_iter().enumerate() {
            let (x, y) = (i as f32 * 1.37 - 2.0, 60.0 - i as f32 * 0.91);
            let (a, b) = (pinhole.ray(x, y), zero.sample_ray(CameraSample { x, y, lens: l }));
            assert_eq!((a.origin.to_array(), a.dir.to_array()), (b.origin.to_array(), b.dir.to_array()));
        }
    }

    #[test]
    fn points_on_the_plane_of_focus_are_sharp_and_others_are_not() {
        let spec = CameraSpec { eye: Vec3::new(0.5, -1.0, 2.0), distance: 0.7, ..a1_spec() };
        let focus = 2.5;
        let cam =
            Camera::new(spec, 64, 48).unwrap().with_lens(ThinLens { aperture: 0.3, focus_distance: focus }).unwrap();
        let [xv, yv, zv] = cam.basis();
        // Project a world point to the image with the lecture's formulas (inverted).
        let sj = 2.0 * spec.distance * (spec.fov_degrees.to_radians() * 0.5).tan();
        let sk = sj * 48.0 / 64.0;
        let project = |p: Vec3| {
            let q = (p - spec.eye) * (spec.distance / (p - spec.eye).dot(zv));
            ((q.dot(xv) + sj / 2.0) / sj * 63.0, (sk / 2.0 - q.dot(yv)) / sk * 47.0)
        };
        // Distance from point P to the line of a ray.
        let miss = |r: Ray, p: Vec3| (p - r.origin).cross(r.dir).length();
        for (a, b) in [(0.0f32, 0.0f32), (0.4, -0.2), (-0.7, 0.5)] {
            let sharp = spec.eye + focus * zv + a * xv + b * yv;
            let (x, y) = project(sharp);
            for l in lens_samples() {
                let r = cam.sample_ray(CameraSample { x, y, lens: l });
                assert!(miss(r, sharp) < 1e-5, "focus-plane point {sharp} missed by {}", miss(r, sharp));
            }
            // A point twice as far, on the same pinhole ray, is missed by off-centre lens rays.
            let far = spec.eye + 2.0 * (sharp - spec.eye);
            let corner = cam.sample_ray(CameraSample { x, y, lens: Vec2::new(0.999, 0.5) });
            assert!(miss(corner, far) > 0.1, "an out-of-focus point must blur");
        }
        // The lens points fill a disc of radius A/2 in the lens plane.
        for l in lens_samples() {
            let o = cam.sample_ray(CameraSample { x: 3.0, y: 4.0, lens: l }).origin - spec.eye;
            assert!(o.length() <= 0.15 + 1e-6 && o.dot(zv).abs() < 1e-6);
        }
    }

    #[test]
    fn the_concentric_map_fills_the_disc() {
        assert_eq!(concentric_disc(Vec2::splat(0.5)), Vec2::ZERO);
        assert!((concentric_disc(Vec2::new(1.0, 0.5)) - Vec2::X).length() < 1e-6);
        assert!((concentric_disc(Vec2::new(0.5, 1.0)) - Vec2::Y).length() < 1e-6);
        assert!((concentric_disc(Vec2::new(0.0, 0.5)) + Vec2::X).length() < 1e-6);
        for l in lens_samples() {
            assert!(concentric_disc(l).length() <= 1.0 + 1e-6);
        }
    }

    #[test]
    fn bad_lenses_are_clear_errors() {
        let cam = Camera::new(a1_spec(), 8, 8).unwrap();
        let err = |aperture, focus_distance| cam.with_lens(ThinLens { aperture, focus_distance }).unwrap_err();
        assert!(err(-0.1, 1.0).contains("aperture"));
        assert!(err(f32::NAN, 1.0).contains("aperture"));
        assert!(err(0.1, 0.0).contains("focus distance"));
        assert!(err(0.1, f32::INFINITY).contains("focus distance"));
    }

    #[test]
    fn impossible_cameras_are_clear_errors() {
        let err = |spec: CameraSpec, w, h| Camera::new(spec, w, h).unwrap_err();
        assert!(err(a1_spec(), 0, 512).contains("too small"));
        assert!(err(a1_spec(), 512, 1).contains("too small"));
        assert!(err(CameraSpec { up: -Vec3::X, ..a1_spec() }, 8, 8).contains("parallel"));
        assert!(err(CameraSpec { view: Vec3::ZERO, ..a1_spec() }, 8, 8).contains("zero length"));
        assert!(err(CameraSpec { fov_degrees: 180.0, ..a1_spec() }, 8, 8).contains("outside"));
        assert!(err(CameraSpec { fov_degrees: 0.0, ..a1_spec() }, 8, 8).contains("outside"));
        assert!(err(CameraSpec { distance: -1.0, ..a1_spec() }, 8, 8).contains("positive"));
        let nan = CameraSpec { eye: Vec3::new(f32::NAN, 0.0, 0.0), ..a1_spec() };
        assert!(err(nan, 8, 8).contains("finite"));
    }

    /// Four rays at a time are `Camera::ray`'s bit for bit: on skewed, far-off and
    /// wide cameras, at every column of a few rows, and at columns past 2²⁴ where
    /// `j + 1.0` would round differently from `(j + 1) as f32`.
    #[test]
    fn centre_rays_four_at_a_time_are_the_pinhole_rays_bit_for_bit() {
        let far = CameraSpec { eye: Vec3::new(1.0e5, -3.0e4, 7.0), ..a1_spec() };
        let skew = CameraSpec {
            eye: Vec3::new(0.3, 1.7, -2.9),
            view: Vec3::new(0.21, -0.33, 0.92),
            up: Vec3::new(0.1, 1.0, 0.05),
            fov_degrees: 73.0,
            distance: 2.5,
        };
        let bits = |r: &Ray| [r.origin.to_array(), r.dir.to_array()].map(|v| v.map(f32::to_bits));
        for (spec, w, h) in [(a1_spec(), 512, 512), (far, 333, 97), (skew, 64, 1000), (a1_spec(), (1 << 24) + 9, 2)] {
            let cam = Camera::new(spec, w, h).unwrap();
            let columns = (0..w.min(400)).chain(w.saturating_sub(12)..w - 3);
            for k in [0, 1, h / 2, h - 1] {
                for j in columns.clone() {
                    let four = cam.centre_rays4(j, k).unwrap();
                    for (i, r) in four.iter().enumerate() {
                        let one = cam.ray((j + i as u32) as f32, k as f32);
                        assert_eq!(bits(r), bits(&one), "pixel ({}, {k}) of {w}×{h}", j + i as u32);
                    }
                }
            }
        }
        let lens = ThinLens { aperture: 0.1, focus_distance: 2.0 };
        assert!(Camera::new(a1_spec(), 8, 8).unwrap().with_lens(lens).unwrap().centre_rays4(0, 0).is_none());
    }
}
