//! Reading a texture file into a linear-RGB image, once (DESIGN §5).
//!
//! | file | samples | decoded as |
//! |---|---|---|
//! | PNG (or PNM), 8-bit | grey, grey+alpha, RGB, RGBA | [`srgb::decode8`] (a table), or v/255 for [`Encoding::Linear`] |
//! | PNG (or PNM), 16-bit | the same | [`srgb::decode16`], or v/65535 for [`Encoding::Linear`] |
//! | OpenEXR | half or float RGB(A) | linear already: taken as it is, whatever the encoding |
//!
//! Grey becomes three equal channels. **Alpha is ignored**: textures here are
//! opaque colours (DESIGN has no alpha or cut-out maps), so the RGB of a
//! transparent texel is what the lookup returns.
//!
//! The result is a [`common::image::Image`]: row 0 is the top row of the file.
//!
//! Refused, with an error naming the file: a file that is missing, unreadable, not
//! an image or corrupt; an image with no texels; one larger than [`MAX_SIDE`] on a
//! side or [`MAX_TEXELS`] in all (checked from the header, before anything is
//! allocated, so a corrupt or hostile 100000 × 100000 header costs nothing); and an
//! EXR with a non-finite texel (it would make NaN pixels).

use std::path::Path;

use ::image::{DynamicImage, ImageFormat, ImageReader, Limits};
use common::color::Rgb;
use common::image::{Image, ImageError};
use common::scene::texture::Encoding;

use crate::srgb;

/// The longest side a texture may have, in texels.
pub const MAX_SIDE: u32 = 32_768;

/// The most texels a texture may have: 2²⁷ (e.g. 16384 × 8192), which with its mip
/// pyramid is about 2.1 GB of linear `f32` RGB.
pub const MAX_TEXELS: u64 = 1 << 27;

/// Loads the image file at `path`, decoded to linear RGB by `encoding` (module docs).
///
/// # Errors
/// An [`ImageError`] naming the file: missing, unreadable, not a supported image,
/// corrupt, empty, too large, or (EXR) holding a non-finite value.
pub fn load(path: &Path, encoding: Encoding) -> Result<Image, ImageError> {
    let error = |message: String| ImageError { path: path.to_path_buf(), message };
    let open = || {
        ImageReader::open(path)
            .and_then(ImageReader::with_guessed_format)
            .map_err(|e| error(format!("cannot read texture: {e}")))
    };
    let mut reader = open()?;
    let format = reader.format().ok_or_else(|| error("not a recognised image file (use PNG or EXR)".into()))?;
    if !matches!(format, ImageFormat::Png | ImageFormat::Pnm | ImageFormat::OpenExr) {
        return Err(error(format!("{format:?} textures are not supported (use PNG or EXR)")));
    }
    // The header alone first (without the decoder's own limits, so that the message
    // is ours): the size is checked before any texel is allocated.
    reader.no_limits();
    let (width, height) = reader.into_dimensions().map_err(|e| error(format!("cannot decode {format:?}: {e}")))?;
    check_size(width, height).map_err(error)?;
    let mut reader = open()?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    // The largest decoded buffer allowed: 16-bit RGBA at MAX_TEXELS, plus slack.
    limits.max_alloc = Some(MAX_TEXELS * 8 + (64 << 20));
    reader.limits(limits);
    let decoded = reader.decode().map_err(|e| error(format!("cannot decode {format:?}: {e}")))?;
    let encoding = if format == ImageFormat::OpenExr { Encoding::Linear } else { encoding };
    let image = decode(decoded, encoding).map_err(error)?;
    if let Some(i) = image.pixels().iter().position(|p| !p.is_finite()) {
        let (x, y) = (i % image.width() as usize, i / image.width() as usize);
        return Err(error(format!("texel ({x}, {y}) is not finite ({:?})", image.pixels()[i].to_array())));
    }
    Ok(image)
}

/// Checks an image size against the limits.
///
/// # Errors
/// A message saying what is wrong with the size.
pub fn check_size(width: u32, height: u32) -> Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!("the image is {width} × {height}: it has no texels"));
    }
    let texels = u64::from(width) * u64::from(height);
    if width > MAX_SIDE || height > MAX_SIDE || texels > MAX_TEXELS {
        return Err(format!(
            "the image is {width} × {height} texels, more than a texture may be (at most {MAX_SIDE} on a side and {MAX_TEXELS} in all)"
        ));
    }
    Ok(())
}

