//! a3-accel: the BVH returns exactly brute force's hits (same object, primitive and
//! t bits) on course, default and SPD scenes for several leaf sizes; images are
//! pixel-identical with `--accel none` and `bvh`; statistics counted by hand;
//! instancing (shared meshes under transforms) matches the flattened mesh and costs
//! a small record per instance.

use std::sync::Arc;

use a1_casting::brute_force::BruteForce;
use a3_accel::bvh::BvhSummary;
use a3_accel::{AccelKind, AccelOptions, Bvh, BvhOptions};
use common::camera::Camera;
use common::image::Image;
use common::math::{DMat4, DVec3, Vec3};
use common::ray::{Hit, Ray};
use common::render::{Aggregate, RenderOptions};
use common::scene::{self, Mesh, Object, Scene, Shape};
use common::stats::RayStats;
use common::transform::Transform;
use tests::scenes::looking_down_z;
use tests::{load_at, project_scene, shared_scenes};

/// A hash of `i` to [0, 1): random numbers as a pure function of an index.
fn hash01(i: u64) -> f32 {
    let mut x = i.wrapping_add(0x9e37_79b9_7f4a_7c15).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x ^= x >> 31;
    x = x.wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^= x >> 29;
    (x >> 40) as f32 / (1u64 << 24) as f32
}

fn hash_vec(i: u64) -> Vec3 {
    Vec3::new(hash01(3 * i), hash01(3 * i + 1), hash01(3 * i + 2))
}

/// A uniformly random unit vector; a tenth of them along an axis with exact (and
/// negative) zeros in the other components.
fn direction(i: u64) -> Vec3 {
    let v = hash_vec(i) * 2.0 - 1.0;
    if i % 10 == 3 {
        let axis = (i / 10 % 3) as usize;
        let mut d = Vec3::new(if i % 4 == 0 { -0.0 } else { 0.0 }, -0.0, 0.0);
        d[axis] = if v.x < 0.0 { -1.0 } else { 1.0 };
        return d;
    }
    v.normalize_or(Vec3::Z)
}

/// `count` rays with a t_max each: a quarter camera rays (through random points of
/// the image plane), the rest from random points around and inside the scene's
/// bounds, in random directions or aimed into the bounds; some origins exactly on
/// a face of the bounds, some t_max finite.
fn rays_for(scene: &Scene, count: usize) -> Vec<(Ray, f32)> {
    let bounds = Bvh::new(scene, &BvhOptions::default()).bounds();
    let (lo, hi) = (bounds.lo.max(Vec3::splat(-1e6)), bounds.hi.min(Vec3::splat(1e6)));
    let (center, size) = ((lo + hi) * 0.5, (hi - lo).max(Vec3::splat(1e-3)));
    let camera = Camera::new(scene.camera, 97, 89).expect("camera");
    (0..count as u64)
        .map(|i| {
            let k = i * 7 + 1;
            let t_max = if i % 5 == 0 { hash01(k) * size.max_element() * 2.0 } else { f32::INFINITY };
            let ray = match i % 4 {
                0 => camera.ray(hash01(k + 1) * 96.0, hash01(k + 2) * 88.0),
                1 => Ray::new(center + (hash_vec(k + 3) - 0.5) * size * 1.4, direction(k + 4)),
                2 => {
                    let o = center + direction(k + 5) * size.length();
                    let target = lo + hash_vec(k + 6) * size;
                    Ray::new(o, if i % 8 == 2 { target - o } else { (target - o).normalize() })
                }
                _ => {
                    // On a face of the bounds, going anywhere.
                    let mut o = lo + hash_vec(k + 7) * size;
                    let axis = (i / 4 % 3) as usize;
                    o[axis] = if i % 3 == 0 { lo[axis] } else { hi[axis] };
                    Ray::new(o, direction(k + 8))
                }
            };
            (ray, t_max)
        })
        .collect()
}

/// The parts of a hit that must agree exactly: object, primitive and the bits of t
/// (and everything else `resolve` derives from them).
fn key(h: &Option<Hit>) -> Option<(u32, u32, u32)> {
    h.as_ref().map(|h| (h.object, h.primitive, h.t.to_bits()))
}

