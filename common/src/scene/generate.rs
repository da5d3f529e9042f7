//! Meshes the project makes itself: an icosphere and a torus.
//!
//! Both are closed (every edge is shared by exactly two triangles, so no vertex is
//! repeated), have exact unit vertex normals and texture coordinates, and list their
//! triangles counter-clockwise seen from outside. The arithmetic is done in `f64`
//! and rounded once, so normals are unit length to `f32` precision.

use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

use super::Mesh;
use crate::math::{DVec3, Vec2};

/// Largest `subdivisions` [`icosphere`] accepts (20·4¹⁰ ≈ 21 million triangles).
pub const MAX_SUBDIVISIONS: u32 = 10;

/// Largest `rings` and `sides` [`torus`] accepts.
pub const MAX_TORUS_STEPS: u32 = 4096;

/// The unit sphere at the origin as a subdivided icosahedron: 20·4ⁿ triangles and
/// 10·4ⁿ + 2 vertices for n = `subdivisions` (clamped to [`MAX_SUBDIVISIONS`]).
///
/// Each step splits every triangle into four at its edge midpoints, which are
/// pushed out onto the sphere. The normal of a vertex is its position; its uv is
/// (φ/2π, θ/π), with θ the angle from +y (v = 0 at the top) and φ measured around
/// +y from −z through +x, so u = 0.5 faces +z and the seam is at −z.
#[must_use]
pub fn icosphere(subdivisions: u32) -> Mesh {
    let subdivisions = subdivisions.min(MAX_SUBDIVISIONS);
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    #[rustfmt::skip]
    let mut points: Vec<DVec3> = [
        [-1.0, t, 0.0], [1.0, t, 0.0], [-1.0, -t, 0.0], [1.0, -t, 0.0],
        [0.0, -1.0, t], [0.0, 1.0, t], [0.0, -1.0, -t], [0.0, 1.0, -t],
        [t, 0.0, -1.0], [t, 0.0, 1.0], [-t, 0.0, -1.0], [-t, 0.0, 1.0],
    ]
    .map(|p| DVec3::from_array(p).normalize())
    .to_vec();
    #[rustfmt::skip]
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11],
        [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9],
        [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        // Each edge's midpoint is made once and shared by the two triangles beside it.
        let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                points.push((points[a as usize] + points[b as usize]).normalize());
                (points.len() - 1) as u32
            })
        };
        triangles = triangles
            .iter()
            .flat_map(|&[a, b, c]| {
                let (ab, bc, ca) = (midpoint(a, b), midpoint(b, c), midpoint(c, a));
                [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
            })
            .collect();
    }
    let uv = |p: &DVec3| {
        let u = (0.5 + p.x.atan2(p.z) / TAU).rem_euclid(1.0);
        Vec2::new(u as f32, (p.y.clamp(-1.0, 1.0).acos() / PI) as f32)
    };
    let positions: Vec<_> = points.iter().map(|p| p.as_vec3()).collect();
    Mesh {
        source: format!("icosphere({subdivisions})"),
        normals: positions.clone(),
        uvs: points.iter().map(uv).collect(),
        positions,
        triangles,
        ..Mesh::default()
    }
}

