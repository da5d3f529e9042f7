//! Shared helpers of the integration tests: where the scenes are, rendering at a
//! small size, and reference-image (snapshot) comparison.
//!
//! Reference images are insta binary snapshots (`tests/tests/snapshots/*.snap.png`),
//! compared by pixels, not bytes: a render passes when no pixel differs from the
//! pinned one by more than one 8-bit level ([`Tolerance::SNAPSHOT`]). When it does
//! not, [`check_against_reference`] writes the new image and a FLIP heat map beside
//! the snapshot and prints FLIP, the largest difference and the differing pixels.

pub mod gallery;
pub mod handout;
pub mod kernel_cost;
pub mod scenes;
pub mod stress;

use std::path::{Path, PathBuf};

use common::compare::{self, Tolerance};
use common::image::{Image, encode_png};
use common::render::RenderOptions;
use common::scene::{self, Scene};

/// The workspace root (the folder with the top-level `Cargo.toml`).
#[must_use]
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ sits in the workspace").to_path_buf()
}

/// The project's own scene `name` in `scenes/`.
#[must_use]
pub fn project_scene(name: &str) -> PathBuf {
    workspace_root().join("scenes").join(name)
}

/// How to get the third-party scenes: the end of every message about them.
pub const HOW_TO_GET_SHARED_SCENES: &str = "The third-party scenes (Haines' SPD scenes, OBJ/MTL models, the course's SMF \
     meshes; 23 MB) are not part of the repository: put the team's `shared/scenes` folder beside the checkout (so that \
     `../shared/scenes` exists), or set RT_SHARED_SCENES to where it is. Its SOURCES.md names every file's origin and \
     checksum. See docs/testing.md for the tests that need it.";

/// The sub-folders a third-party scene folder must have (a folder without them is
/// the wrong one).
const SHARED_SCENES_PARTS: [&str; 3] = ["spd", "obj", "smf"];

/// The third-party scene folder, for a test that needs it: `$RT_SHARED_SCENES`, or
/// else the `shared/scenes` folder beside the workspace (or one of its ancestors).
///
/// Such a test is declared with
/// `#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]`:
/// where the folder is missing (and `CI` is not `true`) it is compiled as ignored and
/// the runner lists it so; see `tests/build.rs`.
///
/// # Panics
/// Whenever the folder cannot be used: a test that runs without its data fails and
/// says why, it never passes without having run. That is the case under `CI=true`
/// when the folder is missing, when `RT_SHARED_SCENES` names something that is not a
/// scene folder, and for an ignored test run with `--include-ignored`.
#[must_use]
pub fn shared_scenes() -> PathBuf {
    locate_shared_scenes(std::env::var_os(scene::SHARED_SCENES_ENV), &workspace_root())
        .unwrap_or_else(|e| panic!("{e}"))
}

/// Where the third-party scenes are, given the value of `RT_SHARED_SCENES` (if set)
/// and the workspace root; the lookup [`shared_scenes`] makes, as a function that
/// can be tested.
///
/// # Errors
/// A message saying what was looked for, what was wrong and how to get the folder:
/// when `env` is set and is not a folder with `spd/`, `obj/` and `smf/` in it (a
/// wrong `RT_SHARED_SCENES` is an error, never a reason to skip), or when `env` is
/// not set and no `shared/scenes` folder is beside `root` or one of its ancestors.
pub fn locate_shared_scenes(env: Option<std::ffi::OsString>, root: &Path) -> Result<PathBuf, String> {
    let var = scene::SHARED_SCENES_ENV;
    let dir = match env {
        Some(value) => {
            let dir = PathBuf::from(value);
            if !dir.is_dir() {
                return Err(format!("{var}={} is not a folder. {HOW_TO_GET_SHARED_SCENES}", dir.display()));
            }
            dir
        }
        // The search of `scene::find_shared_scenes`, without its look at the
        // environment (which is `env` here, so that this can be tested).
        None => std::path::absolute(root)
            .ok()
            .and_then(|root| root.ancestors().map(|a| a.join("shared").join("scenes")).find(|d| d.is_dir()))
            .ok_or_else(|| {
                format!(
                    "the third-party scenes are missing: no shared/scenes folder beside {} or any folder above it, and \
                     {var} is not set. {HOW_TO_GET_SHARED_SCENES}",
                    root.display()
                )
            })?,
    };
    let missing: Vec<&str> = SHARED_SCENES_PARTS.into_iter().filter(|p| !dir.join(p).is_dir()).collect();
    if missing.is_empty() {
        Ok(dir)
    } else {
        Err(format!(
            "{} is not the third-party scene folder: it has no {} sub-folder. {HOW_TO_GET_SHARED_SCENES}",
            dir.display(),
            missing.join(", ")
        ))
    }
}

