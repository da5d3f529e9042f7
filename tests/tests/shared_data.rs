//! The rule for tests that need the third-party scenes (`../shared/scenes` or
//! `$RT_SHARED_SCENES`): they never pass without running. Where the folder is
//! missing they are compiled as ignored and the runner's summary counts them
//! (`tests/build.rs`); under `CI=true`, or with a wrong `RT_SHARED_SCENES`, they run
//! and fail with a message saying what is missing and how to get it
//! ([`tests::shared_scenes`]).

use std::path::Path;

use tests::{HOW_TO_GET_SHARED_SCENES, locate_shared_scenes, workspace_root};

/// A wrong `RT_SHARED_SCENES` is an error naming it, not a skip: a path that does
/// not exist, a file, and a folder that is not the scene folder.
#[test]
fn a_wrong_rt_shared_scenes_is_an_error() {
    let root = workspace_root();
    let e = locate_shared_scenes(Some("/nonexistent".into()), &root).unwrap_err();
    assert!(e.starts_with("RT_SHARED_SCENES=/nonexistent is not a folder"), "{e}");
    assert!(e.ends_with(HOW_TO_GET_SHARED_SCENES), "{e}");
    let file = root.join("Cargo.toml");
    let e = locate_shared_scenes(Some(file.clone().into()), &root).unwrap_err();
    assert!(e.contains(&format!("RT_SHARED_SCENES={} is not a folder", file.display())), "{e}");
    let e = locate_shared_scenes(Some(root.join("scenes").into()), &root).unwrap_err();
    assert!(e.contains("is not the third-party scene folder: it has no spd, obj, smf sub-folder"), "{e}");
}

/// Without `RT_SHARED_SCENES`, a root with no `shared/scenes` above it is an error
/// saying where it looked and how to get the folder.
#[test]
fn a_missing_folder_is_an_error_saying_how_to_get_it() {
    let e = locate_shared_scenes(None, Path::new("/")).unwrap_err();
    assert!(e.starts_with("the third-party scenes are missing: no shared/scenes folder beside /"), "{e}");
    assert!(e.contains("RT_SHARED_SCENES is not set") && e.ends_with(HOW_TO_GET_SHARED_SCENES), "{e}");
}

/// The tests were compiled as ignored (`shared_scenes_missing`) only if the folder
/// is still missing now; if it has appeared since, this fails and says how to
/// compile them again, so that they do not stay ignored by mistake.
#[test]
fn detection_is_current() {
    let now = locate_shared_scenes(std::env::var_os(common::scene::SHARED_SCENES_ENV), &workspace_root());
    if cfg!(shared_scenes_missing) {
        match now {
            Err(e) => eprintln!("the tests that need the third-party scenes are ignored: {e}"),
            Ok(dir) => panic!(
                "the third-party scenes are at {} now, but the tests were compiled without them: run `touch \
                 tests/build.rs` and test again",
                dir.display()
            ),
        }
    }
}
