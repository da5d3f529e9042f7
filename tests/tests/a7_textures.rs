//! a7-textures through the whole stage: textures follow their objects, constant
//! textures and untextured scenes are a6's image bit for bit, filtering removes the
//! horizon's aliasing by the amounts textures.md measured, footprints survive a
//! mirror, renders are the same for any thread count; reference images. (The texture
//! modules' own exact values — sRGB, texel centres, wrap, noise vectors, the sphere
//! map's axis points — are their unit tests.)

use std::sync::Arc;

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use a7_textures::Options;
use common::camera::CameraSpec;
use common::color::Rgb;
use common::image::Image;
use common::math::{DMat4, DVec3, Vec3};
use common::render::{RenderOptions, RenderOutput};
use common::scene::texture::{Texture, TextureFilter, TextureKind};
use common::scene::{self, Material, Mesh, NormalMode, Object, Scene, Shape};
use common::transform::Transform;
use tests::scenes::{looking_down_z, white_point_light};
use tests::{assert_image_snapshot, load_at, project_scene, shared_scenes};

fn a7(scene: &Scene, options: &Options) -> RenderOutput {
    let out = a7_textures::render(scene, options, &RenderOptions::default()).unwrap().output;
    assert_eq!(out.stats.non_finite_samples, 0, "NaN or infinite samples");
    out
}

fn a7_default(scene: &Scene) -> RenderOutput {
    a7(scene, &Options::for_scene(scene))
}

fn a6(scene: &Scene) -> Image {
    let options = a5_shadows_reflect::Options::for_scene(scene);
    a6_refract::render(scene, &options, &RenderOptions::default()).unwrap().output.image
}

fn with_filter(scene: &Scene, filter: TextureFilter) -> Options {
    Options { texture_filter: Some(filter), ..Options::for_scene(scene) }
}

/// A texture of kind `kind` named `name`, described in code.
fn procedural(name: &str, kind: TextureKind) -> Texture {
    Texture {
        name: name.into(),
        kind,
        mapping: None,
        wrap: None,
        filter: None,
        transform: None,
        origin: common::scene::texture::Origin::default(),
    }
}

/// The default scene, small.
fn default_scene() -> Scene {
    let mut s = scene::default_scene(&mut Vec::new()).unwrap();
    s.settings.width = 96;
    s.settings.height = 72;
    s
}

#[test]
fn an_untextured_scene_is_a6s_image() {
    let scene = default_scene();
    for filter in [TextureFilter::Bilinear, TextureFilter::Anisotropic] {
        assert_eq!(differing(&a7(&scene, &with_filter(&scene, filter)).image, &a6(&scene)), 0, "{filter:?}");
    }
}

#[test]
fn constant_textures_are_the_untextured_image_bit_for_bit() {
    // Every material's C from a checker whose two colours are C: mirrors, glass,
    // shadows and all, the image is a6's exactly, with filtering on.
    let plain = default_scene();
    let mut textured = plain.clone();
    for i in 0..textured.materials.len() {
        let c = textured.materials[i].color;
        let kind = TextureKind::Checker { u: 8.0, v: 8.0, colors: [c, c] };
        textured.textures.push(procedural(&format!("constant{i}"), kind));
        textured.materials[i].textures.color = Some(i as u32);
    }
    assert!(a7_textures::is_textured(&textured));
    for filter in [TextureFilter::Trilinear, TextureFilter::Anisotropic] {
        let out = a7(&textured, &with_filter(&textured, filter));
        assert_eq!(differing(&out.image, &a6(&plain)), 0, "{filter:?}");
    }
}

/// A sphere showing its texture as it is: ambient only, Ia = 1, ka = 1.
fn lit_by_its_texture(texture: Texture, transform: Option<DMat4>) -> Scene {
    let mut scene = looking_down_z(65);
    scene.camera.fov_degrees = 25.0;
    scene.textures = vec![texture];
    scene.materials = vec![Material { ka: 1.0, kd: 0.0, ks: 0.0, ..Material::default() }];
    scene.materials[0].textures.color = Some(0);
    let mut sphere = Object::new(Shape::Sphere { center: Vec3::ZERO, radius: 1.0 }, 0);
    sphere.transform = transform.map(|m| Box::new(Transform::new(m).unwrap()));
    scene.objects = vec![sphere];
    scene
}

/// The number of pixels in which `a` and `b` differ.
fn differing(a: &Image, b: &Image) -> usize {
    a.pixels().iter().zip(b.pixels()).filter(|(x, y)| x != y).count()
}