/// Loads a scene file and sets its resolution.
///
/// # Panics
/// If the scene does not load (the message is the loader's error).
#[must_use]
pub fn load_at(path: &Path, width: u32, height: u32) -> Scene {
    let mut warnings = Vec::new();
    let mut scene = scene::load(path, &mut warnings).unwrap_or_else(|e| panic!("{e}"));
    scene.settings.width = width;
    scene.settings.height = height;
    scene
}

/// Renders with a1 and checks that no sample was NaN or infinite.
///
/// # Panics
/// If the render fails or produced a non-finite sample.
#[must_use]
pub fn render_a1(scene: &Scene) -> Image {
    let out = a1_casting::render(scene, &RenderOptions::default()).expect("render");
    assert_eq!(out.stats.non_finite_samples, 0, "NaN or infinite samples");
    out.image
}

/// The insta comparator for image snapshots: decode both PNGs and accept when no
/// pixel differs by more than one 8-bit level.
#[derive(Clone, Copy, Debug, Default)]
pub struct ImageComparator;

impl insta::Comparator for ImageComparator {
    fn matches(&self, reference: &insta::Snapshot, test: &insta::Snapshot) -> bool {
        use insta::internals::SnapshotContents;
        let decode = |s: &insta::Snapshot| match s.contents() {
            SnapshotContents::Binary(Some(bytes)) => decode_png(bytes),
            _ => None,
        };
        match (decode(reference), decode(test)) {
            (Some(a), Some(b)) => compare::compare(&a, &b).is_ok_and(|c| Tolerance::SNAPSHOT.accepts(&c)),
            _ => false,
        }
    }

    fn dyn_clone(&self) -> Box<dyn insta::Comparator> {
        Box::new(*self)
    }
}

fn decode_png(bytes: &[u8]) -> Option<Image> {
    let dir = std::env::temp_dir().join(format!("rt-snapshot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let path = dir.join(format!("{:016x}.png", fxhash(bytes)));
    std::fs::write(&path, bytes).ok()?;
    let image = common::image::read_image(&path).ok();
    let _ = std::fs::remove_file(&path);
    image
}

fn fxhash(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// Compares `image` with the pinned snapshot `<test file>__<name>.snap.png` and, if
/// it differs beyond the snapshot tolerance, writes `<…>.failed.png` (the new image)
/// and `<…>.heatmap.png` (FLIP error) beside it and prints the numbers. Returns the
/// PNG bytes to hand to insta, which then passes or fails the test.
///
/// # Panics
/// Never on a difference (insta reports that); only if files cannot be written.
#[must_use]
pub fn check_against_reference(test_file: &str, name: &str, image: &Image) -> Vec<u8> {
    let stem = Path::new(test_file).file_stem().and_then(|s| s.to_str()).unwrap_or("tests");
    let dir = workspace_root().join("tests").join("tests").join("snapshots");
    if let Some(c) = diagnose(&dir.join(format!("{stem}__{name}")), image) {
        eprintln!("snapshot `{name}`: {c}");
    }
    encode_png(image)
}

/// Compares `image` with the pinned `<base>.snap.png`. On a difference beyond
/// [`Tolerance::SNAPSHOT`] it writes `<base>.failed.png` and `<base>.heatmap.png` and
/// returns a report naming them and the numbers; on a match it removes what an
/// earlier failure left behind and returns `None`.
///
/// # Panics
/// If the diagnostic files cannot be written.
#[must_use]
pub fn diagnose(base: &Path, image: &Image) -> Option<String> {
    let with = |ext: &str| PathBuf::from(format!("{}.{ext}", base.display()));
    let (pinned, failed, heat) = (with("snap.png"), with("failed.png"), with("heatmap.png"));
    let reference = match common::image::read_image(&pinned) {
        Ok(r) => r,
        Err(_) => return Some(format!("no pinned reference yet ({})", pinned.display())),
    };
    match compare::compare(&reference, image) {
        Ok(c) if Tolerance::SNAPSHOT.accepts(&c) => {
            let _ = std::fs::remove_file(&failed);
            let _ = std::fs::remove_file(&heat);
            None
        }
        Ok(c) => {
            image.write_png(&failed).expect("write the new image");
            compare::write_heatmap(&reference, image, &heat).expect("write the heat map");
            Some(format!(
                "differs from its reference: {c}\n  new image: {}\n  heat map:  {}",
                failed.display(),
                heat.display()
            ))
        }
        Err(e) => Some(e),
    }
}

/// Asserts that `image` matches the pinned reference image `name` (see
/// [`check_against_reference`]). Use it in `tests/tests/*.rs`.
#[macro_export]
macro_rules! assert_image_snapshot {
    ($name:expr, $image:expr) => {{
        let name: &str = $name;
        let bytes = $crate::check_against_reference(file!(), name, &$image);
        let mut settings = insta::Settings::clone_current();
        settings.set_comparator(Box::new($crate::ImageComparator));
        settings.set_prepend_module_to_snapshot(true);
        let name_and_extension = format!("{name}.png");
        settings.bind(|| insta::assert_binary_snapshot!(name_and_extension.as_str(), bytes));
    }};
}
