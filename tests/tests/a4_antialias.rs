//! a4-antialias: samplers, filters and the course's adaptive supersampling in the
//! render loop — exact ray counts, no point traced twice, a3's image as the
//! one-sample case, and reference images.

use std::collections::HashSet;
use std::sync::Mutex;

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use common::aov::AovSet;
use common::color::Rgb;
use common::render::{ImageSampler, RenderOptions};
use common::scene::{self, Scene};
use common::stats::RayStats;
use indicatif::ProgressBar;
use tests::{assert_image_snapshot, load_at, project_scene, shared_scenes};

fn a4(scene: &Scene, sampling: Sampling, opts: &RenderOptions) -> common::render::RenderOutput {
    let accel = a3_accel::AccelOptions::default();
    let out = a4_antialias::render(scene, 1, &accel, &sampling, opts).unwrap().output;
    assert_eq!(out.stats.non_finite_samples, 0);
    out
}

fn default_scene(w: u32, h: u32) -> Scene {
    let mut s = scene::default_scene(&mut Vec::new()).unwrap();
    s.settings.width = w;
    s.settings.height = h;
    s
}

fn uniform(kind: SamplerKind, spp: u32, filter: FilterKind) -> Sampling {
    Sampling::Uniform(Supersampler { kind, spp, filter: Filter::new(filter) })
}

fn bits(image: &common::image::Image) -> Vec<u32> {
    image.pixels().iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect()
}

#[test]
fn one_centre_sample_with_the_box_filter_is_a3s_image() {
    let scene = default_scene(96, 72);
    let a3 = a3_accel::render(&scene, 1, &a3_accel::AccelOptions::default(), &RenderOptions::default()).unwrap().output;
    let ours = a4(&scene, Sampling::default(), &RenderOptions::default());
    assert_eq!(bits(&ours.image), bits(&a3.image));
    assert_eq!(ours.stats.rays_primary, 96 * 72);
}

/// Records every image-plane point traced, and gives each a colour that depends
/// only on the point (a hash), so every corner differs from every other.
struct Recorder {
    points: Mutex<Vec<(u32, u32)>>,
}

impl Recorder {
    fn trace(&self, x: f32, y: f32, stats: &mut RayStats, noisy: bool) -> Rgb {
        stats.rays_primary += 1;
        self.points.lock().unwrap().push((x.to_bits(), y.to_bits()));
        if noisy {
            let h = a4_antialias::hash::hash_all(&[x.to_bits(), y.to_bits()]);
            Rgb::splat(a4_antialias::hash::unit_float(h))
        } else {
            Rgb::splat(0.5)
        }
    }
}

fn sample_adaptive(w: u32, h: u32, adaptive: Adaptive, noisy: bool) -> (Vec<(u32, u32)>, common::render::SampledImage) {
    let rec = Recorder { points: Mutex::new(Vec::new()) };
    let trace = |x: f32, y: f32, s: &mut RayStats| rec.trace(x, y, s, noisy);
    let out = adaptive.render_image(w, h, &trace, &ProgressBar::hidden());
    (rec.points.into_inner().unwrap(), out)
}

/// No image-plane point is traced twice: exact counts when nothing splits, when
/// everything splits, and in between.
#[test]
fn adaptive_traces_no_point_twice() {
    let (w, h) = (13u32, 7u32);
    // A flat image: only the (W+1)(H+1) corners.
    let (points, out) = sample_adaptive(w, h, Adaptive { tolerance: 0.05, max_level: 2 }, false);
    assert_eq!(points.len(), ((w + 1) * (h + 1)) as usize);
    assert_eq!(out.stats.rays_primary, points.len() as u64);
    // Noise everywhere: every square splits twice, the full (4W+1)(4H+1) grid, each once.
    for level in 0..=3u32 {
        let (points, out) = sample_adaptive(w, h, Adaptive { tolerance: 0.0, max_level: level }, true);
        let n = 1 << level;
        assert_eq!(points.len(), ((n * w + 1) * (n * h + 1)) as usize, "level {level}");
        let distinct: HashSet<_> = points.iter().collect();
        assert_eq!(distinct.len(), points.len(), "a point was traced twice at level {level}");
        assert_eq!(out.stats.rays_primary, points.len() as u64);
        let density: f32 = out.rays_per_pixel.pixels().iter().sum();
        assert_eq!(density as usize, points.len(), "density sums to the ray count");
    }
}