#[test]
fn a_texture_moves_with_its_object() {
    // A 3D checker (cells of 0.4) on a sphere moved by a rotation and a translation:
    // each pixel shows the cell of the point in the sphere's own space, computed here
    // in f64 (ray and sphere in closed form), on every pixel not within its footprint
    // of a cell boundary (where the filter blends). Evaluated in world space it would
    // show another pattern.
    let (c0, c1) = (Rgb::new(1.0, 0.0, 0.0), Rgb::new(0.0, 0.0, 1.0));
    let cubes = procedural("cubes", TextureKind::Checker3d { size: 0.4, colors: [c0, c1] });
    let (t, angle) = (DVec3::new(0.3, -0.2, 0.1), 50f64.to_radians());
    let moved = DMat4::from_translation(t) * DMat4::from_rotation_y(angle) * DMat4::from_rotation_x(0.4);
    let mut scene = lit_by_its_texture(cubes, Some(moved));
    (scene.settings.width, scene.settings.height) = (129, 129);
    let image = a7_default(&scene).image;
    let cam = common::camera::Camera::new(scene.camera, 129, 129).unwrap();
    let object_from_world = moved.inverse();
    let (mut checked, mut wrong, mut world_wrong) = (0, 0, 0);
    for k in 0..129 {
        for j in 0..129 {
            let ray = cam.ray(j as f32, k as f32);
            let (o, d) = (ray.origin.as_dvec3() - t, ray.dir.as_dvec3());
            let (b, c) = (o.dot(d), o.dot(o) - 1.0);
            if b * b - c < 0.0 {
                continue;
            }
            let world = ray.origin.as_dvec3() + (-b - (b * b - c).sqrt()) * d;
            // A pixel's footprint is about 0.035 cells head-on and grows as 1/cos θ.
            let margin = 0.1 / (world - t).normalize().dot(-d).max(0.05);
            let cell = |p: DVec3| {
                let q = p / 0.4;
                let near_edge = [q.x, q.y, q.z].iter().any(|v| (v - v.round()).abs() < margin);
                let odd = (q.x.floor() + q.y.floor() + q.z.floor()).rem_euclid(2.0) == 1.0;
                (near_edge, if odd { c1 } else { c0 })
            };
            let (edge, want) = cell(object_from_world.transform_point3(world));
            let (world_edge, in_world) = cell(world);
            if edge || world_edge {
                continue;
            }
            checked += 1;
            wrong += usize::from(image.get(j, k) != want);
            world_wrong += usize::from(in_world != want);
        }
    }
    assert!(checked > 1000, "{checked}");
    assert_eq!(wrong, 0, "{wrong} of {checked} pixels show a cell other than their object-space point's");
    assert!(world_wrong > checked / 4, "the test tells the spaces apart ({world_wrong} of {checked})");
}

#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn the_earth_faces_the_camera_with_africa_north_up_east_right() {
    // Natural Earth's plate carrée: the point facing +z is lon 0, lat 0 (the Gulf of
    // Guinea, ocean); Africa lies north and east of it; the +y pole is the Arctic.
    let shared = shared_scenes();
    let mut earth = procedural("earth", TextureKind::Noise { colors: [Rgb::ZERO, Rgb::ONE] });
    earth.kind = TextureKind::Image {
        path: shared.join("textures/earth_natural_earth_720x360.png"),
        encoding: common::scene::texture::Encoding::Srgb,
    };
    earth.filter = Some(TextureFilter::Bilinear);
    let image = a7_default(&lit_by_its_texture(earth, None)).image;
    let blue = |c: Rgb| c.z > c.x && c.z > c.y;
    let land = |c: Rgb| c.x + c.y > 1.2 * c.z;
    assert!(blue(image.get(32, 32)), "lon 0, lat 0 is sea: {}", image.get(32, 32));
    // Lon 20°E, lat 10°N (Chad, Sahel): right of and above the centre.
    let (lon, lat) = (20f32.to_radians(), 10f32.to_radians());
    let q = Vec3::new(lat.cos() * lon.sin(), lat.sin(), lat.cos() * lon.cos());
    let (j, k) = pixel_of(&lit_by_its_texture(procedural("x", TextureKind::Noise { colors: [Rgb::ZERO; 2] }), None), q);
    assert!(j > 32 && k < 32 && land(image.get(j, k)), "({j}, {k}): {}", image.get(j, k));
    // The same longitude at 10°S… and 40°W, in the Atlantic: sea.
    let q = Vec3::new(10f32.to_radians().cos() * (-40f32).to_radians().sin(), 0.1, 0.9);
    let (j, k) = pixel_of(
        &lit_by_its_texture(procedural("x", TextureKind::Noise { colors: [Rgb::ZERO; 2] }), None),
        q.normalize(),
    );
    assert!(j < 32 && blue(image.get(j, k)), "({j}, {k}): {}", image.get(j, k));
}

