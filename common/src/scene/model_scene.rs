//! A mesh file (OBJ/MTL or SMF) rendered on its own: a scene around one model, with
//! a camera that frames its bounding box and a light beside the camera.
//!
//! The camera looks at the centre c of the box from direction (0.35, 0.3, 1) (front,
//! a little right and above, with +y up as OBJ models are made), at the distance
//! where the box's bounding sphere of radius r fits the 40° view with a margin:
//! `eye = c + 1.15·r / sin(20°) · normalize(0.35, 0.3, 1)`.

use std::path::Path;
use std::sync::Arc;

use super::{Light, Material, NormalMode, Object, RenderSettings, Scene, SceneError, Shape, obj, smf};
use crate::camera::CameraSpec;
use crate::color::Rgb;
use crate::math::Vec3;

/// The scene of the model in `path` (`.obj` or `.smf`).
///
/// # Errors
/// The mesh loader's error, or a mesh with no triangles.
pub fn load(path: &Path, warnings: &mut Vec<String>) -> Result<Scene, SceneError> {
    let is_smf = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("smf"));
    let (mut mesh, mut materials, textures) = if is_smf {
        // SMF files have no normals: ask for area-weighted smooth ones (a2 on).
        let mut mesh = smf::load(path, warnings)?;
        mesh.normal_mode = NormalMode::Smooth;
        (mesh, Vec::new(), Vec::new())
    } else {
        let model = obj::load(path, warnings)?;
        (model.mesh, model.materials, model.textures)
    };
    if mesh.triangles.is_empty() {
        let why = match mesh.dropped_degenerate {
            0 => "the model has no triangles (no faces)".to_string(),
            n => format!(
                "the model has no triangles: all of its {n} faces have zero area (collinear or repeated \
                 vertices) and were dropped"
            ),
        };
        return Err(SceneError::in_file(path, why));
    }
    if mesh.dropped_degenerate > 0 {
        warnings.push(format!("{}: dropped {} zero-area faces", path.display(), mesh.dropped_degenerate));
    }
    // Material 0 is the default for faces without one; the file's follow it.
    materials.insert(0, Material { color: Rgb::splat(0.8), ks: 0.3, ..Material::default() });
    mesh.triangle_materials.iter_mut().for_each(|m| *m += 1);
    let (lo, hi) = mesh.bounds();
    let center = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(f32::MIN_POSITIVE);
    let fov = 40.0f32;
    let distance = 1.15 * radius / (fov.to_radians() / 2.0).sin();
    let toward_eye = Vec3::new(0.35, 0.3, 1.0).normalize();
    let eye = center + distance * toward_eye;
    let light_at = eye + radius * Vec3::new(-1.5, 2.0, 0.5);
    Ok(Scene {
        source: Some(path.to_path_buf()),
        camera: CameraSpec { eye, view: center - eye, up: Vec3::Y, fov_degrees: fov, distance: 1.0 },
        settings: RenderSettings::default(),
        background: Rgb::new(0.08, 0.08, 0.1),
        ambient: Rgb::splat(0.3),
        materials,
        lights: vec![Light::Point { position: light_at, color: Rgb::ONE, attenuation: Vec3::X }],
        objects: vec![Object {
            name: None,
            shape: Shape::Mesh(Arc::new(mesh)),
            material: 0,
            transform: None,
            inside_out: false,
        }],
        textures,
    })
}
