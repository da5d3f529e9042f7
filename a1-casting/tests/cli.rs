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

// The broken third-party meshes (tinyobjloader's invalid files, the course's
// invalid dragon.smf) are tested in tests/tests/third_party_files.rs, with the other
// tests that need ../shared/scenes: each names its file and line exactly.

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
    // Each AOV file holds its own quantity: an id of one of the default scene's 7
    // objects, or −1 exactly where the depth is +∞; a finite positive depth and a unit
    // normal wherever something was hit.
    let id = common::image::Channel::read_exr(dir.join("out.id.exr")).unwrap();
    let depth = common::image::Channel::read_exr(dir.join("out.depth.exr")).unwrap();
    let normal = common::image::read_image(dir.join("out.normal.exr")).unwrap();
    assert_eq!((id.width(), id.height(), depth.width(), normal.height()), (32, 24, 32, 24));
    let (mut hits, mut misses) = (0, 0);
    for ((&i, &d), n) in id.pixels().iter().zip(depth.pixels()).zip(normal.pixels()) {
        assert!(i.fract() == 0.0 && (-1.0..7.0).contains(&i), "id {i}");
        if i < 0.0 {
            misses += 1;
            assert_eq!(d, f32::INFINITY, "a miss has depth +inf");
        } else {
            hits += 1;
            assert!(d.is_finite() && d > 0.0, "depth {d} of a hit");
            assert!((n.length() - 1.0).abs() < 1e-5, "normal {n} of a hit");
        }
    }
    assert!(hits > 100 && misses > 10, "{hits} hits, {misses} misses");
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

