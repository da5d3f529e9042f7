//! a2-shading: the Phong model against closed forms, lights, smooth normals, pixel
//! averaging, reference images, and no NaN on degenerate input.

use std::sync::Arc;

use common::camera::Camera;
use common::math::{DVec3, Vec3};
use common::ray::Ray;
use common::render::{Aggregate, RenderOptions};
use common::scene::{self, Light, Material, Mesh, NormalMode, Object, Scene, Shape};
use common::stats::RayStats;
use tests::scenes::{looking_down_z, unit_sphere, white_point_light};
use tests::{assert_image_snapshot, load_at, project_scene, shared_scenes};

fn render(scene: &Scene) -> common::image::Image {
    let out = a2_shading::render(scene, 1, &RenderOptions::default()).unwrap();
    assert_eq!(out.stats.non_finite_samples, 0, "NaN or infinite samples");
    out.image
}

/// DESIGN §5's local shading in f64 for the ray through pixel (j, k) of `scene`,
/// whose only object is the unit sphere: the closed form the render must match.
fn expected_pixel(scene: &Scene, j: u32, k: u32) -> Vec3 {
    let cam = Camera::new(scene.camera, scene.settings.width, scene.settings.height).unwrap();
    let ray = cam.ray(j as f32, k as f32);
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let b = o.dot(d);
    let disc = b * b - (o.dot(o) - 1.0);
    if disc < 0.0 {
        return scene.background;
    }
    let p = o + (-b - disc.sqrt()) * d;
    let n = p.normalize();
    let v = -d;
    let m = &scene.materials[0];
    let c = m.color.as_dvec3();
    let mut sum = f64::from(m.ka) * scene.ambient.as_dvec3() * c;
    for light in &scene.lights {
        let (position, color, cone) = match *light {
            Light::Point { position, color, attenuation } => {
                assert_eq!(attenuation, Vec3::X, "the closed form has no attenuation");
                (position, color, None)
            }
            Light::Spot { position, direction, cone_angle, falloff, color, attenuation } => {
                assert_eq!(attenuation, Vec3::X, "the closed form has no attenuation");
                (position, color, Some((direction.as_dvec3(), f64::from(cone_angle), f64::from(falloff))))
            }
            Light::Directional { .. } | Light::Area { .. } => unreachable!("the closed form has point and spot lights"),
        };
        let l = (position.as_dvec3() - p).normalize();
        let ndl = n.dot(l);
        if ndl <= 0.0 {
            continue;
        }
        // A spot light: the point light times cos(φ)^falloff inside its cone (φ the
        // angle off the axis at most the half-angle), nothing outside.
        let color = match cone {
            None => color.as_dvec3(),
            Some((axis, half_angle, falloff)) => {
                let cos_phi = axis.dot(-l);
                if cos_phi < half_angle.cos() {
                    continue;
                }
                color.as_dvec3() * cos_phi.powf(falloff)
            }
        };
        let r = 2.0 * ndl * n - l;
        let spec = f64::from(m.ks) * r.dot(v).max(0.0).powf(f64::from(m.shininess)) * m.specular_color.as_dvec3();
        sum += color * (f64::from(m.kd) * ndl * c + spec);
    }
    sum.as_vec3()
}

fn phong_scene(ka: f32, kd: f32, ks: f32) -> Scene {
    let mut scene = looking_down_z(64);
    scene.ambient = Vec3::new(0.2, 0.25, 0.3);
    scene.materials[0] =
        Material { color: Vec3::new(0.9, 0.5, 0.2), ka, kd, ks, shininess: 20.0, ..Material::default() };
    scene.lights = vec![white_point_light(Vec3::new(2.0, 3.0, 4.0))];
    scene.objects = vec![unit_sphere()];
    scene
}

/// Pixels across the sphere, lit and unlit.
const PIXELS: [(u32, u32); 8] = [(32, 32), (40, 25), (20, 40), (45, 45), (28, 20), (36, 30), (18, 26), (44, 38)];

fn assert_matches_closed_form(scene: &Scene) {
    let image = render(scene);
    for (j, k) in PIXELS {
        let (got, want) = (image.get(j, k), expected_pixel(scene, j, k));
        assert!((got - want).abs().max_element() < 1e-4, "pixel ({j}, {k}): {got:?} vs {want:?}");
    }
}

#[test]
fn lambert_plus_phong_matches_the_closed_form() {
    assert_matches_closed_form(&phong_scene(0.1, 0.7, 0.5));
}

