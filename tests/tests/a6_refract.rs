//! a6-refract: refraction, total internal reflection, Fresnel, Beer's law and shadows
//! through glass, each against whitted.md's exact values, followed through the
//! stage's own optics (not just its formulas); Haines' counts; reference images.

use std::sync::Arc;

use a1_casting::brute_force::BruteForce;
use a5_shadows_reflect::whitted::{Optics, Scattering};
use a5_shadows_reflect::{Options, RayTree, spd};
use a6_refract::Glass;
use common::camera::CameraSpec;
use common::color::Rgb;
use common::math::{DVec3, Vec3};
use common::ray::{Hit, Ray};
use common::render::{RenderOptions, RenderOutput, World};
use common::scene::{self, Material, Mesh, NormalMode, Object, Scene, Shape};
use common::stats::RayStats;
use tests::scenes::{looking_down_z, white_point_light};
use tests::{assert_image_snapshot, load_at, project_scene, shared_scenes};

fn a6(scene: &Scene, options: &Options) -> RenderOutput {
    let out = a6_refract::render(scene, options, &RenderOptions::default()).unwrap().output;
    assert_eq!(out.stats.non_finite_samples, 0, "NaN or infinite samples");
    out
}

fn a6_default(scene: &Scene) -> RenderOutput {
    a6(scene, &Options::for_scene(scene))
}

fn glass(kt: f32, ior: f32, fresnel: bool) -> Material {
    Material {
        name: "glass".into(),
        ka: 0.0,
        kd: 0.0,
        ks: 0.0,
        kt: Rgb::splat(kt),
        ior,
        fresnel,
        ..Material::default()
    }
}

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

fn sphere(center: Vec3, radius: f32, material: u32) -> Object {
    Object::new(Shape::Sphere { center, radius }, material)
}

/// A scene of `objects` made of `materials`, for following rays by hand.
fn world_of(materials: Vec<Material>, objects: Vec<Object>) -> Scene {
    let mut scene = looking_down_z(8);
    scene.materials = materials;
    scene.objects = objects;
    scene
}

/// The hit of `ray` and the children a6's optics spawn there.
fn step(scene: &Scene, ray: &Ray) -> Option<(Hit, Scattering<()>)> {
    let world = World { scene, aggregate: BruteForce::new(scene) };
    let hit = world.intersect(ray, &mut RayStats::default())?;
    let optics = Glass::new(scene);
    let shading = optics.surface(scene, ray, &hit, &());
    let children = optics.scatter(scene, &shading, ray, &hit, &(), false);
    Some((hit, children))
}

/// The rays of a path that refracts at every surface it meets, the first one
/// included, until it leaves the scene.
fn refracted_path(scene: &Scene, ray: Ray) -> Vec<Ray> {
    let mut path = vec![ray];
    while let Some((_, children)) = step(scene, path.last().unwrap()) {
        path.push(children.refraction.expect("no total internal reflection on this path").ray);
        assert!(path.len() < 20, "the path does not leave");
    }
    path
}

fn angle_degrees(a: Vec3, b: Vec3) -> f64 {
    let (a, b) = (a.as_dvec3().normalize(), b.as_dvec3().normalize());
    a.cross(b).length().atan2(a.dot(b)).to_degrees()
}

