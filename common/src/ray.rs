//! Rays and the record of a ray's closest hit.

use crate::math::{Vec2, Vec3};

/// A ray `P(t) = origin + t·dir`, for t in (0, t_max).
///
/// `dir` is not required to be unit length; camera rays are. Transformed into an
/// object's space, a ray keeps its parameter t: the same t names the same point in
/// both spaces, so hits found in different objects' spaces compare directly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Its direction.
    pub dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir`.
    #[inline]
    #[must_use]
    pub const fn new(origin: Vec3, dir: Vec3) -> Self {
        Self { origin, dir }
    }

    /// The point at parameter `t`.
    #[inline]
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }
}

/// Everything a stage may want to know about the closest hit of a ray.
///
/// Fields only later stages use (`uv`, `point_error`, shading normal) are filled in
/// from a1 on, so no later stage has to change this type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit: `point = origin + t·dir` for the ray that was traced.
    pub t: f32,
    /// The hit point in world space.
    pub point: Vec3,
    /// Conservative per-axis bound on the rounding error of `point`; spawned rays
    /// are offset by it (robust self-intersection avoidance, never a fixed epsilon).
    pub point_error: Vec3,
    /// Unit geometric normal in world space, turned to face the incoming ray.
    pub geometric_normal: Vec3,
    /// Unit shading normal (interpolated where a mesh has vertex normals), turned to
    /// face the incoming ray: N·D ≤ 0. Near a smooth mesh's silhouette that can put it
    /// on the other side of the surface from `geometric_normal`.
    pub shading_normal: Vec3,
    /// True when the ray arrived on the side the surface's outward normal points to
    /// (outside a sphere; the counter-clockwise side of a triangle; the other side
    /// for an object turned [`inside_out`](crate::scene::Object::inside_out)).
    pub front_face: bool,
    /// Surface parameterisation: barycentric (b1, b2) or a mesh's texture coordinates
    /// on triangles, (φ/2π, θ/π) on spheres.
    pub uv: Vec2,
    /// Index of the hit object in scene order.
    pub object: u32,
    /// Index of the primitive within the object (the triangle of a mesh; 0 otherwise).
    pub primitive: u32,
    /// Index of the hit surface's material in the scene's material table.
    pub material: u32,
}
