//! Images: the linear-RGB film a render fills in, and the files it is saved as.
//!
//! A renderer computes *linear* radiance, so an [`Image`] stores one linear [`Rgb`]
//! per pixel, row-major with row 0 at the top. Turning that into what a screen shows
//! happens exactly once, when a file is written (DESIGN §5):
//!
//! | format | what is stored | use it for |
//! |---|---|---|
//! | PNG | per channel clamp to [0, 1], sRGB curve, round to 8 bits ([`encode_srgb8`]) | viewing, snapshots, grading |
//! | OpenEXR | linear `f32`, unclamped (values > 1, even ±∞, survive) | references, HDR, AOVs |
//! | PPM (binary P6) | the same 8-bit sRGB bytes as the PNG, behind a tiny text header | reading with 10 lines of code |
//!
//! A [`Channel`] is the one-value-per-pixel sibling of [`Image`], for AOVs (arbitrary
//! output variables) such as depth or object id.
//!
//! **Atomic writes.** Every writer goes through [`write_atomic`]: the bytes go to a
//! temporary file in the target's own directory, which is then renamed onto the target.
//! A rename within one file system replaces the target in one step, so anyone reading
//! the file (or a crash half-way) sees the old file or the new one, never half of one.

use std::ffi::OsString;
use std::fmt;
use std::fs;
use std::io::{self, Cursor, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use ::image::codecs::png::{CompressionType, FilterType, PngEncoder};
use ::image::{DynamicImage, ImageFormat, ImageReader, Rgb32FImage, RgbImage};

use crate::color::{Rgb, Srgb8Steps, decode_srgb8};

/// What went wrong reading or writing an image file, and which file.
///
/// Displays as `path: message`, e.g. `out/a.png: cannot write: directory out does not exist`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ImageError {
    /// The file being read or written.
    pub path: PathBuf,
    /// What went wrong, in words.
    pub message: String,
}

impl ImageError {
    fn new(path: &Path, message: impl fmt::Display) -> Self {
        Self { path: path.to_path_buf(), message: message.to_string() }
    }
}

impl fmt::Display for ImageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)
    }
}

impl std::error::Error for ImageError {}

/// A `width × height` grid of pixels, row-major, row 0 at the top: pixel `(x, y)`
/// is at `y · width + x`. [`Image`] holds colours, [`Channel`] one number a pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Buffer<T> {
    width: u32,
    height: u32,
    pixels: Vec<T>,
}

/// A linear-RGB image.
pub type Image = Buffer<Rgb>;

/// One `f32` per pixel: an AOV such as depth (`+∞` on a miss) or object id (exact
/// integers, `-1` on a miss; `f32` holds every integer up to 2²⁴ = 16 777 216 exactly).
pub type Channel = Buffer<f32>;

impl<T: Copy> Buffer<T> {
    /// A buffer with every pixel set to `fill`.
    #[must_use]
    pub fn filled(width: u32, height: u32, fill: T) -> Self {
        Self::from_pixels(width, height, vec![fill; pixel_count(width, height)])
    }

    /// A buffer from row-major pixels.
    ///
    /// # Panics
    /// If `pixels.len() != width · height` (a bug in the caller, not bad input).
    #[must_use]
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<T>) -> Self {
        assert_eq!(pixels.len(), pixel_count(width, height), "a {width}×{height} buffer needs that many pixels");
        Self { width, height, pixels }
    }

    /// Width in pixels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The pixel in column `x`, row `y` (row 0 at the top).
    ///
    /// # Panics
    /// If `(x, y)` lies outside the buffer.
    #[must_use]
    pub fn get(&self, x: u32, y: u32) -> T {
        self.pixels[index(self.width, self.height, x, y)]
    }

    /// Sets the pixel in column `x`, row `y`.
    ///
    /// # Panics
    /// If `(x, y)` lies outside the buffer.
    pub fn set(&mut self, x: u32, y: u32, v: T) {
        self.pixels[index(self.width, self.height, x, y)] = v;
    }

    /// All pixels, row-major.
    #[must_use]
    pub fn pixels(&self) -> &[T] {
        &self.pixels
    }

    /// All pixels, mutable (e.g. for `par_chunks_mut(width)` over rows).
    #[must_use]
    pub fn pixels_mut(&mut self) -> &mut [T] {
        &mut self.pixels
    }
}