#[test]
fn a_slab_at_45_degrees_shifts_the_ray_sideways_by_0_32914() {
    // The slab 0 ≥ y ≥ −1 as two faces wound outward (+y on top, −y below), η = 1.5.
    let big = 100.0;
    let scene = world_of(
        vec![glass(1.0, 1.5, false)],
        vec![
            quad(Vec3::new(-big, 0.0, big), Vec3::new(2.0 * big, 0.0, 0.0), Vec3::new(0.0, 0.0, -2.0 * big), 0),
            quad(Vec3::new(-big, -1.0, -big), Vec3::new(2.0 * big, 0.0, 0.0), Vec3::new(0.0, 0.0, 2.0 * big), 0),
        ],
    );
    let entry = Ray::new(Vec3::new(-1.0, 1.0, 0.0), Vec3::new(1.0, -1.0, 0.0).normalize());
    let path = refracted_path(&scene, entry);
    assert_eq!(path.len(), 3, "in, through, out");
    let (inside, exit) = (path[1], path[2]);
    // Snell at the entry: sin 45° = 1.5 sin θt; and the invariant ηi(n × D) = ηt(n × T).
    let n = Vec3::Y;
    assert!((n.cross(entry.dir) - 1.5 * n.cross(inside.dir)).length() < 1e-6);
    assert!((inside.dir.length() - 1.0).abs() < 1e-6);
    // Out parallel to in, displaced by t·sin(θi − θt)/cos θt.
    assert!(angle_degrees(entry.dir, exit.dir) < 1e-4, "{}°", angle_degrees(entry.dir, exit.dir));
    let d = entry.dir.as_dvec3().normalize();
    let offset = exit.origin.as_dvec3() - entry.origin.as_dvec3();
    let shift = (offset - offset.dot(d) * d).length();
    assert!((shift - 0.32914).abs() < 2e-5, "shift {shift}");
}

#[test]
fn a_glass_sphere_deviates_rays_as_snell_says() {
    // deviation = 2(asin b − asin(b/η)): 21.0576° at b = 0.5, 41.7983° at b = 0.8.
    let scene = world_of(vec![glass(1.0, 1.5, false)], vec![sphere(Vec3::ZERO, 1.0, 0)]);
    for (b, expected) in [(0.0f32, 0.0), (0.5, 21.0576), (0.8, 41.7983)] {
        let path = refracted_path(&scene, Ray::new(Vec3::new(b, 0.0, 5.0), -Vec3::Z));
        assert_eq!(path.len(), 3, "in and out once");
        let deviation = angle_degrees(path[0].dir, path[2].dir);
        assert!((deviation - expected).abs() < 2e-4, "b = {b}: {deviation}° against {expected}°");
    }
}

#[test]
fn no_ray_entering_a_solid_sphere_is_totally_reflected_inside() {
    let scene = world_of(vec![glass(1.0, 1.5, false)], vec![sphere(Vec3::ZERO, 1.0, 0)]);
    let mut tested = 0;
    for i in 0..4000u32 {
        // Rays from a shell around the sphere towards points of a disk across it.
        let a = f64::from(i) * 2.399_963; // the golden angle: spread without a generator
        let r = (f64::from(i) / 4000.0).sqrt() * 0.999;
        let target = DVec3::new(r * a.cos(), r * a.sin(), 0.0);
        let origin = DVec3::new(3.0 * (a * 0.7).sin(), 2.0 * (a * 1.3).cos(), 4.0);
        let ray = Ray::new(origin.as_vec3(), (target - origin).normalize().as_vec3());
        let Some((_, entering)) = step(&scene, &ray) else { continue };
        let inside = entering.refraction.expect("entering is never TIR").ray;
        let (hit, leaving) = step(&scene, &inside).expect("the far wall");
        assert!(!hit.front_face);
        assert!(leaving.refraction.is_some(), "ray {i} totally reflected inside a solid sphere");
        tested += 1;
    }
    assert!(tested > 3900, "{tested}");
}

#[test]
fn inside_a_sphere_at_45_degrees_all_light_is_reflected() {
    // From (0, 0, √2/2) along +y the wall is met at 45° > 41.81°: one reflection ray
    // of weight kr + kt, no refraction ray, with or without Fresnel (F = 1 there).
    for fresnel in [false, true] {
        let mut m = glass(0.7, 1.5, fresnel);
        m.kr = Rgb::splat(0.2);
        let scene = world_of(vec![m], vec![sphere(Vec3::ZERO, 1.0, 0)]);
        let ray = Ray::new(Vec3::new(0.0, 0.0, std::f32::consts::FRAC_1_SQRT_2), Vec3::Y);
        let (hit, children) = step(&scene, &ray).unwrap();
        assert!(!hit.front_face);
        assert_eq!(children.refraction, None);
        let reflection = children.reflection.unwrap();
        assert_eq!(reflection.weight, Rgb::splat(0.2) + Rgb::splat(0.7), "fresnel {fresnel}");
        // It starts inside and goes on inside: its origin is on the near side.
        assert!(reflection.ray.origin.length() < 1.0 && reflection.ray.dir.dot(hit.point) < 0.0);
    }
}

