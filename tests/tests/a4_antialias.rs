//! a4-antialias: samplers, filters and the course's adaptive supersampling in the
//! render loop — exact ray counts, no point traced twice, a3's image as the
//! one-sample case, and reference images.

use std::collections::{HashMap, HashSet};
use std::sync::Mutex;

use a4_antialias::Sampling;
use a4_antialias::adaptive::Adaptive;
use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use common::aov::AovSet;
use common::color::Rgb;
use common::math::Vec3;
use common::render::{CameraSample, ImageSampler, Integrator, Pipeline, PixelCenter, PixelSampler, RenderOptions};
use common::scene::{self, Scene};
use common::stats::RayStats;
use indicatif::ProgressBar;
use tests::{assert_image_snapshot, load_at, project_scene, shared_scenes};

fn a4(scene: &Scene, sampling: Sampling, opts: &RenderOptions) -> common::render::RenderOutput {
    let accel = a3_accel::AccelOptions::default();
    let out =
        a4_antialias::render(scene, &a4_antialias::Options { downsample: 1, accel, sampling }, opts).unwrap().output;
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
    Sampling::Uniform(Supersampler { kind, spp, filter: Filter::new(filter), lens: false })
}

fn bits(image: &common::image::Image) -> Vec<u32> {
    image.pixels().iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect()
}

/// The bits of an AOV channel that must be there.
fn channel_bits(c: &Option<common::image::Channel>) -> Vec<u32> {
    c.as_ref().unwrap().pixels().iter().map(|v| v.to_bits()).collect()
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
    fn trace(&self, s: CameraSample, stats: &mut RayStats, noisy: bool) -> Rgb {
        let (x, y) = (s.x, s.y);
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
    let trace = |c: CameraSample, s: &mut RayStats| rec.trace(c, s, noisy);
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
        let density: f32 = out.counts.expect("render_image counts").rays.pixels().iter().sum();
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
        let aovs = AovSet { density: true, cost: true, ..Default::default() };
        let opts = RenderOptions { aovs, ..Default::default() };
        let out = a4(&scene, Sampling::Adaptive(Adaptive { tolerance, max_level: 2 }), &opts);
        let rays = out.stats.rays_primary;
        let density: f32 = out.aovs.density.as_ref().unwrap().pixels().iter().sum();
        assert_eq!(density as u64, rays, "density = rays at tolerance {tolerance}");
        // The cost AOV gives every point's work to the pixel that owns the point.
        let cost: f64 = out.aovs.cost.as_ref().unwrap().pixels().iter().map(|&c| f64::from(c)).sum();
        assert_eq!(cost as u64, out.stats.work(), "cost = nodes + tests at tolerance {tolerance}");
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
            let s = Supersampler { kind, spp: 16, filter: Filter::new(filter), lens: false };
            let trace = |_: CameraSample, _: &mut RayStats| Rgb::new(0.25, 0.5, 0.75);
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
        assert_eq!((one.threads, two.threads), (1, 2), "the thread counts were used");
    }
}

/// The course's three images of the assignment-4 scene: no anti-aliasing, 2×2
/// uniform supersampling, and adaptive with two levels.
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn assignment_4_reference_images() {
    let _ = shared_scenes();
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

// ---------------------------------------------------------------------------
// The thin-lens camera.

/// Two flat white spheres on black, one at distance 3 (on the plane of focus when
/// the lens is on) and one at distance 8 (far behind it).
fn two_depths(lens: &str) -> Scene {
    let text = format!(
        "background = 0\nambient = 1\n[camera]\neye = [0, 0, 0]\ndirection = [0, 0, -1]\nfov = 40\n{lens}\n\
         [image]\nwidth = 64\nheight = 32\n\
         [materials.white]\ncolor = 1\nka = 1\nkd = 0\n\
         [[objects]]\nsphere = {{ center = [-0.6, 0, -3], radius = 0.35 }}\nmaterial = \"white\"\n\
         [[objects]]\nsphere = {{ center = [1.5, 0, -8], radius = 0.9 }}\nmaterial = \"white\"\n"
    );
    scene::toml_format::parse(&text, None, &mut Vec::new()).unwrap()
}

/// Pixels of row 16 in `columns` that are neither background nor sphere: the width
/// of the edges there (a sharp edge is one pixel or two).
fn edge_pixels(image: &common::image::Image, columns: std::ops::Range<u32>) -> usize {
    columns.filter(|&j| (0.02..0.98).contains(&image.get(j, 16).x)).count()
}

fn brightness(image: &common::image::Image, columns: std::ops::Range<u32>) -> f32 {
    (0..image.height()).flat_map(|k| columns.clone().map(move |j| (j, k))).map(|(j, k)| image.get(j, k).x).sum()
}

#[test]
fn zero_aperture_renders_the_pinhole_image_bit_for_bit() {
    let pinhole = default_scene(48, 36);
    let mut zero = pinhole.clone();
    zero.settings.lens = common::camera::ThinLens { aperture: 0.0, focus_distance: 2.0 };
    for sampling in [
        uniform(SamplerKind::Jittered, 4, FilterKind::Box),
        uniform(SamplerKind::Sobol, 8, FilterKind::Gaussian),
        Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 }),
    ] {
        let a = a4(&pinhole, sampling, &RenderOptions::default());
        let b = a4(&zero, sampling, &RenderOptions::default());
        assert_eq!(bits(&a.image), bits(&b.image), "{sampling:?}");
    }
}