impl Image {
    /// A black image.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        Self::filled(width, height, Rgb::ZERO)
    }

    /// Decodes row-major 8-bit sRGB bytes (`R G B R G B …`) to linear with [`decode_srgb8`].
    /// `Image::from_srgb8(w, h, &img.to_srgb8())` gives back exactly `img` whenever
    /// `img` holds only values that are themselves decoded 8-bit levels.
    ///
    /// # Panics
    /// If `bytes.len() != 3 · width · height`.
    #[must_use]
    pub fn from_srgb8(width: u32, height: u32, bytes: &[u8]) -> Self {
        assert_eq!(bytes.len(), 3 * pixel_count(width, height), "{width}×{height} RGB8 image needs 3 bytes a pixel");
        let pixels = bytes
            .chunks_exact(3)
            .map(|p| Rgb::new(decode_srgb8(p[0]), decode_srgb8(p[1]), decode_srgb8(p[2])))
            .collect();
        Self { width, height, pixels }
    }

    /// The 8-bit sRGB encoding a PNG stores: `R G B R G B …`, row-major, each
    /// channel through [`encode_srgb8`] (clamp to [0, 1], sRGB curve, round).
    #[must_use]
    pub fn to_srgb8(&self) -> Vec<u8> {
        let steps = Srgb8Steps::get();
        let mut bytes = Vec::with_capacity(3 * self.pixels.len());
        for c in &self.pixels {
            bytes.extend_from_slice(&[c.x, c.y, c.z].map(|v| steps.encode(v)));
        }
        bytes
    }

    /// How many pixels have a NaN or infinite component (should be 0, DESIGN §8).
    #[must_use]
    pub fn count_non_finite(&self) -> usize {
        self.pixels.iter().filter(|c| !c.is_finite()).count()
    }

    /// Writes an 8-bit sRGB PNG (see [`encode_png`]), atomically.
    ///
    /// # Errors
    /// If the image is empty or the file cannot be written (e.g. missing directory).
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<(), ImageError> {
        let path = path.as_ref();
        let bytes = try_encode_png(self).map_err(|e| ImageError::new(path, e))?;
        write_file(path, &bytes)
    }

    /// Writes a linear, unclamped 32-bit float RGB OpenEXR file, atomically.
    ///
    /// # Errors
    /// If the image is empty or the file cannot be written.
    pub fn write_exr(&self, path: impl AsRef<Path>) -> Result<(), ImageError> {
        let floats = self.pixels.iter().flat_map(|c| c.to_array()).collect();
        write_exr_floats(path.as_ref(), self.width, self.height, floats)
    }

    /// Writes a binary PPM (P6), atomically: the header `P6\n<width> <height>\n255\n`
    /// followed by the bytes of [`Image::to_srgb8`]. (The `image` crate's own `.ppm`
    /// output is P7/PAM, which many viewers cannot open, so this writes P6 itself.)
    ///
    /// # Errors
    /// If the file cannot be written.
    pub fn write_ppm(&self, path: impl AsRef<Path>) -> Result<(), ImageError> {
        let mut bytes = format!("P6\n{} {}\n255\n", self.width, self.height).into_bytes();
        bytes.extend(self.to_srgb8());
        write_file(path.as_ref(), &bytes)
    }

    /// Writes PNG, EXR or PPM, chosen by the file extension (case-insensitive).
    ///
    /// # Errors
    /// On an unknown or missing extension (the message names the supported ones), or
    /// any error of the writer.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), ImageError> {
        let path = path.as_ref();
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
        match ext.as_deref() {
            Some("png") => self.write_png(path),
            Some("exr") => self.write_exr(path),
            Some("ppm") => self.write_ppm(path),
            Some(other) => {
                Err(ImageError::new(path, format!("unsupported extension .{other} (use .png, .exr or .ppm)")))
            }
            None => Err(ImageError::new(path, "no file extension (use .png, .exr or .ppm)")),
        }
    }
}