#[test]
fn fresnel_weights_are_the_exact_dielectric_values() {
    // kr = 0, kt = 1, fresnel on: reflection weight F, transmission 1 − F.
    let scene = world_of(
        vec![glass(1.0, 1.5, true)],
        vec![quad(Vec3::new(-50.0, 0.0, 50.0), Vec3::new(100.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -100.0), 0)],
    );
    for (degrees, f) in [(0.0f32, 0.04), (45.0, 0.050240), (60.0, 0.089187), (80.0, 0.387704)] {
        let t = degrees.to_radians();
        let ray = Ray::new(Vec3::new(-t.sin(), t.cos(), 0.0) * 3.0, Vec3::new(t.sin(), -t.cos(), 0.0));
        let (_, c) = step(&scene, &ray).unwrap();
        let (r, tr) = (c.reflection.unwrap().weight.x, c.refraction.unwrap().weight.x);
        assert!((f64::from(r) - f).abs() < 2e-6, "{degrees}°: F = {r}, not {f}");
        assert!((f64::from(tr) - (1.0 - f)).abs() < 2e-6, "{degrees}°");
        // Reciprocity: from inside along the refracted ray, the same F.
        let inside = c.refraction.unwrap().ray;
        let back = Ray::new(inside.origin + 2.0 * inside.dir, -inside.dir);
        let (_, c2) = step(&scene, &back).unwrap();
        assert!((c2.reflection.unwrap().weight.x - r).abs() < 2e-6, "{degrees}°: F_in(θt) = F_out(θi)");
    }
}

/// A glass sphere in front of a white background, seen head-on through the centre
/// pixel of a 3 × 3 image, with no lights and a black local term.
fn furnace(m: Material, tree: RayTree) -> (Scene, Options) {
    let mut scene = looking_down_z(3);
    scene.background = Rgb::ONE;
    scene.materials = vec![m];
    scene.objects = vec![sphere(Vec3::ZERO, 1.0, 0)];
    let options = Options { tree, ..Options::for_scene(&scene) };
    (scene, options)
}

#[test]
fn the_white_furnace_glass_sphere() {
    // R + (1−R)²(1 + R + R²) at the default limits (0.5¹… the fourth exit is cut off
    // by min_weight), R + (1−R)²(1 + R + R² + R³) with no cut-off.
    let r = 0.04f64;
    let cases = [
        (RayTree::default(), r + (1.0 - r).powi(2) * (1.0 + r + r * r), 0.99993856),
        (
            RayTree { min_weight: 0.0, ..RayTree::default() },
            r + (1.0 - r).powi(2) * (1.0 + r + r * r + r.powi(3)),
            0.9999975424,
        ),
    ];
    for (tree, series, published) in cases {
        assert!((series - published).abs() < 1e-10);
        let (scene, options) = furnace(glass(1.0, 1.5, true), tree);
        let image = a6(&scene, &options).image;
        let centre = f64::from(image.get(1, 1).x);
        assert!((centre - published).abs() < 1e-6, "centre {centre}, expected {published}");
        // Energy is never created (up to the rounding of the sums, 4 ulp of 1).
        let most = image.pixels().iter().map(|p| p.max_element()).fold(0.0, f32::max);
        assert!(most <= 1.0 + 4.0 * f32::EPSILON, "a pixel of {most} > 1");
    }
}

