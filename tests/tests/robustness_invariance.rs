//! Scale and translation invariance of whole images, robustness.md §7 test T9
//! (§3.7 explains why power-of-two scaling must be exact) and DESIGN §8.
//!
//! The scene: a tilted ground quad, two spheres (one resting on the quad, one
//! small and far behind), a flat-shaded icosphere mesh and a point light, seen
//! through the course camera at 96 × 96, one ray per pixel centre; rendered by a2
//! (brute force) and a3 (the BVH), which must agree anyway. Shadows and secondary
//! rays do not exist yet in these stages (a5 adds them; its spawning offsets are
//! tested by T5 and T6), so what is tested here is intersection and local shading.
//!
//! * **(a) Power-of-two scaling** of everything (geometry, eye, image-plane
//!   distance, light position) by 2^k, k ∈ {−20, −10, 10, 20}. Multiplying by a
//!   power of two is exact in IEEE arithmetic, and a kernel without absolute
//!   constants then takes the same decisions and computes values scaled by exactly
//!   2^k; directions, normals and shading are unchanged. Threshold: the f32
//!   framebuffer is **bit-identical** to the scale-1 render.
//! * **(b) Scaling by 1e-3 and 1e3** (inexact: every coordinate is rounded once
//!   more) and a **translation by (1e5, 1e5, 1e5)**, where ulp(1e5) = 2⁻⁷ quantises
//!   the scene to 0.0078. DESIGN §8 asks for "the picture a float64 reference renders
//!   of the same (float32-rounded) scene". For the scalings the rounding is
//!   relative, like that of the scale-1 scene, so the reference is the scale-1
//!   render. For the translation the reference is the *quantised* scene moved back
//!   to the origin — q − 1e5 is exact for every quantised coordinate q, so it is the
//!   same geometry, rendered where f32 has 2⁷ times more precision than it needs.
//!   Threshold: mean **FLIP ≤ 0.005** (robustness.md: wgpu's cross-driver GPU tests
//!   allow 0.02; the robust mini renderer measured 0.0038 at 1e5).
//!
//! Negative control: the slides' kernels (algebraic quadratic with `t > 1e-4`,
//! Cramer's rule with `|det| < 1e-6`; [`tests::stress::NaiveBruteForce`]) plugged
//! into a2's pipeline in place of a1's brute force. Their absolute epsilons do not
//! scale: at 2^-10 the mesh's small triangles fall under the determinant cut-off
//! (not bit-identical), and at 1e-3 the image changes visibly (FLIP far above
//! 0.005). At 1e3 and under the translation the naive kernels pass: this scene's
//! spheres are seen from a few radii away, where the quadratic is still accurate
//! (T4 measures where it is not), and both naive kernels subtract the origin first.

use std::sync::Arc;

use a3_accel::AccelOptions;
use common::aov::AovSet;
use common::compare;
use common::glam::DVec2;
use common::image::{Channel, Image};
use common::math::{DVec3, Vec3};
use common::render::RenderOptions;
use common::scene::{Material, Scene, Shape};
use tests::scenes::{looking_down_z, white_point_light};
use tests::stress::{NaiveBruteForce, icosphere, object, scaled_scene, translated_scene};

/// FLIP threshold of (b).
const MAX_FLIP: f32 = 0.005;

