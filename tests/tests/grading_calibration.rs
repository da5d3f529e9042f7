//! Calibration of the stage-aware grading rules (`common::grade`): a corpus of
//! correct variants of the reference solution's renders (every sampler with its
//! own random numbers, 1/4/16 samples per pixel, adaptive tolerances, thread
//! counts, other rounding, 8-bit truncation) must all PASS, and a corpus of faulty
//! ones (a one-pixel camera shift, a mirrored image, a missing light, a doubled
//! Phong exponent, a wrong index of refraction, unshared adaptive corners) must all
//! FAIL. The table it prints is `docs/grading.md`'s.
//!
//! The converged rule is meant for 16 samples per pixel and more, and for adaptive
//! supersampling (the suites use it nowhere else, `common::cli::check_suite` sees to
//! that): at 1 and 4 samples per pixel a correct random sampler's noise is as large as
//! a doubled Phong exponent's bias, so there the test asks only that the gross faults
//! fail, and prints the rest.
//!
//! `cargo test --release -p tests --test grading_calibration -- --nocapture` prints it.

use common::camera::Camera;
use common::color::Rgb;
use common::grade::{self, GradingRule, Verdict};
use common::image::Image;
use common::math::{DVec3, Vec2};
use common::render::{CameraSample, PixelSampler, RenderOptions};
use common::scene::{self, Scene};

use a4_antialias::adaptive::{Adaptive, point_sample};
use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::hash::{hash_all, pixel_seed};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use a4_antialias::{Options, Sampling};
use tests::{load_at, project_scene, shared_scenes};

/// One image of the corpus.
struct Variant {
    name: String,
    correct: bool,
    image: Image,
    rays: u64,
}

fn variant(name: impl Into<String>, correct: bool, (image, rays): (Image, u64)) -> Variant {
    Variant { name: name.into(), correct, image, rays }
}

/// The scene's camera turned so that its centre ray passes through the next pixel column.
fn shifted(scene: &Scene) -> Scene {
    let (w, h) = (scene.settings.width, scene.settings.height);
    let cam = Camera::new(scene.camera, w, h).unwrap();
    let mut s = scene.clone();
    s.camera.view = cam.ray((w - 1) as f32 / 2.0 + 1.0, (h - 1) as f32 / 2.0).dir;
    s
}

fn without_first_light(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.lights.remove(0);
    s
}

fn doubled_exponent(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.materials.iter_mut().for_each(|m| m.shininess *= 2.0);
    s
}

/// Every transparent material's index of refraction 10 % too high.
fn wrong_ior(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    let mut changed = 0;
    for m in s.materials.iter_mut().filter(|m| m.kt.max_element() > 0.0) {
        m.ior *= 1.1;
        changed += 1;
    }
    assert!(changed > 0, "the scene has glass");
    s
}

fn mirrored(image: &Image) -> Image {
    let (w, h) = (image.width(), image.height());
    let mut out = Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            out.set(x, y, image.get(w - 1 - x, y));
        }
    }
    out
}

/// The 8-bit image a submission writes when it truncates (`(x * 255.0) as u8`) instead of rounding.
fn truncated(image: &Image) -> Image {
    let bytes: Vec<u8> = image
        .pixels()
        .iter()
        .flat_map(|c| c.to_array())
        .map(|v| (common::color::linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0) as u8)
        .collect();
    Image::from_srgb8(image.width(), image.height(), &bytes)
}

/// A student's supersampler: the same pattern with its own random numbers (another
/// hash of the pixel), box filter.
struct Reseeded {
    kind: SamplerKind,
    spp: u32,
}

impl PixelSampler for Reseeded {
    fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, mut trace: F) -> Rgb {
        let seed = hash_all(&[pixel_seed(j, k), 0x5EED_0001]);
        let mut sum = Rgb::ZERO;
        for i in 0..self.spp {
            let u = self.kind.sample(i, self.spp, seed);
            sum += trace(CameraSample::at(j as f32 + u.x - 0.5, k as f32 + u.y - 0.5));
        }
        sum / self.spp as f32
    }
}

/// The fault "unshared adaptive corners": each pixel runs the adaptive algorithm on
/// its own square, its corners pulled in by 1/64 pixel so that no point is shared
/// with a neighbour (every pixel traces at least four rays of its own).
struct UnsharedAdaptive {
    tolerance: f32,
    max_level: u32,
}

impl UnsharedAdaptive {
    const INSET: f32 = 1.0 / 64.0;

