//! The course's "pixel averaging": render K·W × K·H, then average each K × K block
//! (in linear colour) into one pixel of the W × H image — a box filter, the simplest
//! anti-aliasing (a4 replaces it with real samplers and filters).
//!
//! ```text
//! out(x, y) = (1/K²) Σ_{i,j < K} in(K·x + i, K·y + j)
//! ```

use common::color::Rgb;
use common::image::Image;

/// The K × K box average of `image` (its size must be a multiple of `k`).
///
/// # Panics
/// If `k` is 0 or does not divide both sides (the caller rendered the wrong size).
#[must_use]
pub fn downsample(image: &Image, k: u32) -> Image {
    // assignment: begin the K × K pixel average
    assert!(
        k > 0 && image.width() % k == 0 && image.height() % k == 0,
        "{}×{} is not a multiple of {k}",
        image.width(),
        image.height()
    );
    let (w, h) = (image.width() / k, image.height() / k);
    let weight = 1.0 / (k * k) as f32;
    let mut out = Image::new(w, h);
    for y in 0..h {
        for x in 0..w {
            let mut sum = Rgb::ZERO;
            for j in 0..k {
                for i in 0..k {
                    sum += image.get(k * x + i, k * y + j);
                }
            }
            out.set(x, y, sum * weight);
        }
    }
    out
    // assignment: end
}
