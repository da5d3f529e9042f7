//! The second phase of intersection: from "object i, primitive j, at t" to a full
//! [`Hit`]. Only the closest candidate of a ray gets here, so the normal, texture
//! coordinates and world-space transform are computed once per ray, not per test.

use common::math::{Vec2, Vec3, gamma};
use common::ray::{Hit, Ray};
use common::scene::{Mesh, NormalMode, Object, Shape};
use common::transform::Transform;

use crate::cone::{Cone, ConePart};
use crate::sphere::{Sphere, SurfacePoint};
use crate::triangle;

/// The closest candidate found so far: which primitive of which object, and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrimitiveHit {
    /// Ray parameter (the same in world and object space).
    pub t: f32,
    /// Object index in scene order.
    pub object: u32,
    /// Triangle index within a mesh, the [`ConePart`] of a cone, 0 for other shapes.
    pub primitive: u32,
    /// Barycentric weights on a triangle (unused for spheres).
    pub b: Vec3,
}

/// Builds the full [`Hit`] of `candidate` on `object`, for the world-space `ray`.
#[must_use]
pub fn resolve(object: &Object, candidate: PrimitiveHit, ray: &Ray) -> Hit {
    let local_ray = object.transform.as_ref().map_or(*ray, |t| t.ray_to_object(ray));
    let (sp, shading, material) = match &object.shape {
        Shape::Sphere { center, radius } => {
            let sp = Sphere { center: *center, radius: *radius }.surface(&local_ray, candidate.t);
            (sp, sp.normal, object.material)
        }
        Shape::Cone { base, base_radius, apex, apex_radius, capped } => {
            let cone = Cone::new(*base, *base_radius, *apex, *apex_radius, *capped);
            let part = [ConePart::Side, ConePart::BaseCap, ConePart::ApexCap][candidate.primitive as usize];
            let sp = cone.surface(&local_ray, candidate.t, part);
            (sp, sp.normal, object.material)
        }
        Shape::Triangle { vertices } => {
            let sp = triangle_surface(*vertices, candidate.b);
            (sp, sp.normal, object.material)
        }
        Shape::Mesh(mesh) => {
            let (sp, shading) = mesh_surface(mesh, candidate.primitive, candidate.b);
            let material =
                mesh.triangle_materials.get(candidate.primitive as usize).copied().unwrap_or(object.material);
            (sp, shading, material)
        }
    };
    let (point, point_error, mut outward, shading) = match &object.transform {
        None => (sp.point, sp.error, sp.normal, shading),
        Some(t) => {
            let (p, e) = point_to_world(t, sp.point, sp.error);
            (p, e, t.normal_to_world(sp.normal), t.normal_to_world(shading))
        }
    };
    if object.inside_out {
        outward = -outward;
    }
    // Two-sided shading: turn the normals to face the incoming ray.
    let front_face = outward.dot(ray.dir) < 0.0;
    let geometric_normal = if front_face { outward } else { -outward };
    let shading_normal = if shading.dot(geometric_normal) < 0.0 { -shading } else { shading };
    Hit {
        t: candidate.t,
        point,
        point_error,
        geometric_normal,
        shading_normal,
        front_face,
        uv: sp.uv,
        object: candidate.object,
        primitive: candidate.primitive,
        material,
    }
}

fn triangle_surface(p: [Vec3; 3], b: Vec3) -> SurfacePoint {
    let (point, error) = triangle::hit_point(p, b);
    // In f64: finite for every triangle the intersection test accepts (it rejects
    // exactly zero-area ones), also for slivers and tiny triangles whose f32 cross
    // product would cancel or underflow to zero.
    let [p0, p1, p2] = p.map(Vec3::as_dvec3);
    let normal = (p1 - p0).cross(p2 - p0).normalize().as_vec3();
    SurfacePoint { point, error, normal, uv: Vec2::new(b.y, b.z) }
}

/// A mesh triangle's surface point and its shading normal (interpolated vertex
/// normals where the mesh has them and its mode allows; the face normal otherwise).
fn mesh_surface(mesh: &Mesh, primitive: u32, b: Vec3) -> (SurfacePoint, Vec3) {
    let idx = mesh.triangles[primitive as usize].map(|i| i as usize);
    let mut sp = triangle_surface(idx.map(|i| mesh.positions[i]), b);
    if !mesh.uvs.is_empty() {
        sp.uv = b.x * mesh.uvs[idx[0]] + b.y * mesh.uvs[idx[1]] + b.z * mesh.uvs[idx[2]];
    }
    let shading = if mesh.normals.is_empty() || mesh.normal_mode == NormalMode::Flat {
        sp.normal
    } else {
        let n = b.x * mesh.normals[idx[0]] + b.y * mesh.normals[idx[1]] + b.z * mesh.normals[idx[2]];
        n.try_normalize().unwrap_or(sp.normal)
    };
    (sp, shading)
}

/// Transforms a point and grows its error bound by the rounding of the transform
/// itself: γ₃·(|M|·|p| + |translation|) + (1 + γ₃)·|M|·error (pbrt-v4).
fn point_to_world(t: &Transform, p: Vec3, error: Vec3) -> (Vec3, Vec3) {
    let m = &t.world_from_object;
    let abs_m =
        common::math::Mat3::from_cols(m.x_axis.truncate().abs(), m.y_axis.truncate().abs(), m.z_axis.truncate().abs());
    let translation = m.w_axis.truncate().abs();
    let e = gamma(3) * (abs_m * p.abs() + translation) + (1.0 + gamma(3)) * (abs_m * error);
    (t.point_to_world(p), e)
}