#[test]
fn beer_absorbs_exp_minus_sigma_d_along_the_inside() {
    // σ = 0.5 over the diameter 2: e⁻¹. max_depth 2 leaves exactly two paths: the
    // front reflection R and in-and-out (1 − R)² e⁻¹ (the internal reflection at
    // depth 2 returns its black local term).
    let mut m = glass(1.0, 1.5, true);
    m.absorption = Rgb::splat(0.5);
    let (scene, options) = furnace(m.clone(), RayTree { max_depth: 2, ..RayTree::default() });
    let r = 0.04f64;
    let expected = r + (1.0 - r).powi(2) * (-1f64).exp();
    let centre = f64::from(a6(&scene, &options).image.get(1, 1).x);
    assert!((centre - expected).abs() < 1e-6, "{centre} against {expected}");
    // Without Fresnel: e⁻¹ alone; per channel: σ = (0, 0.5, 1) gives (1, e⁻¹, e⁻²).
    m.fresnel = false;
    m.absorption = Rgb::new(0.0, 0.5, 1.0);
    let (scene, options) = furnace(m, RayTree::default());
    let c = a6(&scene, &options).image.get(1, 1);
    let want = Vec3::new(1.0, (-1f32).exp(), (-2f32).exp());
    assert!((c - want).abs().max_element() < 1e-6, "{c} against {want}");
}

/// A floor seen from low down, a light straight above its origin, and `blockers`
/// between them: the floor's origin as the pixel at (16, 16).
fn floor_under(blockers: Vec<Object>, materials: Vec<Material>) -> Scene {
    let mut scene = looking_down_z(33);
    scene.camera = CameraSpec {
        eye: Vec3::new(0.0, 0.3, 5.0),
        view: Vec3::new(0.0, -0.3, -5.0),
        up: Vec3::Y,
        fov_degrees: 8.0,
        distance: 1.0,
    };
    scene.ambient = Rgb::splat(0.3);
    scene.materials =
        vec![Material { color: Rgb::new(0.8, 0.7, 0.6), ka: 0.3, kd: 0.7, ks: 0.0, ..Material::default() }];
    scene.materials.extend(materials);
    scene.lights = vec![white_point_light(Vec3::new(0.0, 8.0, 0.0))];
    scene.objects = vec![quad(Vec3::new(-20.0, 0.0, 20.0), Vec3::new(40.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -40.0), 0)];
    scene.objects.extend(blockers);
    scene
}

#[test]
fn shadows_through_glass_are_dimmed_by_kt_at_each_crossing() {
    let kt = 0.8f32;
    let pane = glass(kt, 1.5, true);
    let floor = |objects: Vec<Object>| floor_under(objects, vec![pane.clone()]);
    let pixel = |scene: &Scene| a6_default(scene).image.get(16, 16);
    let (lit, dark) = (pixel(&floor(vec![])), {
        let mut opaque = floor(vec![quad(Vec3::new(-0.5, 4.0, 0.5), Vec3::X, -Vec3::Z, 0)]);
        opaque.materials[1].kt = Rgb::ZERO;
        opaque.objects[1].material = 1;
        pixel(&opaque)
    });
    let (m, scene) = (&floor(vec![]).materials[0], floor(vec![]));
    let ambient = m.ka * scene.ambient * m.color;
    assert_eq!(dark, ambient, "an opaque blocker leaves ambient, exactly");
    let diffuse = lit - ambient;
    for (what, objects, crossings) in [
        ("one sheet", vec![quad(Vec3::new(-0.5, 4.0, 0.5), Vec3::X, -Vec3::Z, 1)], 1),
        ("a sphere", vec![sphere(Vec3::new(0.0, 4.0, 0.0), 0.5, 1)], 2),
        ("two spheres", vec![sphere(Vec3::new(0.0, 3.0, 0.0), 0.5, 1), sphere(Vec3::new(0.0, 5.5, 0.0), 0.5, 1)], 4),
    ] {
        let got = pixel(&floor(objects)) - ambient;
        let want = kt.powi(crossings) * diffuse;
        assert!((got - want).abs().max_element() < 1e-6, "{what}: {got} against kt^{crossings} × {diffuse} = {want}");
    }
}

