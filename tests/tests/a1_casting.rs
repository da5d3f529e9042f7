//! a1-casting: reference images of the course scenes, AOVs, transforms and
//! determinism across thread counts.

use std::sync::Arc;

use common::aov::AovSet;
use common::camera::CameraSpec;
use common::math::{DMat4, DVec3, Vec3};
use common::ray::Ray;
use common::render::{Aggregate, RenderOptions};
use common::scene::{self, Material, Mesh, Object, RenderSettings, Scene, Shape};
use common::stats::RayStats;
use common::transform::Transform;
use tests::{assert_image_snapshot, load_at, project_scene, render_a1, shared_scenes};

#[test]
fn default_scene_reference() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    scene.settings.width = 160;
    scene.settings.height = 120;
    assert_image_snapshot!("default_160x120", render_a1(&scene));
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn assignment_1_reference() {
    let _ = shared_scenes();
    let scene = load_at(&project_scene("a1-course.toml"), 128, 128);
    assert_image_snapshot!("a1_course_128", render_a1(&scene));
}

/// The course's check: bunny end-on in the middle, the z = +1 sphere on the left,
/// and the id AOV names exactly those objects where they should be.
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn assignment_1_layout_and_id_aov() {
    let _ = shared_scenes();
    let scene = load_at(&project_scene("a1-course.toml"), 128, 128);
    let opts = RenderOptions {
        aovs: AovSet { id: true, depth: true, normal: true, density: true, cost: true, tree: false },
        ..Default::default()
    };
    let out = a1_casting::render(&scene, &opts).unwrap();
    let id = out.aovs.id.as_ref().unwrap();
    // Brute force tests every primitive for every ray: bound-bunny_1k's 1000
    // triangles and the 2 spheres, 1002 tests and no node visits per pixel.
    assert_eq!(scene.triangle_count(), 1000);
    let cost = out.aovs.cost.as_ref().unwrap();
    assert!(cost.pixels().iter().all(|&c| c == 1002.0), "cost per pixel: {:?}", &cost.pixels()[..4]);
    assert_eq!((out.stats.primitive_tests, out.stats.nodes_visited), (1002 * 128 * 128, 0));
    // Objects in scene order: 0 bunny, 1 sphere z=+1, 2 sphere z=−1.
    assert_eq!(scene.objects[1].name.as_deref(), Some("sphere z=+1"));
    let mut seen = std::collections::BTreeSet::new();
    for v in id.pixels() {
        assert_eq!(v.fract(), 0.0, "ids are exact integers");
        seen.insert(*v as i32);
    }
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), vec![-1, 0, 1, 2]);
    // The sphere at z = +1 projects to column 128/2 − tan⁻¹-spacing… ≈ 23 at the middle row.
    assert_eq!(id.get(23, 64), 1.0, "z=+1 sphere on the left");
    assert_eq!(id.get(104, 64), 2.0, "z=−1 sphere on the right");
    assert_eq!(id.get(64, 64), 0.0, "bunny in the middle");
    assert_eq!(id.get(0, 0), -1.0);
    // Depth: a miss is +inf; on a sphere, t along the unit camera ray, against the
    // closed form in f64 (the near root of |o + t·d − c|² = r²) within T4's bound of
    // 4ε(|o − c| + r). Every pixel of both spheres.
    let depth = out.aovs.depth.as_ref().unwrap();
    assert_eq!(depth.get(0, 0), f32::INFINITY);
    let cam = common::camera::Camera::new(scene.camera, 128, 128).unwrap();
    let mut sphere_pixels = 0;
    for k in 0..128 {
        for j in 0..128 {
            let center = match id.get(j, k) as i32 {
                1 => DVec3::Z,
                2 => -DVec3::Z,
                _ => continue,
            };
            let ray = cam.ray(j as f32, k as f32);
            let (o, d) = (ray.origin.as_dvec3() - center, ray.dir.as_dvec3().normalize());
            let (b, c) = (o.dot(d), o.length_squared() - 0.16);
            let t = -b - (b * b - c).sqrt();
            let bound = 4.0 * f64::from(f32::EPSILON) * (o.length() + 0.4);
            let got = f64::from(depth.get(j, k));
            assert!((got - t).abs() <= bound, "pixel ({j}, {k}): depth {got} vs {t} (bound {bound:.1e})");
            sphere_pixels += 1;
        }
    }
    assert!(sphere_pixels > 200, "{sphere_pixels} sphere pixels");
    let ray = cam.ray(23.0, 64.0);
    // Normals are unit and face the camera.
    let normal = out.aovs.normal.as_ref().unwrap();
    let n = normal.get(23, 64);
    assert!((n.length() - 1.0).abs() < 1e-5 && n.dot(ray.dir) < 0.0);
    // One centre ray per pixel.
    assert!(out.aovs.density.as_ref().unwrap().pixels().iter().all(|&n| n == 1.0));
    // Hit pixels are the material colour (white), misses the background (black).
    assert_eq!(out.image.get(64, 64), Vec3::ONE);
    assert_eq!(out.image.get(0, 0), Vec3::ZERO);
}

