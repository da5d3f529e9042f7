//! Which way a closed mesh faces. Refraction takes a surface's outward normal to say
//! which side is glass (DESIGN §5), and a triangle's outward side is the one its
//! vertices run counter-clockwise around; a closed mesh is wound outward when its
//! signed volume is positive:
//!
//! ```text
//! V = (1/6) Σ_triangles p0 · (p1 × p2)       > 0: outward,  < 0: inward
//! ```
//!
//! (the divergence theorem), in the object's own space: a transform carries outward
//! normals to outward normals, mirror images included. A transparent mesh wound
//! inward renders with its inside and outside swapped, so this stage says so before
//! rendering. Open meshes have no inside and are not checked.

use std::collections::HashMap;

use common::scene::{Mesh, Object, Scene, Shape};

use crate::glass::is_transparent;

/// Whether every edge of `mesh` is shared by exactly two triangles that run along it
/// in opposite directions (closed and consistently wound).
#[must_use]
pub fn is_closed(mesh: &Mesh) -> bool {
    let mut directed: HashMap<(u32, u32), u32> = HashMap::new();
    for t in &mesh.triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *directed.entry((a, b)).or_default() += 1;
        }
    }
    directed.iter().all(|(&(a, b), &n)| n == 1 && directed.get(&(b, a)) == Some(&1))
}

/// The signed volume of `mesh` (positive when wound outward), in f64.
#[must_use]
pub fn signed_volume(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize].as_dvec3());
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0
}

/// One line for each closed transparent mesh of `scene` that faces inward.
#[must_use]
pub fn inward_glass(scene: &Scene) -> Vec<String> {
    scene
        .objects
        .iter()
        .enumerate()
        .filter_map(|(i, o)| {
            let Shape::Mesh(mesh) = &o.shape else { return None };
            let transparent = std::iter::once(o.material)
                .chain(mesh.triangle_materials.iter().copied())
                .any(|m| is_transparent(&scene.materials[m as usize]));
            if !transparent || !is_closed(mesh) {
                return None;
            }
            let volume = signed_volume(mesh) * if o.inside_out { -1.0 } else { 1.0 };
            (volume < 0.0).then(|| {
                format!(
                    "{} is a closed transparent mesh wound inward (signed volume {volume:.4} < 0): refraction \
                     takes its inside for its outside; reverse its triangles, or set `inside_out = true`",
                    name(o, i, mesh)
                )
            })
        })
        .collect()
}

fn name(o: &Object, index: usize, mesh: &Mesh) -> String {
    match &o.name {
        Some(n) => format!("object {index} ({n})"),
        None => format!("object {index} ({})", mesh.source),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_icosphere_is_closed_and_outward_and_its_mirror_image_inward() {
        let mut m = common::scene::generate::icosphere(1);
        assert!(is_closed(&m));
        let v = signed_volume(&m);
        // Inscribed in the unit sphere, around the icosahedron (volume 2.536).
        assert!(v > 2.536 && v < 4.0 * std::f64::consts::PI / 3.0, "{v}");
        m.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        assert!(is_closed(&m) && signed_volume(&m) < 0.0);
        m.triangles.pop();
        assert!(!is_closed(&m), "a hole");
    }
}
