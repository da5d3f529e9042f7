//! A bounded fuzz smoke test (issue 18 item 3): deterministic mutations of real scene
//! files — byte flips, truncations, token swaps, deleted and doubled lines, numbers
//! replaced by huge, tiny, negative and non-finite ones — each loaded by the reader of
//! its format and, where it loads, rendered at 8 × 8 by a7 (recursion, glass and
//! textures included). Every case must end in a scene or a clear error: never a
//! panic, never a hang (each case has a time limit), never a NaN pixel.
//!
//! The mutations come from a fixed hash of (file, case), so a failure names the case
//! that reproduces it; the coverage-guided fuzzing of every reader is in `fuzz/`.

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

use common::render::RenderOptions;
use common::scene;
use tests::{project_scene, shared_scenes};

/// How long one case may take (load and an 8 × 8 render) before it counts as a hang.
const LIMIT: Duration = Duration::from_secs(20);

/// A small deterministic generator (SplitMix64), seeded per case.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const NUMBERS: [&str; 14] = [
    "0",
    "-0",
    "-1",
    "1e38",
    "3.4e39",
    "-1e30",
    "1e-45",
    "99999999",
    "4294967296",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "0.5",
];

/// Mutant `case` of `text`.
fn mutate(text: &str, case: u64) -> String {
    let mut rng = Rng(case.wrapping_mul(0x2545_f491_4f6c_dd1d) ^ text.len() as u64);
    let mut bytes = text.as_bytes().to_vec();
    let rounds = 1 + rng.below(3);
    for _ in 0..rounds {
        match rng.below(7) {
            // Flip a byte.
            0 if !bytes.is_empty() => {
                let i = rng.below(bytes.len());
                bytes[i] ^= 1 << rng.below(8);
            }
            // Truncate.
            1 if !bytes.is_empty() => bytes.truncate(rng.below(bytes.len())),
            // Replace a number with an awkward one.
            2 | 3 => {
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let numbers: Vec<(usize, usize)> = number_spans(&s);
                if let Some(&(a, b)) = numbers.get(rng.below(numbers.len())) {
                    let replacement = NUMBERS[rng.below(NUMBERS.len())];
                    bytes = format!("{}{replacement}{}", &s[..a], &s[b..]).into_bytes();
                }
            }
            // Swap two tokens.
            4 => {
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let mut tokens: Vec<&str> = s.split(' ').collect();
                if tokens.len() > 1 {
                    let (i, j) = (rng.below(tokens.len()), rng.below(tokens.len()));
                    tokens.swap(i, j);
                    bytes = tokens.join(" ").into_bytes();
                }
            }
            // Delete or double a line.
            _ => {
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let mut lines: Vec<&str> = s.lines().collect();
                if !lines.is_empty() {
                    let i = rng.below(lines.len());
                    if rng.below(2) == 0 {
                        lines.remove(i);
                    } else {
                        lines.insert(i, lines[i]);
                    }
                    bytes = (lines.join("\n") + "\n").into_bytes();
                }
            }
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Byte ranges of the decimal numbers in `s`.
fn number_spans(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.' || b[i] == b'e' || b[i] == b'-') {
                i += 1;
            }
            spans.push((start, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// Loads `path` (and renders what loads at 8 × 8) in a thread of its own, within
/// [`LIMIT`]; `Err` describes a panic or a hang.
fn run_case(path: PathBuf) -> Result<(), String> {
    let (send, receive) = mpsc::channel();
    let worker = path.clone();
    std::thread::spawn(move || {
        let outcome = std::panic::catch_unwind(|| {
            let Ok(mut scene) = scene::load(&worker, &mut Vec::new()) else { return 0 };
            scene.settings.width = 8;
            scene.settings.height = 8;
            let options = a7_textures::Options::for_scene(&scene);
            match a7_textures::render(&scene, &options, &RenderOptions { threads: Some(1), ..Default::default() }) {
                Ok(out) => out.output.stats.non_finite_samples,
                Err(_) => 0,
            }
        });
        let _ = send.send(outcome.map_err(|p| {
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default()
        }));
    });
    match receive.recv_timeout(LIMIT) {
        Ok(Ok(0)) => Ok(()),
        Ok(Ok(n)) => Err(format!("{n} NaN or infinite samples")),
        Ok(Err(panic)) => Err(format!("panicked: {panic}")),
        Err(_) => Err(format!("no answer within {LIMIT:?}")),
    }
}

/// Runs `cases` mutants of each seed file (written beside it, so relative paths
/// still resolve) and fails listing every case that panicked, hung or made a NaN.
fn fuzz(name: &str, seeds: &[PathBuf], cases: u64) {
    let dir = std::env::temp_dir().join(format!("rt-fuzz-smoke-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut failures = Vec::new();
    let mut ran = 0;
    for seed in seeds {
        let text = std::fs::read_to_string(seed).unwrap_or_else(|e| panic!("{}: {e}", seed.display()));
        let ext = seed.extension().and_then(|e| e.to_str()).unwrap_or("txt");
        for case in 0..cases {
            // Beside the seed when it has relative references (TOML meshes, MTL files).
            let here = seed.parent().filter(|_| ext == "toml").unwrap_or(&dir);
            let path = here.join(format!(".fuzz-{name}-{}-{case}.{ext}", std::process::id()));
            std::fs::write(&path, mutate(&text, case)).unwrap();
            let result = run_case(path.clone());
            let _ = std::fs::remove_file(&path);
            ran += 1;
            if let Err(e) = result {
                failures.push(format!("{} case {case}: {e}", seed.display()));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(failures.is_empty(), "{} of {ran} cases failed:\n{}", failures.len(), failures.join("\n"));
    eprintln!("{ran} mutated scenes: every one loaded or was refused cleanly");
}

#[test]
fn mutated_project_scenes_load_or_fail_cleanly() {
    let seeds: Vec<PathBuf> = [
        "default.toml",
        "a1-course.toml",
        "a6-course.toml",
        "whitted-1980.toml",
        "a7-procedural.toml",
        "a4-checker-black.smf",
    ]
    .iter()
    .map(|n| project_scene(n))
    .collect();
    fuzz("project", &seeds, 250);
}

#[test]
#[cfg_attr(shared_scenes_missing, ignore = "needs the third-party scenes (docs/testing.md)")]
fn mutated_third_party_scenes_load_or_fail_cleanly() {
    let shared = shared_scenes();
    let seeds: Vec<PathBuf> = [
        "spd/tetra_s1.nff",
        "spd/balls_s1.nff",
        "spd/mount_s1.nff",
        "spd/gears_s1.nff",
        "smf/cube.smf",
        "smf/icos.smf",
        "obj/tobj_tests/cornell_box.obj",
        "obj/tobj_tests/quad.obj",
    ]
    .iter()
    .map(|n| shared.join(n))
    .collect();
    // OBJ mutants are written to a scratch folder: their MTL is not beside them, which
    // is one more thing the reader must survive.
    fuzz("shared", &seeds, 250);
}

/// Writes one mutant to stdout, to reproduce a failure:
/// `RT_FUZZ_CASE=scenes/whitted-1980.toml:120 cargo test --release -p tests --test fuzz_smoke -- --ignored --nocapture`
#[test]
#[ignore = "a tool: set RT_FUZZ_CASE=FILE:CASE"]
fn reproduce() {
    let spec = std::env::var("RT_FUZZ_CASE").expect("RT_FUZZ_CASE=FILE:CASE");
    let (file, case) = spec.rsplit_once(':').expect("FILE:CASE");
    let path = tests::workspace_root().join(file);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    println!("{}", mutate(&text, case.parse().expect("a case number")));
}

/// Found by this test (whitted-1980.toml, case 120: `ka = 1e38`): the light summed
/// over a glass path overflowed to ∞, and 0·∞ was a NaN; radiance now saturates at
/// `f32::MAX` (`common::color::saturate`).
#[test]
fn a_coefficient_of_1e38_saturates_instead_of_overflowing() {
    let mut scene = scene::load(&project_scene("whitted-1980.toml"), &mut Vec::new()).unwrap();
    (scene.settings.width, scene.settings.height) = (16, 12);
    scene.materials.iter_mut().for_each(|m| m.ka = 1e38);
    let options = a7_textures::Options::for_scene(&scene);
    let out = a7_textures::render(&scene, &options, &RenderOptions::default()).unwrap().output;
    assert_eq!(out.stats.non_finite_samples, 0);
    assert!(out.image.pixels().iter().any(|p| p.max_element() == f32::MAX), "saturated, not lost");
}

/// Found by this test (tetra_s1.nff, case 191: `f 1 0.2 0.2 1 0 -1 0 0`): a negative
/// Phong exponent made max(0, R·V)^n infinite where R·V = 0; the reader refuses it.
#[test]
fn a_negative_nff_exponent_is_an_error_at_its_line() {
    let text =
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 8 8\nf 1 0.2 0.2 1 0 -1 0 0\ns 0 0 0 1\n";
    let e = scene::nff::parse(text, std::path::Path::new("x.nff"), &mut Vec::new()).unwrap_err();
    assert!(e.message.contains("Shine must be ≥ 0, not -1") && e.line == Some(8), "{e}");
}