#[test]
fn each_term_alone_matches_its_closed_form() {
    let ambient = phong_scene(0.3, 0.0, 0.0);
    assert_matches_closed_form(&ambient);
    // Ambient only is exactly ka·Ia⊙C on every hit pixel.
    let m = &ambient.materials[0];
    assert_eq!(render(&ambient).get(32, 32), m.ka * ambient.ambient * m.color);
    assert_matches_closed_form(&phong_scene(0.0, 0.8, 0.0));
    assert_matches_closed_form(&phong_scene(0.0, 0.0, 0.9));
}

#[test]
fn a_light_behind_the_surface_contributes_nothing() {
    let mut scene = phong_scene(0.1, 0.7, 0.5);
    let lit = render(&scene);
    // The same light moved behind the sphere: the visible side is ambient only.
    scene.lights = vec![white_point_light(Vec3::new(0.0, 0.0, -6.0))];
    let unlit = render(&scene);
    let m = &scene.materials[0];
    assert_eq!(unlit.get(32, 32), m.ka * scene.ambient * m.color);
    assert!(lit.get(32, 32).x > unlit.get(32, 32).x);
}

#[test]
fn attenuation_and_light_colour() {
    let mut scene = phong_scene(0.0, 1.0, 0.0);
    let plain = render(&scene).get(32, 32);
    scene.lights = vec![Light::Point {
        position: Vec3::new(2.0, 3.0, 4.0),
        color: Vec3::new(2.0, 1.0, 0.5),
        attenuation: Vec3::new(1.0, 0.5, 0.25),
    }];
    // At the pixel centre's hit point the light is d away: E = colour / (1 + d/2 + d²/4).
    let cam = Camera::new(scene.camera, 64, 64).unwrap();
    let ray = cam.ray(32.0, 32.0);
    let agg = a1_casting::brute_force::BruteForce::new(&scene);
    let hit = agg.intersect(&ray, f32::INFINITY, &mut RayStats::default()).unwrap();
    let d = (Vec3::new(2.0, 3.0, 4.0) - hit.point).length();
    let e = Vec3::new(2.0, 1.0, 0.5) / (1.0 + 0.5 * d + 0.25 * d * d);
    let got = render(&scene).get(32, 32);
    assert!((got - plain * e).abs().max_element() < 1e-5, "{got:?} vs {:?}", plain * e);
}

/// The cosine of the angle off the spot's axis (from (0, 0, 4) down −z) of the
/// surface point pixel (j, k) sees, and whether a point light there lights it; `None`
/// on a miss.
fn spot_geometry(scene: &Scene, j: u32, k: u32) -> Option<(f64, bool)> {
    let cam = Camera::new(scene.camera, scene.settings.width, scene.settings.height).unwrap();
    let ray = cam.ray(j as f32, k as f32);
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let b = o.dot(d);
    let disc = b * b - (o.dot(o) - 1.0);
    if disc < 0.0 {
        return None;
    }
    let p = o + (-b - disc.sqrt()) * d;
    let l = (DVec3::new(0.0, 0.0, 4.0) - p).normalize();
    Some((DVec3::NEG_Z.dot(-l), p.normalize().dot(l) > 0.0))
}

/// A spot light 3 units in front of the unit sphere with an 8° half-angle lights a
/// disc of radius ≈ 0.42 on it (the sphere fills 14.5° of the light's view): every
/// pixel matches the closed form (E of a point light times cos(φ)^4 inside the cone),
/// the surface outside the cone is black where the same light as a point light
/// lights it, and inside the ratio to the point light's image is cos(φ)^4. A point
/// light in the spot's place fails this.
#[test]
fn spot_light_lights_only_its_cone() {
    let mut scene = phong_scene(0.0, 1.0, 0.0);
    scene.lights = vec![Light::Spot {
        position: Vec3::new(0.0, 0.0, 4.0),
        direction: Vec3::new(0.0, 0.0, -1.0),
        cone_angle: 8f32.to_radians(),
        falloff: 4.0,
        color: Vec3::ONE,
        attenuation: Vec3::X,
    }];
    let spot = render(&scene);
    let mut as_point = scene.clone();
    as_point.lights = vec![white_point_light(Vec3::new(0.0, 0.0, 4.0))];
    let point = render(&as_point);
    let cos_edge = 8f64.to_radians().cos();
    let (mut inside, mut outside) = (0, 0);
    for k in 0..64 {
        for j in 0..64 {
            let Some((cos_phi, lit_by_point)) = spot_geometry(&scene, j, k) else { continue };
            let (s, p) = (spot.get(j, k), point.get(j, k));
            if (cos_phi - cos_edge).abs() < 1e-5 {
                continue; // on the cone's edge f32 and f64 may decide differently
            }
            let want = expected_pixel(&scene, j, k);
            assert!((s - want).abs().max_element() < 1e-4, "pixel ({j}, {k}): {s:?} vs {want:?}");
            if cos_phi < cos_edge && lit_by_point {
                outside += 1;
                assert_eq!(s, Vec3::ZERO, "pixel ({j}, {k}) is outside the cone");
                assert!(p.x > 0.01, "pixel ({j}, {k}): the point light lights it");
            } else if cos_phi >= cos_edge {
                inside += 1;
                let ratio = f64::from(s.x / p.x);
                assert!((ratio - cos_phi.powi(4)).abs() < 1e-4, "pixel ({j}, {k}): falloff {ratio} vs cos⁴φ");
            }
        }
    }
    assert!(inside > 150 && outside > 300, "{inside} pixels inside the cone, {outside} outside and lit by a point");
    assert!(spot.get(32, 32).x > 0.5, "the cone's centre is lit");
}