/// Checks that the BVH (for each leaf size) answers every ray — closest hit and
/// any-hit — exactly as brute force does; returns how many rays hit.
fn assert_bvh_matches_brute_force(name: &str, scene: &Scene, count: usize, leaf_sizes: &[usize]) -> usize {
    let rays = rays_for(scene, count);
    let brute = BruteForce::new(scene);
    let mut stats = RayStats::default();
    let expected: Vec<(Option<Hit>, bool)> =
        rays.iter().map(|(r, t)| (brute.intersect(r, *t, &mut stats), brute.occluded(r, *t, &mut stats))).collect();
    let hits = expected.iter().filter(|e| e.0.is_some()).count();
    // Each leaf size with the node test the processor allows (AVX here) and with SSE.
    for (leaf_size, avx) in leaf_sizes.iter().flat_map(|&l| [(l, true), (l, false)]) {
        let bvh = Bvh::new(scene, &BvhOptions { leaf_size, avx });
        let mut bad = Vec::new();
        for (i, ((ray, t_max), (want, want_blocked))) in rays.iter().zip(&expected).enumerate() {
            let got = bvh.intersect(ray, *t_max, &mut stats);
            let blocked = bvh.occluded(ray, *t_max, &mut stats);
            // The hit before a1 resolves it, as the throughput benchmark measures it.
            let nearest = bvh.nearest(ray, *t_max, &mut stats);
            let want_nearest = brute.nearest(ray, *t_max, &mut stats);
            if key(&got) != key(want) || got != *want || blocked != *want_blocked || nearest != want_nearest {
                bad.push(format!(
                    "ray {i} {ray:?} t_max {t_max}: bvh {:?}/{blocked}, brute force {:?}/{want_blocked}",
                    key(&got),
                    key(want)
                ));
            }
        }
        assert!(
            bad.is_empty(),
            "{name}, leaf size {leaf_size}, {} nodes: {} of {} rays differ, e.g.\n{}",
            bvh.node_test(),
            bad.len(),
            rays.len(),
            bad[..bad.len().min(5)].join("\n")
        );
    }
    assert!(hits > count / 20, "{name}: only {hits} of {count} rays hit; the test would prove little");
    hits
}

const LEAF_SIZES: [usize; 3] = [1, 4, 16];