/// The pixel of `scene`'s camera that sees the point `q` (on the unit sphere).
fn pixel_of(scene: &Scene, q: Vec3) -> (u32, u32) {
    let cam = common::camera::Camera::new(scene.camera, scene.settings.width, scene.settings.height).unwrap();
    let [xv, yv, zv] = cam.basis();
    let d = q - scene.camera.eye;
    let plane = d * (scene.camera.distance / d.dot(zv));
    let (dj, dk) = cam.pixel_steps();
    let offset = plane - cam.plane_offset(0.0, 0.0);
    ((offset.dot(xv) / dj.dot(xv)).round() as u32, (offset.dot(yv) / dk.dot(yv)).round() as u32)
}

/// RMSE over linear channels.
fn rmse(a: &Image, b: &Image) -> f64 {
    let sum: f64 = a.pixels().iter().zip(b.pixels()).map(|(x, y)| f64::from((*x - *y).length_squared())).sum();
    (sum / (3.0 * a.pixels().len() as f64)).sqrt()
}

#[test]
fn filtering_removes_most_of_the_horizons_aliasing() {
    // textures.md measured (numpy, 1 spp) trilinear at about 0.34× and anisotropic at
    // about 0.08× the unfiltered RMSE against a converged reference; the floor
    // is 0.5× and 0.15×. The reference: 16 × 16 jittered samples a pixel of the
    // unfiltered texture, with the same (box) pixel filter.
    let scene = load_at(&project_scene("a7-horizon.toml"), 128, 80);
    let sampling = |spp| {
        Sampling::Uniform(Supersampler {
            kind: SamplerKind::Jittered,
            spp,
            filter: a4_antialias::filter::Filter::new(a4_antialias::filter::FilterKind::Box),
            lens: false,
        })
    };
    let options = |filter, spp| {
        let mut o = with_filter(&scene, filter);
        o.whitted.antialias.sampling = sampling(spp);
        o
    };
    let reference = a7(&scene, &options(TextureFilter::Bilinear, 256)).image;
    let one = |filter| rmse(&a7(&scene, &with_filter(&scene, filter)).image, &reference);
    let (bilinear, trilinear, anisotropic) =
        (one(TextureFilter::Bilinear), one(TextureFilter::Trilinear), one(TextureFilter::Anisotropic));
    eprintln!("horizon RMSE at 1 spp: bilinear {bilinear:.4}, trilinear {trilinear:.4}, anisotropic {anisotropic:.4}");
    assert!(bilinear > 0.05, "the unfiltered horizon aliases: {bilinear}");
    assert!(trilinear <= 0.5 * bilinear, "trilinear {trilinear} against {bilinear}");
    assert!(anisotropic <= 0.15 * bilinear, "anisotropic {anisotropic} against {bilinear}");
}

#[test]
fn a_mirror_passes_on_the_footprint_of_the_unfolded_view() {
    // A checker wall at z = 4 seen in a mirror at z = 0 by a camera at z = 3, and
    // seen directly by that camera's mirror image: the same trilinear lookups, pixel
    // for mirrored pixel. A footprint that forgot the way to the mirror (or the
    // mirror's turn) would filter the reflection at another width.
    let wall_texture = procedural("checks", TextureKind::Checker { u: 60.0, v: 60.0, colors: [Rgb::ONE, Rgb::ZERO] });
    let build = |eye: Vec3, view: Vec3, with_mirror: bool| {
        let mut s = looking_down_z(48);
        s.camera = CameraSpec { eye, view, up: Vec3::Y, fov_degrees: 40.0, distance: 1.0 };
        s.textures = vec![wall_texture.clone()];
        let mut wall = Material { ka: 1.0, kd: 0.0, ks: 0.0, ..Material::default() };
        wall.textures.color = Some(0);
        let mirror = Material { ka: 0.0, kd: 0.0, ks: 0.0, kr: Rgb::ONE, ..Material::default() };
        s.materials = vec![wall, mirror];
        let quad = |z: f32, material: u32| {
            let (c, e1, e2) = (Vec3::new(-6.0, -6.0, z), Vec3::new(12.0, 0.0, 0.0), Vec3::new(0.0, 12.0, 0.0));
            let mesh = Mesh {
                source: "quad".into(),
                positions: vec![c, c + e1, c + e1 + e2, c + e2],
                triangles: vec![[0, 1, 2], [0, 2, 3]],
                normal_mode: NormalMode::Flat,
                ..Mesh::default()
            };
            Object::new(Shape::Mesh(Arc::new(mesh)), material)
        };
        s.objects = vec![quad(4.0, 0)];
        if with_mirror {
            s.objects.push(quad(0.0, 1));
        }
        s
    };
    let (eye, view) = (Vec3::new(0.4, 0.3, 3.0), Vec3::new(-0.1, -0.05, -1.0));
    let flip = |v: Vec3| Vec3::new(v.x, v.y, -v.z);
    let in_mirror = a7_default(&build(eye, view, true)).image;
    let direct = a7_default(&build(flip(eye), flip(view), false)).image;
    let mut worst = 0.0f32;
    for k in 0..48 {
        for j in 0..48 {
            worst = worst.max((in_mirror.get(j, k) - direct.get(47 - j, k)).abs().max_element());
        }
    }
    assert!(worst < 1e-3, "the reflection differs from the direct view by {worst}");
    // And the wall really is filtered there: some pixels are neither check.
    assert!(direct.pixels().iter().any(|p| p.x > 0.1 && p.x < 0.9));
}

