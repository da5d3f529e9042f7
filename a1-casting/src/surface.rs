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
    resolve_with_vertices(object, candidate, ray, None)
}

/// [`resolve`] for a caller that already holds the hit triangle's vertices (in object
/// space, exactly the mesh's positions of `candidate.primitive`): a BVH, whose leaf
/// has just tested them. The hit is the same bit for bit; a mesh without normals,
/// texture coordinates or per-triangle materials then needs no lookup at all, which
/// on incoherent rays through a big mesh saves up to four cache misses a hit.
#[must_use]
pub fn resolve_with_vertices(object: &Object, candidate: PrimitiveHit, ray: &Ray, vertices: Option<[Vec3; 3]>) -> Hit {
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
            let (sp, shading) = mesh_surface(mesh, candidate.primitive, candidate.b, vertices);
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
    // Two-sided shading: turn the normals to face the incoming ray (N·D < 0, DESIGN §5).
    // The shading normal goes to the geometric normal's side, then is turned by its own
    // N·D: near the silhouette of a smooth mesh an interpolated normal on the side the
    // face shows the ray can still face away from it (only N·D = 0 keeps that side).
    let front_face = outward.dot(ray.dir) < 0.0;
    let geometric_normal = if front_face { outward } else { -outward };
    let shading_normal = if shading.dot(geometric_normal) < 0.0 { -shading } else { shading };
    let shading_normal = if shading_normal.dot(ray.dir) > 0.0 { -shading_normal } else { shading_normal };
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
/// `vertices`, when given, are the triangle's positions, read by the caller already.
fn mesh_surface(mesh: &Mesh, primitive: u32, b: Vec3, vertices: Option<[Vec3; 3]>) -> (SurfacePoint, Vec3) {
    let idx = || mesh.triangles[primitive as usize].map(|i| i as usize);
    let mut sp = triangle_surface(vertices.unwrap_or_else(|| idx().map(|i| mesh.positions[i])), b);
    if !mesh.uvs.is_empty() {
        let idx = idx();
        sp.uv = b.x * mesh.uvs[idx[0]] + b.y * mesh.uvs[idx[1]] + b.z * mesh.uvs[idx[2]];
    }
    let shading = if mesh.normals.is_empty() || mesh.normal_mode == NormalMode::Flat {
        sp.normal
    } else {
        let idx = idx();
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

#[cfg(test)]
mod tests {
    use super::*;
    use common::math::DMat4;
    use common::scene::Mesh;
    use std::sync::Arc;

    /// A BVH passes the vertices it tested; the hit must be the one `resolve` finds
    /// from the mesh itself, bit for bit, whatever the mesh carries.
    #[test]
    fn resolving_with_the_vertices_given_is_resolving_from_the_mesh() {
        let positions = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.1, 0.0),
            Vec3::new(0.2, 1.0, 0.3),
            Vec3::new(1.3, 1.1, -0.7),
        ];
        let full = Mesh {
            positions: positions.clone(),
            normals: vec![Vec3::Z, Vec3::new(0.0, 0.6, 0.8), Vec3::X, Vec3::new(0.3, 0.3, 0.9)],
            uvs: vec![Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::ONE],
            triangles: vec![[0, 1, 2], [1, 3, 2]],
            triangle_materials: vec![3, 5],
            normal_mode: NormalMode::Smooth,
            ..Mesh::default()
        };
        let bare = Mesh { normals: Vec::new(), uvs: Vec::new(), triangle_materials: Vec::new(), ..full.clone() };
        let moved = Transform::new(DMat4::from_scale_rotation_translation(
            common::math::DVec3::new(2.0, 0.5, 1.0),
            common::glam::DQuat::from_rotation_y(0.4),
            common::math::DVec3::new(3.0, -1.0, 2.0),
        ))
        .unwrap();
        for mesh in [full, bare] {
            for transform in [None, Some(Box::new(moved))] {
                let object = Object {
                    name: None,
                    shape: Shape::Mesh(Arc::new(mesh.clone())),
                    material: 1,
                    transform,
                    inside_out: false,
                };
                for (primitive, b) in [(0, Vec3::new(0.2, 0.3, 0.5)), (1, Vec3::new(0.7, 0.2, 0.1))] {
                    let vertices = mesh.triangles[primitive].map(|i| positions[i as usize]);
                    let candidate = PrimitiveHit { t: 2.5, object: 0, primitive: primitive as u32, b };
                    let ray = Ray::new(Vec3::new(0.4, 0.4, 3.0), Vec3::new(0.01, -0.02, -1.0).normalize());
                    let from_mesh = resolve(&object, candidate, &ray);
                    let given = resolve_with_vertices(&object, candidate, &ray, Some(vertices));
                    assert_eq!(format!("{given:?}"), format!("{from_mesh:?}"));
                    assert_eq!(given, from_mesh);
                }
            }
        }
    }

    /// DESIGN §5: the shading normal N faces the incoming ray, N·D < 0, also where the
    /// interpolated normal and the face disagree about the ray (a smooth mesh's
    /// silhouette). A triangle in the z = 0 plane, seen from above, with its vertex
    /// normals leaning so that N faces the ray or faces away from it, on the face's
    /// side or below it: each time the result is N turned by its own N·D.
    #[test]
    fn the_shading_normal_faces_the_ray_where_the_face_does_not_say_so() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
        // Rays from +z going down and to +x: the face's normal +z faces them.
        let ray = Ray::new(Vec3::new(0.2, 0.3, 1.0), Vec3::new(0.8, 0.0, -0.6));
        let candidate = PrimitiveHit { t: 1.0, object: 0, primitive: 0, b: Vec3::new(0.5, 0.3, 0.2) };
        // +x tilts: N·D = 0.8·sin − 0.6·cos, positive past 36.9°.
        for (n, faces) in [
            (Vec3::new(0.2, 0.0, 1.0), true),    // on the face's side, facing the ray
            (Vec3::new(2.0, 0.0, 1.0), false),   // on the face's side, facing away: turned
            (Vec3::new(-0.2, 0.0, -1.0), true),  // below the face, its negation faces the ray
            (Vec3::new(-2.0, 0.0, -1.0), false), // below the face, facing away once put above
        ] {
            let n = n.normalize();
            let mesh = Mesh {
                positions: positions.clone(),
                normals: vec![n; 3],
                triangles: vec![[0, 1, 2]],
                normal_mode: NormalMode::Smooth,
                ..Mesh::default()
            };
            let object = Object {
                name: None,
                shape: Shape::Mesh(Arc::new(mesh)),
                material: 0,
                transform: None,
                inside_out: false,
            };
            let hit = resolve(&object, candidate, &ray);
            assert_eq!(hit.geometric_normal, Vec3::Z);
            assert!(hit.shading_normal.dot(ray.dir) < 0.0, "{n:?} gave {:?}", hit.shading_normal);
            let expected = if n.dot(ray.dir) < 0.0 { n } else { -n };
            assert!(hit.shading_normal.abs_diff_eq(expected, 1e-6), "{n:?}: {:?}", hit.shading_normal);
            // Whether the one on the face's side faces the ray says which way it ends up.
            let above = if n.z < 0.0 { -n } else { n };
            assert_eq!(hit.shading_normal.z > 0.0, faces, "{n:?}: {:?}", hit.shading_normal);
            assert_eq!(above.dot(ray.dir) < 0.0, faces);
        }
    }
}