#[test]
fn bvh_matches_brute_force_on_the_default_scene() {
    let scene = scene::default_scene(&mut Vec::new()).unwrap();
    assert_bvh_matches_brute_force("default", &scene, 120_000, &LEAF_SIZES);
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn bvh_matches_brute_force_on_the_course_scenes() {
    let _ = shared_scenes();
    for (file, count) in [("a1-course.toml", 100_000), ("a2-course.toml", 20_000)] {
        let scene = load_at(&project_scene(file), 64, 64);
        assert_bvh_matches_brute_force(file, &scene, count, &LEAF_SIZES);
    }
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn bvh_matches_brute_force_on_spd_scenes() {
    let shared = shared_scenes();
    // Spheres, cones and cylinders, concave polygons, pp-normal patches, fractals.
    for (file, count) in [
        ("balls_s2.nff", 100_000),
        ("rings_s1.nff", 100_000),
        ("gears_s1.nff", 60_000),
        ("teapot_s1.nff", 100_000),
        ("tetra_s3.nff", 100_000),
        ("mount_s1.nff", 100_000),
        ("sombrero_s1.nff", 30_000),
    ] {
        let scene = scene::load(&shared.join("spd").join(file), &mut Vec::new()).unwrap();
        assert_bvh_matches_brute_force(file, &scene, count, &LEAF_SIZES);
    }
}

/// Rays aimed exactly at the shared edges and vertices of a closed mesh, and at
/// the coinciding faces of two overlapping copies: where ties happen.
#[test]
fn bvh_matches_brute_force_where_primitives_tie() {
    assert_ties_resolved_like_brute_force(None);
}

/// The same ties inside instances: one mesh shared by two objects under the same
/// transform (and the single triangles and the sphere under it too), so that the
/// tied candidates lie in object-space trees and are replayed with the ray carried
/// into their objects' space.
#[test]
fn bvh_matches_brute_force_where_primitives_tie_in_instances() {
    let m = DMat4::from_translation(DVec3::new(0.3, -0.2, 0.1))
        * DMat4::from_axis_angle(DVec3::new(0.4, 1.0, -0.3).normalize(), 0.7)
        * DMat4::from_scale(DVec3::new(1.3, 0.8, 1.1));
    assert_ties_resolved_like_brute_force(Some(m));
}

/// Two copies of an icosphere, 40 of its triangles once more as single triangles
/// and a sphere through them, all under `placement` when given (the copies then
/// share one mesh: instances); rays at the mesh's edges and vertices (placed as the
/// mesh is) must get brute force's hit, for every leaf size.
fn assert_ties_resolved_like_brute_force(placement: Option<DMat4>) {
    let mesh = scene::generate::icosphere(2);
    let shared = Arc::new(mesh.clone());
    let object =
        |shape| Object { name: None, shape, material: 0, transform: placement.and_then(transform), inside_out: false };
    let mut objects: Vec<Object> = (0..2)
        .map(|_| object(Shape::Mesh(if placement.is_some() { shared.clone() } else { Arc::new(mesh.clone()) })))
        .collect();
    // The same triangles once more as single triangles, and a sphere through them.
    for t in mesh.triangles.iter().take(40) {
        objects.push(object(Shape::Triangle { vertices: t.map(|i| mesh.positions[i as usize]) }));
    }
    objects.push(object(Shape::Sphere { center: Vec3::ZERO, radius: 1.0 }));
    let mut scene = looking_down_z(32);
    scene.objects = objects;
    let to_world = |p: Vec3| placement.map_or(p, |m| m.transform_point3(p.as_dvec3()).as_vec3());
    let brute = BruteForce::new(&scene);
    let bvhs: Vec<Bvh<'_>> = LEAF_SIZES
        .iter()
        .map(|&leaf_size| Bvh::new(&scene, &BvhOptions { leaf_size, ..BvhOptions::default() }))
        .collect();
    if placement.is_some() {
        assert!(bvhs.iter().all(|b| b.summary().instances == scene.objects.len()), "every object an instance");
    }
    let mut stats = RayStats::default();
    let mut hits = 0;
    for i in 0..30_000u64 {
        let t =
            mesh.triangles[(i % mesh.triangles.len() as u64) as usize].map(|v| to_world(mesh.positions[v as usize]));
        let s = hash01(i);
        let target = match i % 3 {
            0 => t[0] + s * (t[1] - t[0]),
            1 => t[(i / 3 % 3) as usize],
            _ => t[1] + s * (t[2] - t[1]),
        };
        let origin = to_world(Vec3::ZERO) + direction(i + 17) * (2.0 + 3.0 * hash01(i + 5));
        let ray = Ray::new(origin, if i % 2 == 0 { target - origin } else { (target - origin).normalize() });
        let want = brute.intersect(&ray, f32::INFINITY, &mut stats);
        hits += usize::from(want.is_some());
        for bvh in &bvhs {
            assert_eq!(key(&bvh.intersect(&ray, f32::INFINITY, &mut stats)), key(&want), "ray {i}");
            // And with t_max exactly at the hit: the kernels' own rule for t == t_max.
            if let Some(h) = want {
                let got = bvh.intersect(&ray, h.t, &mut stats);
                assert_eq!(key(&got), key(&brute.intersect(&ray, h.t, &mut stats)), "ray {i}, t_max = t");
                assert_eq!(bvh.occluded(&ray, h.t, &mut stats), brute.occluded(&ray, h.t, &mut stats));
            }
        }
    }
    assert!(hits > 29_000, "{hits}");
}

/// Rays with NaN or infinite components, or a NaN t_max: answered as brute force
/// answers them, without a panic.
#[test]
fn degenerate_rays_do_not_panic() {
    let scene = scene::default_scene(&mut Vec::new()).unwrap();
    let (brute, bvh) = (BruteForce::new(&scene), Bvh::new(&scene, &BvhOptions::default()));
    let mut stats = RayStats::default();
    let n = f32::NAN;
    let i = f32::INFINITY;
    let rays = [
        (Ray::new(Vec3::new(n, 0.0, 0.0), Vec3::Z), i),
        (Ray::new(Vec3::ZERO, Vec3::new(0.0, n, 1.0)), i),
        (Ray::new(Vec3::ZERO, Vec3::new(i, 0.0, 1.0)), i),
        (Ray::new(Vec3::new(-i, 0.0, 0.0), Vec3::X), i),
        (Ray::new(Vec3::new(0.0, 1.0, 8.0), -Vec3::Z), n),
        (Ray::new(Vec3::new(0.0, 1.0, 8.0), Vec3::ZERO), i),
        (Ray::new(Vec3::new(0.0, 1.0, 8.0), -Vec3::Z), -0.0),
    ];
    for (ray, t_max) in rays {
        let (a, b) = (bvh.intersect(&ray, t_max, &mut stats), brute.intersect(&ray, t_max, &mut stats));
        assert_eq!(key(&a).is_some(), key(&b).is_some(), "{ray:?}");
        assert_eq!(bvh.nearest(&ray, t_max, &mut stats).is_some(), key(&b).is_some(), "{ray:?}");
        assert_eq!(bvh.occluded(&ray, t_max, &mut stats), brute.occluded(&ray, t_max, &mut stats));
    }
}

fn render(scene: &Scene, kind: AccelKind, leaf_size: usize) -> (Image, RayStats) {
    let accel = AccelOptions { kind, bvh: BvhOptions { leaf_size, ..BvhOptions::default() } };
    let out = a3_accel::render(scene, 1, &accel, &RenderOptions::default()).unwrap().output;
    assert_eq!(out.stats.non_finite_samples, 0);
    (out.image, out.stats)
}

fn assert_images_identical(name: &str, scene: &Scene) {
    let (reference, brute_stats) = render(scene, AccelKind::None, 4);
    for leaf_size in [1, 4, 16] {
        let (image, stats) = render(scene, AccelKind::Bvh, leaf_size);
        let differing = reference.pixels().iter().zip(image.pixels()).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{name}, leaf size {leaf_size}: {differing} pixels differ");
        assert_eq!(stats.rays_primary, brute_stats.rays_primary);
        assert_eq!(stats.hits_primary, brute_stats.hits_primary);
    }
}

#[test]
fn images_are_identical_with_and_without_the_bvh() {
    let scene = scene::default_scene(&mut Vec::new()).unwrap();
    let mut small = scene.clone();
    (small.settings.width, small.settings.height) = (96, 72);
    assert_images_identical("default", &small);
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn images_are_identical_with_and_without_the_bvh_on_course_and_spd_scenes() {
    let shared = shared_scenes();
    for file in ["a1-course.toml", "a2-course.toml"] {
        assert_images_identical(file, &load_at(&project_scene(file), 80, 80));
    }
    for file in ["balls_s2.nff", "rings_s1.nff", "gears_s1.nff", "teapot_s1.nff", "tetra_s3.nff", "mount_s1.nff"] {
        assert_images_identical(file, &load_at(&shared.join("spd").join(file), 64, 64));
    }
}

#[test]
fn downsampled_renders_agree_too() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    (scene.settings.width, scene.settings.height) = (40, 30);
    let render = |kind| {
        let accel = AccelOptions { kind, bvh: BvhOptions::default() };
        a3_accel::render(&scene, 3, &accel, &RenderOptions::default()).unwrap().output.image
    };
    let (a, b) = (render(AccelKind::None), render(AccelKind::Bvh));
    assert_eq!((a.width(), a.height()), (40, 30));
    assert!(a.pixels() == b.pixels());
}

/// Zero-area triangles (collinear vertices, a repeated vertex), which a1 never hits,
/// are left out of the tree (the block test relies on it and does not check the
/// area), and rays aimed at their points meet nothing, as in brute force; a triangle
/// with area among them is still hit.
#[test]
fn zero_area_triangles_are_left_out_and_never_hit() {
    let triangle = |vertices: [Vec3; 3]| Object {
        name: None,
        shape: Shape::Triangle { vertices },
        material: 0,
        transform: None,
        inside_out: false,
    };
    let collinear = [Vec3::new(-1.0, -1.0, 0.0), Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 1.0, 0.0)];
    let repeated = [Vec3::new(-1.0, 1.0, 0.0), Vec3::new(-1.0, 1.0, 0.0), Vec3::new(1.0, -1.0, 0.0)];
    let with_area = [Vec3::new(2.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0)];
    let mut scene = looking_down_z(16);
    scene.objects = vec![triangle(collinear), triangle(repeated), triangle(with_area)];
    let brute = BruteForce::new(&scene);
    let mut stats = RayStats::default();
    for leaf_size in LEAF_SIZES {
        let bvh = Bvh::new(&scene, &BvhOptions { leaf_size, ..BvhOptions::default() });
        assert_eq!(bvh.summary().top_primitives, 1, "leaf size {leaf_size}");
        let mut hits = 0;
        for i in 0..2000u64 {
            let s = hash01(2 * i) * 2.0 - 1.0;
            let target = match i % 3 {
                0 => Vec3::new(s, s, 0.0),
                1 => Vec3::new(-s, s, 0.0),
                _ => Vec3::new(2.0 + 0.3 * hash01(2 * i + 1), 0.3 * hash01(2 * i + 1), 0.0),
            };
            let origin = hash_vec(i) * 4.0 - 2.0 + Vec3::Z * 3.0;
            let ray = Ray::new(origin, target - origin);
            let want = brute.nearest(&ray, f32::INFINITY, &mut stats);
            assert_eq!(bvh.nearest(&ray, f32::INFINITY, &mut stats), want, "ray {i}");
            assert_eq!(bvh.occluded(&ray, f32::INFINITY, &mut stats), want.is_some(), "ray {i}");
            assert!(want.is_none_or(|h| h.object == 2), "ray {i} hit a zero-area triangle");
            hits += usize::from(want.is_some());
        }
        assert!(hits > 600, "{hits} hits on the triangle with area");
    }
}

fn sphere_at(x: f32) -> Object {
    Object {
        name: None,
        shape: Shape::Sphere { center: Vec3::new(x, 0.0, 0.0), radius: 1.0 },
        material: 0,
        transform: None,
        inside_out: false,
    }
}

/// Two unit spheres at x = −2 and x = +2, leaf size 1: the build makes one wide
/// node with two leaf children. Counted by hand: every ray tests that node's four
/// boxes at once (1 node visit), then the spheres whose boxes it meets, nearest
/// first, skipping a box that starts beyond the hit found.
#[test]
fn statistics_are_exact_on_a_tiny_scene() {
    let mut scene = looking_down_z(16);
    scene.objects = vec![sphere_at(-2.0), sphere_at(2.0)];
    let bvh = Bvh::new(&scene, &BvhOptions { leaf_size: 1, ..BvhOptions::default() });
    assert_eq!(bvh.summary().nodes, 1);
    let count = |ray: Ray, any: bool| {
        let mut s = RayStats::default();
        let hit = if any {
            bvh.occluded(&ray, f32::INFINITY, &mut s)
        } else {
            bvh.intersect(&ray, f32::INFINITY, &mut s).is_some()
        };
        (hit, s.nodes_visited, s.primitive_tests)
    };
    // Straight down onto the left sphere: its box only.
    assert_eq!(count(Ray::new(Vec3::new(-2.0, 0.0, 5.0), -Vec3::Z), false), (true, 1, 1));
    // Between the two: no box, no test.
    assert_eq!(count(Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z), false), (false, 1, 0));
    // Along the x axis through both: the near one hits at t = 7, the far box starts
    // at t ≈ 11 and is skipped. From the other side, the same.
    assert_eq!(count(Ray::new(Vec3::new(-10.0, 0.0, 0.0), Vec3::X), false), (true, 1, 1));
    assert_eq!(count(Ray::new(Vec3::new(10.0, 0.0, 0.0), -Vec3::X), false), (true, 1, 1));
    // Through both boxes but missing both spheres (the boxes' corners): both tested.
    let corner = Ray::new(Vec3::new(-10.0, 0.95, 0.95), Vec3::X);
    assert_eq!(count(corner, false), (false, 1, 2));
    // Any-hit stops at the first sphere.
    assert_eq!(count(Ray::new(Vec3::new(-10.0, 0.0, 0.0), Vec3::X), true), (true, 1, 1));
    // Brute force tests both spheres for every ray.
    let mut s = RayStats::default();
    let _ = BruteForce::new(&scene).intersect(&Ray::new(Vec3::new(-10.0, 0.0, 0.0), Vec3::X), f32::INFINITY, &mut s);
    assert_eq!((s.nodes_visited, s.primitive_tests), (0, 2));
    // One sphere: the whole tree is one leaf, a single box test before the sphere.
    scene.objects = vec![sphere_at(0.0)];
    let one = Bvh::new(&scene, &BvhOptions::default());
    let mut s = RayStats::default();
    assert!(one.intersect(&Ray::new(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z), f32::INFINITY, &mut s).is_some());
    assert_eq!((s.nodes_visited, s.primitive_tests), (1, 1));
    let mut s = RayStats::default();
    assert!(one.intersect(&Ray::new(Vec3::new(3.0, 0.0, 5.0), -Vec3::Z), f32::INFINITY, &mut s).is_none());
    assert_eq!((s.nodes_visited, s.primitive_tests), (1, 0));
}

