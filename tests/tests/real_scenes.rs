//! Real scenes from elsewhere (../shared/scenes): Haines' SPD scenes in NFF, OBJ/MTL
//! models and the course's SMF meshes load and render; the SPD renders have the
//! composition and orientation of the published images.

use std::path::{Path, PathBuf};

use common::aov::AovSet;
use common::color::encode_srgb8;
use common::image::{Channel, read_image};
use common::render::RenderOptions;
use common::scene::{self, Scene};
use tests::{assert_image_snapshot, shared_scenes};

fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    v.sort();
    v
}

fn load(path: &Path, size: u32) -> Scene {
    let mut scene = scene::load(path, &mut Vec::new()).unwrap_or_else(|e| panic!("{e}"));
    scene.settings.width = size;
    scene.settings.height = size;
    scene
}

/// The hit mask (object id ≥ 0) of an a1 render.
fn hit_mask(scene: &Scene) -> Channel {
    let opts = RenderOptions { aovs: AovSet { id: true, ..Default::default() }, ..Default::default() };
    let out = a1_casting::render(scene, &opts).unwrap();
    assert_eq!(out.stats.non_finite_samples, 0);
    out.aovs.id.unwrap()
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn every_spd_scene_renders_in_a1_without_nan() {
    let shared = shared_scenes();
    let nffs = files(&shared.join("spd"), "nff");
    assert_eq!(nffs.len(), 53);
    for path in nffs {
        let scene = load(&path, 48);
        let out = a1_casting::render(&scene, &RenderOptions::default()).unwrap();
        assert_eq!(out.image.count_non_finite(), 0, "{}", path.display());
        assert_eq!(out.stats.non_finite_samples, 0, "{}", path.display());
        assert!(out.stats.hits_primary > 0, "{}: something is in view", path.display());
    }
}

/// The published images' background is the NFF `b` colour written as 8-bit values;
/// everything else is geometry. Masks are compared at 64×64 (an 8×8 block of the
/// 512×512 reference is geometry when most of it is).
fn reference_mask(path: &Path, background: [u8; 3]) -> Vec<bool> {
    let image = read_image(path).unwrap();
    assert_eq!((image.width(), image.height()), (512, 512));
    let is_geometry = |x: u32, y: u32| {
        let c = image.get(x, y).to_array().map(encode_srgb8);
        c.iter().zip(background).any(|(&a, b)| a.abs_diff(b) > 12)
    };
    (0..SIZE * SIZE)
        .map(|i| {
            let (bx, by) = (i % SIZE * 8, i / SIZE * 8);
            let n = (0..64).filter(|k| is_geometry(bx + k % 8, by + k / 8)).count();
            n >= 32
        })
        .collect()
}

fn agreement(a: &[bool], b: &[bool]) -> f64 {
    a.iter().zip(b).filter(|(x, y)| x == y).count() as f64 / a.len() as f64
}

/// Pearson correlation of two equally long series.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

/// The size the SPD scenes are compared at.
const SIZE: u32 = 64;

/// Mean luminance of 8×8 blocks of 8-bit sRGB values (Rec. 709 weights) of `image`.
fn block_luminance(image: &common::image::Image) -> Vec<f64> {
    let (w, h) = (image.width(), image.height());
    let (bw, bh) = (w / 8, h / 8);
    (0..64)
        .map(|b| {
            let (x0, y0) = (b % 8 * bw, b / 8 * bh);
            let mut sum = 0.0;
            for y in y0..y0 + bh {
                for x in x0..x0 + bw {
                    let [r, g, bl] = image.get(x, y).to_array().map(|c| f64::from(encode_srgb8(c)));
                    sum += 0.2126 * r + 0.7152 * g + 0.0722 * bl;
                }
            }
            sum / f64::from(bw * bh)
        })
        .collect()
}

fn mirror<T: Copy>(v: &[T], width: usize) -> Vec<T> {
    (0..v.len()).map(|i| v[i / width * width + (width - 1 - i % width)]).collect()
}

/// The seven standard SPD scenes against their published renders: a1's silhouette
/// (hit mask) agrees with the reference's non-background region, a2's coarse
/// brightness layout correlates with the reference's, and for both the left–right
/// mirror image agrees less (the render is not mirrored).
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn spd_scenes_match_the_published_images() {
    let shared = shared_scenes();
    // The silhouette must agree; then either it tells the mirror image apart, or (where
    // geometry fills the whole frame: balls, rings) the brightness layout does.
    // Thresholds, with what they allow for: a silhouette shifted by one pixel costs
    // about its perimeter (a few %); glass shows the background through it in the
    // references (gears, mount); their shadows and reflections change brightness.
    const MIN_AGREEMENT: f64 = 0.90;
    const MIN_MIRROR_MARGIN: f64 = 0.02;
    const MIN_CORRELATION: f64 = 0.5;
    let mut failures = Vec::new();
    for (file, reference) in [
        ("balls_s4", "balls"),
        ("gears_s4", "gears"),
        ("mount_s6", "mount"),
        ("rings_s7", "rings"),
        ("teapot_s12", "teapot"),
        ("tetra_s6", "tetra"),
        ("tree_s11", "tree"),
    ] {
        let scene = load(&shared.join(format!("spd/{file}.nff")), SIZE);
        let ref_path = shared.join(format!("spd/reference/{reference}.png"));
        let background = scene.background.to_array().map(|c| (c * 255.0).round() as u8);
        let ours: Vec<bool> = hit_mask(&scene).pixels().iter().map(|&id| id >= 0.0).collect();
        let theirs = reference_mask(&ref_path, background);
        let n = SIZE as usize;
        let (same, flipped) = (agreement(&ours, &theirs), agreement(&mirror(&ours, n), &theirs));
        let lum = block_luminance(&a2_shading::render(&scene, 1, &RenderOptions::default()).unwrap().image);
        let ref_lum = block_luminance(&read_image(&ref_path).unwrap());
        let (corr, corr_flipped) = (correlation(&lum, &ref_lum), correlation(&mirror(&lum, 8), &ref_lum));
        eprintln!(
            "{file}: silhouette agreement {same:.4} (mirrored {flipped:.4}), brightness correlation {corr:.3} (mirrored {corr_flipped:.3})"
        );
        let silhouette_orients = same - flipped >= MIN_MIRROR_MARGIN;
        let brightness_orients = corr >= MIN_CORRELATION && corr - corr_flipped >= MIN_MIRROR_MARGIN;
        if same < MIN_AGREEMENT || !(silhouette_orients || brightness_orients) {
            failures.push(file);
        }
    }
    assert!(failures.is_empty(), "composition differs from the published images: {failures:?}");
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn every_obj_and_smf_model_loads_and_renders() {
    let shared = shared_scenes();
    let mut models: Vec<PathBuf> = files(&shared.join("smf"), "smf");
    for dir in std::fs::read_dir(shared.join("obj")).unwrap() {
        let dir = dir.unwrap().path();
        if dir.file_name().is_some_and(|n| n != "invalid_tinyobjloader") {
            models.extend(files(&dir, "obj"));
        }
    }
    assert!(models.len() >= 35, "{} models", models.len());
    for path in models {
        let scene = load(&path, 24);
        let image = a2_shading::render(&scene, 1, &RenderOptions::default()).unwrap().image;
        assert_eq!(image.count_non_finite(), 0, "{}", path.display());
        // The default camera frames the model: it looks at the centre of the model's
        // box from where the box's bounding sphere fills 17.3° of the 20° half-view
        // (model_scene.rs), so every hit lies in the disc of radius
        // 11.5 · tan 17.3° / tan 20° = 9.84 pixels around the image centre; and the
        // model is not a speck: it spans its box's longest edge (≥ 2r/√3), which is
        // at least 24.9° off the view direction (z is), so over 0.42 · 2/√3 · 9.84
        // = 4.8 pixels of the image.
        let mask = hit_mask(&scene);
        let (mut lo, mut hi, mut outside) = ([u32::MAX; 2], [0u32; 2], 0);
        for k in 0..24 {
            for j in 0..24 {
                if mask.get(j, k) >= 0.0 {
                    (lo, hi) = ([lo[0].min(j), lo[1].min(k)], [hi[0].max(j), hi[1].max(k)]);
                    outside += usize::from((f64::from(j) - 11.5).hypot(f64::from(k) - 11.5) > 9.84);
                }
            }
        }
        assert!(hi[0] >= lo[0], "{}: the model is not in view", path.display());
        assert_eq!(outside, 0, "{}: hits outside the framing disc", path.display());
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]) + 1;
        assert!(span >= 4, "{}: the model spans only {span} pixels", path.display());
    }
}

#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
#[test]
fn real_scene_reference_images() {
    let shared = shared_scenes();
    for (name, file) in [
        ("spd_tetra_s3", "spd/tetra_s3.nff"),
        ("spd_rings_s1", "spd/rings_s1.nff"),
        ("spd_mount_s3", "spd/mount_s3.nff"),
    ] {
        let scene = load(&shared.join(file), 96);
        assert_image_snapshot!(&format!("a1_{name}_96"), tests::render_a1(&scene));
        let a2 = a2_shading::render(&scene, 1, &RenderOptions::default()).unwrap().image;
        assert_image_snapshot!(&format!("a2_{name}_96"), a2);
    }
    let teapot = load(&shared.join("smf/teapot.smf"), 96);
    assert_image_snapshot!(
        "a2_teapot_smf_96",
        a2_shading::render(&teapot, 1, &RenderOptions::default()).unwrap().image
    );
    let spot = load(&shared.join("obj/spot/spot_triangulated.obj"), 96);
    assert_image_snapshot!("a2_spot_obj_96", a2_shading::render(&spot, 1, &RenderOptions::default()).unwrap().image);
}
