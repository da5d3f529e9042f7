//! a5-shadows-reflect: shadow rays, recursive mirrors, the ray tree's limits, soft
//! shadows, Haines' statistics mode — each against a value counted or computed on
//! paper (whitted.md's testable consequences) — and the reference images.

use std::sync::Arc;

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use a5_shadows_reflect::light_samples::{self, LightPoint};
use a5_shadows_reflect::{Options, RayTree, shadow, spd};
use common::camera::CameraSpec;
use common::color::Rgb;
use common::image::Image;
use common::math::Vec3;
use common::render::{RenderOptions, RenderOutput, World};
use common::scene::{self, AreaShape, Light, Material, Mesh, NormalMode, Object, Scene, Shape};
use common::stats::RayStats;
use tests::scenes::{looking_down_z, white_point_light};
use tests::{assert_image_snapshot, load_at, project_scene, shared_scenes};

fn a5(scene: &Scene, options: &Options, opts: &RenderOptions) -> RenderOutput {
    let out = a5_shadows_reflect::render(scene, options, opts).unwrap().output;
    assert_eq!(out.stats.non_finite_samples, 0, "NaN or infinite samples");
    out
}

fn a5_default(scene: &Scene) -> RenderOutput {
    a5(scene, &Options::for_scene(scene), &RenderOptions::default())
}

fn a2(scene: &Scene) -> Image {
    a2_shading::render(scene, 1, &RenderOptions::default()).unwrap().image
}

/// The quad `corner`, `corner + e1`, `corner + e1 + e2`, `corner + e2` as one mesh,
/// counter-clockwise seen from the side e1 × e2 points to.
fn quad(corner: Vec3, e1: Vec3, e2: Vec3, material: u32) -> Object {
    let mesh = Mesh {
        source: "quad".into(),
        positions: vec![corner, corner + e1, corner + e1 + e2, corner + e2],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        normal_mode: NormalMode::Flat,
        ..Mesh::default()
    };
    Object::new(Shape::Mesh(Arc::new(mesh)), material)
}

fn mirror(kr: f32) -> Material {
    Material { name: "mirror".into(), ka: 0.0, kd: 0.0, ks: 0.0, kr: Rgb::splat(kr), ..Material::default() }
}

/// Two parallel mirrors at z = ±1, 200 wide, facing each other, and a camera between
/// them looking along −z with a 1° view: all four rays of the 2 × 2 image bounce
/// between the mirrors for hundreds of levels.
fn facing_mirrors(kr: f32) -> Scene {
    let mut scene = looking_down_z(2);
    scene.camera = CameraSpec { eye: Vec3::ZERO, view: -Vec3::Z, up: Vec3::Y, fov_degrees: 1.0, distance: 1.0 };
    scene.materials = vec![mirror(kr)];
    let (e1, e2) = (Vec3::new(200.0, 0.0, 0.0), Vec3::new(0.0, 200.0, 0.0));
    scene.objects =
        vec![quad(Vec3::new(-100.0, -100.0, -1.0), e1, e2, 0), quad(Vec3::new(100.0, -100.0, 1.0), -e1, e2, 0)];
    scene
}

fn with_tree(scene: &Scene, max_depth: u32, min_weight: f32) -> Options {
    Options { tree: RayTree { max_depth, min_weight, haines: false }, ..Options::for_scene(scene) }
}

#[test]
fn facing_perfect_mirrors_recurse_to_exactly_max_depth() {
    let scene = facing_mirrors(1.0);
    for max_depth in [0, 1, 5, 12, 200] {
        let out = a5(&scene, &with_tree(&scene, max_depth, 1e-4), &RenderOptions::default());
        assert_eq!(out.stats.rays_primary, 4);
        assert_eq!(out.stats.rays_reflect, 4 * u64::from(max_depth), "max_depth {max_depth}");
    }
    // The scene's own default: 5.
    assert_eq!(a5_default(&scene).stats.rays_reflect, 4 * 5);
}

#[test]
fn half_mirrors_stop_at_the_weight_cut_off() {
    // 0.5¹³ ≥ 1e-4 > 0.5¹⁴: thirteen reflection rays per eye ray.
    let scene = facing_mirrors(0.5);
    let out = a5(&scene, &with_tree(&scene, 100, 1e-4), &RenderOptions::default());
    assert_eq!(out.stats.rays_reflect, 4 * 13);
    // Below that depth the depth limit wins; with no cut-off the depth limit alone.
    assert_eq!(a5(&scene, &with_tree(&scene, 7, 1e-4), &RenderOptions::default()).stats.rays_reflect, 4 * 7);
    assert_eq!(a5(&scene, &with_tree(&scene, 40, 0.0), &RenderOptions::default()).stats.rays_reflect, 4 * 40);
}