/// The cost AOV: each pixel's nodes visited plus primitives tested, summing to the
/// render's totals. Brute force tests every primitive for every ray, a flat image;
/// the BVH's work is a fraction of that and varies: more where rays meet geometry
/// than where they pass by it.
#[test]
fn the_cost_aov_shows_where_the_work_goes() {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    (scene.settings.width, scene.settings.height) = (48, 36);
    let opts = RenderOptions {
        aovs: common::aov::AovSet { cost: true, id: true, ..Default::default() },
        ..Default::default()
    };
    let cost = |kind| {
        let accel = AccelOptions { kind, bvh: BvhOptions::default() };
        let out = a3_accel::render(&scene, 1, &accel, &opts).unwrap().output;
        let cost = out.aovs.cost.unwrap();
        let total: f64 = cost.pixels().iter().map(|&c| f64::from(c)).sum();
        assert_eq!(total as u64, out.stats.work(), "{kind:?}: the AOV sums to the counters");
        (cost, out.aovs.id.unwrap())
    };
    let (brute, _) = cost(AccelKind::None);
    let per_ray = brute.pixels()[0];
    assert!(per_ray > 1000.0, "the default scene has over a thousand primitives: {per_ray}");
    assert!(brute.pixels().iter().all(|&c| c == per_ray), "brute force tests everything for every ray");
    let (bvh, id) = cost(AccelKind::Bvh);
    let mean = |hit: bool| {
        let v: Vec<f32> =
            bvh.pixels().iter().zip(id.pixels()).filter(|(_, i)| (**i >= 0.0) == hit).map(|(c, _)| *c).collect();
        v.iter().sum::<f32>() / v.len().max(1) as f32
    };
    let (on_geometry, background) = (mean(true), mean(false));
    assert!(bvh.pixels().iter().all(|&c| c >= 1.0 && c < per_ray / 4.0), "every BVH pixel costs a fraction");
    let misses = id.pixels().iter().filter(|&&i| i < 0.0).count();
    assert!(misses > 100, "the sky is in the picture: {misses} pixels");
    assert!(on_geometry > background, "hits cost more ({on_geometry}) than misses ({background})");
}

