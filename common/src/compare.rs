//! Comparing a render with a reference image, for snapshot tests and grading.
//!
//! Both images are compared as they would be seen: on their 8-bit sRGB encodings
//! ([`Image::to_srgb8`]), the bytes a PNG stores. [`compare`] reports three kinds of number:
//!
//! * **Counts** of pixels that differ at all, or by more than one 8-bit level in any
//!   channel. A one-level difference is rounding noise (a different but equally correct
//!   order of floating-point operations can cause it); more than that is a real change.
//! * **PSNR**, peak signal-to-noise ratio, over all `N = 3·width·height` channel values:
//!   `MSE = Σ (ref − test)² / N`, `PSNR = 10·log10(255² / MSE)` dB. Higher is closer;
//!   identical images have PSNR = ∞. About 48–50 dB is ±1-level noise, 30 dB is clearly visible.
//! * **FLIP** (Andersson et al., "FLIP: A Difference Evaluator for Alternating Images",
//!   2020), NVIDIA's perceptual metric, via the `nv-flip` crate: a per-pixel error in
//!   [0, 1] estimating how noticeable the difference is when flipping between the two
//!   images at a typical viewing distance (67 pixels per degree). We report its mean, and
//!   draw the per-pixel errors as a heat map ([`heatmap`]: black = same, yellow = very different).
//!
//! A [`Tolerance`] turns a [`Comparison`] into a verdict.

use std::fmt;
use std::path::Path;

use nv_flip::{FlipImageFloat, FlipImageRgb8, FlipPool};
use serde::Serialize;

use crate::image::Image;

/// How different two images are (see the module docs for what each number means).
///
/// Serialises to JSON with an identical pair's infinite `psnr` written as `null`
/// (JSON has no infinity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Comparison {
    /// Width of both images.
    pub width: u32,
    /// Height of both images.
    pub height: u32,
    /// Mean FLIP error in [0, 1]; 0 for identical images.
    pub flip_mean: f32,
    /// `10·log10(255² / MSE)` in dB on 8-bit sRGB values; `f32::INFINITY` when identical.
    pub psnr: f32,
    /// The largest difference of any channel of any pixel, in 8-bit levels.
    pub max_difference: u8,
    /// Pixels where some channel differs by more than one 8-bit level.
    pub pixels_over_one_level: usize,
    /// Pixels where some channel differs at all.
    pub pixels_differing: usize,
}

impl Comparison {
    /// Number of pixels, `width · height`.
    #[must_use]
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// `pixels_over_one_level / pixel_count`, in [0, 1] (0 for an empty image).
    #[must_use]
    pub fn fraction_over_one_level(&self) -> f32 {
        if self.pixel_count() == 0 { 0.0 } else { self.pixels_over_one_level as f32 / self.pixel_count() as f32 }
    }
}

impl fmt::Display for Comparison {
    /// One line, e.g. `FLIP 0.0123, PSNR 41.2 dB, max diff 3 levels, 17 of 4096 pixels differ by more than 1 level`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let levels = if self.max_difference == 1 { "level" } else { "levels" };
        write!(
            f,
            "FLIP {:.4}, PSNR {:.1} dB, max diff {} {levels}, {} of {} pixels differ by more than 1 level",
            self.flip_mean,
            self.psnr,
            self.max_difference,
            self.pixels_over_one_level,
            self.pixel_count()
        )
    }
}

/// Compares `test` with `reference` (the order matters only for FLIP, slightly).
///
/// # Errors
/// If the sizes differ or the images are empty.
pub fn compare(reference: &Image, test: &Image) -> Result<Comparison, String> {
    analyse(reference, test).map(|(comparison, _)| comparison)
}

/// [`compare`] plus the FLIP heat map, computing FLIP once.
///
/// # Errors
/// If the sizes differ or the images are empty.
pub fn compare_with_heatmap(reference: &Image, test: &Image) -> Result<(Comparison, Image), String> {
    let (comparison, error) = analyse(reference, test)?;
    let magma = error.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    Ok((comparison, Image::from_srgb8(comparison.width, comparison.height, &magma)))
}

