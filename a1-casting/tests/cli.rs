//! The a1-casting binary on bad input: each case is a clear error naming the file
//! (and line) with a non-zero exit, never a panic; usable files give a warning.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_a1-casting");

/// A scratch folder for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("a1-cli-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs the binary on `scene` (written into a scratch file) and expects failure
/// with every one of `expect` in the message.
fn expect_error(test: &str, scene: &str, expect: &[&str]) {
    let dir = scratch(test);
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let out = dir.join("out.png");
    let o = run(&[path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{test}: exit status {:?}, stderr: {err}", o.status);
    assert!(!err.contains("panicked"), "{test}: panicked: {err}");
    for e in expect {
        assert!(err.contains(e), "{test}: `{e}` not in: {err}");
    }
    assert!(!out.exists(), "{test}: no image is written on error");
}

const CAMERA: &str =
    "[camera]\neye = [0, 0, 5]\ndirection = [0, 0, -1]\nup = [0, 1, 0]\nfov = 45\n\n[image]\nwidth = 16\nheight = 16\n";

fn with_objects(objects: &str) -> String {
    format!("{CAMERA}\n{objects}")
}

#[test]
fn malformed_toml() {
    expect_error(
        "malformed",
        &with_objects("[[objects]]\nsphere = { center = [0, 0, 0], radius = 1\n"),
        &["scene.toml:12:"],
    );
}

#[test]
fn unknown_key_suggests_the_right_one() {
    expect_error(
        "unknown-key",
        &with_objects("[[objects]]\nsphere = { center = [0, 0, 0], raduis = 1 }\n"),
        &["scene.toml:12:", "unknown field `raduis`", "did you mean `radius`?"],
    );
}

#[test]
fn unknown_material_suggests_the_right_one() {
    let scene = with_objects(
        "[materials.red]\ncolor = [1, 0, 0]\n\n[[objects]]\nsphere = { center = [0, 0, 0], radius = 1 }\nmaterial = \"rde\"\n",
    );
    expect_error("unknown-material", &scene, &["scene.toml:16:12", "unknown material `rde`", "did you mean `red`?"]);
}

#[test]
fn missing_mesh_file() {
    expect_error(
        "missing-mesh",
        &with_objects("[[objects]]\nmesh = { file = \"nowhere.smf\" }\n"),
        &["scene.toml:12:", "nowhere.smf", "not found"],
    );
}

#[test]
fn nan_coordinate() {
    expect_error(
        "nan",
        &with_objects("[[objects]]\nsphere = { center = [0, nan, 0], radius = 1 }\n"),
        &["scene.toml:12:", "not a finite number"],
    );
}

#[test]
fn negative_radius() {
    expect_error(
        "radius",
        &with_objects("[[objects]]\nsphere = { center = [0, 0, 0], radius = -1 }\n"),
        &["scene.toml:12:", "radius must be positive"],
    );
}

#[test]
fn zero_resolution() {
    let scene = CAMERA.replace("width = 16", "width = 0");
    expect_error("resolution", &scene, &["scene.toml:8:9", "width must be at least 2"]);
}

#[test]
fn up_parallel_to_the_view_direction() {
    let scene = CAMERA.replace("up = [0, 1, 0]", "up = [0, 0, 2]");
    expect_error("vup", &scene, &["scene.toml:1:", "parallel to the view direction"]);
}

#[test]
fn missing_scene_file_and_bad_output_extension() {
    let o = run(&["/nonexistent/scene.toml", "--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("/nonexistent/scene.toml") && stderr(&o).contains("cannot read scene"),
        "{}",
        stderr(&o)
    );
    let dir = scratch("ext");
    let o = run(&["-o", dir.join("out.jpg").to_str().unwrap(), "--size", "8x8", "--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("out.jpg"), "{}", stderr(&o));
}

#[test]
fn bad_flags_are_usage_errors() {
    for args in [&["--size", "0x8"][..], &["--threads", "0"], &["--aov", "colour"]] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
}

fn shared() -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = common::scene::find_shared_scenes(root);
    if dir.is_none() {
        eprintln!("skipping: the shared scene folder was not found (set {})", common::scene::SHARED_SCENES_ENV);
    }
    dir
}

fn mesh_scene(mesh: &Path) -> String {
    with_objects(&format!("[[objects]]\nmesh = {{ file = {:?} }}\n", mesh.display().to_string()))
}

/// Every broken third-party mesh is an error naming the mesh file and its line.
#[test]
fn invalid_third_party_meshes() {
    let Some(shared) = shared() else { return };
    let cases: &[(&str, &str)] = &[
        ("obj/invalid_tinyobjloader/invalid-face-definition.obj", ":"),
        ("obj/invalid_tinyobjloader/invalid-relative-vertex-index.obj", ":1:"),
        ("obj/invalid_tinyobjloader/invalid-relative-texture-index.obj", ":"),
        ("obj/invalid_tinyobjloader/issue-140-zero-face-idx.obj", ":"),
        ("obj/invalid_tinyobjloader/invalid_index_tobj.obj", ":"),
        ("obj/invalid_tinyobjloader/test-nan.obj", ":12:"),
        ("smf/invalid/dragon.smf", ":25419:"),
    ];
    for (file, line) in cases {
        let path = shared.join(file);
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        expect_error(&name.replace('.', "-"), &mesh_scene(&path), &[name, line]);
    }
}

/// A `usemtl` whose library is missing: a warning, the default material, an image.
#[test]
fn missing_material_library_is_a_warning() {
    let Some(shared) = shared() else { return };
    let dir = scratch("mtl");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, mesh_scene(&shared.join("obj/invalid_tinyobjloader/missing_material_file.obj"))).unwrap();
    let out = dir.join("out.png");
    let o = run(&[scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("warning") && stderr(&o).contains("missing_material_file.obj"), "{}", stderr(&o));
    assert!(out.is_file());
}

/// Zero-area faces are dropped and counted, not fatal.
#[test]
fn zero_area_faces_are_dropped_and_counted() {
    let dir = scratch("degenerate");
    std::fs::write(dir.join("m.smf"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n").unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, with_objects("[[objects]]\nmesh = { file = \"m.smf\" }\n")).unwrap();
    let out = dir.join("out.png");
    let o = run(&[scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("dropped 1 zero-area faces"), "{}", stderr(&o));
}

/// The default render writes the image, AOVs and a stats JSON with the promised keys.
#[test]
fn outputs_aovs_and_stats_json() {
    let dir = scratch("outputs");
    let out = dir.join("out.png");
    let json = dir.join("stats.json");
    let o = run(&[
        "-o",
        out.to_str().unwrap(),
        "--size",
        "32x24",
        "--aov",
        "depth,normal,id",
        "--stats-json",
        json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["out.png", "out.depth.exr", "out.normal.exr", "out.id.exr", "stats.json"] {
        assert!(dir.join(f).is_file(), "{f} written");
    }
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in [
        "width",
        "height",
        "threads",
        "seconds_load",
        "seconds_build",
        "seconds_render",
        "rays_primary",
        "hits_primary",
        "rays_shadow",
        "rays_reflect",
        "rays_refract",
    ] {
        assert!(stats.get(key).is_some(), "stats JSON has `{key}`");
    }
    assert_eq!(stats["width"], 32);
    assert_eq!(stats["rays_primary"], 32 * 24);
    // The summary line: resolution, primary rays, time, Mrays/s.
    let err = stderr(&o);
    assert!(err.contains("32×24") && err.contains("768 primary rays") && err.contains("Mrays/s"), "{err}");
}

#[test]
fn compare_reports_and_grades() {
    let dir = scratch("compare");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    assert!(run(&["-o", a.to_str().unwrap(), "--size", "40x30", "--quiet"]).status.success());
    assert!(run(&["-o", b.to_str().unwrap(), "--size", "40x30", "--quiet"]).status.success());
    let heat = dir.join("heat.png");
    let o = run(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--heatmap", heat.to_str().unwrap(), "--grade"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.contains("FLIP 0.0000") && text.contains("PASS"), "{text}");
    assert!(heat.is_file());
    let c = dir.join("c.png");
    assert!(run(&["-o", c.to_str().unwrap(), "--size", "40x30", "--quiet", "--threads", "1"]).status.success());
    let small = dir.join("small.png");
    assert!(run(&["-o", small.to_str().unwrap(), "--size", "20x30", "--quiet"]).status.success());
    let o = run(&["compare", a.to_str().unwrap(), small.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "size mismatch is an error");
}

/// `info` counts what a scene holds; a render says once what this stage ignores.
#[test]
fn info_and_ignored_features() {
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.toml");
    let o = run(&["info", scene.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    for line in [
        "spheres    3",
        "triangles  2",
        "meshes     2",
        "lights       2 (1 point, 1 directional, 0 spot, 0 area)",
        "1 glass",
    ] {
        assert!(text.contains(line), "`{line}` not in:\n{text}");
    }
    let dir = scratch("ignored");
    let o = run(&["-o", dir.join("o.png").to_str().unwrap(), "--size", "16x12"]);
    let err = stderr(&o);
    assert_eq!(err.matches("ignoring 2 lights (shading arrives in a2-shading)").count(), 1, "{err}");
    assert!(err.contains("ignoring 1 transparent materials (refraction arrives in a6-refract)"), "{err}");
    let quiet = run(&["-o", dir.join("o.png").to_str().unwrap(), "--size", "16x12", "--quiet"]);
    assert!(stderr(&quiet).is_empty(), "--quiet prints nothing: {}", stderr(&quiet));
}

/// A feature whose absence would make the geometry wrong is an error, not a silent
/// wrong image: an SMF transform command (which no stage applies).
#[test]
fn geometry_features_that_cannot_be_honoured_are_errors() {
    let dir = scratch("smf-transform");
    std::fs::write(dir.join("m.smf"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nrot x 90\nf 1 2 3\n").unwrap();
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, with_objects("[[objects]]\nmesh = { file = \"m.smf\" }\n")).unwrap();
    let o = run(&[scene.to_str().unwrap(), "-o", dir.join("o.png").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("m.smf:4") && stderr(&o).contains("rot"), "{}", stderr(&o));
}