/// A handful of objects costs a node test or two beyond brute force's tests.
#[test]
fn a_handful_of_objects_costs_a_node_test() {
    let mut scene = looking_down_z(32);
    scene.objects = vec![sphere_at(-2.0), sphere_at(0.0), sphere_at(2.0)];
    let a3 = render(&scene, AccelKind::Bvh, 4).1;
    let a2 = render(&scene, AccelKind::None, 4).1;
    assert!(a3.nodes_visited <= 2 * a3.rays_primary, "{} nodes for {} rays", a3.nodes_visited, a3.rays_primary);
    assert!(a3.primitive_tests <= a2.primitive_tests);
}

fn transform(m: DMat4) -> Option<Box<Transform>> {
    Some(Box::new(Transform::new(m).unwrap()))
}

/// The world-from-object matrix of instance `i` of a ring of `n`.
fn placement(i: usize, n: usize) -> DMat4 {
    let a = i as f64 / n as f64 * std::f64::consts::TAU;
    DMat4::from_translation(DVec3::new(3.0 * a.cos(), 0.3 * (i % 3) as f64, 3.0 * a.sin() - 4.0))
        * DMat4::from_axis_angle(DVec3::new(0.3, 1.0, 0.2).normalize(), a)
        * DMat4::from_scale(DVec3::new(0.6, 0.4 + 0.1 * (i % 4) as f64, 0.5))
}

