//! Smooth shading normals for meshes that ask for them but have none in their file
//! (SMF meshes never do): each vertex gets the area-weighted average of the normals
//! of the faces around it,
//!
//! ```text
//! n_v = normalize( Σ_{faces f ∋ v} (b_f − a_f) × (c_f − a_f) )
//! ```
//!
//! (the cross product's length is twice the face's area, so big faces count more).
//! a1's hit code then interpolates them with the barycentric weights.

use std::borrow::Cow;
use std::sync::Arc;

use common::math::Vec3;
use common::scene::{Mesh, NormalMode, Scene, Shape};

/// Area-weighted vertex normals of `mesh`; a vertex no face uses (or whose faces
/// cancel) gets a zero normal, which the hit code replaces by the face normal.
#[must_use]
pub fn vertex_normals(mesh: &Mesh) -> Vec<Vec3> {
    // assignment: begin area-weighted vertex normals
    let mut normals = vec![Vec3::ZERO; mesh.positions.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
        let n = (b - a).cross(c - a);
        for &i in t {
            normals[i as usize] += n;
        }
    }
    normals.iter().map(|n| n.normalize_or_zero()).collect()
    // assignment: end
}

/// `scene` with vertex normals computed for every mesh that is `Smooth` but has
/// none; borrowed unchanged when there is nothing to do.
#[must_use]
pub fn with_smooth_normals(scene: &Scene) -> Cow<'_, Scene> {
    let needs = |s: &Shape| matches!(s, Shape::Mesh(m) if m.normal_mode == NormalMode::Smooth && m.normals.is_empty());
    if !scene.objects.iter().any(|o| needs(&o.shape)) {
        return Cow::Borrowed(scene);
    }
    let mut scene = scene.clone();
    // A mesh shared by several objects is computed once and stays shared.
    let mut done: Vec<(*const Mesh, Arc<Mesh>)> = Vec::new();
    for o in &mut scene.objects {
        if let Shape::Mesh(m) = &o.shape {
            if !needs(&o.shape) {
                continue;
            }
            let key = Arc::as_ptr(m);
            let smooth = match done.iter().find(|(k, _)| *k == key) {
                Some((_, s)) => s.clone(),
                None => {
                    let s = Arc::new(Mesh { normals: vertex_normals(m), ..(**m).clone() });
                    done.push((key, s.clone()));
                    s
                }
            };
            o.shape = Shape::Mesh(smooth);
        }
    }
    Cow::Owned(scene)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_closed_mesh_point_outward() {
        let mut m = common::scene::generate::icosphere(2);
        let exact = std::mem::take(&mut m.normals);
        let n = vertex_normals(&m);
        for (i, (a, b)) in n.iter().zip(&exact).enumerate() {
            assert!(a.dot(*b) > 0.99, "vertex {i}: {a:?} vs {b:?}");
        }
    }

    #[test]
    fn area_weighting() {
        // Two faces meet at vertex 0: a big one in the xy plane, a small one in xz.
        let m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X * 4.0, Vec3::Y * 4.0, Vec3::X, Vec3::Z],
            triangles: vec![[0, 1, 2], [0, 4, 3]],
            ..Mesh::default()
        };
        let n = vertex_normals(&m);
        // (16·z + 1·y) normalised.
        assert!((n[0] - Vec3::new(0.0, 1.0, 16.0).normalize()).length() < 1e-6);
    }
}