/// A torus around the y axis (its ring lies in the xz plane) at the origin:
/// `rings` steps around y, `sides` steps around the tube, `rings·sides` vertices and
/// `rings·sides·2` triangles. Both counts are clamped to 3..=[`MAX_TORUS_STEPS`].
///
/// The vertex on ring i, side j has uv = (i/rings, j/sides) in [0, 1)², so the
/// texture wraps once each way with a seam where the indices wrap. Radii are not
/// checked: the caller makes sure they are positive.
#[must_use]
pub fn torus(major_radius: f32, minor_radius: f32, rings: u32, sides: u32) -> Mesh {
    let (rings, sides) = (rings.clamp(3, MAX_TORUS_STEPS), sides.clamp(3, MAX_TORUS_STEPS));
    let (big, small) = (f64::from(major_radius), f64::from(minor_radius));
    let mut mesh =
        Mesh { source: format!("torus({major_radius}, {minor_radius}, {rings}, {sides})"), ..Mesh::default() };
    for i in 0..rings {
        let phi = TAU * f64::from(i) / f64::from(rings);
        let out = DVec3::new(phi.sin(), 0.0, phi.cos()); // from the y axis to the tube's centre
        for j in 0..sides {
            let psi = TAU * f64::from(j) / f64::from(sides);
            let normal = psi.cos() * out + psi.sin() * DVec3::Y;
            mesh.positions.push((big * out + small * normal).as_vec3());
            mesh.normals.push(normal.as_vec3());
            mesh.uvs.push(Vec2::new(i as f32 / rings as f32, j as f32 / sides as f32));
        }
    }
    let index = |i: u32, j: u32| (i % rings) * sides + j % sides;
    for i in 0..rings {
        for j in 0..sides {
            // Going to i + 1 then j + 1 turns counter-clockwise about the outward normal.
            let (a, b, c, d) = (index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
            mesh.triangles.extend([[a, b, c], [a, c, d]]);
        }
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// Every edge is used once in each direction: the mesh is closed and
    /// consistently oriented.
    fn assert_closed(mesh: &Mesh) {
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        for &[a, b, c] in &mesh.triangles {
            for e in [(a, b), (b, c), (c, a)] {
                *edges.entry(e).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "{}: edge {a}→{b} used {n} times", mesh.source);
            assert_eq!(edges.get(&(b, a)), Some(&1), "{}: edge {a}→{b} has no twin", mesh.source);
        }
    }

    fn face_normal(mesh: &Mesh, t: [u32; 3]) -> (Vec3, Vec3) {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        ((b - a).cross(c - a), (a + b + c) / 3.0)
    }

    #[test]
    fn icosphere_is_a_closed_outward_unit_sphere() {
        let m = icosphere(2);
        assert_eq!((m.triangles.len(), m.positions.len()), (320, 162));
        assert_eq!(m.source, "icosphere(2)");
        assert_closed(&m);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!((p.length() - 1.0).abs() < 1e-6, "{p}");
            assert!((n.length() - 1.0).abs() < 1e-6 && p == n);
        }
        for &t in &m.triangles {
            let (n, centroid) = face_normal(&m, t);
            assert!(n.dot(centroid) > 0.0, "triangle {t:?} faces inward");
        }
        assert!(m.uvs.iter().all(|uv| (0.0..1.0).contains(&uv.x) && (0.0..=1.0).contains(&uv.y)));
        assert!(m.uvs[0].y < 0.5 && m.uvs[2].y > 0.5);
        assert_eq!(icosphere(0).triangles.len(), 20);
        assert_eq!(icosphere(3).triangles.len(), 1280);
        assert_eq!(icosphere(3).positions.len(), 642);
    }

    #[test]
    fn torus_is_closed_and_faces_out() {
        let (big, small) = (1.0, 0.25);
        let m = torus(big, small, 12, 8);
        assert_eq!((m.triangles.len(), m.positions.len(), m.normals.len(), m.uvs.len()), (192, 96, 96, 96));
        assert_closed(&m);
        for (p, n) in m.positions.iter().zip(&m.normals) {
            assert!((n.length() - 1.0).abs() < 1e-6);
            // The tube's centre is at distance `big` from the y axis, in the xz plane.
            let centre = Vec3::new(p.x, 0.0, p.z).normalize() * big;
            assert!(((*p - centre).length() - small).abs() < 1e-6);
            assert!((*p - centre).normalize().dot(*n) > 0.9999);
        }
        for &t in &m.triangles {
            let (n, centroid) = face_normal(&m, t);
            let centre = Vec3::new(centroid.x, 0.0, centroid.z).normalize() * big;
            assert!(n.dot(centroid - centre) > 0.0, "triangle {t:?} faces inward");
        }
        assert!(m.uvs.iter().all(|uv| (0.0..1.0).contains(&uv.x) && (0.0..1.0).contains(&uv.y)));
        assert_eq!(torus(1.0, 0.5, 0, 1).triangles.len(), 3 * 3 * 2);
    }
}