fn instanced_scene(mesh: &Arc<Mesh>, n: usize) -> Scene {
    let mut scene = looking_down_z(96);
    scene.camera.eye = Vec3::new(0.0, 4.0, 6.0);
    scene.camera.view = Vec3::new(0.0, -4.0, -10.0);
    scene.objects = (0..n)
        .map(|i| Object {
            name: None,
            shape: Shape::Mesh(mesh.clone()),
            material: 0,
            transform: transform(placement(i, n)),
            inside_out: false,
        })
        .collect();
    scene
}

/// Two objects sharing one mesh under different transforms render like the mesh
/// copied into world space. Not pixel-exact: the instance is intersected in object
/// space (the ray transformed, rounded), the copy in world space (the vertices
/// transformed, rounded), so a ray that grazes a silhouette may hit one and miss
/// the other. We allow 3 such pixels of the ~300 covered. Exactness holds where it
/// is defined: the BVH of the instanced scene is brute force's, bit for bit.
#[test]
fn instances_render_like_the_flattened_mesh() {
    let mesh = Arc::new(scene::generate::torus(1.0, 0.35, 24, 12));
    let instanced = instanced_scene(&mesh, 2);
    let mut flat = instanced.clone();
    flat.objects = instanced
        .objects
        .iter()
        .map(|o| {
            let m = o.transform.as_ref().unwrap().world_from_object;
            let positions = mesh.positions.iter().map(|p| m.transform_point3(*p)).collect();
            Object { transform: None, shape: Shape::Mesh(Arc::new(Mesh { positions, ..(*mesh).clone() })), ..o.clone() }
        })
        .collect();
    let bvh = Bvh::new(&instanced, &BvhOptions::default());
    assert_eq!((bvh.summary().instances, bvh.summary().object_trees), (2, 1));
    let (a, b) = (render(&instanced, AccelKind::Bvh, 4).0, render(&flat, AccelKind::Bvh, 4).0);
    let covered = a.pixels().iter().filter(|p| **p != Vec3::ZERO).count();
    let differing = a.pixels().iter().zip(b.pixels()).filter(|(x, y)| (**x - **y).abs().max_element() > 1e-3).count();
    assert!(covered > 250, "{covered} pixels covered");
    assert!(differing <= 3, "{differing} pixels differ");
    assert_bvh_matches_brute_force("two instances", &instanced, 40_000, &LEAF_SIZES);
}

