//! Affine transforms of objects: world_from_object and its inverse.
//!
//! A ray is carried into object space with the inverse matrix and *not*
//! renormalised, so its parameter t names the same point in both spaces (the hit
//! distance stays consistent under non-uniform scale). Normals go back to world
//! space by the inverse transpose: for a surface tangent v, n·v = 0 must survive
//! the map v ↦ M v, which holds for n ↦ (M⁻¹)ᵀ n.

use crate::math::{DMat4, Mat3, Mat4, Vec3};
use crate::ray::Ray;

/// An invertible affine transform with its inverse, kept in `f32` for the hot path
/// (both are computed in `f64` when built).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Object space → world space.
    pub world_from_object: Mat4,
    /// World space → object space.
    pub object_from_world: Mat4,
    /// (M⁻¹)ᵀ restricted to 3×3: object normals → world normals (not normalised).
    pub normal_to_world: Mat3,
}

impl Transform {
    /// The transform of matrix `m` (object → world).
    ///
    /// # Errors
    /// When `m` is not finite, not affine (last row ≠ 0 0 0 1) or singular.
    pub fn new(m: DMat4) -> Result<Self, String> {
        if !m.is_finite() {
            return Err("transform matrix is not finite".into());
        }
        let row3 = m.row(3);
        if row3 != glam::DVec4::new(0.0, 0.0, 0.0, 1.0) {
            return Err(format!("transform is not affine: its last row is {:?}, not [0, 0, 0, 1]", row3.to_array()));
        }
        let det = m.determinant();
        let scale = m.x_axis.truncate().length() * m.y_axis.truncate().length() * m.z_axis.truncate().length();
        if det.abs() <= 1e-12 * scale || scale == 0.0 {
            return Err("transform is singular (it squashes space flat), so it has no inverse".into());
        }
        let inv = m.inverse();
        let n = glam::DMat3::from_mat4(inv).transpose();
        Ok(Self { world_from_object: m.as_mat4(), object_from_world: inv.as_mat4(), normal_to_world: n.as_mat3() })
    }

    /// The ray in object space, same parameter t.
    #[inline]
    #[must_use]
    pub fn ray_to_object(&self, ray: &Ray) -> Ray {
        Ray::new(self.object_from_world.transform_point3(ray.origin), self.object_from_world.transform_vector3(ray.dir))
    }

    /// A point from object to world space.
    #[inline]
    #[must_use]
    pub fn point_to_world(&self, p: Vec3) -> Vec3 {
        self.world_from_object.transform_point3(p)
    }

    /// A normal from object to world space, unit length.
    #[inline]
    #[must_use]
    pub fn normal_to_world(&self, n: Vec3) -> Vec3 {
        (self.normal_to_world * n).normalize()
    }
}