/// The FLIP error of each pixel drawn with the magma colour map (black = no visible
/// difference, through purple and orange, to pale yellow = maximal), as an image of
/// the same size. Its 8-bit sRGB encoding is exactly the colour map's bytes, so
/// [`Image::write_png`] stores them unchanged.
///
/// # Errors
/// If the sizes differ or the images are empty.
pub fn heatmap(reference: &Image, test: &Image) -> Result<Image, String> {
    compare_with_heatmap(reference, test).map(|(_, map)| map)
}

/// Writes the [`heatmap`] of the two images (PNG, EXR or PPM by the extension,
/// atomically) and returns their
/// [`Comparison`], e.g. to print beside the file name when a snapshot test fails.
///
/// # Errors
/// If the sizes differ, the images are empty, or the file cannot be written.
pub fn write_heatmap(reference: &Image, test: &Image, path: impl AsRef<Path>) -> Result<Comparison, String> {
    let (comparison, map) = compare_with_heatmap(reference, test)?;
    map.save(path).map_err(|e| e.to_string())?;
    Ok(comparison)
}

/// The comparison and FLIP's per-pixel error map.
fn analyse(reference: &Image, test: &Image) -> Result<(Comparison, FlipImageFloat), String> {
    let (width, height) = (reference.width(), reference.height());
    if (width, height) != (test.width(), test.height()) {
        return Err(format!(
            "image sizes differ: reference is {width}×{height}, test is {}×{}",
            test.width(),
            test.height()
        ));
    }
    if width == 0 || height == 0 {
        return Err(format!("cannot compare empty {width}×{height} images"));
    }
    let (ref8, test8) = (reference.to_srgb8(), test.to_srgb8());

    let (mut squared_sum, mut max_difference, mut over, mut differing) = (0_u64, 0_u8, 0, 0);
    for (a, b) in ref8.chunks_exact(3).zip(test8.chunks_exact(3)) {
        let d = [0, 1, 2].map(|i| a[i].abs_diff(b[i]));
        let largest = d[0].max(d[1]).max(d[2]);
        squared_sum += d.iter().map(|&d| u64::from(d) * u64::from(d)).sum::<u64>();
        max_difference = max_difference.max(largest);
        over += usize::from(largest > 1);
        differing += usize::from(largest > 0);
    }
    let psnr = if squared_sum == 0 {
        f32::INFINITY
    } else {
        let mse = squared_sum as f64 / ref8.len() as f64;
        (10.0 * (255.0_f64 * 255.0 / mse).log10()) as f32
    };

    let error = nv_flip::flip(
        FlipImageRgb8::with_data(width, height, &ref8),
        FlipImageRgb8::with_data(width, height, &test8),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let flip_mean = FlipPool::from_image(&error).mean();

    let comparison = Comparison {
        width,
        height,
        flip_mean,
        psnr,
        max_difference,
        pixels_over_one_level: over,
        pixels_differing: differing,
    };
    Ok((comparison, error))
}

/// How different a render may be from its reference and still pass.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerance {
    /// Largest acceptable [`Comparison::flip_mean`].
    pub max_flip_mean: f32,
    /// Largest acceptable [`Comparison::fraction_over_one_level`].
    pub max_fraction_over_one_level: f32,
}

impl Tolerance {
    /// A single loose tolerance for two renders of one scene: mean FLIP at most 0.02
    /// **and** at most 0.5 % of the pixels off by more than one 8-bit level. Grading
    /// (`compare --grade`, `grade`) no longer uses it: it fails correct renders that
    /// differ only in their sampler and passes a doubled Phong exponent; the
    /// stage-aware rules of [`crate::grade`] replace it (docs/grading.md).
    ///
    /// Calibrated on the default scene at 128×96 (`tests/tests/grading.rs`): ±1-level
    /// noise on every channel (another machine's rounding) measures FLIP 0.010 and 0 %
    /// and passes; a camera turned by one pixel (FLIP 0.071, 2.6 %) and a missing
    /// sphere (FLIP 0.038, 2.8 %) fail on both counts. Silhouette pixels that flip
    /// because a submission rounds differently stay well under 0.5 %.
    pub const GRADING: Tolerance = Tolerance { max_flip_mean: 0.02, max_fraction_over_one_level: 0.005 };

    /// For the workspace's own snapshot tests: no pixel may differ by more than one
    /// 8-bit level (rounding noise across platforms is allowed, anything else is a
    /// change that must be reviewed). FLIP is not consulted.
    pub const SNAPSHOT: Tolerance = Tolerance { max_flip_mean: f32::INFINITY, max_fraction_over_one_level: 0.0 };