/// The image formats [`Image::save`] writes, by extension.
pub const IMAGE_FORMATS: [&str; 3] = ["png", "exr", "ppm"];

/// Checks, before the work that produces it, that a file can be written at `path`:
/// its extension is one of `extensions` (any, when empty), its directory exists and
/// it is not itself a directory. A render checks its outputs this way so that a bad
/// `-o` does not throw away a finished render.
///
/// # Errors
/// The same messages [`Image::save`] and the writers give, naming `path`.
pub fn check_writable(path: &Path, extensions: &[&str]) -> Result<(), ImageError> {
    if !extensions.is_empty() {
        let list = extensions.iter().map(|e| format!(".{e}")).collect::<Vec<_>>().join(", ");
        match path.extension().map(|e| e.to_string_lossy().to_lowercase()) {
            Some(ext) if extensions.contains(&ext.as_str()) => {}
            Some(ext) => return Err(ImageError::new(path, format!("unsupported extension .{ext} (use {list})"))),
            None => return Err(ImageError::new(path, format!("no file extension (use {list})"))),
        }
    }
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(ImageError::new(path, format!("cannot write: directory {} does not exist", dir.display())));
    }
    if path.is_dir() {
        return Err(ImageError::new(path, "cannot write: it is a directory"));
    }
    Ok(())
}

impl Channel {
    /// Writes the values, exactly and unclamped (`±∞` and NaN included), as a 32-bit
    /// float OpenEXR file, atomically.
    ///
    /// The `image` crate's EXR encoder only writes RGB or RGBA, so the value is stored in
    /// all three of R, G and B: viewers show it as grey, and [`Channel::read_exr`] (or
    /// any EXR reader's R channel) gives it back exactly.
    ///
    /// # Errors
    /// If the channel is empty or the file cannot be written.
    pub fn write_exr(&self, path: impl AsRef<Path>) -> Result<(), ImageError> {
        let floats = self.pixels.iter().flat_map(|&v| [v, v, v]).collect();
        write_exr_floats(path.as_ref(), self.width, self.height, floats)
    }

    /// Reads the R channel of an OpenEXR file, e.g. one written by [`Channel::write_exr`].
    ///
    /// # Errors
    /// If the file cannot be read, is not an EXR, or is malformed.
    pub fn read_exr(path: impl AsRef<Path>) -> Result<Self, ImageError> {
        let path = path.as_ref();
        let (format, decoded) = decode_file(path)?;
        if format != ImageFormat::OpenExr {
            return Err(ImageError::new(path, format!("expected an OpenEXR file, found {format:?}")));
        }
        let rgb = decoded.into_rgb32f();
        let (width, height) = rgb.dimensions();
        Ok(Self::from_pixels(width, height, rgb.pixels().map(|p| p.0[0]).collect()))
    }
}

/// Encodes an 8-bit sRGB PNG in memory, e.g. for `insta::assert_binary_snapshot!`.
///
/// The encoder settings are fixed (best compression, adaptive filtering), so the bytes
/// depend only on the pixels and the `image`/`png` crate versions: the same image gives
/// the same bytes on every run and every machine.
///
/// # Panics
/// If the image has zero width or height (PNG cannot store an empty image); use
/// [`Image::write_png`] to get an error instead.
#[must_use]
pub fn encode_png(image: &Image) -> Vec<u8> {
    match try_encode_png(image) {
        Ok(bytes) => bytes,
        Err(e) => panic!("encode_png: {e}"),
    }
}