#[test]
fn refraction_rays_never_hit_the_surface_they_leave() {
    // A clear sphere (kt = 1, no reflection) before a white background: every eye ray
    // that hits it spawns exactly two refraction rays (in, out) and arrives at the
    // background with its full weight: the image is white. A refraction ray that hit
    // its own surface would spawn a third, or come back darker. A flat-faced
    // icosphere with η = 1 (a ray inside a polyhedron could otherwise reflect totally).
    for (scale, offset) in [(1e-3f64, 0.0f64), (1.0, 0.0), (1e3, 0.0), (1.0, 1e5)] {
        let mut ico = scene::generate::icosphere(2);
        ico.normal_mode = NormalMode::Flat;
        for (shape, ior) in
            [(Shape::Sphere { center: Vec3::ZERO, radius: 1.0 }, 1.5), (Shape::Mesh(Arc::new(ico)), 1.0)]
        {
            let mut scene = looking_down_z(64);
            scene.background = Rgb::ONE;
            scene.materials = vec![glass(1.0, ior, false)];
            scene.objects = vec![Object::new(shape, 0)];
            let scene =
                tests::stress::translated_scene(&tests::stress::scaled_scene(&scene, scale), DVec3::splat(offset));
            let out = a6_default(&scene);
            assert!(out.stats.hits_primary > 500);
            assert_eq!(out.stats.rays_refract, 2 * out.stats.hits_primary, "scale {scale}, offset {offset}, η {ior}");
            assert!(out.image.pixels().iter().all(|&p| p == Rgb::ONE), "scale {scale}, offset {offset}, η {ior}");
        }
    }
}

#[test]
fn the_hollow_ball_keeps_bouguers_invariant() {
    // Whitted's hollow ball: glass between r = 1 and r = 0.96, the inner wall turned
    // inside out. On every segment n_region·|(P − C) × D| equals the impact parameter.
    let mut inner = sphere(Vec3::ZERO, 0.96, 0);
    inner.inside_out = true;
    let scene = world_of(vec![glass(1.0, 1.5, false)], vec![sphere(Vec3::ZERO, 1.0, 0), inner]);
    for b in [0.1f32, 0.4, 0.6] {
        let path = refracted_path(&scene, Ray::new(Vec3::new(b, 0.0, 5.0), -Vec3::Z));
        assert_eq!(path.len(), 5, "air, glass, air, glass, air");
        for (ray, n) in path.iter().zip([1.0, 1.5, 1.0, 1.5, 1.0]) {
            let invariant = n * f64::from(ray.origin.cross(ray.dir.normalize()).length());
            assert!((invariant - f64::from(b)).abs() < 2e-5, "b {b}: {invariant} on a segment of index {n}");
        }
    }
    // Two outward spheres instead give the wrong index inside: the path differs.
    let wrong = world_of(vec![glass(1.0, 1.5, false)], vec![sphere(Vec3::ZERO, 1.0, 0), sphere(Vec3::ZERO, 0.96, 0)]);
    let path = refracted_path(&wrong, Ray::new(Vec3::new(0.4, 0.0, 5.0), -Vec3::Z));
    let invariant = 1.0 * f64::from(path[2].origin.cross(path[2].dir.normalize()).length());
    assert!((invariant - 0.4).abs() > 0.05, "the core must not be glass-to-air without inside_out");
}

#[test]
fn haines_counts_reflection_and_refraction_at_every_transmitter() {
    let eye = 513 * 513;
    // A pane filling the view: every eye ray spawns one reflection ray (weight F, or
    // zero without Fresnel) and one refraction ray; both leave the scene.
    for fresnel in [true, false] {
        let mut scene = looking_down_z(512);
        scene.materials = vec![glass(0.9, 1.5, fresnel)];
        scene.lights = vec![white_point_light(Vec3::new(1.0, 2.0, 3.0))];
        scene.objects =
            vec![quad(Vec3::new(-50.0, -50.0, -1.0), Vec3::new(100.0, 0.0, 0.0), Vec3::new(0.0, 100.0, 0.0), 0)];
        let s = a6(&spd::scene(&scene), &spd::options(&Options::for_scene(&scene))).stats;
        assert_eq!(
            (s.hits_primary, s.rays_reflect, s.rays_refract, s.rays_shadow),
            (eye, eye, eye, eye),
            "fresnel {fresnel}"
        );
    }
}

#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn mount_reflects_and_refracts_equally() {
    // Haines' mount: only the four glass spheres spawn rays, and a ray that entered
    // a sphere is never totally reflected inside it, so every node spawns both.
    let shared = shared_scenes();
    let scene = load_at(&shared.join("spd/mount_s1.nff"), 512, 512);
    let s = a6(&spd::scene(&scene), &spd::options(&Options::for_scene(&scene))).stats;
    assert_eq!(s.rays_primary, 513 * 513);
    assert!(s.rays_reflect > 10_000);
    assert_eq!(s.rays_reflect, s.rays_refract);
}

