//! The grading tolerance: what a grader's `compare --grade` accepts and rejects.
//!
//! It must accept a render that differs by ±1 8-bit level everywhere (another
//! machine's rounding), and reject a camera shifted by one pixel and a scene with
//! one sphere missing.

use common::camera::Camera;
use common::compare::{Tolerance, compare};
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

#[test]
fn grading_accepts_one_level_noise() {
    let reference = render_a1(&reference_scene());
    let noisy = with_one_level_noise(&reference);
    let c = compare(&reference, &noisy).unwrap();
    eprintln!("±1 noise: {c}");
    assert!(c.pixels_differing > 1000, "the noise touches most pixels");
    assert!(Tolerance::GRADING.accepts(&c), "{c}");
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
}