/// The spot light as a scene file gives it: `angle` is the half-angle in degrees,
/// the direction is normalised, and the render is the one of the light built in
/// code. Angles outside (0°, 90°] are errors.
#[test]
fn spot_light_from_toml() {
    let text = |angle: &str| {
        format!(
            "background = 0\nambient = 1\n[camera]\neye = [0, 0, 5]\ndirection = [0, 0, -1]\nfov = 40\n\
             [image]\nwidth = 64\nheight = 64\n\
             [materials.orange]\ncolor = [0.9, 0.5, 0.2]\nka = 0\nkd = 1\nks = 0\nshininess = 20\n\
             [[lights]]\nspot = {{ position = [0, 0, 4], direction = [0, 0, -2], angle = {angle}, falloff = 4 }}\n\
             [[objects]]\nsphere = {{ center = [0, 0, 0], radius = 1 }}\nmaterial = \"orange\"\n"
        )
    };
    let parse = |angle: &str| scene::toml_format::parse(&text(angle), None, &mut Vec::new());
    let from_file = parse("8").unwrap_or_else(|e| panic!("{e}"));
    let Light::Spot { direction, cone_angle, falloff, .. } = from_file.lights[0] else { panic!("a spot light") };
    assert_eq!((direction, cone_angle, falloff), (-Vec3::Z, 8f32.to_radians(), 4.0));
    let mut in_code = phong_scene(0.0, 1.0, 0.0);
    in_code.lights = vec![Light::Spot {
        position: Vec3::new(0.0, 0.0, 4.0),
        direction: -Vec3::Z,
        cone_angle: 8f32.to_radians(),
        falloff: 4.0,
        color: Vec3::ONE,
        attenuation: Vec3::X,
    }];
    in_code.ambient = Vec3::ONE;
    assert!(render(&from_file).pixels() == render(&in_code).pixels(), "the file's spot light is the one in code");
    assert!(parse("90").is_ok(), "90° is a hemisphere");
    for bad in ["0", "-10", "90.5", "180"] {
        let e = parse(bad).expect_err(bad).to_string();
        assert!(e.contains("outside (0°, 90°]"), "angle {bad}: {e}");
    }
}

#[test]
fn no_lights_renders_ambient_only() {
    let mut scene = phong_scene(0.25, 0.7, 0.5);
    scene.lights.clear();
    let m = &scene.materials[0];
    assert_eq!(render(&scene).get(32, 32), m.ka * scene.ambient * m.color);
    let notes = <a2_shading::A2Shading as common::cli::Stage>::notes(&scene, &Default::default());
    assert_eq!(notes, ["the scene has no lights: rendering ambient light only"]);
}