/// The lens blurs the far sphere's edges by several pixels (its circle of confusion
/// is A·|z − f|/z = 0.4·5/8 = 0.25 units on the plane of focus, about 7 pixels) but
/// leaves the sphere on the plane of focus sharp, and blur moves light without
/// making or losing it.
#[test]
fn a_thin_lens_blurs_out_of_focus_edges_and_only_those() {
    let sampling = uniform(SamplerKind::Jittered, 64, FilterKind::Box);
    let sharp = a4(&two_depths(""), sampling, &RenderOptions::default()).image;
    let lens = a4(&two_depths("aperture = 0.4\nfocus_distance = 3"), sampling, &RenderOptions::default()).image;
    let (near, far) = (0..32, 32..64);
    eprintln!(
        "edge pixels: pinhole near {} far {}, lens near {} far {}",
        edge_pixels(&sharp, near.clone()),
        edge_pixels(&sharp, far.clone()),
        edge_pixels(&lens, near.clone()),
        edge_pixels(&lens, far.clone())
    );
    assert!(edge_pixels(&sharp, near.clone()) <= 4 && edge_pixels(&sharp, far.clone()) <= 4);
    assert!(edge_pixels(&lens, near.clone()) <= 4, "the sphere on the plane of focus stays sharp");
    assert!(edge_pixels(&lens, far.clone()) >= 8, "the far sphere's edges blur");
    let (b0, b1) = (brightness(&sharp, far.clone()), brightness(&lens, far));
    assert!((b0 - b1).abs() < 0.05 * b0, "blur keeps the light: {b0} vs {b1}");
}

#[test]
fn thin_lens_renders_are_the_same_for_any_thread_count() {
    let scene = two_depths("aperture = 0.4\nfocus_distance = 3");
    for sampling in [
        uniform(SamplerKind::Jittered, 16, FilterKind::Box),
        uniform(SamplerKind::MultiJittered, 8, FilterKind::Tent),
        Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 }),
    ] {
        let one = a4(&scene, sampling, &RenderOptions { threads: Some(1), ..Default::default() });
        let two = a4(&scene, sampling, &RenderOptions { threads: Some(2), ..Default::default() });
        assert_eq!(bits(&one.image), bits(&two.image), "{sampling:?}");
        assert_eq!(one.stats, two.stats);
        assert_eq!((one.threads, two.threads), (1, 2), "the thread counts were used");
    }
    // …and the lens changes the picture (the test above would pass for a pinhole too).
    let pinhole = a4(&two_depths(""), uniform(SamplerKind::Jittered, 16, FilterKind::Box), &RenderOptions::default());
    let lens = a4(&scene, uniform(SamplerKind::Jittered, 16, FilterKind::Box), &RenderOptions::default());
    assert_ne!(bits(&pinhole.image), bits(&lens.image));
}