/// `compare` prints the numbers and `--grade` the verdict, with the exit code a
/// grading script reads: 0 for PASS, 1 for FAIL.
#[test]
fn compare_reports_and_grades() {
    let dir = scratch("compare");
    let path = |name: &str| dir.join(name).to_str().unwrap().to_string();
    assert!(run(&["-o", &path("a.png"), "--size", "40x30", "--quiet"]).status.success());
    assert!(run(&["-o", &path("b.png"), "--size", "40x30", "--quiet", "--threads", "1"]).status.success());
    let o = run(&["compare", &path("a.png"), &path("b.png"), "--heatmap", &path("heat.png"), "--grade"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}{}", stderr(&o));
    assert!(text.contains("FLIP 0.0000") && text.contains("max diff 0 levels"), "any thread count, same image: {text}");
    assert!(text.contains("PASS") && !text.contains("FAIL"), "{text}");
    assert!(dir.join("heat.png").is_file());

    // A 12×12 block gone magenta: 144 of 1200 pixels (12 %) off by more than one
    // level, far over the 0.5 % the grading tolerance allows.
    let a = common::image::read_image(path("a.png")).unwrap();
    let mut broken = a.clone();
    for y in 9..21 {
        for x in 14..26 {
            broken.set(x, y, common::math::Vec3::new(1.0, 0.0, 1.0));
        }
    }
    broken.write_png(path("broken.png")).unwrap();
    let o = run(&["compare", &path("a.png"), &path("broken.png"), "--grade"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "FAIL exits with 1: {text}{}", stderr(&o));
    assert!(text.contains("FAIL") && !text.contains("PASS"), "{text}");
    assert!(text.contains("of 1200 pixels differ by more than 1 level"), "{text}");
    // Without --grade the same pair is only reported: exit 0, no verdict.
    let o = run(&["compare", &path("a.png"), &path("broken.png")]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(!text.contains("FAIL") && !text.contains("PASS"), "{text}");

    assert!(run(&["-o", &path("small.png"), "--size", "20x30", "--quiet"]).status.success());
    let o = run(&["compare", &path("a.png"), &path("small.png")]);
    assert_eq!(o.status.code(), Some(1), "size mismatch is an error");
    assert!(stderr(&o).contains("image sizes differ"), "{}", stderr(&o));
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

/// A render that needs more memory than the machine has (or `--max-memory` allows) is
/// refused before it allocates: exit 1 and a message with the size, the need and the
/// limit, never the allocator's abort (exit 134).
#[test]
fn renders_too_big_for_memory_are_refused() {
    let dir = scratch("memory");
    let nff = dir.join("huge.nff");
    std::fs::write(
        &nff,
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 99999999 99999999\nb 0 0 0\nf 1 0 0 1 0 0 0 0\ns 0 0 0 1\n",
    )
    .unwrap();
    let out = dir.join("out.png");
    let o = run(&[nff.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("99999999×99999999 needs 120 PB for the image (160 PB in all)"), "{err}");
    assert!(err.contains("this machine has") || err.contains("--max-memory is"), "{err}");

    // The cap is the user's when given: a 512² render needs about 4 MB.
    let size = ["--size", "512x512", "-o", out.to_str().unwrap(), "--quiet"];
    let o = run(&[&size[..], &["--max-memory", "4MB"]].concat());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("512×512 needs 3.1 MB for the image (4.2 MB in all); --max-memory is 4.0 MB"), "{err}");
    assert!(!out.exists(), "nothing is written");
    let o = run(&[&size[..], &["--max-memory", "6MB"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    // A tile of a huge frame needs only its own pixels.
    let o = run(&["--size", "100000x100000", "--region", "0,0,32,32", "-o", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["--max-memory", "lots"]);
    assert_eq!(o.status.code(), Some(2), "a bad size is a usage error");
}

/// The command line as a new user meets it: outputs checked before the render, a
/// reader that closes the pipe, a directory or a second scene, a heat map's format,
/// a model with only zero-area faces, `RT_SHARED_SCENES` pointing nowhere.
#[test]
fn the_command_line_as_a_new_user_meets_it() {
    let dir = scratch("new-user");
    let out = dir.join("out.png");
    let o_out = out.to_str().unwrap();

    // A bad --stats-json is refused before the render: the image is not written either.
    let missing = dir.join("no-such-dir").join("stats.json");
    let o = run(&["-o", o_out, "--quiet", "--stats-json", missing.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no-such-dir does not exist"), "{}", stderr(&o));
    assert!(!out.exists(), "nothing rendered for a path that cannot be written");
    let o = run(&["-o", dir.join("out.jpg").to_str().unwrap(), "--quiet"]);
    assert!(stderr(&o).contains("unsupported extension .jpg (use .png, .exr, .ppm)"), "{}", stderr(&o));

    // `info` and `compare` into a reader that has gone: quiet, and the verdict's status kept.
    assert!(run(&["-o", o_out, "--quiet", "--size", "24x16"]).status.success());
    let other = dir.join("other.png");
    assert!(run(&["-o", other.to_str().unwrap(), "--quiet", "--size", "24x16", "--threads", "1"]).status.success());
    std::fs::write(dir.join("black.ppm"), [b"P6\n24 16\n255\n".as_slice(), &[0u8; 24 * 16 * 3]].concat()).unwrap();
    let closed_pipe = |args: &[&str]| {
        let mut child = Command::new(BIN)
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take()); // the reader goes away before anything is printed
        child.wait_with_output().unwrap()
    };
    let o = closed_pipe(&["info", concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/default.toml")]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    let black = dir.join("black.ppm");
    let o = closed_pipe(&["compare", "--grade", o_out, black.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1), "FAIL stays FAIL: {}", stderr(&o));
    let o = closed_pipe(&["compare", "--grade", o_out, other.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "PASS stays PASS: {}", stderr(&o));

    // The heat map is written in the format its name asks for, or refused.
    let exr = dir.join("heat.exr");
    assert!(run(&["compare", o_out, black.to_str().unwrap(), "--heatmap", exr.to_str().unwrap()]).status.success());
    assert!(std::fs::read(&exr).unwrap().starts_with(&[0x76, 0x2f, 0x31, 0x01]), "OpenEXR's magic number");
    let o = run(&["compare", o_out, black.to_str().unwrap(), "--heatmap", dir.join("heat.jpg").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unsupported extension .jpg"), "{}", stderr(&o));

    // A directory, or a second scene.
    let o = run(&[dir.to_str().unwrap(), "-o", o_out, "--quiet"]);
    assert!(stderr(&o).contains("is a directory: give a scene file"), "{}", stderr(&o));
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/a1-course.toml");
    let o = run(&[scene, "extra.toml", "-o", o_out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`extra.toml`: a render takes one scene"), "{}", stderr(&o));

    // Every face of zero area.
    let obj = dir.join("flat.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n").unwrap();
    let o = run(&[obj.to_str().unwrap(), "-o", o_out, "--quiet"]);
    assert!(stderr(&o).contains("all of its 2 faces have zero area"), "{}", stderr(&o));

    // A scene that needs the shared folder (a1-course's bunny), with RT_SHARED_SCENES
    // pointing nowhere.
    let o = Command::new(BIN)
        .args([scene, "-o", o_out, "--quiet"])
        .env("RT_SHARED_SCENES", dir.join("nowhere"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("RT_SHARED_SCENES is `") && stderr(&o).contains("which is not a folder"),
        "{}",
        stderr(&o)
    );
}
