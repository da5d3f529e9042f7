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

use crate::math::{DVec3, Vec3};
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

/// A camera ready to generate rays for one resolution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    spec: CameraSpec,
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
            width,
            height,
            p00_from_eye: p00_from_eye.as_vec3(),
            step_j: (sj / f64::from(width - 1) * xv).as_vec3(),
            step_k: (sk / f64::from(height - 1) * yv).as_vec3(),
            basis: [xv.as_vec3(), yv.as_vec3(), zv.as_vec3()],
        })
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

    /// The ray through image-plane point (j, k) in pixel units: integers are pixel
    /// centres, j grows to the right and k downwards. The direction is unit length:
    /// `normalize(P00 − O + j·sj/(hres−1)·Xv − k·sk/(vres−1)·Yv)`.
    #[inline]
    #[must_use]
    pub fn ray(&self, j: f32, k: f32) -> Ray {
        let dir = self.p00_from_eye + j * self.step_j - k * self.step_k;
        Ray::new(self.spec.eye, dir.normalize())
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
}