fn try_encode_png(image: &Image) -> Result<Vec<u8>, String> {
    if image.width == 0 || image.height == 0 {
        return Err(format!("cannot encode an empty {}×{} image as PNG", image.width, image.height));
    }
    let rgb =
        RgbImage::from_raw(image.width, image.height, image.to_srgb8()).ok_or("pixel buffer has the wrong size")?;
    let mut bytes = Vec::new();
    let encoder = PngEncoder::new_with_quality(&mut bytes, CompressionType::Best, FilterType::Adaptive);
    rgb.write_with_encoder(encoder).map_err(|e| format!("PNG encoding failed: {e}"))?;
    Ok(bytes)
}

/// Encodes `3 · width · height` floats (RGB) as OpenEXR and writes them atomically.
fn write_exr_floats(path: &Path, width: u32, height: u32, floats: Vec<f32>) -> Result<(), ImageError> {
    if width == 0 || height == 0 {
        return Err(ImageError::new(path, format!("cannot write an empty {width}×{height} image")));
    }
    let rgb = Rgb32FImage::from_raw(width, height, floats).ok_or_else(|| ImageError::new(path, "wrong buffer size"))?;
    let mut bytes = Cursor::new(Vec::new());
    rgb.write_to(&mut bytes, ImageFormat::OpenExr)
        .map_err(|e| ImageError::new(path, format!("EXR encoding failed: {e}")))?;
    write_file(path, bytes.get_ref())
}

/// Reads a PNG or PPM (8-bit sRGB, decoded to linear with [`decode_srgb8`]) or an
/// OpenEXR file (linear, taken as is). The format is recognised from the file's
/// contents, falling back to its extension. Alpha, if any, is dropped; 16-bit PNG/PNM
/// samples are rounded to 8 bits first.
///
/// # Errors
/// If the file is missing or unreadable, in another format, truncated or malformed.
pub fn read_image(path: impl AsRef<Path>) -> Result<Image, ImageError> {
    let path = path.as_ref();
    let (format, decoded) = decode_file(path)?;
    let (width, height) = (decoded.width(), decoded.height());
    match format {
        ImageFormat::OpenExr => {
            let pixels = decoded.into_rgb32f().pixels().map(|p| Rgb::from_array(p.0)).collect();
            Ok(Image::from_pixels(width, height, pixels))
        }
        ImageFormat::Png | ImageFormat::Pnm => Ok(Image::from_srgb8(width, height, decoded.into_rgb8().as_raw())),
        other => Err(ImageError::new(path, format!("{other:?} images are not supported (use PNG, EXR or PPM)"))),
    }
}

/// Opens, recognises and decodes an image file, with errors that name it.
fn decode_file(path: &Path) -> Result<(ImageFormat, DynamicImage), ImageError> {
    let reader = ImageReader::open(path)
        .and_then(ImageReader::with_guessed_format)
        .map_err(|e| ImageError::new(path, format!("cannot read: {e}")))?;
    let format =
        reader.format().ok_or_else(|| ImageError::new(path, "not a recognised image file (use PNG, EXR or PPM)"))?;
    let decoded = reader.decode().map_err(|e| ImageError::new(path, format!("cannot decode {format:?}: {e}")))?;
    Ok((format, decoded))
}

/// Writes `bytes` to `path` so that `path` is never seen half-written: the bytes go to
/// a temporary file `.<name>.tmp-<pid>-<n>` in the same directory, are flushed to disk,
/// and the temporary file is then renamed onto `path` (replacing any existing file).
/// On failure the temporary file is removed and `path` is untouched.
///
/// # Errors
/// If the directory does not exist or is not writable, or `path` names a directory;
/// the message names `path`.
pub fn write_atomic(path: impl AsRef<Path>, bytes: &[u8]) -> io::Result<()> {
    let path = path.as_ref();
    write_atomic_inner(path, bytes)
        .map_err(|e| io::Error::new(e.kind(), format!("{}: {}", path.display(), describe(path, &e))))
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), ImageError> {
    write_atomic_inner(path, bytes).map_err(|e| ImageError::new(path, describe(path, &e)))
}