#[test]
fn the_deepest_allowed_tree_fits_on_the_stack() {
    let scene = facing_mirrors(1.0);
    let max = a5_shadows_reflect::ray_tree::MAX_DEPTH;
    let out = a5(&scene, &with_tree(&scene, max, 0.0), &RenderOptions { threads: Some(2), ..Default::default() });
    assert_eq!(out.stats.rays_reflect, 4 * u64::from(max));
    let too_deep = with_tree(&scene, max + 1, 0.0);
    let e = a5_shadows_reflect::render(&scene, &too_deep, &RenderOptions::default()).err().unwrap();
    assert!(e.contains("above the limit"), "{e}");
}

#[test]
fn the_tree_aov_counts_each_pixels_secondary_rays() {
    let scene = facing_mirrors(1.0);
    let opts = RenderOptions { aovs: common::aov::AovSet::parse("tree").unwrap(), ..Default::default() };
    let out = a5(&scene, &Options::for_scene(&scene), &opts);
    assert!(out.aovs.tree.as_ref().unwrap().pixels().iter().all(|&n| n == 5.0));
}

/// On the course scene, with and without adaptive supersampling, the tree AOV sums
/// to the render's reflection and refraction counters.
#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn the_tree_aov_sums_to_the_counters() {
    let _ = shared_scenes();
    let opts = RenderOptions { aovs: common::aov::AovSet::parse("tree").unwrap(), ..Default::default() };
    let course = load_at(&project_scene("a5-course.toml"), 48, 48);
    for sampling in [Sampling::default(), Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 })] {
        let options = Options {
            antialias: a4_antialias::Options { sampling, ..Default::default() },
            ..Options::for_scene(&course)
        };
        let out = a5(&course, &options, &opts);
        let sum: f64 = out.aovs.tree.as_ref().unwrap().pixels().iter().map(|&n| f64::from(n)).sum();
        assert_eq!(sum as u64, out.stats.secondary());
        assert!(out.stats.rays_reflect > 0);
    }
}

/// A floor (y = 0, seen from above), two point lights above it, and a camera looking
/// straight down at the floor's centre.
fn floor_under_lights() -> Scene {
    let mut scene = looking_down_z(33);
    scene.camera =
        CameraSpec { eye: Vec3::new(0.0, 3.0, 0.0), view: -Vec3::Y, up: -Vec3::Z, fov_degrees: 30.0, distance: 1.0 };
    scene.ambient = Rgb::new(0.3, 0.2, 0.1);
    scene.materials = vec![Material {
        color: Rgb::new(0.8, 0.6, 0.4),
        ka: 0.25,
        kd: 0.7,
        ks: 0.3,
        shininess: 10.0,
        ..Material::default()
    }];
    scene.lights = vec![white_point_light(Vec3::new(4.0, 5.0, 0.0)), white_point_light(Vec3::new(-4.0, 5.0, 1.0))];
    scene.objects = vec![quad(Vec3::new(-10.0, 0.0, 10.0), Vec3::new(20.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -20.0), 0)];
    scene
}

/// An opaque square of side 1 at height 2.5 under light `i` of [`floor_under_lights`],
/// on the line from the floor's centre to it.
fn blocker_for(scene: &Scene, i: usize) -> Object {
    let Light::Point { position, .. } = scene.lights[i] else { unreachable!() };
    let c = position * 0.5;
    quad(c - Vec3::new(0.5, 0.0, -0.5), Vec3::X, -Vec3::Z, 0)
}

#[test]
fn a_point_with_every_light_blocked_is_ambient_exactly() {
    let base = floor_under_lights();
    let mut blocked = base.clone();
    blocked.objects.push(blocker_for(&base, 0));
    blocked.objects.push(blocker_for(&base, 1));
    let image = a5_default(&blocked).image;
    let m = &base.materials[0];
    // The floor's centre, straight below the camera: both lights hidden by the squares.
    assert_eq!(image.get(16, 16), m.ka * base.ambient * m.color);
    // Without the blockers it is lit, and a2 (no shadows) agrees there.
    let lit = a5_default(&base).image;
    assert_eq!(lit.get(16, 16), a2(&base).get(16, 16));
    assert!(lit.get(16, 16).min_element() > image.get(16, 16).max_element());
}

