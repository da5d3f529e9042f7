//! AOVs (per-pixel counts) as viewable PNG images: the viridis colour map (dark
//! blue-purple = little, yellow = the scene's most), exact zeros in black.

use common::image::{Channel, Image};

/// How counts map to the colour scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// t = v / max.
    Linear,
    /// t = ln(1 + v) / ln(1 + max): for counts that span orders of magnitude.
    Log,
}

/// The scale each AOV is drawn with: traversal work and the ray tree on a log scale
/// (they span orders of magnitude), primary rays per pixel linearly.
#[must_use]
pub fn scale_of(aov: &str) -> Scale {
    if aov == "density" { Scale::Linear } else { Scale::Log }
}

/// The viridis colour map at `t` in [0, 1], as 8-bit sRGB (a degree-6 polynomial fit
/// of matplotlib's table, within a few 8-bit levels of it).
#[must_use]
pub fn viridis(t: f32) -> [u8; 3] {
    const C: [[f32; 3]; 7] = [
        [0.277_727_33, 0.005_407_344_5, 0.334_099_8],
        [0.105_093_04, 1.404_613_5, 1.384_590_2],
        [-0.330_861_83, 0.214_847_56, 0.095_095_16],
        [-4.634_230_6, -5.799_101, -19.332_441],
        [6.228_27, 14.179_933, 56.690_55],
        [4.776_385, -13.745_145, -65.353_03],
        [-5.435_456, 4.645_852_6, 26.312_435],
    ];
    let t = t.clamp(0.0, 1.0);
    let mut rgb = [0u8; 3];
    for (i, out) in rgb.iter_mut().enumerate() {
        let v = C.iter().rev().fold(0.0f32, |acc, c| acc * t + c[i]);
        *out = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    }
    rgb
}

/// `channel` in false colour on the scale 0 … `max`.
#[must_use]
pub fn draw(channel: &Channel, max: f32, scale: Scale) -> Image {
    let norm = |v: f32| match scale {
        Scale::Linear => v / max,
        Scale::Log => v.ln_1p() / max.ln_1p(),
    };
    let bytes: Vec<u8> = channel
        .pixels()
        .iter()
        .flat_map(|&v| if v > 0.0 && max > 0.0 { viridis(norm(v)) } else { [0, 0, 0] })
        .collect();
    Image::from_srgb8(channel.width(), channel.height(), &bytes)
}

/// A CSS `linear-gradient` of the colour map, for the page's legends.
#[must_use]
pub fn css_gradient() -> String {
    let stops: Vec<String> = (0..=8)
        .map(|i| {
            let [r, g, b] = viridis(i as f32 / 8.0);
            format!("#{r:02x}{g:02x}{b:02x}")
        })
        .collect();
    format!("linear-gradient(to right, {})", stops.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends() {
        // matplotlib: #440154 at 0, #fde725 at 1.
        let [r, g, b] = viridis(0.0);
        assert!(r.abs_diff(0x44) <= 4 && g.abs_diff(0x01) <= 4 && b.abs_diff(0x54) <= 4, "{r} {g} {b}");
        let [r, g, b] = viridis(1.0);
        assert!(r.abs_diff(0xfd) <= 4 && g.abs_diff(0xe7) <= 4 && b.abs_diff(0x25) <= 4, "{r} {g} {b}");
    }

    #[test]
    fn zero_is_black_and_max_is_yellow() {
        let c = Channel::from_pixels(2, 1, vec![0.0, 9.0]);
        let img = draw(&c, 9.0, Scale::Log);
        let bytes = img.to_srgb8();
        assert_eq!(&bytes[..3], &[0, 0, 0]);
        assert_eq!(&bytes[3..], &viridis(1.0));
    }
}
