//! Student handouts (`tests::handout`, docs/handouts.md): every stage fences the
//! bodies that are its assignment; the handout of every stage builds; and the a5
//! handout's a5 tests fail (on the `todo!`s) where the full workspace's pass.
//!
//! The handouts are written under `target/handouts/` and built with one shared
//! `CARGO_TARGET_DIR` (`target/handouts/target`), so that the dependencies are
//! compiled once for all of them: `cargo check` for every stage, and one real
//! `cargo test` of the a5 handout restricted to its a5 test file.

use std::path::{Path, PathBuf};
use std::process::Command;

use tests::handout::{self, STAGES};

/// The stages whose fences are required (a7-textures gets its own when it is built).
const FENCED: std::ops::RangeInclusive<usize> = 1..=7;

fn handouts_dir() -> PathBuf {
    tests::workspace_root().join("target").join("handouts")
}

fn fresh_handout(stage: usize) -> PathBuf {
    let dir = handouts_dir().join(STAGES[stage - 1].0);
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    handout::write_handout(&tests::workspace_root(), stage, &dir).unwrap_or_else(|e| panic!("{e}"));
    dir
}

fn cargo(dir: &Path, args: &[&str]) -> std::process::Output {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    Command::new(cargo)
        .args(args)
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", handouts_dir().join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .expect("cargo runs")
}

#[test]
fn every_stage_fences_its_assignment() {
    let root = tests::workspace_root();
    for stage in FENCED {
        let (short, dir, _) = STAGES[stage - 1];
        let fences = handout::fences_under(&root.join(dir).join("src")).unwrap_or_else(|e| panic!("{e}"));
        let count: usize = fences.values().map(Vec::len).sum();
        eprintln!("{short} {dir}: {count} fenced bodies in {} files", fences.len());
        assert!(count >= 2, "{dir} fences {count} bodies");
        let lib = std::fs::read_to_string(root.join(dir).join("src/lib.rs")).unwrap();
        assert!(
            lib.contains("// assignment: begin") && lib.contains("--bin handout -- --stage"),
            "{dir}/src/lib.rs explains the convention"
        );
    }
}

#[test]
fn the_handout_of_every_stage_builds_and_the_a5_handout_fails_its_tests() {
    // cargo check every handout (all targets: tests, benches, examples, binaries).
    for stage in 1..=STAGES.len() {
        let (short, dir_name, _) = STAGES[stage - 1];
        let fenced = handout::fences_under(&tests::workspace_root().join(dir_name).join("src")).unwrap();
        if fenced.is_empty() {
            eprintln!("{short}: no fences yet, no handout");
            assert!(!FENCED.contains(&stage), "{dir_name} must fence its assignment");
            continue;
        }
        let dir = fresh_handout(stage);
        assert!(!dir.join(STAGES.get(stage).map_or("-", |s| s.1)).exists(), "{short}: later stages are left out");
        let o = cargo(&dir, &["check", "--offline", "--workspace", "--all-targets", "--quiet"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "the {short} handout does not build:\n{err}");
        assert!(!err.contains("warning: unused"), "{short}: the stripped stage warns:\n{err}");
        eprintln!("{short}: handout builds");
    }

    // The a5 handout: its a5 tests compile and fail, each on a todo!.
    let dir = handouts_dir().join("a5");
    let o =
        cargo(&dir, &["test", "--offline", "-p", "tests", "--test", "a5_shadows_reflect", "--", "--test-threads", "2"]);
    let out = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the a5 handout's tests pass without the assignment:\n{out}");
    let failed: Vec<&str> = out.lines().filter(|l| l.starts_with("test ") && l.ends_with("FAILED")).collect();
    let passed: Vec<&str> = out.lines().filter(|l| l.starts_with("test ") && l.ends_with(" ok")).collect();
    eprintln!("a5 handout: {} tests fail, {} pass:\n{}", failed.len(), passed.len(), failed.join("\n"));
    assert!(failed.len() >= 10, "most a5 tests fail:\n{out}\n{err}");
    assert!(out.contains("not yet implemented: a5:"), "they fail on the assignment's todo!s:\n{out}");
    // A test that still passes uses nothing of the assignment (e.g. a5's flags).
    for line in &passed {
        assert!(!line.contains("reference_images"), "{line}: a reference image test passes without the assignment");
    }
}

#[test]
fn handouts_leave_out_what_needs_later_stages() {
    let dir = handouts_dir().join("a3-layout");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).unwrap();
    }
    let summary = handout::write_handout(&tests::workspace_root(), 3, &dir).unwrap();
    let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
    assert!(manifest.contains("\"a3-accel\"") && !manifest.contains("a4-antialias"), "{manifest}");
    assert!(manifest.contains("default-members = [\"a3-accel\"]"));
    let tests_manifest = std::fs::read_to_string(dir.join("tests/Cargo.toml")).unwrap();
    assert!(
        !tests_manifest.contains("a5-shadows-reflect") && !tests_manifest.contains("robustness_kernels"),
        "{tests_manifest}"
    );
    assert!(dir.join("tests/tests/a3_accel.rs").is_file() && !dir.join("tests/tests/a4_antialias.rs").exists());
    assert!(dir.join("tests/tests/snapshots/a2_shading__a2_course_128.snap.png").is_file());
    assert!(!dir.join("tests/tests/snapshots/a4_antialias__a4_course_none_128.snap.png").exists());
    assert!(!dir.join("tests/src/bin/handout.rs").exists());
    // The Python reference renderer solves the assignments: in no handout.
    assert!(!dir.join("tests/design_reference").exists() && !dir.join("tests/tests/design_reference.rs").exists());
    let sah = std::fs::read_to_string(dir.join("a3-accel/src/build.rs")).unwrap();
    assert!(
        sah.contains("todo!(\"a3: the binned surface-area-heuristic split\")") && !sah.contains("// assignment: begin")
    );
    let a2 = std::fs::read_to_string(dir.join("a2-shading/src/phong.rs")).unwrap();
    assert!(a2.contains("// assignment: begin") && !a2.contains("todo!("), "earlier stages stay complete");
    assert!(summary.dropped.iter().any(|p| p.ends_with("a4_antialias.rs")));
    assert!(handout::write_handout(&tests::workspace_root(), 3, &dir).unwrap_err().contains("not empty"));
    let _ = std::fs::remove_dir_all(&dir);
}
