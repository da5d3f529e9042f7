//! The reference-image machinery itself: a difference is reported with numbers and
//! leaves the new image and a heat map beside the reference; a match leaves nothing.

use common::image::{Image, encode_png};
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

/// A binary PNG snapshot of `image` as insta reads one from disk: the `.snap`
/// metadata and the `.snap.png` beside it.
fn snapshot(dir: &std::path::Path, name: &str, png: Option<Vec<u8>>) -> insta::Snapshot {
    let meta = dir.join(format!("{name}.snap"));
    let header =
        "---\nsource: tests/tests/snapshot_harness.rs\nexpression: bytes\nextension: png\nsnapshot_kind: binary\n---\n";
    std::fs::write(&meta, header).unwrap();
    if let Some(png) = png {
        std::fs::write(dir.join(format!("{name}.snap.png")), png).unwrap();
    }
    insta::Snapshot::from_file(&meta).unwrap()
}

/// An image given by its 8-bit sRGB values (so that each change below is exactly
/// the number of levels it says): a gradient over most of the range.
fn srgb8_image(bytes: &[u8]) -> Image {
    Image::from_srgb8(16, 16, bytes)
}

/// The gate every snapshot test goes through, [`tests::ImageComparator`]: it
/// accepts a render whose pixels are each within one 8-bit level of the pinned
/// one (one pixel, or every channel of every pixel) and rejects a single channel of
/// a single pixel off by two, another size, a missing image and bytes that are not
/// a PNG. A comparator that always (or never) accepts fails here.
#[test]
fn the_snapshot_gate_rejects_two_levels_on_one_pixel_and_accepts_one() {
    use insta::Comparator;
    let dir = std::env::temp_dir().join(format!("rt-gate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base: Vec<u8> = (0..16 * 16 * 3).map(|i| (20 + (i * 7) % 215) as u8).collect();
    let reference = snapshot(&dir, "reference", Some(encode_png(&srgb8_image(&base))));
    let gate = tests::ImageComparator;
    let with = |name: &str, change: &dyn Fn(&mut Vec<u8>)| {
        let mut bytes = base.clone();
        change(&mut bytes);
        gate.matches(&reference, &snapshot(&dir, name, Some(encode_png(&srgb8_image(&bytes)))))
    };
    // The PNG round trip keeps every level: the image matches itself, and one level
    // is one level (not rounded away or doubled).
    assert!(with("same", &|_| {}), "an image matches itself");
    assert!(with("one-up", &|b| b[3 * 37 + 1] += 1), "one level on one pixel is accepted");
    assert!(with("one-down", &|b| b[3 * 200] -= 1), "one level down on one pixel is accepted");
    assert!(
        with("one-everywhere", &|b| b
            .iter_mut()
            .enumerate()
            .for_each(|(i, v)| *v = if i % 2 == 0 { *v + 1 } else { *v - 1 })),
        "every channel off by one level is accepted"
    );
    assert!(!with("two-up", &|b| b[3 * 37 + 1] += 2), "two levels on one channel of one pixel are rejected");
    assert!(!with("two-down", &|b| b[3 * 255 + 2] -= 2), "two levels down on the last pixel are rejected");
    assert!(!with("big", &|b| b[0] = 255), "a large change is rejected");
    let other_size = snapshot(&dir, "other-size", Some(encode_png(&Image::from_srgb8(16, 8, &base[..16 * 8 * 3]))));
    assert!(!gate.matches(&reference, &other_size), "another size is rejected");
    assert!(!gate.matches(&reference, &snapshot(&dir, "absent", None)), "a missing image is rejected");
    let garbage = snapshot(&dir, "garbage", Some(b"not a png".to_vec()));
    assert!(!gate.matches(&reference, &garbage), "bytes that are not a PNG are rejected");
    std::fs::remove_dir_all(&dir).unwrap();
}