    fn square<F: FnMut(CameraSample) -> Rgb>(
        &self,
        x0: f32,
        y0: f32,
        side: f32,
        corners: [Rgb; 4],
        level: u32,
        trace: &mut F,
    ) -> Rgb {
        let clamp = |c: Rgb| c.clamp(Rgb::ZERO, Rgb::ONE);
        let differ = (0..4)
            .any(|i| (i + 1..4).any(|j| (clamp(corners[i]) - clamp(corners[j])).abs().max_element() > self.tolerance));
        if !differ || level == self.max_level {
            return (corners[0] + corners[1] + corners[2] + corners[3]) * 0.25;
        }
        let h = side / 2.0;
        let mut at = |x: f32, y: f32| trace(point_sample(x, y));
        let (top, left, right, bottom, centre) =
            (at(x0 + h, y0), at(x0, y0 + h), at(x0 + side, y0 + h), at(x0 + h, y0 + side), at(x0 + h, y0 + h));
        let [c00, c10, c01, c11] = corners;
        (self.square(x0, y0, h, [c00, top, left, centre], level + 1, trace)
            + self.square(x0 + h, y0, h, [top, c10, centre, right], level + 1, trace)
            + self.square(x0, y0 + h, h, [left, centre, c01, bottom], level + 1, trace)
            + self.square(x0 + h, y0 + h, h, [centre, right, bottom, c11], level + 1, trace))
            * 0.25
    }
}

impl PixelSampler for UnsharedAdaptive {
    fn sample_pixel<F: FnMut(CameraSample) -> Rgb>(&self, j: u32, k: u32, mut trace: F) -> Rgb {
        let (x0, y0) = (j as f32 - 0.5 + Self::INSET, k as f32 - 0.5 + Self::INSET);
        let side = 1.0 - 2.0 * Self::INSET;
        let mut at = |x: f32, y: f32| trace(point_sample(x, y));
        let corners = [at(x0, y0), at(x0 + side, y0), at(x0, y0 + side), at(x0 + side, y0 + side)];
        self.square(x0, y0, side, corners, 0, &mut trace)
    }
}

fn opts(threads: usize) -> RenderOptions {
    RenderOptions { threads: Some(threads), ..Default::default() }
}

/// a4's render of `scene` (image, primary rays).
fn a4(scene: &Scene, sampling: Sampling, threads: usize) -> (Image, u64) {
    let options = Options { sampling, ..Options::default() };
    let out = a4_antialias::render(scene, &options, &opts(threads)).unwrap().output;
    (out.image, out.stats.rays_primary)
}

/// a4's pipeline (a3's BVH, a2's Phong) with a sampler of this file's.
fn a4_with<S: common::render::ImageSampler>(scene: &Scene, sampler: S) -> (Image, u64) {
    let scene = a2_shading::prepare(scene, 1);
    let p = a3_accel::pipeline(&scene, &a3_accel::BvhOptions::default()).unwrap().with_sampler(sampler);
    let out = p.render(&opts(2)).unwrap();
    (out.image, out.stats.rays_primary)
}

fn a6(scene: &Scene, sampling: Sampling, threads: usize) -> (Image, u64) {
    let mut options = a5_shadows_reflect::Options::for_scene(scene);
    options.antialias.sampling = sampling;
    let out = a6_refract::render(scene, &options, &opts(threads)).unwrap().output;
    (out.image, out.stats.rays_primary)
}

fn uniform(kind: SamplerKind, spp: u32) -> Sampling {
    Sampling::Uniform(Supersampler { kind, spp, filter: Filter::new(FilterKind::Box), lens: false })
}

fn adaptive(tolerance: f32) -> Sampling {
    Sampling::Adaptive(Adaptive { tolerance, max_level: 2 })
}

const SAMPLERS: [SamplerKind; 7] = [
    SamplerKind::Regular,
    SamplerKind::Random,
    SamplerKind::Jittered,
    SamplerKind::NRooks,
    SamplerKind::MultiJittered,
    SamplerKind::Hammersley,
    SamplerKind::Sobol,
];

fn sampler_name(k: SamplerKind) -> &'static str {
    match k {
        SamplerKind::Regular => "regular",
        SamplerKind::Random => "random",
        SamplerKind::Jittered => "jittered",
        SamplerKind::NRooks => "n-rooks",
        SamplerKind::MultiJittered => "multi-jittered",
        SamplerKind::Hammersley => "hammersley",
        SamplerKind::Sobol => "sobol",
    }
}

