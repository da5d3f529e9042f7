//! a4's flags on the command line: a flag the chosen sampling ignores is an error or
//! a note, never silent, and a negative value gets the range message.

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_a4-antialias");

fn run(args: &[&str]) -> Output {
    let out = std::env::temp_dir().join(format!("a4-cli-{}.png", std::process::id()));
    Command::new(BIN).args(args).args(["--size", "16x16", "-o", out.to_str().unwrap()]).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn flags_the_sampling_ignores_are_errors_or_notes() {
    for flag in [["--spp", "4"], ["--sampler", "jittered"], ["--filter", "tent"], ["--filter-radius", "1"]] {
        let o = run(&["--adaptive", "0.1", flag[0], flag[1]]);
        assert_eq!(o.status.code(), Some(2), "{flag:?}");
        assert!(stderr(&o).contains("cannot be used with"), "{flag:?}: {}", stderr(&o));
    }
    let o = run(&["--max-level", "3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--adaptive"), "{}", stderr(&o));
    assert!(run(&["--adaptive", "0.1", "--max-level", "3", "-q"]).status.success());
    let o = run(&["--focus-distance", "3"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("--focus-distance has no effect without an aperture"), "{}", stderr(&o));
    let o = run(&["--adaptive", "-1"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--adaptive tolerance must be a number ≥ 0, not -1"), "{}", stderr(&o));
}