    /// Whether `comparison` is within this tolerance (both limits inclusive).
    #[must_use]
    pub fn accepts(&self, comparison: &Comparison) -> bool {
        comparison.flip_mean <= self.max_flip_mean
            && comparison.fraction_over_one_level() <= self.max_fraction_over_one_level
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: u32 = 64;
    const H: u32 = 64;

    /// A smooth 8-bit gradient that stays away from 0 and 255, so ±1 never clamps.
    fn gradient() -> Vec<u8> {
        (0..W * H * 3).map(|i| (20 + (i % (W * 3)) * 200 / (W * 3) + (i / (W * 3)) / 4) as u8).collect()
    }

    #[test]
    fn identical_images() {
        let img = Image::from_srgb8(W, H, &gradient());
        let c = compare(&img, &img).expect("same size");
        assert_eq!((c.flip_mean, c.psnr), (0.0, f32::INFINITY));
        assert_eq!((c.max_difference, c.pixels_over_one_level, c.pixels_differing), (0, 0, 0));
        assert!(Tolerance::SNAPSHOT.accepts(&c) && Tolerance::GRADING.accepts(&c));
        assert!(c.to_string().starts_with("FLIP 0.0000, PSNR inf dB, max diff 0 levels, 0 of 4096"), "{c}");
    }

    #[test]
    fn one_level_noise_is_not_over_one_level() {
        let mut noisy = gradient();
        for (i, v) in noisy.iter_mut().enumerate() {
            // A cheap deterministic hash picks −1, 0 or +1 for every channel.
            match (i as u32).wrapping_mul(2_654_435_761) >> 30 {
                0 => *v -= 1,
                1 => *v += 1,
                _ => {}
            }
        }
        let c = compare(&Image::from_srgb8(W, H, &gradient()), &Image::from_srgb8(W, H, &noisy)).expect("same size");
        assert_eq!((c.max_difference, c.pixels_over_one_level), (1, 0));
        assert!(c.pixels_differing > 0 && c.flip_mean > 0.0 && c.psnr > 45.0 && c.psnr.is_finite(), "{c}");
        assert!(Tolerance::SNAPSHOT.accepts(&c));
    }

    #[test]
    fn one_pixel_off_by_ten_levels() {
        let mut changed = gradient();
        changed[3 * (10 * W as usize + 20) + 1] += 10;
        let c = compare(&Image::from_srgb8(W, H, &gradient()), &Image::from_srgb8(W, H, &changed)).expect("same size");
        assert_eq!((c.max_difference, c.pixels_over_one_level, c.pixels_differing), (10, 1, 1));
        // MSE = 10² / (3·64·64), so PSNR = 10·log10(255² · 12288 / 100) ≈ 69.03 dB.
        assert!((c.psnr - 69.03).abs() < 0.01, "{c}");
        assert!(!Tolerance::SNAPSHOT.accepts(&c));
        assert!(Tolerance::GRADING.accepts(&c), "1 of 4096 pixels is under the 0.5 % limit");
        assert!(serde_json::to_string(&c).expect("json").contains("\"max_difference\":10"));
    }

    #[test]
    fn size_mismatch_and_empty_are_errors() {
        let err = compare(&Image::new(4, 4), &Image::new(4, 5)).expect_err("mismatch");
        assert!(err.contains("4×4") && err.contains("4×5"), "{err}");
        assert!(compare(&Image::new(0, 0), &Image::new(0, 0)).is_err());
        assert!(heatmap(&Image::new(4, 4), &Image::new(5, 4)).is_err());
    }

    #[test]
    fn heatmap_has_the_right_size() {
        let a = Image::from_srgb8(W, H, &gradient());
        let b = Image::new(W, H);
        let map = heatmap(&a, &b).expect("same size");
        assert_eq!((map.width(), map.height()), (W, H));
        assert!(map.pixels().iter().any(|p| p.max_element() > 0.0));

        let path = std::env::temp_dir().join(format!("common-compare-heat-{}.png", std::process::id()));
        let c = write_heatmap(&a, &b, &path).expect("write");
        assert_eq!(crate::image::read_image(&path).expect("read"), map);
        assert!(c.flip_mean > 0.1, "{c}");
        let _ = std::fs::remove_file(&path);
    }
}