/// Turns an I/O error from [`write_atomic_inner`] into a message a user can act on.
fn describe(path: &Path, e: &io::Error) -> String {
    if e.kind() == io::ErrorKind::NotFound {
        format!("cannot write: directory {} does not exist", parent_dir(path).display())
    } else {
        format!("cannot write: {e}")
    }
}

fn parent_dir(path: &Path) -> &Path {
    path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// The temporary files being written now, so that an interrupted process can remove
/// them ([`remove_unfinished_writes`]).
static UNFINISHED: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

fn unfinished() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    UNFINISHED.lock().unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Removes every temporary file a write in progress has created: what a process
/// interrupted by SIGINT or SIGTERM does before it exits (the CLI installs that
/// handler), so that no half-written file is left behind and the existing output is
/// untouched.
pub fn remove_unfinished_writes() {
    for tmp in unfinished().drain(..) {
        let _ = fs::remove_file(tmp);
    }
}

fn write_atomic_inner(path: &Path, bytes: &[u8]) -> io::Result<()> {
    // A per-process counter keeps two threads writing the same target apart.
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file name"))?;
    let mut tmp_name = OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}-{}", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed)));
    let tmp = parent_dir(path).join(tmp_name);

    unfinished().push(tmp.clone());
    let result = fs::File::create(&tmp)
        .and_then(|mut file| {
            file.write_all(bytes)?;
            file.sync_all()
        })
        .and_then(|()| fs::rename(&tmp, path));
    if result.is_err() {
        let _ = fs::remove_file(&tmp); // best effort; it may never have been created
    }
    unfinished().retain(|t| t != &tmp);
    result
}

fn pixel_count(width: u32, height: u32) -> usize {
    width as usize * height as usize
}