#[test]
fn a_blocker_removes_exactly_its_lights_terms() {
    let base = floor_under_lights();
    for i in 0..2 {
        let mut one_blocked = base.clone();
        one_blocked.objects.push(blocker_for(&base, i));
        // The same point lit by the other light alone, as a2 shades it (no shadows).
        let mut other_only = base.clone();
        other_only.lights = vec![base.lights[1 - i]];
        assert_eq!(a5_default(&one_blocked).image.get(16, 16), a2(&other_only).get(16, 16), "light {i} blocked");
    }
}

/// Convex objects cannot shadow or reflect themselves: with flat normals, a5's image
/// of one of them alone under a light (reflective, over a black background) is a2's
/// exactly, at every scale and far from the origin. A shadow or mirror ray that hit
/// its own surface would darken or brighten a pixel.
#[test]
fn secondary_rays_never_hit_the_surface_they_leave() {
    let ico = scene::generate::icosphere(2);
    for (scale, offset) in [(1e-3f32, 0.0f32), (1.0, 0.0), (1e3, 0.0), (1.0, 1e5)] {
        for shape in [Shape::Sphere { center: Vec3::ZERO, radius: 1.0 }, Shape::Mesh(Arc::new(ico.clone()))] {
            let mut scene = looking_down_z(96);
            scene.materials[0] = Material { ks: 0.4, kr: Rgb::splat(0.5), ..Material::default() };
            scene.lights = vec![white_point_light(Vec3::new(2.0, 3.0, 4.0))];
            scene.objects = vec![Object::new(shape, 0)];
            if let Shape::Mesh(m) = &mut scene.objects[0].shape {
                Arc::make_mut(m).normal_mode = NormalMode::Flat;
            }
            let scene = tests::stress::translated_scene(
                &tests::stress::scaled_scene(&scene, f64::from(scale)),
                common::math::DVec3::splat(f64::from(offset)),
            );
            let out = a5_default(&scene);
            assert!(out.stats.rays_shadow > 500 && out.stats.rays_reflect > 500);
            let flat = a2(&scene);
            let differ = out.image.pixels().iter().zip(flat.pixels()).filter(|(a, b)| a != b).count();
            assert_eq!(differ, 0, "scale {scale}, offset {offset}: {differ} pixels hit their own surface");
        }
    }
}

#[test]
fn a_mesh_shadows_itself() {
    // A torus lying flat, lit from low on the −x side: its ring shadows its own inner
    // wall. Flat normals, so that no pixel is darkened by the smooth-normal terminator
    // rather than by the mesh.
    let mut scene = looking_down_z(128);
    scene.camera = CameraSpec {
        eye: Vec3::new(0.0, 2.5, 2.5),
        view: Vec3::new(0.0, -1.0, -1.0),
        up: Vec3::Y,
        fov_degrees: 50.0,
        distance: 1.0,
    };
    scene.lights = vec![white_point_light(Vec3::new(-6.0, 1.0, 0.0))];
    let mut torus = scene::generate::torus(1.0, 0.35, 48, 24);
    torus.normal_mode = NormalMode::Flat;
    scene.objects = vec![Object::new(Shape::Mesh(Arc::new(torus)), 0)];
    let (shadowed, unshadowed) = (a5_default(&scene).image, a2(&scene));
    let m = &scene.materials[0];
    let mut in_shadow = 0;
    for k in 0..128 {
        for j in 0..128 {
            let (s, u) = (shadowed.get(j, k), unshadowed.get(j, k));
            if s != u {
                // The one light is hidden there: ambient exactly.
                assert_eq!(s, m.ka * scene.ambient * m.color, "pixel ({j}, {k})");
                in_shadow += 1;
            }
        }
    }
    // The inner wall's shadow is a band of a few hundred pixels.
    assert!(in_shadow > 100, "only {in_shadow} pixels in the torus' own shadow");
}

/// A floor point under a 2 × 2 rectangle light 4 above it, and an opaque half-plane
/// x < 0 halfway up: every sample with x < 0 on the light is hidden.
fn half_covered_light(samples: u32) -> (Scene, Light) {
    let light = Light::Area {
        shape: AreaShape::Rectangle {
            corner: Vec3::new(-1.0, 4.0, -1.0),
            edge1: Vec3::new(2.0, 0.0, 0.0),
            edge2: Vec3::new(0.0, 0.0, 2.0),
        },
        color: Rgb::ONE,
        attenuation: Vec3::X,
        samples,
    };
    let mut scene = floor_under_lights();
    scene.lights = vec![light];
    scene.objects.push(quad(Vec3::new(-50.0, 2.0, 50.0), Vec3::new(50.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -100.0), 0));
    (scene, light)
}