/// T9's scene (see the module documentation).
fn scene() -> Scene {
    let mut s = looking_down_z(96);
    s.camera.eye = Vec3::new(0.3, 1.6, 5.5);
    s.camera.view = Vec3::new(-0.3, -2.4, -5.5);
    s.ambient = Vec3::splat(0.15);
    s.background = Vec3::new(0.1, 0.12, 0.2);
    let shiny = |color: Vec3, ks: f32| Material { color, ka: 0.3, kd: 0.7, ks, shininess: 40.0, ..Material::default() };
    s.materials = vec![
        shiny(Vec3::new(0.6, 0.6, 0.55), 0.0),
        shiny(Vec3::new(0.8, 0.3, 0.2), 0.5),
        shiny(Vec3::new(0.2, 0.4, 0.8), 0.8),
        shiny(Vec3::new(0.3, 0.8, 0.3), 0.3),
    ];
    // A ground quad, tilted a little about x and z, split along a diagonal.
    let ground = [(-8.0f32, -8.0f32), (8.0, -8.0), (8.0, 3.0), (-8.0, 3.0)]
        .map(|(x, z)| Vec3::new(x, -1.0 + 0.05 * x + 0.08 * z, z));
    let mut objects = vec![
        object(Shape::Triangle { vertices: [ground[0], ground[2], ground[1]] }),
        object(Shape::Triangle { vertices: [ground[0], ground[3], ground[2]] }),
    ];
    let with = |shape: Shape, material: u32| {
        let mut o = object(shape);
        o.material = material;
        o
    };
    objects.push(with(Shape::Sphere { center: Vec3::new(-0.9, -0.1, 0.2), radius: 0.8 }, 1));
    objects.push(with(Shape::Sphere { center: Vec3::new(1.4, 0.0, -2.5), radius: 0.35 }, 2));
    objects.push(with(Shape::Mesh(Arc::new(icosphere(0.6, DVec3::new(1.0, -0.35, 0.8)))), 3));
    s.objects = objects;
    s.lights = vec![white_point_light(Vec3::new(2.0, 4.0, 3.0))];
    s
}

fn options() -> RenderOptions {
    RenderOptions { threads: Some(1), ..RenderOptions::default() }
}

/// a2's render (brute force), checked to be free of NaN and ∞.
fn render_a2(scene: &Scene) -> Image {
    let out = a2_shading::render(scene, 1, &options()).expect("a2 render");
    assert_eq!(out.stats.non_finite_samples, 0, "non-finite samples");
    out.image
}

/// a3's render (BVH).
fn render_a3(scene: &Scene) -> Image {
    let out = a3_accel::render(scene, 1, &AccelOptions::default(), &options()).expect("a3 render").output;
    assert_eq!(out.stats.non_finite_samples, 0, "non-finite samples");
    out.image
}

/// a2's shading over the slides' kernels: the negative control.
fn render_naive(scene: &Scene) -> Image {
    let pipeline = a2_shading::pipeline(scene).expect("pipeline").with_aggregate(NaiveBruteForce::new(scene));
    pipeline.render(&options()).expect("naive render").image
}

/// Pixels whose f32 values differ in any bit.
fn differing_pixels(a: &Image, b: &Image) -> usize {
    a.pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(x, y)| x.to_array().map(f32::to_bits) != y.to_array().map(f32::to_bits))
        .count()
}

fn flip(reference: &Image, test: &Image) -> f32 {
    compare::compare(reference, test).expect("same size").flip_mean
}

#[test]
fn t9a_power_of_two_scaling_is_bit_identical() {
    let base = scene();
    let (a2, a3, naive) = (render_a2(&base), render_a3(&base), render_naive(&base));
    assert_eq!(differing_pixels(&a2, &a3), 0, "a2 and a3 disagree at scale 1");
    let background = a2.pixels().iter().filter(|p| **p == base.background).count();
    assert!(background < a2.pixels().len() / 3, "T9: the scene should fill most of the image");
    let mut naive_broken = 0;
    for k in [-20, -10, 10, 20] {
        let scaled = scaled_scene(&base, 2f64.powi(k));
        let (d2, d3) = (differing_pixels(&a2, &render_a2(&scaled)), differing_pixels(&a3, &render_a3(&scaled)));
        let dn = differing_pixels(&naive, &render_naive(&scaled));
        eprintln!(
            "T9a scale 2^{k}: pixels not bit-identical: a2 {d2}, a3 {d3} of {}; negative control (slides' kernels) {dn}",
            a2.pixels().len()
        );
        assert_eq!((d2, d3), (0, 0), "T9a: scale 2^{k} changed the image");
        if k == -10 {
            naive_broken = dn;
        }
    }
    assert!(naive_broken > 0, "T9a: the negative control should change the image at scale 2^-10");
}