/// Memory: N instances of one mesh store the mesh's tree once, plus a small record
/// per instance.
#[test]
fn instances_cost_a_small_record_each() {
    let mesh = Arc::new(scene::generate::icosphere(4));
    let summary = |n| Bvh::new(&instanced_scene(&mesh, n), &BvhOptions::default()).summary();
    let (one, hundred): (BvhSummary, BvhSummary) = (summary(1), summary(100));
    assert_eq!((hundred.object_trees, hundred.instances), (1, 100));
    assert_eq!(hundred.object_primitives, mesh.triangles.len());
    let per_instance = (hundred.bytes - one.bytes) as f64 / 99.0;
    assert!(per_instance < 600.0, "{per_instance} bytes per instance");
    assert!(one.bytes as f64 > 20.0 * per_instance, "the mesh ({} bytes) dwarfs an instance", one.bytes);
    // The instanced BVH is brute force's.
    let small = Arc::new(scene::generate::icosphere(2));
    assert_bvh_matches_brute_force("12 instances", &instanced_scene(&small, 12), 20_000, &[1, 4]);
}

/// The scene: 1000 instances of the 69,451-triangle Stanford bunny, in
/// memory proportional to one bunny plus the instances.
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn a_thousand_bunnies() {
    let shared = shared_scenes();
    let model = scene::obj::load(&shared.join("obj/bunny/stanford-bunny.obj"), &mut Vec::new()).unwrap();
    let mesh = Arc::new(model.mesh);
    let mut scene = instanced_scene(&mesh, 1000);
    for (i, o) in scene.objects.iter_mut().enumerate() {
        let m = placement(i % 100, 100)
            * DMat4::from_translation(DVec3::new(0.0, (i / 100) as f64 * 0.2, 0.0))
            * DMat4::from_scale(DVec3::splat(5.0));
        o.transform = transform(m);
    }
    let bvh = Bvh::new(&scene, &BvhOptions::default());
    let s = bvh.summary();
    let single = Bvh::new(&instanced_scene(&mesh, 1), &BvhOptions::default()).summary();
    eprintln!(
        "1000 bunnies: {} bytes ({} for one bunny; {:.0} bytes per extra instance)",
        s.bytes,
        single.bytes,
        (s.bytes - single.bytes) as f64 / 999.0
    );
    assert!(s.bytes < single.bytes + 1000 * 600, "{} bytes", s.bytes);
    (scene.settings.width, scene.settings.height) = (48, 48);
    let (image, stats) = render(&scene, AccelKind::Bvh, 4);
    assert!(stats.hits_primary > 100, "{} of the pixels see a bunny", stats.hits_primary);
    assert_eq!(image.count_non_finite(), 0);
}