#[test]
fn bumps_tilt_the_shading_normal_only_where_bound() {
    let mut scene = looking_down_z(64);
    scene.lights = vec![white_point_light(Vec3::new(3.0, 4.0, 5.0))];
    scene.textures = vec![procedural(
        "bumps",
        TextureKind::Fbm {
            octaves: common::scene::texture::Octaves { octaves: 4, gain: 0.5, lacunarity: 2.0 },
            colors: [Rgb::ZERO, Rgb::ONE],
        },
    )];
    scene.materials = vec![Material { ks: 0.5, ..Material::default() }, Material::default()];
    scene.objects = vec![
        Object::new(Shape::Sphere { center: Vec3::new(-0.6, 0.0, 0.0), radius: 0.5 }, 0),
        Object::new(Shape::Sphere { center: Vec3::new(0.6, 0.0, 0.0), radius: 0.5 }, 1),
    ];
    let flat = a6(&scene);
    let bumped_by = |scale: f32| {
        let mut s = scene.clone();
        s.materials[0].textures.bump = Some(common::scene::texture::Bump { texture: 0, scale });
        a7_default(&s).image
    };
    assert_eq!(differing(&bumped_by(0.0), &flat), 0, "a bump of scale 0 changes nothing");
    let bumped = bumped_by(0.3);
    let changed: Vec<(u32, u32)> =
        (0..64 * 64).map(|i| (i % 64, i / 64)).filter(|&(j, k)| bumped.get(j, k) != flat.get(j, k)).collect();
    let on_left_sphere = (0..64 * 64).filter(|&i| i % 64 < 32 && flat.get(i % 64, i / 64) != scene.background).count();
    assert!(2 * changed.len() > on_left_sphere, "{} of the sphere's {on_left_sphere} pixels bumped", changed.len());
    assert!(changed.iter().all(|&(j, _)| j < 32), "only the left sphere is bumped");
}