#[test]
fn t9b_inexact_scaling_and_far_translation_stay_within_flip_0_005() {
    let base = scene();
    let (a2, naive) = (render_a2(&base), render_naive(&base));
    let mut naive_small = 0.0;
    for s in [1e-3, 1e3] {
        let scaled = scaled_scene(&base, s);
        let (f2, f3) = (flip(&a2, &render_a2(&scaled)), flip(&a2, &render_a3(&scaled)));
        let fnaive = flip(&naive, &render_naive(&scaled));
        eprintln!("T9b scale {s:e}: mean FLIP a2 {f2:.5}, a3 {f3:.5}; negative control {fnaive:.5}");
        assert!(f2 <= MAX_FLIP && f3 <= MAX_FLIP, "T9b scale {s:e}: FLIP above {MAX_FLIP}");
        if s < 1.0 {
            naive_small = fnaive;
        }
    }
    assert!(naive_small > MAX_FLIP, "T9b: the negative control should fail at scale 1e-3");

    let offset = DVec3::splat(1e5);
    let far = translated_scene(&base, offset);
    // The same quantised scene, moved back exactly (q − 1e5 is exact in f32 here).
    let back = translated_scene(&far, -offset);
    let reference = render_a2(&back);
    let (f2, f3) = (flip(&reference, &render_a2(&far)), flip(&reference, &render_a3(&far)));
    let fnaive = flip(&render_naive(&back), &render_naive(&far));
    let quantisation = flip(&a2, &reference);
    eprintln!(
        "T9b translation 1e5: mean FLIP a2 {f2:.5}, a3 {f3:.5} against the quantised scene at the origin; negative \
         control {fnaive:.5}; (what the quantisation itself changes: {quantisation:.5} against the exact scene)"
    );
    assert!(f2 <= MAX_FLIP && f3 <= MAX_FLIP, "T9b translation 1e5: FLIP above {MAX_FLIP}");
}

/// The id AOVs (object index per pixel, −1 on a miss) of a2's and a3's renders.
fn ids(scene: &Scene) -> [Channel; 2] {
    let opts = RenderOptions { aovs: AovSet { id: true, ..AovSet::default() }, ..options() };
    let a2 = a2_shading::render(scene, 1, &opts).expect("a2 render").aovs.id.expect("id AOV");
    let a3 = a3_accel::render(scene, 1, &AccelOptions::default(), &opts).expect("a3 render").output.aovs.id;
    [a2, a3.expect("id AOV")]
}

/// Whether pixel (j, k) of `id` has a 4-neighbour that shows another object (or the
/// background): a silhouette pixel, whose ray passes within a pixel of an edge.
fn on_silhouette(id: &Channel, j: u32, k: u32) -> bool {
    let v = id.get(j, k);
    let (w, h) = (id.width(), id.height());
    [(-1i32, 0i32), (1, 0), (0, -1), (0, 1)].iter().any(|&(dj, dk)| {
        let (x, y) = (j as i32 + dj, k as i32 + dk);
        x >= 0 && y >= 0 && x < w as i32 && y < h as i32 && id.get(x as u32, y as u32) != v
    })
}

/// Pixel count and centroid (mean column and row) of object `o` in `id`.
fn footprint(id: &Channel, o: usize) -> (usize, DVec2) {
    let (mut n, mut sum) = (0, DVec2::ZERO);
    for k in 0..id.height() {
        for j in 0..id.width() {
            if id.get(j, k) == o as f32 {
                n += 1;
                sum += DVec2::new(f64::from(j), f64::from(k));
            }
        }
    }
    (n, sum / n.max(1) as f64)
}

/// How far `test`'s geometry is from `reference`'s, seen in the id AOV: the pixels
/// whose object differs (and how many of them are not silhouette pixels of the
/// reference), and the largest move of an object's centroid, in pixels.
#[derive(Debug)]
struct IdChange {
    differing: usize,
    off_silhouette: usize,
    silhouette: usize,
    max_centroid_move: f64,
}

fn id_change(reference: &Channel, test: &Channel, objects: usize) -> IdChange {
    let (mut differing, mut off_silhouette, mut silhouette) = (0, 0, 0);
    for k in 0..reference.height() {
        for j in 0..reference.width() {
            let edge = on_silhouette(reference, j, k);
            silhouette += usize::from(edge);
            if reference.get(j, k) != test.get(j, k) {
                differing += 1;
                off_silhouette += usize::from(!edge);
            }
        }
    }
    let max_centroid_move =
        (0..objects).map(|o| (footprint(reference, o).1 - footprint(test, o).1).length()).fold(0.0, f64::max);
    IdChange { differing, off_silhouette, silhouette, max_centroid_move }
}