#[test]
fn a_half_covered_rectangle_light_is_exactly_half_visible() {
    for n in [2, 4, 6, 8, 16] {
        let (scene, light) = half_covered_light(n);
        let world = World { scene: &scene, aggregate: a1_casting::brute_force::BruteForce::new(&scene) };
        let down = common::ray::Ray::new(Vec3::new(0.0, 1.0, 0.0), -Vec3::Y);
        let floor_hit = world.intersect(&down, &mut RayStats::default()).expect("the floor is below");
        assert_eq!(floor_hit.point, Vec3::ZERO);
        for seed in 0..20 {
            let (mut visible, mut all) = (0, 0);
            light_samples::for_each(
                &light,
                0,
                floor_hit.point,
                || seed,
                |p: &LightPoint| {
                    all += 1;
                    visible += usize::from(!shadow::blocked(&world, &floor_hit, p, &mut RayStats::default()));
                },
            );
            assert_eq!((visible, all), ((n * n / 2) as usize, (n * n) as usize), "n = {n}, seed {seed}");
        }
    }
}

#[test]
fn an_on_axis_disk_light_converges_to_the_closed_form() {
    // Disk of radius a = 1 at height h = 1 facing down, no attenuation: a point below
    // it receives the mean of N·L over the disk, (2h/a²)(√(h² + a²) − h) = 2(√2 − 1).
    let exact = 2.0 * (2f64.sqrt() - 1.0);
    let disk = |samples| Light::Area {
        shape: AreaShape::Disk { center: Vec3::new(0.0, 1.0, 0.0), normal: -Vec3::Y, radius: 1.0 },
        color: Rgb::ONE,
        attenuation: Vec3::X,
        samples,
    };
    // The estimate's RMS error over 32 seeds falls as the strata shrink (stratified
    // jitter: about (n²)^(-3/4), 8× for each 4× in n).
    let rms: Vec<f64> = [4, 16, 64]
        .iter()
        .map(|&n| {
            let squares: f64 = (0..32)
                .map(|seed| {
                    let mut sum = 0.0f64;
                    light_samples::for_each(
                        &disk(n),
                        0,
                        Vec3::ZERO,
                        || seed,
                        |p| {
                            sum += f64::from(p.sample.irradiance.x) * f64::from(p.sample.direction.y);
                        },
                    );
                    (sum - exact).powi(2)
                })
                .sum();
            (squares / 32.0).sqrt()
        })
        .collect();
    assert!(rms[0] > 4.0 * rms[1] && rms[1] > 4.0 * rms[2] && rms[2] < 1e-4, "RMS errors {rms:?}");
    // Through the renderer: kd = C = 1, no ambient, no highlight, 64 × 64 samples.
    let mut scene = floor_under_lights();
    scene.camera =
        CameraSpec { eye: Vec3::new(0.0, 0.5, 0.0), view: -Vec3::Y, up: -Vec3::Z, fov_degrees: 10.0, distance: 1.0 };
    scene.settings.width = 3;
    scene.settings.height = 3;
    scene.materials[0] = Material { color: Rgb::ONE, ka: 0.0, kd: 1.0, ks: 0.0, ..Material::default() };
    scene.lights = vec![disk(64)];
    let got = f64::from(a5_default(&scene).image.get(1, 1).x);
    assert!((got - exact).abs() < 2e-4, "{got} against {exact}");
}

#[test]
fn one_area_sample_is_the_point_light_at_its_centre_bit_for_bit() {
    let (mut area, light) = half_covered_light(1);
    area.objects.truncate(1); // just the floor
    let Light::Area { shape, color, attenuation, .. } = light else { unreachable!() };
    let mut point = area.clone();
    point.lights = vec![Light::Point { position: shape.center(), color, attenuation }];
    let (a, p) = (a5_default(&area).image, a5_default(&point).image);
    assert_eq!(a.pixels(), p.pixels());
    // And a2, which renders every area light at its centre, agrees with both.
    assert_eq!(a2(&area).pixels(), a2(&point).pixels());
}

#[test]
fn soft_shadows_are_the_same_for_any_thread_count() {
    let (mut scene, _) = half_covered_light(4);
    scene.settings.width = 48;
    scene.settings.height = 48;
    let options = Options {
        antialias: a4_antialias::Options {
            sampling: Sampling::Adaptive(Adaptive { tolerance: 0.02, max_level: 2 }),
            ..Default::default()
        },
        ..Options::for_scene(&scene)
    };
    let one = a5(&scene, &options, &RenderOptions { threads: Some(1), ..Default::default() });
    let two = a5(&scene, &options, &RenderOptions { threads: Some(2), ..Default::default() });
    assert_eq!(one.image.pixels(), two.image.pixels());
    assert_eq!(one.stats, two.stats);
    // And the penumbra is really there: some floor pixels are neither fully lit nor dark.
    let values: std::collections::BTreeSet<u32> = one.image.pixels().iter().map(|p| p.x.to_bits()).collect();
    assert!(values.len() > 100, "{} distinct values", values.len());
}