/// The "done when" on the course scene, at the benchmark's resolution:
/// adaptive supersampling (the course's default two levels, tolerance 0.05) reaches
/// both the RMSE and the FLIP of 16-spp jittered sampling with at most a third of
/// its primary rays, measured against a 256-spp jittered reference. (The benchmark,
/// `cargo run --release -p a4-antialias --example error_vs_time`, measures the rest.)
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn adaptive_reaches_16_spp_jittered_with_a_third_of_its_rays() {
    let _ = shared_scenes();
    let scene = load_at(&project_scene("a4-course.toml"), 128, 128);
    let opts = RenderOptions::default();
    let reference = a4(&scene, uniform(SamplerKind::Jittered, 256, FilterKind::Box), &opts).image;
    let jittered = a4(&scene, uniform(SamplerKind::Jittered, 16, FilterKind::Box), &opts);
    let adaptive = a4(&scene, Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 }), &opts);
    let rmse = |image: &common::image::Image| {
        let sum: f64 =
            reference.pixels().iter().zip(image.pixels()).map(|(a, b)| (*a - *b).as_dvec3().length_squared()).sum();
        (sum / (3.0 * reference.pixels().len() as f64)).sqrt()
    };
    let flip = |image: &common::image::Image| common::compare::compare(&reference, image).unwrap().flip_mean;
    let (j, a) = (&jittered, &adaptive);
    eprintln!(
        "16-spp jittered: {} rays, RMSE {:.5}, FLIP {:.4}; adaptive 0.05: {} rays, RMSE {:.5}, FLIP {:.4}",
        j.stats.rays_primary,
        rmse(&j.image),
        flip(&j.image),
        a.stats.rays_primary,
        rmse(&a.image),
        flip(&a.image)
    );
    assert!(3 * a.stats.rays_primary <= j.stats.rays_primary, "adaptive must cost at most a third of the rays");
    assert!(rmse(&a.image) <= rmse(&j.image), "adaptive's RMSE must be at most jittered's");
    assert!(flip(&a.image) <= flip(&j.image), "adaptive's FLIP must be at most jittered's");
}

/// Depth, normal and id come from the render's own rays: with a centre sample among a
/// pixel's samples (regular 3×3) they are exactly a1's centre-ray AOVs; the image is the
/// same with and without them; adaptive supersampling's equally near corners give the
/// same AOVs for any thread count.
#[test]
fn primary_hit_aovs_come_from_the_render_pass() {
    let scene = default_scene(40, 30);
    let aovs = AovSet { depth: true, normal: true, id: true, ..Default::default() };
    let with = RenderOptions { aovs, ..Default::default() };
    let centre = a1_casting::render(&scene, &with).unwrap();
    let regular = a4(&scene, uniform(SamplerKind::Regular, 9, FilterKind::Box), &with);
    assert_eq!(channel_bits(&regular.aovs.depth), channel_bits(&centre.aovs.depth));
    assert_eq!(channel_bits(&regular.aovs.id), channel_bits(&centre.aovs.id));
    assert_eq!(bits(regular.aovs.normal.as_ref().unwrap()), bits(centre.aovs.normal.as_ref().unwrap()));
    let ids = regular.aovs.id.as_ref().unwrap().pixels();
    assert!(ids.contains(&-1.0) && ids.iter().any(|&i| i >= 0.0), "the view holds both hits and misses");
    assert_eq!(regular.stats.rays_primary, 40 * 30 * 9, "no extra ray for the AOVs");

    let adaptive = Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 });
    let without = a4(&scene, adaptive, &RenderOptions::default());
    let one = a4(&scene, adaptive, &RenderOptions { threads: Some(1), ..with.clone() });
    let two = a4(&scene, adaptive, &RenderOptions { threads: Some(2), ..with });
    assert_eq!(bits(&one.image), bits(&without.image));
    assert_eq!(one.stats.rays_primary, without.stats.rays_primary);
    assert_eq!(channel_bits(&one.aovs.depth), channel_bits(&two.aovs.depth));
    assert_eq!(channel_bits(&one.aovs.id), channel_bits(&two.aovs.id));
    assert_eq!(bits(one.aovs.normal.as_ref().unwrap()), bits(two.aovs.normal.as_ref().unwrap()));
}