/// Grades every variant of a group against `reference` under `rule` and returns
/// the table rows and the variants graded wrongly.
/// `in_range`: whether the rule is meant for this setting (every suite entry graded by
/// it is); outside, only the gross faults (mirrored, a missing light) must fail.
fn grade_group(
    group: &str,
    reference: &(Image, u64),
    rule: &GradingRule,
    converged: Option<&Image>,
    variants: &[Variant],
    in_range: bool,
) -> (Vec<String>, Vec<String>) {
    let (mut rows, mut wrong) = (Vec::new(), Vec::new());
    for v in variants {
        let g = grade::grade_image(&reference.0, &v.image, rule, converged, Some(v.rays)).unwrap();
        let c = g.comparison.unwrap();
        let (error, rays) = match rule {
            GradingRule::Converged(r) => (
                format!("{:.1} (limit {:.1})", g.error.unwrap(), r.max_error.unwrap()),
                format!("{:.2}×", v.rays as f64 / reference.1 as f64),
            ),
            GradingRule::Exact { .. } => ("–".into(), "–".into()),
        };
        rows.push(format!(
            "| {group} | {} | {} | {:.2} % | {} | {error} | {rays} | {} |",
            v.name,
            if v.correct { "correct" } else { "fault" },
            100.0 * c.fraction_over_one_level(),
            c.max_difference,
            g.verdict
        ));
        let gross = v.name == "mirrored image" || v.name == "a missing light";
        if (in_range || gross) && (g.verdict == Verdict::Pass) != v.correct {
            wrong.push(format!(
                "{group}: {} ({}) graded {}: {}",
                v.name,
                if v.correct { "correct" } else { "fault" },
                g.verdict,
                g.reason
            ));
        }
    }
    (rows, wrong)
}

fn converged_rule(reference: &(Image, u64), converged: &Image) -> GradingRule {
    let mut rule = GradingRule::converged("(calibration)");
    if let GradingRule::Converged(r) = &mut rule {
        r.set_reference("converged.exr".into(), grade::converged_error(&reference.0, converged).unwrap(), reference.1);
    }
    rule
}

/// The faults every group has, rendered by `render` at the group's settings.
fn common_faults(scene: &Scene, reference: &(Image, u64), render: &dyn Fn(&Scene) -> (Image, u64)) -> Vec<Variant> {
    vec![
        variant("one-pixel camera shift", false, render(&shifted(scene))),
        variant("mirrored image", false, (mirrored(&reference.0), reference.1)),
        variant("a missing light", false, render(&without_first_light(scene))),
        variant("doubled Phong exponent", false, render(&doubled_exponent(scene))),
    ]
}

const SIZE: u32 = 96;

#[test]
fn every_correct_variant_passes_and_every_fault_fails() {
    calibrate(Groups::ProjectScenes);
}

/// The same on the course's assignment-4 scene (its meshes are third-party).
#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn every_correct_variant_passes_and_every_fault_fails_on_the_a4_course() {
    let _ = shared_scenes();
    calibrate(Groups::A4Course);
}

/// Which groups of the table a test checks.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Groups {
    ProjectScenes,
    A4Course,
}