#[test]
fn closed_glass_meshes_wound_inward_are_reported() {
    let mut scene = world_of(vec![glass(0.9, 1.5, true)], vec![]);
    let mut ico = scene::generate::icosphere(1);
    scene.objects = vec![Object::new(Shape::Mesh(Arc::new(ico.clone())), 0)];
    assert!(a6_refract::orientation::inward_glass(&scene).is_empty());
    ico.triangles.iter_mut().for_each(|t| t.swap(1, 2));
    scene.objects = vec![Object::new(Shape::Mesh(Arc::new(ico)), 0)];
    let notes = a6_refract::orientation::inward_glass(&scene);
    assert!(notes.len() == 1 && notes[0].contains("wound inward"), "{notes:?}");
    scene.objects[0].inside_out = true;
    assert!(a6_refract::orientation::inward_glass(&scene).is_empty(), "inside_out turns it the right way");
}

/// Haines' gears: every transparent polygon faces outward (whitted.md §2).
#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn the_glass_gears_face_outward() {
    let shared = shared_scenes();
    let gears = load_at(&shared.join("spd/gears_s1.nff"), 64, 64);
    assert!(a6_refract::orientation::inward_glass(&gears).is_empty());
}

#[test]
fn an_opaque_scene_is_a5s_image() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    scene.settings.width = 80;
    scene.settings.height = 60;
    for m in &mut scene.materials {
        m.kt = Rgb::ZERO;
    }
    let a5 = a5_shadows_reflect::render(&scene, &Options::for_scene(&scene), &RenderOptions::default()).unwrap();
    let out = a6_default(&scene);
    assert_eq!(out.image.pixels(), a5.output.image.pixels());
    assert_eq!(out.stats, a5.output.stats, "the same rays, the same work");
}

#[test]
fn glass_everywhere_at_any_scale_is_never_nan() {
    // The default scene with every material turned to glass (with and without Fresnel
    // and absorption), scaled and moved far away: no NaN or infinite sample.
    let mut base = scene::default_scene(&mut Vec::new()).unwrap();
    base.settings.width = 48;
    base.settings.height = 36;
    base.objects.retain(|o| o.transform.is_none()); // the stress suite's scaling takes none
    for (i, m) in base.materials.iter_mut().enumerate() {
        m.kt = Rgb::splat(0.9);
        m.kr = Rgb::splat(0.1);
        m.ior = [1.5, 0.0, -1.0, 2.4, 1.0][i % 5];
        m.fresnel = i % 2 == 0;
        m.absorption = Rgb::new(0.0, 0.3, 3.0);
    }
    for (scale, offset) in [(1e-3, 0.0), (1.0, 0.0), (1e3, 0.0), (1.0, 1e5)] {
        let scene = tests::stress::translated_scene(&tests::stress::scaled_scene(&base, scale), DVec3::splat(offset));
        let out = a6_default(&scene); // asserts no NaN
        assert!(out.stats.rays_refract > 0);
    }
}

#[test]
fn assignment_6_reference_images() {
    let mut default = scene::default_scene(&mut Vec::new()).unwrap();
    default.settings.width = 160;
    default.settings.height = 120;
    assert_image_snapshot!("default_160x120", a6_default(&default).image);
    let whitted = load_at(&project_scene("whitted-1980-polygons.toml"), 160, 120);
    assert_image_snapshot!("whitted_160x120", a6_default(&whitted).image);
}

#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn assignment_6_reference_images_of_the_shared_scenes() {
    let shared = shared_scenes();
    let course = load_at(&project_scene("a6-course.toml"), 128, 128);
    assert_image_snapshot!("a6_course_128", a6_default(&course).image);
    for name in ["mount_s1", "gears_s1"] {
        let spd = load_at(&shared.join("spd").join(format!("{name}.nff")), 128, 128);
        assert_image_snapshot!(&format!("spd_{name}_128"), a6_default(&spd).image);
    }
}
