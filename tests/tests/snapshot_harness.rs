//! The reference-image machinery itself: a difference is reported with numbers and
//! leaves the new image and a heat map beside the reference; a match leaves nothing.

use common::image::Image;
use common::math::Vec3;
use tests::diagnose;

#[test]
fn a_changed_image_writes_the_new_image_and_a_heat_map() {
    let dir = std::env::temp_dir().join(format!("rt-harness-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = dir.join("probe");
    let mut reference = Image::new(32, 32);
    for (i, p) in reference.pixels_mut().iter_mut().enumerate() {
        *p = Vec3::splat((i % 32) as f32 / 31.0);
    }
    reference.write_png(dir.join("probe.snap.png")).unwrap();

    // Identical: nothing to report, nothing written.
    assert_eq!(diagnose(&base, &reference), None);
    assert!(!dir.join("probe.failed.png").exists());

    // A 4×4 block gone black: reported with the numbers, files written.
    let mut changed = reference.clone();
    for y in 10..14 {
        for x in 20..24 {
            changed.set(x, y, Vec3::ZERO);
        }
    }
    let report = diagnose(&base, &changed).expect("a difference is reported");
    assert!(report.contains("FLIP") && report.contains("16 of 1024 pixels"), "{report}");
    let heat = common::image::read_image(dir.join("probe.heatmap.png")).unwrap();
    assert_eq!((heat.width(), heat.height()), (32, 32));
    let failed = common::image::read_image(dir.join("probe.failed.png")).unwrap();
    assert_eq!(failed.get(21, 11), Vec3::ZERO);

    // Fixed again: the leftovers are removed.
    assert_eq!(diagnose(&base, &reference), None);
    assert!(!dir.join("probe.failed.png").exists() && !dir.join("probe.heatmap.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