/// Grades every variant of `groups` and fails listing those graded wrongly; prints
/// the calibration table (docs/grading.md).
fn calibrate(groups: Groups) {
    let mut rows = vec![
        "| group | variant | kind | pixels > 1 level | max diff | worst 4×4 block vs converged (levels) | primary rays (× reference's) | verdict |".to_string(),
        "|---|---|---|---|---|---|---|---|".to_string(),
    ];
    let mut wrong = Vec::new();
    let mut add = |(r, w): (Vec<String>, Vec<String>)| {
        rows.extend(r);
        wrong.extend(w);
    };

    if groups == Groups::ProjectScenes {
        // Exact rule: a6 at one centre sample per pixel on the default scene (mirrors and
        // glass), without its two transformed objects (the stress suite's scaling takes none).
        let mut default = scene::default_scene(&mut Vec::new()).unwrap();
        (default.settings.width, default.settings.height) = (SIZE, SIZE * 3 / 4);
        default.objects.retain(|o| o.transform.is_none());
        let one = Sampling::default();
        let reference = a6(&default, one, 2);
        let mut variants = vec![
            variant("1 thread", true, a6(&default, one, 1)),
            variant("8-bit truncation", true, (truncated(&reference.0), reference.1)),
            variant(
                "scene scaled by 2⁻¹⁰ (same rounding)",
                true,
                a6(&tests::stress::scaled_scene(&default, 1.0 / 1024.0), one, 2),
            ),
            variant(
                "scene scaled by 1e3 (other rounding)",
                true,
                a6(&tests::stress::scaled_scene(&default, 1e3), one, 2),
            ),
            variant(
                "scene moved by 1e3 (other rounding)",
                true,
                a6(&tests::stress::translated_scene(&default, DVec3::splat(1e3)), one, 2),
            ),
        ];
        variants.extend(common_faults(&default, &reference, &|s| a6(s, one, 2)));
        variants.push(variant("wrong ior (+10 %)", false, a6(&wrong_ior(&default), one, 2)));
        add(grade_group("a6 default*, 1 centre ray (exact)", &reference, &GradingRule::exact(), None, &variants, true));

        // Converged rule: a6 adaptive on the default scene.
        let converged = a6(&default, uniform(SamplerKind::Jittered, 256), 2).0;
        let reference = a6(&default, adaptive(0.05), 2);
        let rule = converged_rule(&reference, &converged);
        let mut variants = vec![
            variant("1 thread", true, a6(&default, adaptive(0.05), 1)),
            variant("8-bit truncation", true, (truncated(&reference.0), reference.1)),
            variant("tolerance 0.02", true, a6(&default, adaptive(0.02), 2)),
            variant("tolerance 0.1", true, a6(&default, adaptive(0.1), 2)),
        ];
        variants.extend(common_faults(&default, &reference, &|s| a6(s, adaptive(0.05), 2)));
        variants.push(variant("wrong ior (+10 %)", false, a6(&wrong_ior(&default), adaptive(0.05), 2)));
        add(grade_group(
            "a6 default*, adaptive 0.05 (converged)",
            &reference,
            &rule,
            Some(&converged),
            &variants,
            true,
        ));
    }

    if groups == Groups::A4Course {
        let course = load_at(&project_scene("a4-course.toml"), SIZE, SIZE);
        let converged = a4(&course, uniform(SamplerKind::Jittered, 1024), 2).0;
        for spp in [1, 4, 16] {
            let settings = uniform(SamplerKind::Jittered, spp);
            let reference = a4(&course, settings, 2);
            let rule = converged_rule(&reference, &converged);
            let mut variants = vec![variant("1 thread", true, a4(&course, settings, 1))];
            variants.push(variant("8-bit truncation", true, (truncated(&reference.0), reference.1)));
            for kind in SAMPLERS {
                variants.push(variant(sampler_name(kind), true, a4(&course, uniform(kind, spp), 2)));
                if kind != SamplerKind::Regular {
                    variants.push(variant(
                        format!("{}, own random numbers", sampler_name(kind)),
                        true,
                        a4_with(&course, Reseeded { kind, spp }),
                    ));
                }
            }
            variants.extend(common_faults(&course, &reference, &|s| a4(s, settings, 2)));
            let group = if spp >= 16 {
                format!("a4 course, {spp} spp jittered (converged)")
            } else {
                format!("a4 course, {spp} spp jittered (converged, below the rule's range)")
            };
            add(grade_group(&group, &reference, &rule, Some(&converged), &variants, spp >= 16));
        }
        let reference = a4(&course, adaptive(0.05), 2);
        let rule = converged_rule(&reference, &converged);
        let mut variants = vec![
            variant("1 thread", true, a4(&course, adaptive(0.05), 1)),
            variant("8-bit truncation", true, (truncated(&reference.0), reference.1)),
        ];
        for tolerance in [0.02, 0.1] {
            variants.push(variant(format!("tolerance {tolerance}"), true, a4(&course, adaptive(tolerance), 2)));
        }
        variants.extend(common_faults(&course, &reference, &|s| a4(s, adaptive(0.05), 2)));
        variants.push(variant(
            "unshared adaptive corners",
            false,
            a4_with(&course, UnsharedAdaptive { tolerance: 0.05, max_level: 2 }),
        ));
        add(grade_group("a4 course, adaptive 0.05 (converged)", &reference, &rule, Some(&converged), &variants, true));
    }

    println!("{}", rows.join("\n"));
    assert!(wrong.is_empty(), "graded wrongly:\n{}", wrong.join("\n"));
}

/// The lens point helper the unshared sampler uses is the adaptive sampler's own.
#[test]
fn unshared_corners_trace_their_own_points() {
    let s = UnsharedAdaptive { tolerance: 0.05, max_level: 2 };
    let mut points = Vec::new();
    let _ = s.sample_pixel(3, 4, |c| {
        points.push(Vec2::new(c.x, c.y));
        Rgb::ZERO
    });
    assert_eq!(points.len(), 4, "flat: corners only");
    assert!(points.iter().all(|p| (p.x - 3.0).abs() < 0.5 && (p.y - 4.0).abs() < 0.5), "inside the pixel: {points:?}");
}