/// On a real scene: no point twice, the density AOV sums to the ray count, and a
/// smaller tolerance never traces fewer rays.
#[test]
fn adaptive_on_a_scene_counts_exactly_and_monotonically() {
    let scene = default_scene(64, 48);
    let mut last = 0;
    for tolerance in [1.0f32, 0.2, 0.1, 0.05, 0.02, 0.01, 0.0] {
        let opts = RenderOptions { aovs: AovSet { density: true, ..Default::default() }, ..Default::default() };
        let out = a4(&scene, Sampling::Adaptive(Adaptive { tolerance, max_level: 2 }), &opts);
        let rays = out.stats.rays_primary;
        let density: f32 = out.aovs.density.as_ref().unwrap().pixels().iter().sum();
        assert_eq!(density as u64, rays, "density = rays at tolerance {tolerance}");
        assert!(rays >= last, "tolerance {tolerance}: {rays} rays < {last}");
        assert!((65 * 49..=257 * 193).contains(&rays), "{rays}");
        last = rays;
    }
    assert!(last > 65 * 49 * 2, "tolerance 0 splits the edges at least");
}

#[test]
fn density_of_uniform_sampling_is_the_sample_count() {
    let scene = default_scene(24, 16);
    let opts = RenderOptions { aovs: AovSet { density: true, ..Default::default() }, ..Default::default() };
    let out = a4(&scene, uniform(SamplerKind::Jittered, 9, FilterKind::Box), &opts);
    assert!(out.aovs.density.unwrap().pixels().iter().all(|&n| n == 9.0));
    assert_eq!(out.stats.rays_primary, 24 * 16 * 9);
}

/// Filter weights are normalised: a constant colour comes back unchanged from every
/// sampler and filter (Mitchell's negative lobes included).
#[test]
fn filters_are_normalised() {
    for kind in SamplerKind::ALL {
        for filter in [FilterKind::Box, FilterKind::Tent, FilterKind::Gaussian, FilterKind::Mitchell] {
            let s = Supersampler { kind, spp: 16, filter: Filter::new(filter) };
            let trace = |_: f32, _: f32, _: &mut RayStats| Rgb::new(0.25, 0.5, 0.75);
            let out = s.render_image(5, 4, &trace, &ProgressBar::hidden());
            for p in out.image.pixels() {
                assert!((*p - Rgb::new(0.25, 0.5, 0.75)).abs().max_element() < 1e-6, "{kind:?} {filter:?}: {p:?}");
            }
        }
    }
}

#[test]
fn supersampled_images_are_the_same_for_any_thread_count() {
    let scene = default_scene(48, 36);
    for sampling in [
        uniform(SamplerKind::Sobol, 8, FilterKind::Mitchell),
        Sampling::Adaptive(Adaptive { tolerance: 0.02, max_level: 2 }),
    ] {
        let one = a4(&scene, sampling, &RenderOptions { threads: Some(1), ..Default::default() });
        let two = a4(&scene, sampling, &RenderOptions { threads: Some(2), ..Default::default() });
        assert_eq!(bits(&one.image), bits(&two.image), "{sampling:?}");
        assert_eq!(one.stats, two.stats);
    }
}

/// The course's three images of the assignment-4 scene: no anti-aliasing, 2×2
/// uniform supersampling, and adaptive with two levels.
#[test]
fn assignment_4_reference_images() {
    if shared_scenes("assignment_4_reference_images").is_none() {
        return;
    }
    let scene = load_at(&project_scene("a4-course.toml"), 128, 128);
    let opts = RenderOptions::default();
    let none = a4(&scene, Sampling::default(), &opts);
    let uniform_2x2 = a4(&scene, uniform(SamplerKind::Regular, 4, FilterKind::Box), &opts);
    let adaptive = a4(&scene, Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 }), &opts);
    eprintln!(
        "primary rays: none {}, uniform 2×2 {}, adaptive {}",
        none.stats.rays_primary, uniform_2x2.stats.rays_primary, adaptive.stats.rays_primary
    );
    // The course expects adaptive to cost about what uniform 2×2 costs.
    assert!(adaptive.stats.rays_primary < uniform_2x2.stats.rays_primary);
    assert_image_snapshot!("a4_course_none_128", none.image);
    assert_image_snapshot!("a4_course_uniform2x2_128", uniform_2x2.image);
    assert_image_snapshot!("a4_course_adaptive_128", adaptive.image);
}