/// The most pixels whose object may differ between two renders of the same
/// geometry computed with different roundings: a ray can change its object only if
/// it passes within the f32 resolution δ of a silhouette edge, δ = 8ε × the largest
/// coordinate (8, the ground quad's corners; after the kernels' exact first
/// subtraction of the ray origin, the far copy's arithmetic is that of the scene at
/// the origin). A pixel is at least 0.0077 rad × 2 (the nearest hit is over 2 units
/// away) = 0.015 units wide, and the edges are at most `silhouette` pixels long, so
/// ⌈silhouette · δ / 0.015⌉: 1 pixel for the ~800 silhouette pixels of this scene.
fn max_flips(silhouette: usize) -> usize {
    let delta = 8.0 * f64::from(f32::EPSILON) * 8.0;
    (silhouette as f64 * delta / 0.015).ceil() as usize
}

/// Whether the geometry seen in `test` is where it is in `reference`: every pixel
/// whose object differs is a silhouette pixel, and there are at most [`max_flips`].
fn geometry_unmoved(change: &IdChange) -> bool {
    change.off_silhouette == 0 && change.differing <= max_flips(change.silhouette)
}

/// T9b's FLIP bound cannot see a sphere moved by a fraction of a pixel (at 1e5 the
/// small sphere moved by a quarter pixel measures FLIP 0.0050, within the bound, beside
/// the legitimate translation's 0.0035). The id AOV can: under the scalings and the translation every object covers the same
/// pixels as in the reference (the scale-1 render; for the translation the quantised
/// scene moved back), up to [`max_flips`] silhouette pixels; and each object's
/// centroid stays within 0.05 pixel. Negative control: the far scene with its small
/// sphere moved by 0.25 pixel, or its big one by 0.8 pixel (before the translation's
/// rounding), fails.
#[test]
fn t9b_geometry_stays_where_it_is_under_scaling_and_translation() {
    let base = scene();
    let n = base.objects.len();
    let [reference, reference_a3] = ids(&base);
    assert!(reference.pixels() == reference_a3.pixels(), "a2 and a3 see the same objects");
    let check = |case: &str, reference: &Channel, id: &Channel| {
        let change = id_change(reference, id, n);
        eprintln!(
            "T9b id AOV, {case}: {change:?} (at most {} silhouette pixels may differ)",
            max_flips(change.silhouette)
        );
        assert!(geometry_unmoved(&change), "T9b {case}: the geometry moved: {change:?}");
        assert!(change.max_centroid_move <= 0.05, "T9b {case}: an object moved by {} pixel", change.max_centroid_move);
    };
    for s in [1e-3, 1e3] {
        for (stage, id) in ["a2", "a3"].iter().zip(ids(&scaled_scene(&base, s))) {
            check(&format!("scale {s:e}, {stage}"), &reference, &id);
        }
    }
    let offset = DVec3::splat(1e5);
    let far = translated_scene(&base, offset);
    let [back, _] = ids(&translated_scene(&far, -offset));
    for (stage, id) in ["a2", "a3"].iter().zip(ids(&far)) {
        check(&format!("translation 1e5, {stage}"), &back, &id);
    }
    // Negative control: the small far sphere moved by a quarter pixel (FLIP 0.0050,
    // within T9b's FLIP bound) and the big one by 0.8 pixel. A pixel is 0.0659 and
    // 0.0436 units wide at their distances.
    for (object, px, pixel_width) in [(3, 0.25, 0.0659), (2, 0.8, 0.0436)] {
        let mut moved = base.clone();
        let Shape::Sphere { center, .. } = &mut moved.objects[object].shape else { panic!("a sphere") };
        center.x += px * pixel_width;
        let [id, _] = ids(&translated_scene(&moved, offset));
        let change = id_change(&back, &id, n);
        eprintln!("T9b negative control, sphere {object} moved by {px} pixel: {change:?}");
        assert!(!geometry_unmoved(&change), "T9b: a sphere moved by {px} pixel should fail the id check");
    }
}
