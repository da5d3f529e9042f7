//! SIGINT and SIGTERM: an interrupted render leaves an existing output untouched and
//! no temporary file behind, and exits with 130 (issue 18 item 5).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_a1-casting");

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("a1-interrupt-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The files in `dir` other than `keep`.
fn others(dir: &Path, keep: &str) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != keep)
        .collect()
}

/// Starts a render of `scene` (the default scene if `None`) at `size` into `out`.
fn start(scene: Option<&Path>, out: &Path, size: &str) -> Child {
    let scene = scene.map(|s| s.to_str().unwrap().to_string());
    Command::new(BIN)
        .args(scene.iter().map(String::as_str))
        .args(["-o", out.to_str().unwrap(), "--size", size, "--threads", "1", "--quiet"])
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status().unwrap();
    assert!(ok.success(), "kill -{name}");
}

#[test]
fn an_interrupted_render_leaves_the_old_output_and_no_temporary() {
    for name in ["INT", "TERM"] {
        let dir = scratch(&format!("render-{name}"));
        let out = dir.join("out.png");
        std::fs::write(&out, b"the previous image").unwrap();
        // Brute force over the default scene at 4000 × 3000 takes several seconds.
        let child = start(None, &out, "4000x3000");
        std::thread::sleep(Duration::from_millis(700));
        signal(&child, name);
        let done = child.wait_with_output().unwrap();
        assert_eq!(done.status.code(), Some(130), "SIG{name}: {}", String::from_utf8_lossy(&done.stderr));
        assert!(String::from_utf8_lossy(&done.stderr).contains("interrupted"));
        assert_eq!(std::fs::read(&out).unwrap(), b"the previous image", "SIG{name}: the old output is untouched");
        assert_eq!(others(&dir, "out.png"), Vec::<String>::new(), "SIG{name}: nothing left behind");
    }
}

#[test]
fn an_interrupt_during_the_write_leaves_no_temporary() {
    // Wait for the temporary to appear, then interrupt: the write is either cut off
    // (exit 130, the old output untouched) or was already done (exit 0, the new image
    // in place); in both cases no temporary may remain. Which of the two happened is
    // printed; the assertion holds for both.
    let dir = scratch("write");
    let out = dir.join("out.ppm");
    std::fs::write(&out, b"the previous image").unwrap();
    // An empty scene renders at once; a large uncompressed PPM takes long enough to
    // write to be caught mid-way.
    let scene = dir.join("empty.toml");
    std::fs::write(&scene, "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 40\n").unwrap();
    let child = start(Some(&scene), &out, "6000x4000");
    let started = Instant::now();
    let mut seen = false;
    while started.elapsed() < Duration::from_secs(60) {
        if others(&dir, "out.ppm").iter().any(|n| n.starts_with(".out.ppm.tmp-")) {
            seen = true;
            break;
        }
        std::thread::sleep(Duration::from_micros(200));
    }
    signal(&child, "INT");
    let done = child.wait_with_output().unwrap();
    let contents = std::fs::read(&out).unwrap();
    match done.status.code() {
        Some(130) => {
            assert_eq!(contents, b"the previous image", "interrupted: the old output is untouched");
            eprintln!("interrupted during the write (temporary seen: {seen})");
        }
        Some(0) => {
            assert!(contents.starts_with(b"P6"), "finished: the new image is whole");
            eprintln!("the write had finished when the signal came");
        }
        other => panic!("exit {other:?}: {}", String::from_utf8_lossy(&done.stderr)),
    }
    assert_eq!(others(&dir, "out.ppm"), vec!["empty.toml".to_string()], "no temporary left behind");
}