/// The scene [`spd`] is tested on: a quad filling the whole view, lit by one light in
/// front of it and one behind it (which it does not face).
fn spd_scene(material: Material) -> Scene {
    let mut scene = looking_down_z(512);
    scene.materials = vec![material];
    scene.lights = vec![white_point_light(Vec3::new(1.0, 2.0, 3.0)), white_point_light(Vec3::new(0.0, 0.0, -5.0))];
    scene.objects =
        vec![quad(Vec3::new(-50.0, -50.0, -1.0), Vec3::new(100.0, 0.0, 0.0), Vec3::new(0.0, 100.0, 0.0), 0)];
    scene
}

fn spd_counts(scene: &Scene) -> RayStats {
    let options = spd::options(&Options::for_scene(scene));
    a5(&spd::scene(scene), &options, &RenderOptions::default()).stats
}

#[test]
fn haines_statistics_count_what_the_readme_counts() {
    let eye = 513 * 513;
    // A mirror: every eye ray hits and spawns one reflection ray, which leaves the
    // scene; one shadow ray per eye hit, to the light in front only; none from the
    // background.
    let s = spd_counts(&spd_scene(Material { kr: Rgb::splat(0.5), ..Material::default() }));
    assert_eq!((s.rays_primary, s.hits_primary, s.rays_reflect, s.rays_shadow), (eye, eye, eye, eye));
    // A transmitter with Ks = 0 (kr = 0): rule 8 still spawns its reflection rays, of
    // weight zero — in this mode only.
    let glass = Material { kt: Rgb::splat(0.8), ..Material::default() };
    assert_eq!(spd_counts(&spd_scene(glass.clone())).rays_reflect, eye);
    assert_eq!(a5_default(&spd_scene(glass)).stats.rays_reflect, 0);
    // Diffuse: no reflection rays; and with a zero diffuse term Haines still counts the
    // shadow rays a tracer that skips them would not cast.
    let black = Material { kd: 0.0, ks: 0.0, ..Material::default() };
    let s = spd_counts(&spd_scene(black.clone()));
    assert_eq!((s.rays_reflect, s.rays_shadow), (0, eye));
    assert_eq!(a5_default(&spd_scene(black)).stats.rays_shadow, 0);
    // An empty scene: eye rays only.
    let mut empty = spd_scene(Material::default());
    empty.objects.clear();
    let s = spd_counts(&empty);
    assert_eq!((s.rays_primary, s.hits_primary, s.rays_reflect, s.rays_shadow), (eye, 0, 0, 0));
}

#[test]
fn haines_trees_are_five_deep_counting_the_eye_ray() {
    // Facing mirrors at 512²: every eye ray spawns 4 reflection rays (tree depth 5),
    // whatever the scene asks for, with no weight cut-off even at kr = 0.01.
    let mut scene = facing_mirrors(0.01);
    scene.settings.max_depth = 9;
    let s = spd_counts(&scene);
    assert_eq!((s.rays_primary, s.rays_reflect), (513 * 513, 4 * 513 * 513));
}

#[test]
fn a_scene_without_lights_or_mirrors_is_a4s_image() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    scene.settings.width = 80;
    scene.settings.height = 60;
    scene.lights.clear();
    for m in &mut scene.materials {
        m.kr = Rgb::ZERO;
    }
    let a4 = a4_antialias::render(&scene, &a4_antialias::Options::default(), &RenderOptions::default()).unwrap();
    let out = a5_default(&scene);
    assert_eq!(out.image.pixels(), a4.output.image.pixels());
    assert_eq!((out.stats.rays_shadow, out.stats.rays_reflect), (0, 0));
}

#[test]
fn assignment_5_reference_image_of_the_default_scene() {
    let mut default = scene::default_scene(&mut Vec::new()).unwrap();
    default.settings.width = 160;
    default.settings.height = 120;
    assert_image_snapshot!("default_160x120", a5_default(&default).image);
}

#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn assignment_5_reference_images() {
    let shared = shared_scenes();
    let course = load_at(&project_scene("a5-course.toml"), 128, 128);
    assert_image_snapshot!("a5_course_128", a5_default(&course).image);
    for name in ["balls_s1", "rings_s1"] {
        let spd = load_at(&shared.join("spd").join(format!("{name}.nff")), 128, 128);
        assert_image_snapshot!(&format!("spd_{name}_128"), a5_default(&spd).image);
    }
}