/// A pixel sampler's depth, normal and id come from the sample nearest the pixel's
/// centre among those its own `sample_pixel` call traced (ranked in the frame loop,
/// without locks). Checked against the samples themselves — recorded by a wrapping
/// sampler, the nearest chosen here, its ray traced again — with the box filter and
/// with filters wider than a pixel (where a neighbour's sample can lie nearer a
/// pixel's centre than any of its own), on one thread and two.
#[test]
fn pixel_samplers_aovs_come_from_each_pixels_nearest_own_sample() {
    struct Recording {
        inner: Supersampler,
        samples: Mutex<HashMap<(u32, u32), Vec<CameraSample>>>,
    }
    impl PixelSampler for Recording {
        fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, mut trace: F) -> Rgb {
            let mut own = Vec::new();
            let c = self.inner.sample_pixel(j, k, |s| {
                own.push(s);
                trace(s)
            });
            self.samples.lock().unwrap().insert((j, k), own);
            c
        }
    }
    let scene = default_scene(40, 30);
    let scene = a2_shading::prepare(&scene, 1);
    let aovs = AovSet { depth: true, normal: true, id: true, ..Default::default() };
    // Nearest the centre, then by row, column and lens point.
    let rank = |j: u32, k: u32, s: &CameraSample| {
        let (dx, dy) = (s.x - j as f32, s.y - k as f32);
        [dx * dx + dy * dy, dy, dx, s.lens.y, s.lens.x]
    };
    let by_rank = |a: &[f32; 5], b: &[f32; 5]| a.iter().zip(b).map(|(p, q)| p.total_cmp(q)).find(|o| o.is_ne());
    for filter in [FilterKind::Box, FilterKind::Tent, FilterKind::Mitchell] {
        let inner = Supersampler { kind: SamplerKind::Jittered, spp: 16, filter: Filter::new(filter), lens: false };
        let sampler = Recording { inner, samples: Mutex::new(HashMap::new()) };
        let pipeline = a3_accel::pipeline(&scene, &a3_accel::BvhOptions::default()).unwrap().with_sampler(sampler);
        let one = pipeline.render(&RenderOptions { aovs, threads: Some(1), ..Default::default() }).unwrap();
        let samples = pipeline.sampler.samples.lock().unwrap().clone();
        let (depth, id, normal) =
            (one.aovs.depth.as_ref().unwrap(), one.aovs.id.as_ref().unwrap(), one.aovs.normal.as_ref().unwrap());
        let mut nearer_from_a_neighbour = 0;
        for ((j, k), own) in &samples {
            let key = |s: &CameraSample| rank(*j, *k, s);
            let nearest = own.iter().min_by(|a, b| by_rank(&key(a), &key(b)).unwrap_or(std::cmp::Ordering::Equal));
            let nearest = *nearest.expect("every pixel traces a sample");
            let hit = pipeline.world.intersect(&pipeline.camera.sample_ray(nearest), &mut RayStats::default());
            let (t, n, object) =
                hit.map_or((f32::INFINITY, Vec3::ZERO, -1.0), |h| (h.t, h.geometric_normal, h.object as f32));
            let i = (*k * 40 + *j) as usize;
            assert_eq!(depth.pixels()[i].to_bits(), t.to_bits(), "{filter:?}: depth of pixel ({j}, {k})");
            assert_eq!(id.pixels()[i], object, "{filter:?}: id of pixel ({j}, {k})");
            assert_eq!(normal.pixels()[i].to_array().map(f32::to_bits), n.to_array().map(f32::to_bits));
            // The samples of the pixels around (j, k): a filter's radius is at most 2.
            let around = (-2..=2i32).flat_map(|dy| (-2..=2i32).map(move |dx| (dx, dy)));
            let neighbours = around
                .filter(|&d| d != (0, 0))
                .filter_map(|(dx, dy)| samples.get(&(j.wrapping_add_signed(dx), k.wrapping_add_signed(dy))))
                .flatten();
            nearer_from_a_neighbour += usize::from(
                neighbours.into_iter().any(|s| by_rank(&key(s), &key(&nearest)).is_some_and(|o| o.is_lt())),
            );
        }
        assert_eq!(samples.len(), 40 * 30);
        assert_eq!(
            nearer_from_a_neighbour > 0,
            filter != FilterKind::Box,
            "{filter:?}: {nearer_from_a_neighbour} pixels"
        );
        let two = pipeline.render(&RenderOptions { aovs, threads: Some(2), ..Default::default() }).unwrap();
        assert_eq!(bits(&two.image), bits(&one.image));
        assert_eq!(bits(two.aovs.normal.as_ref().unwrap()), bits(normal));
        assert_eq!(two.aovs.id.as_ref().unwrap().pixels(), id.pixels());
        assert_eq!(channel_bits(&two.aovs.depth), channel_bits(&one.aovs.depth));
        assert!(id.pixels().contains(&-1.0) && id.pixels().iter().any(|&i| i >= 0.0), "hits and misses");
    }
}