/// An instance whose transform is finite but extreme (a scale of 10⁻³⁸, accepted by
/// `Transform::new`) carries finite world rays into object space as infinite or NaN
/// ones. The BVH must answer those rays as brute force does, and must finish: the
/// world-space guard that sends non-finite rays to brute force never sees them.
#[test]
fn rays_that_overflow_in_an_instances_space_are_answered_like_brute_force() {
    let mesh = Arc::new(scene::generate::icosphere(2));
    for scale in [1e-38, 1e-30, 1e30] {
        let mut scene = looking_down_z(16);
        let tiny_or_huge = |offset: f64| Object {
            name: None,
            shape: Shape::Mesh(mesh.clone()),
            material: 0,
            transform: transform(
                DMat4::from_translation(DVec3::new(offset, 0.0, 0.0)) * DMat4::from_scale(DVec3::splat(scale)),
            ),
            inside_out: false,
        };
        scene.objects = vec![tiny_or_huge(0.0), tiny_or_huge(1e-3), sphere_at(2.0)];
        let (brute, bvh) = (BruteForce::new(&scene), Bvh::new(&scene, &BvhOptions::default()));
        let mut stats = RayStats::default();
        // Rays from the camera and from far away, through the instances' origin.
        let origins = [scene.camera.eye, Vec3::new(0.0, 0.0, 3e4), Vec3::new(1e4, 1e4, 1e4)];
        for (k, origin) in origins.into_iter().enumerate() {
            for i in 0..200u64 {
                let target = (hash_vec(i + 1000 * k as u64) - 0.5) * 2e-3;
                let ray = Ray::new(origin, (target - origin).normalize());
                let (a, b) =
                    (bvh.intersect(&ray, f32::INFINITY, &mut stats), brute.intersect(&ray, f32::INFINITY, &mut stats));
                assert_eq!(key(&a), key(&b), "scale {scale}, {ray:?}");
                assert_eq!(bvh.occluded(&ray, 1e9, &mut stats), brute.occluded(&ray, 1e9, &mut stats), "scale {scale}");
            }
        }
    }
}