/// The linear RGB image of decoded samples: floats as they are; 8 and 16-bit
/// samples through the sRGB curve, or scaled to [0, 1] for [`Encoding::Linear`].
///
/// # Errors
/// A sample layout this does not know (the `image` crate may add some).
pub fn decode(image: DynamicImage, encoding: Encoding) -> Result<Image, String> {
    let (width, height) = (image.width(), image.height());
    let srgb = encoding == Encoding::Srgb;
    let d8 = |v: u8| if srgb { srgb::decode8(v) } else { f32::from(v) / 255.0 };
    let d16 = |v: u16| if srgb { srgb::decode16(v) } else { f32::from(v) / 65535.0 };
    // `channels` samples a texel, of which the first 1 (grey) or 3 (RGB) are colour.
    fn texels<T: Copy>(raw: &[T], channels: usize, grey: bool, d: impl Fn(T) -> f32) -> Vec<Rgb> {
        raw.chunks_exact(channels)
            .map(|t| if grey { Rgb::splat(d(t[0])) } else { Rgb::new(d(t[0]), d(t[1]), d(t[2])) })
            .collect()
    }
    let pixels = match &image {
        DynamicImage::ImageLuma8(b) => texels(b.as_raw(), 1, true, d8),
        DynamicImage::ImageLumaA8(b) => texels(b.as_raw(), 2, true, d8),
        DynamicImage::ImageRgb8(b) => texels(b.as_raw(), 3, false, d8),
        DynamicImage::ImageRgba8(b) => texels(b.as_raw(), 4, false, d8),
        DynamicImage::ImageLuma16(b) => texels(b.as_raw(), 1, true, d16),
        DynamicImage::ImageLumaA16(b) => texels(b.as_raw(), 2, true, d16),
        DynamicImage::ImageRgb16(b) => texels(b.as_raw(), 3, false, d16),
        DynamicImage::ImageRgba16(b) => texels(b.as_raw(), 4, false, d16),
        DynamicImage::ImageRgb32F(b) => texels(b.as_raw(), 3, false, |v| v),
        DynamicImage::ImageRgba32F(b) => texels(b.as_raw(), 4, false, |v| v),
        other => return Err(format!("unsupported sample layout {:?}", other.color())),
    };
    Ok(Image::from_pixels(width, height, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ::image::{GrayImage, ImageBuffer, Luma, LumaA, Rgb as IRgb, Rgb32FImage, Rgba};
    use common::scene::find_shared_scenes;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("rt-a7-load-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join(name)
    }

    #[test]
    fn every_layout_decodes_to_linear_rgb() {
        let grey = GrayImage::from_raw(2, 1, vec![128, 255]).unwrap();
        let img = decode(DynamicImage::ImageLuma8(grey), Encoding::Srgb).unwrap();
        assert_eq!(img.pixels(), [Rgb::splat(srgb::decode8(128)), Rgb::ONE], "grey → equal channels");
        let ga: ImageBuffer<LumaA<u8>, _> = ImageBuffer::from_raw(1, 1, vec![188u8, 0]).unwrap();
        let img = decode(DynamicImage::ImageLumaA8(ga), Encoding::Srgb).unwrap();
        assert_eq!(img.pixels(), [Rgb::splat(srgb::decode8(188))], "alpha is ignored");
        let rgba: ImageBuffer<Rgba<u8>, _> = ImageBuffer::from_raw(1, 1, vec![0u8, 128, 255, 7]).unwrap();
        let img = decode(DynamicImage::ImageRgba8(rgba), Encoding::Srgb).unwrap();
        assert_eq!(img.pixels(), [Rgb::new(0.0, srgb::decode8(128), 1.0)]);
        let rgb16: ImageBuffer<IRgb<u16>, _> = ImageBuffer::from_raw(1, 1, vec![0u16, 32896, 65535]).unwrap();
        let img = decode(DynamicImage::ImageRgb16(rgb16), Encoding::Srgb).unwrap();
        assert_eq!(img.pixels(), [Rgb::new(0.0, srgb::decode16(32896), 1.0)]);
        let l16: ImageBuffer<Luma<u16>, _> = ImageBuffer::from_raw(1, 1, vec![32768u16]).unwrap();
        let img = decode(DynamicImage::ImageLuma16(l16), Encoding::Linear).unwrap();
        assert_eq!(img.pixels(), [Rgb::splat(32768.0 / 65535.0)], "linear data is only rescaled");
        let f = Rgb32FImage::from_raw(1, 1, vec![2.5, -0.25, 0.5]).unwrap();
        let img = decode(DynamicImage::ImageRgb32F(f), Encoding::Srgb).unwrap();
        assert_eq!(img.pixels(), [Rgb::new(2.5, -0.25, 0.5)], "floats are linear as they are");
    }

    #[test]
    fn png_and_exr_files_load() {
        let path = scratch("grey16.png");
        let buf: ImageBuffer<Luma<u16>, _> = ImageBuffer::from_raw(2, 1, vec![0u16, 65535]).unwrap();
        buf.save(&path).unwrap();
        assert_eq!(load(&path, Encoding::Srgb).unwrap().pixels(), [Rgb::ZERO, Rgb::ONE]);
        let path = scratch("t.exr");
        let exr = Image::from_pixels(2, 1, vec![Rgb::new(4.0, 0.5, 0.125), Rgb::ZERO]);
        exr.write_exr(&path).unwrap();
        assert_eq!(load(&path, Encoding::Srgb).unwrap(), exr, "EXR is linear whatever the encoding");
    }

    /// A PNG of a signature, an IHDR chunk for a `width` × `height` RGB8 image and an
    /// IDAT chunk of 4 bytes that are not image data.
    fn png_header(width: u32, height: u32) -> Vec<u8> {
        fn crc32(bytes: &[u8]) -> u32 {
            let mut c = !0u32;
            for &b in bytes {
                c ^= u32::from(b);
                for _ in 0..8 {
                    c = if c & 1 == 1 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
                }
            }
            !c
        }
        let mut chunk = b"IHDR".to_vec();
        chunk.extend(width.to_be_bytes());
        chunk.extend(height.to_be_bytes());
        chunk.extend([8, 2, 0, 0, 0]); // 8 bits, RGB, deflate, adaptive filter, no interlace
        let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
        for chunk in [chunk, b"IDATjunk".to_vec()] {
            png.extend((chunk.len() as u32 - 4).to_be_bytes());
            png.extend(&chunk);
            png.extend(crc32(&chunk).to_be_bytes());
        }
        png
    }

    #[test]
    fn bad_files_are_errors_naming_them() {
        let missing = scratch("missing.png");
        let e = load(&missing, Encoding::Srgb).unwrap_err();
        assert_eq!(e.path, missing);
        assert!(e.to_string().starts_with(&format!("{}: cannot read texture", missing.display())), "{e}");

        let corrupt = scratch("corrupt.png");
        std::fs::write(&corrupt, png_header(4, 4)).unwrap();
        let e = load(&corrupt, Encoding::Srgb).unwrap_err();
        assert!(e.path == corrupt && e.message.starts_with("cannot decode Png"), "{e}");

        let text = scratch("text.png");
        std::fs::write(&text, "this is not an image").unwrap();
        let e = load(&text, Encoding::Srgb).unwrap_err();
        assert!(e.path == text && e.message.contains("cannot decode"), "{e}");

        // A header announcing 100000 × 100000 (3·10¹⁰ bytes): refused from the header.
        let huge = scratch("huge.png");
        std::fs::write(&huge, png_header(100_000, 100_000)).unwrap();
        let e = load(&huge, Encoding::Srgb).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{}: the image is 100000 × 100000 texels, more than a texture may be (at most 32768 on a side and 134217728 in all)",
                huge.display()
            )
        );
        let zero = scratch("zero.png");
        std::fs::write(&zero, png_header(0, 16)).unwrap();
        let e = load(&zero, Encoding::Srgb).unwrap_err();
        assert!(e.path == zero, "{e}");
        assert_eq!(check_size(0, 16).unwrap_err(), "the image is 0 × 16: it has no texels");
        assert!(check_size(16384, 8192).is_ok() && check_size(16384, 8193).is_err());

        let nan = scratch("nan.exr");
        Image::from_pixels(2, 1, vec![Rgb::ZERO, Rgb::new(0.0, f32::NAN, 0.0)]).write_exr(&nan).unwrap();
        let e = load(&nan, Encoding::Srgb).unwrap_err();
        assert!(e.message.starts_with("texel (1, 0) is not finite"), "{e}");
    }

    #[test]
    fn the_shared_textures_load() {
        let Some(shared) = find_shared_scenes(Path::new(env!("CARGO_MANIFEST_DIR"))) else {
            eprintln!("skipping the_shared_textures_load: shared/scenes not found (set RT_SHARED_SCENES)");
            return;
        };
        let t = shared.join("textures");
        let earth = load(&t.join("earth_natural_earth_720x360.png"), Encoding::Srgb).unwrap();
        assert_eq!((earth.width(), earth.height()), (720, 360));
        // Row 0 is the Arctic: blue (118, 168, 204) at the top, Antarctic white at the bottom.
        let top = earth.get(360, 0);
        let expected = Rgb::new(srgb::decode8(118), srgb::decode8(168), srgb::decode8(204));
        assert!((top - expected).abs().max_element() < 0.02, "{top}");
        assert!(earth.get(360, 359).min_element() > 0.7, "{}", earth.get(360, 359));
        let c8 = load(&t.join("checker_200_gray.png"), Encoding::Srgb).unwrap();
        let c16 = load(&t.join("checker_200_rgb.png"), Encoding::Srgb).unwrap();
        assert_eq!((c8.width(), c8.height(), c8.get(0, 0)), (200, 200, Rgb::ONE), "texel (0,0) white");
        // The 16-bit RGB checker is the 8-bit grey one to within one 8-bit step.
        let worst =
            c8.pixels().iter().zip(c16.pixels()).map(|(a, b)| (*a - *b).abs().max_element()).fold(0.0, f32::max);
        assert!(worst <= 1.0 / 255.0, "{worst}");
        assert!(c16.pixels().iter().all(|p| p.x == p.y && p.y == p.z), "grey in RGB");
    }
}