/// Whatever a render records (primary hits or not, per-pixel counts or not, each
/// only when asked for), it makes the same image, statistics and AOVs, for a pixel
/// sampler and for the adaptive one.
#[test]
fn what_a_render_records_does_not_change_it() {
    let scene = default_scene(40, 30);
    let tent = uniform(SamplerKind::Jittered, 4, FilterKind::Tent);
    let adaptive = Sampling::Adaptive(Adaptive { tolerance: 0.05, max_level: 2 });
    for sampling in [tent, adaptive] {
        let sets = ["", "depth", "normal", "id", "density,tree", "cost", "depth,normal,id,density,cost,tree"];
        let outs: Vec<_> = sets
            .iter()
            .map(|set| a4(&scene, sampling, &RenderOptions { aovs: AovSet::parse(set).unwrap(), ..Default::default() }))
            .collect();
        let all = &outs[sets.len() - 1].aovs;
        for (set, out) in sets.iter().zip(&outs) {
            assert_eq!(bits(&out.image), bits(&outs[0].image), "{sampling:?} with `{set}`");
            assert_eq!(out.stats, outs[0].stats, "{sampling:?} with `{set}`");
            let same = |a: &Option<common::image::Channel>, b: &Option<common::image::Channel>| {
                a.as_ref().is_none_or(|a| a.pixels() == b.as_ref().unwrap().pixels())
            };
            let channels =
                |a: &common::aov::AovBuffers| [&a.depth, &a.id, &a.density, &a.cost, &a.tree].map(Clone::clone);
            for (c, all) in channels(&out.aovs).iter().zip(&channels(all)) {
                assert!(same(c, all), "{sampling:?} with `{set}`");
            }
            if let Some(normal) = &out.aovs.normal {
                assert_eq!(bits(normal), bits(all.normal.as_ref().unwrap()));
            }
            let present = [&out.aovs.depth, &out.aovs.id, &out.aovs.density, &out.aovs.cost, &out.aovs.tree];
            let present = present.map(Option::is_some);
            let asked = ["depth", "id", "density", "cost", "tree"].map(|name| set.contains(name));
            assert_eq!(present, asked, "{sampling:?} with `{set}`");
            assert_eq!(out.aovs.normal.is_some(), set.contains("normal"));
        }
        let density: f32 = all.density.as_ref().unwrap().pixels().iter().sum();
        assert_eq!(density as u64, outs[0].stats.rays_primary);
    }
}

/// The adaptive grid is counted before it is allocated: at level 4 a 200×200 image has
/// (3201)² points of 22 bytes (225 MB), refused under a 100 MB cap and rendered
/// under a cap it fits.
#[test]
fn the_adaptive_grid_counts_against_the_memory_limit() {
    let scene = default_scene(200, 200);
    let adaptive = Sampling::Adaptive(Adaptive { tolerance: 1.0, max_level: 4 });
    let options = a4_antialias::Options { downsample: 1, accel: a3_accel::AccelOptions::default(), sampling: adaptive };
    let capped = |bytes: u64| RenderOptions { max_memory: Some(bytes), ..Default::default() };
    let err = a4_antialias::render(&scene, &options, &capped(100_000_000)).err().expect("refused");
    assert!(err.contains("200×200 needs 225 MB for the adaptive grid"), "{err}");
    assert!(a4_antialias::render(&scene, &options, &capped(300_000_000)).is_ok());
    // The AOV recorder of the shared corners (36 bytes a pixel) counts too: at level 0 a
    // 400×400 render needs 10 MB, 16 MB with the depth AOV.
    let scene = default_scene(400, 400);
    let level_0 = Sampling::Adaptive(Adaptive { tolerance: 1.0, max_level: 0 });
    let options = a4_antialias::Options { sampling: level_0, ..options };
    assert!(a4_antialias::render(&scene, &options, &capped(14_000_000)).is_ok());
    let depth = RenderOptions { aovs: AovSet::parse("depth").unwrap(), ..capped(14_000_000) };
    let err = a4_antialias::render(&scene, &options, &depth).err().expect("refused");
    assert!(err.contains("for the AOV recorder (16 MB in all)"), "{err}");
}

