//! The course kit on the command line, end to end with the a1-casting binary:
//! `--region` tiles and `assemble`, `suite` (and `--reference`), `grade` and
//! `compare --grade`, with their exit codes (0 PASS, 1 FAIL, 2 error).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_a1-casting");

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("a1-course-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("the binary runs")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn tiles_assemble_to_the_full_render_byte_for_byte() {
    let dir = scratch("tiles");
    let (full, t0, t1, whole) = (dir.join("full.png"), dir.join("t0.png"), dir.join("t1.png"), dir.join("whole.png"));
    assert!(run(&["-o", s(&full), "--size", "40x30", "--quiet"]).status.success());
    assert!(run(&["-o", s(&t0), "--size", "40x30", "--quiet", "--region", "0,0,17,30"]).status.success());
    assert!(
        run(&["-o", s(&t1), "--size", "40x30", "--quiet", "--region", "17,0,40,30", "--threads", "1"]).status.success()
    );
    let sidecar = std::fs::read_to_string(dir.join("t1.tile.json")).unwrap();
    assert!(
        sidecar.contains("\"width\": 40") && sidecar.contains("a1-casting") && sidecar.contains("<default>"),
        "{sidecar}"
    );
    let o = run(&["assemble", "-o", s(&whole), s(&t1), s(&t0)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&full).unwrap(), "assembled PNG differs");

    let o = run(&["assemble", "-o", s(&whole), s(&t0)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("in no tile"), "{}", stderr(&o));
    let o = run(&["-o", s(&t0), "--size", "40x30", "--quiet", "--region", "0,0,41,30"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("does not lie inside the 40×30 image"), "{}", stderr(&o));
    let o = run(&["-o", s(&t0), "--region", "5,0,5,3"]);
    assert_eq!(o.status.code(), Some(2), "clap rejects an empty region: {}", stderr(&o));
}

#[test]
fn suite_grade_and_compare_grade() {
    let dir = scratch("suite");
    let (reference, alice, bob) = (dir.join("ref"), dir.join("alice"), dir.join("bob"));
    let suite = |out: &Path, reference: bool| {
        let mut args = vec!["suite", "--out", s(out), "--only", "default", "--size", "40x30"];
        if reference {
            args.push("--reference");
        }
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    suite(&reference, true);
    suite(&alice, false);
    suite(&bob, false);
    let json = std::fs::read_to_string(reference.join("suite.json")).unwrap();
    assert!(json.contains("\"stage\": \"a1-casting\"") && json.contains("\"rule\": \"exact\""), "{json}");
    assert!(json.contains("\"rays_primary\": 1200"), "{json}");
    // Bob's image is the wrong size.
    let o = run(&["-o", s(&bob.join("default.png")), "--size", "20x30", "--quiet"]);
    assert!(o.status.success());

    let grades = dir.join("grades");
    let o = run(&["grade", "--reference", s(&reference), s(&alice), "-o", s(&grades)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(&["grade", "--reference", s(&reference), s(&alice), s(&bob), "-o", s(&grades)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let csv = std::fs::read_to_string(grades.join("grades.csv")).unwrap();
    assert!(csv.contains("alice,default,PASS") && csv.contains("bob,default,FAIL"), "{csv}");
    assert!(csv.contains("wrong size: 20×30, the reference is 40×30"), "{csv}");
    assert!(grades.join("report.html").is_file());
    let o = run(&["grade", "--reference", s(&dir.join("nothing")), s(&alice)]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));

    let o = run(&["compare", s(&reference.join("default.png")), s(&alice.join("default.png")), "--grade"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("exact: at most 0.1 %"));
    let o = run(&["compare", s(&reference.join("default.png")), s(&bob.join("default.png")), "--grade"]);
    assert_eq!(o.status.code(), Some(2), "wrong size: {}", stderr(&o));
    let o = run(&["compare", s(&reference.join("default.png")), s(&dir.join("missing.png")), "--grade"]);
    assert_eq!(o.status.code(), Some(2), "missing: {}", stderr(&o));
    // The same scene on another background: a FAIL (1), not an error.
    let default =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/default.toml")).unwrap();
    let line = default.lines().find(|l| l.starts_with("background")).unwrap();
    let other = dir.join("other.toml");
    std::fs::write(&other, default.replace(line, "background = [1, 0, 1]")).unwrap();
    let wrong = dir.join("wrong.png");
    let o = run(&[s(&other), "-o", s(&wrong), "--size", "40x30", "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = run(&["compare", s(&reference.join("default.png")), s(&wrong), "--grade"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stdout));
    assert!(String::from_utf8_lossy(&o.stdout).contains("FAIL: "));

    let o = run(&["suite", "--out", s(&dir.join("x")), "--only", "nonsense"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("has no image `nonsense`"), "{}", stderr(&o));
}