#[test]
fn images_are_bit_identical_for_any_thread_count() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    scene.settings.width = 96;
    scene.settings.height = 72;
    let render = |threads| {
        let opts = RenderOptions { threads: Some(threads), ..Default::default() };
        a1_casting::render(&scene, &opts).unwrap()
    };
    let (one, two, five) = (render(1), render(2), render(5));
    let bits = |o: &common::render::RenderOutput| {
        o.image.pixels().iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect::<Vec<_>>()
    };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(bits(&one), bits(&five));
    assert_eq!(one.stats, two.stats);
    assert_eq!(one.stats.rays_primary, 96 * 72);
    // …and the renders did use those thread counts (else this proves nothing).
    assert_eq!((one.threads, two.threads, five.threads), (1, 2, 5));
}

fn scene_with(objects: Vec<Object>) -> Scene {
    Scene {
        source: None,
        camera: CameraSpec {
            eye: Vec3::new(0.0, 0.0, 10.0),
            view: -Vec3::Z,
            up: Vec3::Y,
            fov_degrees: 40.0,
            distance: 1.0,
        },
        settings: RenderSettings { width: 48, height: 48, ..Default::default() },
        background: Vec3::ZERO,
        ambient: Vec3::ONE,
        materials: vec![Material::default()],
        lights: Vec::new(),
        objects,
        textures: Vec::new(),
    }
}

fn transform(m: DMat4) -> Option<Box<Transform>> {
    Some(Box::new(Transform::new(m).unwrap()))
}

/// Non-uniform scale: the unit sphere scaled ×2 along x is an ellipsoid whose
/// surface at +x is 2 away from the centre; t is in world units along the world ray.
#[test]
fn transformed_sphere_keeps_t_and_normals() {
    let sphere = Object {
        name: None,
        shape: Shape::Sphere { center: Vec3::ZERO, radius: 1.0 },
        material: 0,
        transform: transform(DMat4::from_scale(DVec3::new(2.0, 1.0, 1.0))),
        inside_out: false,
    };
    let scene = scene_with(vec![sphere]);
    let agg = a1_casting::brute_force::BruteForce::new(&scene);
    let mut stats = RayStats::default();
    let hit = agg.intersect(&Ray::new(Vec3::new(10.0, 0.0, 0.0), -Vec3::X), f32::INFINITY, &mut stats).unwrap();
    assert!((hit.t - 8.0).abs() < 1e-5, "t = {}", hit.t);
    assert!((hit.point - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5);
    // On the ellipsoid x²/4 + y² + z² = 1 at (1, ½, √½) the normal is ∝ (x/4, y, z).
    let p = Vec3::new(1.0, 0.5, 0.5f32.sqrt());
    let origin = Vec3::new(p.x, p.y, 5.0);
    let hit = agg.intersect(&Ray::new(origin, -Vec3::Z), f32::INFINITY, &mut stats).unwrap();
    let expect = Vec3::new(p.x / 4.0, p.y, p.z).normalize();
    assert!((hit.t - (5.0 - p.z)).abs() < 1e-5, "t = {}", hit.t);
    assert!((hit.geometric_normal - expect).length() < 1e-4, "{:?}", hit.geometric_normal);
    assert!(hit.front_face);
}

/// A mesh rendered through a transform is the same picture as the mesh with its
/// vertices moved into world space beforehand.
#[test]
fn transformed_mesh_matches_the_flattened_mesh() {
    let mesh = scene::generate::torus(1.0, 0.35, 24, 12);
    let m = DMat4::from_translation(DVec3::new(0.5, -0.25, 0.0))
        * DMat4::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), 0.9)
        * DMat4::from_scale(DVec3::new(1.5, 1.0, 0.75));
    let flattened =
        Mesh { positions: mesh.positions.iter().map(|p| m.as_mat4().transform_point3(*p)).collect(), ..mesh.clone() };
    let instanced = scene_with(vec![Object {
        name: None,
        shape: Shape::Mesh(Arc::new(mesh)),
        material: 0,
        transform: transform(m),
        inside_out: false,
    }]);
    let flat = scene_with(vec![Object {
        name: None,
        shape: Shape::Mesh(Arc::new(flattened)),
        material: 0,
        transform: None,
        inside_out: false,
    }]);
    let (a, b) = (render_a1(&instanced), render_a1(&flat));
    let differing = a.pixels().iter().zip(b.pixels()).filter(|(x, y)| x != y).count();
    let hits = a.pixels().iter().filter(|p| **p != Vec3::ZERO).count();
    assert!(hits > 100, "the torus is in view ({hits} pixels)");
    // Only silhouette pixels may flip, where the two float paths round differently.
    assert!(differing <= 2, "{differing} pixels differ");
}