/// The frame loop traces pixel centres a batch at a time (`PixelSampler::PIXEL_CENTRES`,
/// `SampleTracer::trace_centres`: `CENTRE_BATCH` rays made first, four at a time by
/// `Camera::centre_rays4`, then traced; a3's Phong shades them four at a time,
/// `Integrator::shade4`). Against the same centre samples asked for one pixel at a
/// time, through `sample_pixel`: the same image, statistics and AOVs (counts of the
/// glass's secondary rays included), bit for bit, for every remainder of the width by
/// 4, for rows of one batch, of more than one and of a part of one, for regions that
/// start inside a group of four, and with a thin lens (whose centre rays are traced
/// one by one); with a5–a6's Whitted integrator and with a3's Phong.
#[test]
fn centre_pixels_traced_a_batch_at_a_time_are_traced_one_at_a_time() {
    struct OneByOne;
    impl PixelSampler for OneByOne {
        fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, mut trace: F) -> Rgb {
            trace(CameraSample::at(j as f32, k as f32))
        }
    }
    fn compare<'s, I: Integrator<a3_accel::Bvh<'s>>>(
        case: &str,
        centres: Pipeline<'s, a3_accel::Bvh<'s>, PixelCenter, I>,
        opts: &RenderOptions,
        secondary: bool,
    ) {
        let bits = |image: &common::image::Image| -> Vec<u32> {
            image.pixels().iter().flat_map(|p| p.to_array().map(f32::to_bits)).collect()
        };
        let channel = |c: &Option<common::image::Channel>| -> Vec<u32> {
            c.as_ref().expect("asked for").pixels().iter().map(|v| v.to_bits()).collect()
        };
        let four = centres.render(opts).unwrap();
        let one = centres.with_sampler(OneByOne).render(opts).unwrap();
        assert_eq!(bits(&four.image), bits(&one.image), "{case}: image");
        assert_eq!(four.stats, one.stats, "{case}: statistics");
        assert_eq!(four.stats.secondary() > 0, secondary, "{case}: the glass spawns rays in Whitted only");
        for (a, b) in [
            (&four.aovs.depth, &one.aovs.depth),
            (&four.aovs.id, &one.aovs.id),
            (&four.aovs.density, &one.aovs.density),
            (&four.aovs.cost, &one.aovs.cost),
            (&four.aovs.tree, &one.aovs.tree),
        ] {
            assert_eq!(channel(a), channel(b), "{case}: an AOV");
        }
        assert_eq!(bits(four.aovs.normal.as_ref().unwrap()), bits(one.aovs.normal.as_ref().unwrap()), "{case}");
    }
    let aovs = AovSet::parse("depth,normal,id,density,cost,tree").unwrap();
    let lens = common::camera::ThinLens { aperture: 0.05, focus_distance: 3.0 };
    let batch = common::render::CENTRE_BATCH as u32;
    let rows = [(8, None), (9, None), (10, None), (11, None), (23, Some((3, 2, 18, 7)))];
    let batches = [(batch, None), (2 * batch + 5, None), (2 * batch + 7, Some((batch - 3, 1, 2 * batch + 6, 8)))];
    for (w, region) in rows.into_iter().chain(batches) {
        let scene = load_at(&project_scene("a6-course.toml"), w, 9);
        let scene = a2_shading::prepare(&scene, 1);
        let scene = &scene;
        let region = region.map(|(x0, y0, x1, y1)| common::render::Region { x0, y0, x1, y1 });
        for thin_lens in [false, true] {
            let phong = a3_accel::pipeline(scene, &a3_accel::BvhOptions::default()).unwrap();
            let phong = phong.with_lens(if thin_lens { lens } else { common::camera::ThinLens::PINHOLE }).unwrap();
            let tree = a5_shadows_reflect::ray_tree::RayTree::of(scene);
            let optics = a6_refract::glass::Glass::new(scene);
            let whitted = a3_accel::pipeline(scene, &a3_accel::BvhOptions::default()).unwrap();
            let whitted = whitted.with_integrator(a5_shadows_reflect::whitted::Whitted { tree, optics });
            let whitted = whitted.with_lens(if thin_lens { lens } else { common::camera::ThinLens::PINHOLE }).unwrap();
            let opts = RenderOptions { aovs, region, threads: Some(1), ..Default::default() };
            let case = format!("width {w}, region {region:?}, thin lens {thin_lens}");
            compare(&format!("{case}, Whitted"), whitted, &opts, true);
            compare(&format!("{case}, Phong"), phong, &opts, false);
        }
    }
}