/// Flat and smooth normals on the course's bound-bunny_200 (camera at (2, 0, 0)):
/// the images differ, and smooth shading normals are continuous across edges.
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn flat_and_smooth_normals_on_bunny_200() {
    let _ = shared_scenes();
    let smooth = load_at(&project_scene("a2-bunny.toml"), 96, 96);
    let mut flat = smooth.clone();
    let Shape::Mesh(mesh) = &flat.objects[0].shape else { panic!("a mesh") };
    flat.objects[0].shape = Shape::Mesh(Arc::new(Mesh { normal_mode: NormalMode::Flat, ..(**mesh).clone() }));
    let (a, b) = (render(&smooth), render(&flat));
    let differing = a.pixels().iter().zip(b.pixels()).filter(|(x, y)| (**x - **y).abs().max_element() > 0.02).count();
    assert!(differing > 500, "flat and smooth differ visibly ({differing} pixels)");
    assert_image_snapshot!("bunny200_smooth_96", a);
    assert_image_snapshot!("bunny200_flat_96", b);

    // Continuity: rays just either side of shared edges see (nearly) the same
    // shading normal when smooth, and the faces' own normals when flat.
    let prepared = a2_shading::normals::with_smooth_normals(&smooth).into_owned();
    let Shape::Mesh(m) = &prepared.objects[0].shape else { panic!() };
    let jump = |scene: &Scene| {
        let agg = a1_casting::brute_force::BruteForce::new(scene);
        let (mut worst, mut pairs) = (0.0f32, 0);
        for t in m.triangles.iter().take(100) {
            let [p0, p1, p2] = t.map(|i| m.positions[i as usize]);
            let edge_point = p0 + 0.4 * (p1 - p0);
            let inward = ((p2 - edge_point) * 1e-3).as_dvec3();
            let n = (p1 - p0).cross(p2 - p0).normalize();
            let shoot = |target: DVec3| {
                let origin = target.as_vec3() + n * 3.0;
                agg.intersect(&Ray::new(origin, -n), f32::INFINITY, &mut RayStats::default())
            };
            let (Some(h1), Some(h2)) = (shoot(edge_point.as_dvec3() + inward), shoot(edge_point.as_dvec3() - inward))
            else {
                continue;
            };
            // Only pairs that really straddle this edge: both hit triangles hold p0 and p1.
            let holds_edge = |h: &common::ray::Hit| {
                let tri = m.triangles[h.primitive as usize];
                tri.contains(&t[0]) && tri.contains(&t[1])
            };
            if h1.primitive != h2.primitive && holds_edge(&h1) && holds_edge(&h2) {
                pairs += 1;
                worst = worst.max(h1.shading_normal.angle_between(h2.shading_normal));
            }
        }
        assert!(pairs > 20, "only {pairs} edges checked");
        worst
    };
    let smooth_jump = jump(&prepared);
    let flat_jump = jump(&flat);
    assert!(smooth_jump < 0.02, "smooth normals jump by {smooth_jump} rad across an edge");
    assert!(flat_jump > 0.1, "flat normals jump at edges ({flat_jump} rad)");
}

/// `--downsample K` is exactly the mean of the K×K blocks of the K-times finer render.
#[test]
fn downsampling_is_the_mean_of_blocks() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    scene.settings.width = 40;
    scene.settings.height = 30;
    for k in [2u32, 3] {
        let small = a2_shading::render(&scene, k, &RenderOptions::default()).unwrap();
        assert_eq!((small.image.width(), small.image.height()), (40, 30));
        assert_eq!(small.stats.rays_primary, u64::from(40 * 30 * k * k));
        let mut big_scene = scene.clone();
        big_scene.settings.width *= k;
        big_scene.settings.height *= k;
        let big = render(&big_scene);
        for y in 0..30 {
            for x in 0..40 {
                let mut sum = Vec3::ZERO;
                for j in 0..k {
                    for i in 0..k {
                        sum += big.get(k * x + i, k * y + j);
                    }
                }
                assert_eq!(small.image.get(x, y), sum * (1.0 / (k * k) as f32), "pixel ({x}, {y}) at K = {k}");
            }
        }
    }
}

#[test]
fn degenerate_input_gives_no_nan() {
    // A mesh whose file normals are zero, a light exactly on the surface, n = 0.
    let mut scene = looking_down_z(48);
    scene.materials[0] = Material { ks: 0.5, shininess: 0.0, ..Material::default() };
    let quad = Mesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::ZERO; 4],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        normal_mode: NormalMode::Smooth,
        ..Mesh::default()
    };
    scene.objects = vec![Object {
        name: None,
        shape: Shape::Mesh(Arc::new(quad)),
        material: 0,
        transform: None,
        inside_out: false,
    }];
    scene.lights = vec![white_point_light(Vec3::ZERO), white_point_light(Vec3::new(0.0, 0.0, 2.0))];
    let image = render(&scene);
    assert_eq!(image.count_non_finite(), 0);
    assert!(image.get(24, 24).x > 0.0);
}

#[test]
fn a2_reference_images() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    scene.settings.width = 160;
    scene.settings.height = 120;
    assert_image_snapshot!("default_160x120", render(&scene));
}

/// The course's assignment-2 scene and the Cornell box (both use meshes from the
/// third-party scenes).
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn a2_reference_images_of_the_course_scenes() {
    let _ = shared_scenes();
    assert_image_snapshot!("a2_course_128", render(&load_at(&project_scene("a2-course.toml"), 128, 128)));
    assert_image_snapshot!("cornell_box_128", render(&load_at(&project_scene("cornell-box.toml"), 128, 128)));
}