#[test]
fn a_cones_and_a_spheres_own_uv_are_bumped_and_filtered() {
    // A cone (whose 2D textures read its own (u, v)) and a sphere told `mapping = "uv"`
    // (a1's (φ/2π, θ/π)). Their (u, v) change across the surface, so a height image
    // bound as a bump must tilt the normal, and a fine checker must be filtered by the
    // footprint (trilinear differs from level-0 bilinear). Both need the gradients of
    // the shapes' own (u, v): without them neither happens.
    let mut scene = looking_down_z(64);
    scene.lights = vec![white_point_light(Vec3::new(3.0, 4.0, 5.0))];
    let dir = std::env::temp_dir().join(format!("rt-a7-own-uv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let waves = dir.join("waves.png");
    let mut height = Image::new(64, 64);
    for (i, px) in height.pixels_mut().iter_mut().enumerate() {
        let (u, v) = ((i % 64) as f32 / 64.0, (i / 64) as f32 / 64.0);
        *px = Rgb::splat(
            0.5 + 0.25 * (std::f32::consts::TAU * 6.0 * u).sin() + 0.2 * (std::f32::consts::TAU * 3.0 * v).cos(),
        );
    }
    height.write_png(&waves).unwrap();
    let image = TextureKind::Image { path: waves, encoding: common::scene::texture::Encoding::Linear };
    let fine = TextureKind::Checker { u: 64.0, v: 64.0, colors: [Rgb::new(0.9, 0.2, 0.1), Rgb::new(0.1, 0.3, 0.9)] };
    let own_uv = |t: Texture| Texture { mapping: Some(common::scene::texture::Mapping::Uv), ..t };
    scene.textures = vec![own_uv(procedural("waves", image)), own_uv(procedural("fine", fine))];
    scene.materials = vec![Material { ks: 0.4, ..Material::default() }];
    let cone = Shape::Cone {
        base: Vec3::new(-0.8, -0.9, 0.0),
        base_radius: 0.55,
        apex: Vec3::new(-0.8, 0.9, 0.0),
        apex_radius: 0.25,
        capped: false,
    };
    scene.objects =
        vec![Object::new(cone, 0), Object::new(Shape::Sphere { center: Vec3::new(0.8, 0.0, 0.0), radius: 0.7 }, 0)];
    let plain = a7_default(&scene).image;
    // The pixels of each object: the cone on the left half, the sphere on the right.
    let objects: Vec<(&str, Vec<(u32, u32)>)> = [("cone", true), ("sphere", false)]
        .into_iter()
        .map(|(name, left)| {
            let all = (0..64 * 64).map(|i| (i % 64, i / 64));
            (name, all.filter(|&(j, k)| (j < 32) == left && plain.get(j, k) != scene.background).collect())
        })
        .collect();
    let changed = |a: &Image, b: &Image, pixels: &[(u32, u32)]| {
        pixels.iter().filter(|&&(j, k)| a.get(j, k) != b.get(j, k)).count()
    };

    let mut bumped = scene.clone();
    bumped.materials[0].textures.bump = Some(common::scene::texture::Bump { texture: 0, scale: 0.05 });
    let bumped = a7_default(&bumped).image;
    let mut checkered = scene.clone();
    checkered.materials[0].textures.color = Some(1);
    let filtered = a7_default(&checkered).image;
    let unfiltered = a7(&checkered, &with_filter(&checkered, TextureFilter::Bilinear)).image;
    for (name, pixels) in &objects {
        assert!(pixels.len() > 200, "the {name} covers {} pixels", pixels.len());
        let n = changed(&bumped, &plain, pixels);
        assert!(2 * n > pixels.len(), "the {name}: {n} of its {} pixels bumped", pixels.len());
        let n = changed(&filtered, &unfiltered, pixels);
        assert!(2 * n > pixels.len(), "the {name}: {n} of its {} pixels filtered", pixels.len());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn textured_renders_are_the_same_for_any_thread_count() {
    let _ = shared_scenes();
    let scene = load_at(&project_scene("a7-course.toml"), 64, 64);
    let mut options = Options::for_scene(&scene);
    options.whitted.antialias.sampling = Sampling::Adaptive(Adaptive { tolerance: 0.03, max_level: 2 });
    let run = |threads| {
        a7_textures::render(&scene, &options, &RenderOptions { threads: Some(threads), ..Default::default() })
            .unwrap()
            .output
    };
    let (one, two) = (run(1), run(2));
    assert_eq!(differing(&one.image, &two.image), 0);
    assert_eq!(one.stats, two.stats);
}

#[test]
fn a_missing_texture_file_is_an_error_naming_it() {
    let mut scene = lit_by_its_texture(procedural("x", TextureKind::Noise { colors: [Rgb::ZERO; 2] }), None);
    scene.textures[0].kind =
        TextureKind::Image { path: "no/such/picture.png".into(), encoding: common::scene::texture::Encoding::Srgb };
    let e = a7_textures::render(&scene, &Options::for_scene(&scene), &RenderOptions::default()).err().unwrap();
    assert!(e.contains("no/such/picture.png"), "{e}");
}

#[test]
fn assignment_7_reference_images() {
    let whitted = load_at(&project_scene("whitted-1980.toml"), 160, 120);
    assert_image_snapshot!("whitted_160x120", a7_default(&whitted).image);
    let procedural = load_at(&project_scene("a7-procedural.toml"), 192, 120);
    assert_image_snapshot!("procedural_192x120", a7_default(&procedural).image);
}

#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn assignment_7_reference_images_of_the_shared_scenes() {
    let shared = shared_scenes();
    let course = load_at(&project_scene("a7-course.toml"), 128, 128);
    assert_image_snapshot!("a7_course_128", a7_default(&course).image);
    let spot = load_at(&shared.join("obj/spot/spot_textured.obj"), 128, 128);
    assert!(a7_textures::is_textured(&spot), "spot's map_Kd binds its texture");
    assert_image_snapshot!("spot_textured_obj_128", a7_default(&spot).image);
}
