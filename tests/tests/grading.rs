//! The grading tolerance: what a grader's `compare --grade` accepts and rejects.
//!
//! It must accept a render that differs by ±1 8-bit level everywhere (another
//! machine's rounding), and reject a camera shifted by one pixel and a scene with
//! one sphere missing. The measured numbers of each case are the calibration that
//! `Tolerance::GRADING`'s documentation and the README state; they are asserted to
//! the digits printed there, so that the two cannot drift apart. (`compare
//! --grade`'s verdict line and exit code are tested in `a1-casting/tests/cli.rs`.)

use common::camera::Camera;
use common::color::linear_to_srgb;
use common::compare::{Comparison, Tolerance, compare};
use common::image::Image;
use common::scene::{self, Scene};
use tests::render_a1;

fn reference_scene() -> Scene {
    let mut scene = scene::default_scene(&mut Vec::new()).unwrap();
    scene.settings.width = 128;
    scene.settings.height = 96;
    scene
}

/// Every channel moved by −1, 0 or +1 level (a fixed hash decides which).
fn with_one_level_noise(image: &Image) -> Image {
    let mut bytes = image.to_srgb8();
    for (i, b) in bytes.iter_mut().enumerate() {
        let h = (i as u32).wrapping_mul(2_654_435_761) >> 30; // 0..=3
        *b = match h {
            0 => b.saturating_sub(1),
            1 => b.saturating_add(1),
            _ => *b,
        };
    }
    Image::from_srgb8(image.width(), image.height(), &bytes)
}

/// Asserts the calibration table's numbers for one case (README, "Reference images
/// and grading", and the documentation of `Tolerance::GRADING`): mean FLIP to the 3
/// decimals and the share of pixels off by more than one level to the 0.1 % printed
/// there. If a renderer change moves them, the documentation must move with them.
fn assert_calibration(case: &str, c: &Comparison, flip: f32, percent_over: f32) {
    let measured = 100.0 * c.fraction_over_one_level();
    assert!(
        (c.flip_mean - flip).abs() <= 0.0005 && (measured - percent_over).abs() <= 0.05,
        "{case}: the documented calibration is FLIP {flip:.3}, {percent_over:.1} %; measured FLIP {:.4}, {measured:.2} %",
        c.flip_mean
    );
}

#[test]
fn grading_accepts_one_level_noise() {
    let reference = render_a1(&reference_scene());
    let noisy = with_one_level_noise(&reference);
    let c = compare(&reference, &noisy).unwrap();
    eprintln!("±1 noise: {c}");
    assert!(c.pixels_differing > c.pixel_count() / 2, "the noise touches most pixels");
    assert_eq!(c.max_difference, 1);
    assert!(Tolerance::GRADING.accepts(&c), "{c}");
    assert_calibration("±1 noise", &c, 0.010, 0.0);
}

/// The common student encoding `(srgb * 255.0) as u8`, which truncates instead of
/// rounding: every channel is 0 or 1 level *below* the reference, never above, so
/// no pixel is off by more than one level, but the whole image is a little darker.
///
/// **Today this FAILS grading** (on FLIP alone: mean FLIP above 0.02 while 0 % of
/// the pixels are off by more than a level). Whether it should pass is for the
/// course kit's grading calibration to decide (issue 16); this test pins today's
/// behaviour so that the decision is a visible change, not a silent one.
#[test]
fn grading_of_truncated_8_bit_output_is_pinned() {
    let reference = render_a1(&reference_scene());
    let truncated_bytes: Vec<u8> = reference
        .pixels()
        .iter()
        .flat_map(|p| p.to_array())
        .map(|c| (linear_to_srgb(c.clamp(0.0, 1.0)) * 255.0) as u8)
        .collect();
    let truncated = Image::from_srgb8(reference.width(), reference.height(), &truncated_bytes);
    let rounded = reference.to_srgb8();
    assert!(truncated_bytes.iter().zip(&rounded).all(|(t, r)| *t == *r || *t + 1 == *r), "one-sided, one level");
    let c = compare(&reference, &truncated).unwrap();
    eprintln!("truncation (x·255 as u8): {c}");
    assert!(c.pixels_differing > c.pixel_count() / 4, "truncation moves many pixels: {c}");
    assert_eq!((c.max_difference, c.pixels_over_one_level), (1, 0), "{c}");
    assert!(!Tolerance::GRADING.accepts(&c), "today truncation fails grading (see the comment): {c}");
}

#[test]
fn grading_rejects_a_one_pixel_camera_shift() {
    let scene = reference_scene();
    let reference = render_a1(&scene);
    // Turn the camera so the view direction passes through the next pixel column.
    let cam = Camera::new(scene.camera, scene.settings.width, scene.settings.height).unwrap();
    let mut shifted = scene.clone();
    shifted.camera.view = cam.ray(64.5, 47.5).dir;
    let c = compare(&reference, &render_a1(&shifted)).unwrap();
    eprintln!("one-pixel shift: {c}");
    assert!(!Tolerance::GRADING.accepts(&c), "{c}");
    // Rejected on both counts, as documented.
    assert!(c.flip_mean > Tolerance::GRADING.max_flip_mean, "{c}");
    assert!(c.fraction_over_one_level() > Tolerance::GRADING.max_fraction_over_one_level, "{c}");
    assert_calibration("one-pixel camera turn", &c, 0.071, 2.6);
}

#[test]
fn grading_rejects_a_missing_sphere() {
    let scene = reference_scene();
    let reference = render_a1(&scene);
    let mut missing = scene.clone();
    let before = missing.objects.len();
    missing.objects.retain(|o| o.name.as_deref() != Some("blue ball"));
    assert_eq!(missing.objects.len(), before - 1);
    let c = compare(&reference, &render_a1(&missing)).unwrap();
    eprintln!("missing sphere: {c}");
    assert!(!Tolerance::GRADING.accepts(&c), "{c}");
    assert!(c.flip_mean > Tolerance::GRADING.max_flip_mean, "{c}");
    assert!(c.fraction_over_one_level() > Tolerance::GRADING.max_fraction_over_one_level, "{c}");
    assert_calibration("missing sphere", &c, 0.038, 2.8);
}
