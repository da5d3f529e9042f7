//! Decides, at build time, whether the tests that need the third-party scenes
//! (`../shared/scenes`, or `$RT_SHARED_SCENES`) are compiled as `#[ignore]`d.
//!
//! The cfg `shared_scenes_missing` is set only when all of these hold: no
//! `RT_SHARED_SCENES` is set, `CI` is not `true`, and no `shared/scenes` folder sits
//! beside the workspace or one of its ancestors (the lookup of
//! `common::scene::find_shared_scenes`). Then each such test shows in the runner's
//! summary as `ignored, needs the third-party scenes …` instead of passing without
//! running. In every other case the tests are compiled to run, and
//! `tests::shared_scenes` fails them loudly when the folder is not there (under
//! `CI=true`, or when `RT_SHARED_SCENES` names a folder that does not exist).
//!
//! The test `shared_data::detection_is_current` fails if the folder has appeared
//! since this script last ran (so that tests are not left ignored by mistake).

use std::path::{Path, PathBuf};

fn main() {
    println!("cargo::rustc-check-cfg=cfg(shared_scenes_missing)");
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=RT_SHARED_SCENES");
    println!("cargo::rerun-if-env-changed=CI");
    let ci = std::env::var("CI").is_ok_and(|v| v == "true");
    let explicit = std::env::var_os("RT_SHARED_SCENES").is_some();
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let found = beside(manifest.parent().unwrap_or(&manifest));
    if let Some(dir) = &found {
        // One file, not the folder (which cargo would scan file by file on every
        // build): if the folder goes away, this script runs again.
        println!("cargo::rerun-if-changed={}", dir.join("SOURCES.md").display());
    }
    if found.is_none() && !explicit && !ci {
        println!("cargo::rustc-cfg=shared_scenes_missing");
    }
}

/// The first `shared/scenes` folder beside `start` or one of its ancestors.
fn beside(start: &Path) -> Option<PathBuf> {
    let start = std::path::absolute(start).ok()?;
    start.ancestors().map(|a| a.join("shared").join("scenes")).find(|d| d.is_dir())
}