fn index(width: u32, height: u32, x: u32, y: u32) -> usize {
    assert!(x < width && y < height, "pixel ({x}, {y}) lies outside the {width}×{height} image");
    y as usize * width as usize + x as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh empty directory under the system temp dir, removed when dropped.
    struct ScratchDir(PathBuf);

    impl ScratchDir {
        fn join(&self, name: &str) -> PathBuf {
            self.0.join(name)
        }
    }

    impl Drop for ScratchDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn scratch_dir(test: &str) -> ScratchDir {
        let dir = std::env::temp_dir().join(format!("common-image-{test}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("create scratch dir");
        ScratchDir(dir)
    }

    /// Every 8-bit level appears in some channel.
    fn all_levels() -> Image {
        let bytes: Vec<u8> = (0..16 * 16 * 3).map(|i| (i * 7 % 256) as u8).collect();
        Image::from_srgb8(16, 16, &bytes)
    }

    #[test]
    fn srgb8_round_trip_is_exact() {
        let img = all_levels();
        assert_eq!(Image::from_srgb8(16, 16, &img.to_srgb8()), img);
    }

    #[test]
    fn png_file_round_trip_is_exact() {
        let dir = scratch_dir("png");
        let img = all_levels();
        img.write_png(dir.join("a.png")).expect("write");
        assert_eq!(read_image(dir.join("a.png")).expect("read"), img);
    }

    #[test]
    fn encode_png_is_deterministic() {
        let img = all_levels();
        let bytes = encode_png(&img);
        assert_eq!(bytes, encode_png(&img.clone()));
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }

    #[test]
    fn exr_round_trip_is_exact_and_unclamped() {
        let dir = scratch_dir("exr");
        let pixels = vec![Rgb::new(0.0, 0.18, 1.0), Rgb::new(1.5, 1e6, -0.25), Rgb::new(1e-7, 3.0, 0.5)];
        let img = Image::from_pixels(3, 1, pixels);
        img.save(dir.join("a.EXR")).expect("write");
        assert_eq!(read_image(dir.join("a.EXR")).expect("read"), img);
    }

    #[test]
    fn channel_exr_keeps_infinity_and_ids() {
        let dir = scratch_dir("channel");
        let depth = Channel::from_pixels(2, 2, vec![1.25, f32::INFINITY, 1e5, 0.0]);
        depth.write_exr(dir.join("depth.exr")).expect("write");
        assert_eq!(Channel::read_exr(dir.join("depth.exr")).expect("read"), depth);

        let mut ids = Channel::filled(2, 1, -1.0);
        ids.set(1, 0, 16_777_216.0);
        ids.write_exr(dir.join("id.exr")).expect("write");
        assert_eq!(Channel::read_exr(dir.join("id.exr")).expect("read"), ids);
    }

    #[test]
    fn ppm_is_p6() {
        let dir = scratch_dir("ppm");
        let img = all_levels();
        img.save(dir.join("a.ppm")).expect("write");
        let bytes = fs::read(dir.join("a.ppm")).expect("read");
        let header = b"P6\n16 16\n255\n";
        assert_eq!(&bytes[..header.len()], header);
        assert_eq!(&bytes[header.len()..], img.to_srgb8().as_slice());
        assert_eq!(read_image(dir.join("a.ppm")).expect("decode"), img);
    }

    #[test]
    fn existing_file_is_replaced_and_no_temp_file_left() {
        let dir = scratch_dir("atomic");
        let target = dir.join("out.png");
        fs::write(&target, b"old contents").expect("write old");
        all_levels().save(&target).expect("replace");
        assert_eq!(fs::read(&target).expect("read"), encode_png(&all_levels()));
        let names: Vec<_> = fs::read_dir(&dir.0).expect("list").map(|e| e.expect("entry").file_name()).collect();
        assert_eq!(names, [OsString::from("out.png")]);

        write_atomic(dir.join("stats.json"), b"{}").expect("write json");
        assert_eq!(fs::read(dir.join("stats.json")).expect("read"), b"{}");
    }

    #[test]
    fn bad_paths_and_files_are_errors_not_panics() {
        let dir = scratch_dir("errors");
        let img = all_levels();
        let missing = dir.join("no-such-dir").join("a.png");
        let err = img.write_png(&missing).expect_err("missing directory");
        assert!(err.to_string().contains("does not exist"), "{err}");
        assert!(write_atomic(&missing, b"x").is_err());
        assert!(img.write_exr(dir.join("no-such-dir").join("a.exr")).is_err());

        let err = img.save(dir.join("a.jpg")).expect_err("jpg");
        assert!(err.to_string().contains(".jpg") && err.to_string().contains(".png"), "{err}");
        assert!(img.save(dir.join("noext")).is_err());
        assert!(Image::new(0, 0).write_png(dir.join("empty.png")).is_err());

        let png = encode_png(&img);
        fs::write(dir.join("cut.png"), &png[..png.len() / 2]).expect("write");
        assert!(read_image(dir.join("cut.png")).is_err());
        fs::write(dir.join("junk.png"), b"not an image").expect("write");
        assert!(read_image(dir.join("junk.png")).is_err());
        assert!(read_image(dir.join("missing.png")).is_err());
        assert!(Channel::read_exr(dir.join("cut.png")).is_err());
    }

    #[test]
    fn accessors_and_non_finite_count() {
        let mut img = Image::new(3, 2);
        img.set(2, 1, Rgb::new(f32::NAN, 0.0, 0.0));
        img.set(0, 1, Rgb::splat(f32::INFINITY));
        img.set(1, 0, Rgb::ONE);
        assert_eq!(img.get(1, 0), Rgb::ONE);
        assert_eq!(img.pixels()[3], Rgb::splat(f32::INFINITY));
        assert_eq!(img.count_non_finite(), 2);
    }
}
