//! Grading a synthetic class (`common::grade::grade_class`): one perfect submission,
//! one whose camera is turned by a pixel, one with an image missing, one of the wrong
//! size, one truncated PNG, and one correct render made with another sampler. The
//! CSV must say PASS and FAIL exactly where expected, with the reasons.

use std::path::{Path, PathBuf};

use common::camera::Camera;
use common::grade::{self, GradingRule, split_csv};
use common::image::Image;
use common::render::RenderOptions;
use common::scene::{self, Scene};
use common::stats::RayStats;
use common::suite::{SuiteImage, SuiteJson};

use a4_antialias::filter::{Filter, FilterKind};
use a4_antialias::samplers::SamplerKind;
use a4_antialias::supersample::Supersampler;
use a4_antialias::{Options, Sampling};

const W: u32 = 64;
const H: u32 = 48;

fn scene() -> Scene {
    let mut s = scene::default_scene(&mut Vec::new()).unwrap();
    (s.settings.width, s.settings.height) = (W, H);
    s
}

fn shifted(s: &Scene) -> Scene {
    let cam = Camera::new(s.camera, s.settings.width, s.settings.height).unwrap();
    let mut out = s.clone();
    out.camera.view = cam.ray((s.settings.width - 1) as f32 / 2.0 + 1.0, (s.settings.height - 1) as f32 / 2.0).dir;
    out
}

fn flat(s: &Scene) -> (Image, RayStats) {
    let out = a1_casting::render(s, &RenderOptions::default()).unwrap();
    (out.image, out.stats)
}

fn aa(s: &Scene, kind: SamplerKind, spp: u32) -> (Image, RayStats) {
    let sampling = Sampling::Uniform(Supersampler { kind, spp, filter: Filter::new(FilterKind::Box), lens: false });
    let out =
        a4_antialias::render(s, &Options { sampling, ..Options::default() }, &RenderOptions::default()).unwrap().output;
    (out.image, out.stats)
}

fn record(name: &str, flags: &str, rays: RayStats, grading: GradingRule) -> SuiteImage {
    SuiteImage {
        name: name.into(),
        file: format!("{name}.png"),
        scene: "<default>".into(),
        size: [W, H],
        flags: flags.into(),
        seconds_load: 0.0,
        seconds_build: 0.0,
        seconds_render: 0.0,
        rays,
        grading,
    }
}

/// A suite directory with `flat.png` (a1) and `aa.png` (16-spp jittered) as given
/// (`None`: not handed in), and its suite.json.
fn write_suite(dir: &Path, flat: Option<&(Image, RayStats)>, aa: Option<&(Image, RayStats)>, rules: [GradingRule; 2]) {
    std::fs::create_dir_all(dir).unwrap();
    let [flat_rule, aa_rule] = rules;
    let mut images = Vec::new();
    if let Some((image, stats)) = flat {
        image.write_png(dir.join("flat.png")).unwrap();
        images.push(record("flat", "", *stats, flat_rule));
    }
    if let Some((image, stats)) = aa {
        image.write_png(dir.join("aa.png")).unwrap();
        images.push(record("aa", "--spp 16 --sampler jittered", *stats, aa_rule));
    }
    let json = SuiteJson { stage: "test".into(), version: "0".into(), reference: false, threads: 2, images };
    std::fs::write(dir.join("suite.json"), serde_json::to_string_pretty(&json).unwrap()).unwrap();
}

#[test]
fn a_synthetic_class_gets_the_expected_grades() {
    let root = std::env::temp_dir().join(format!("rt-class-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let s = scene();
    let student_rules = || [GradingRule::exact(), GradingRule::converged("--spp 256 --sampler sobol")];

    // The reference, with its converged image and limits.
    let (flat_ref, aa_ref) = (flat(&s), aa(&s, SamplerKind::Jittered, 16));
    let converged = aa(&s, SamplerKind::Sobol, 256).0;
    let reference = root.join("reference");
    let mut rules = student_rules();
    if let GradingRule::Converged(r) = &mut rules[1] {
        r.set_reference(
            "converged/aa.exr".into(),
            grade::converged_error(&aa_ref.0, &converged).unwrap(),
            aa_ref.1.rays_primary,
        );
    }
    write_suite(&reference, Some(&flat_ref), Some(&aa_ref), rules);
    std::fs::create_dir_all(reference.join("converged")).unwrap();
    converged.write_exr(reference.join("converged/aa.exr")).unwrap();

    let class = root.join("class");
    let sub = |name: &str| class.join(name);
    write_suite(&sub("perfect"), Some(&flat_ref), Some(&aa_ref), student_rules());
    let moved = shifted(&s);
    write_suite(&sub("shifted"), Some(&flat(&moved)), Some(&aa(&moved, SamplerKind::Jittered, 16)), student_rules());
    write_suite(&sub("missing"), None, Some(&aa_ref), student_rules());
    let mut small = s.clone();
    (small.settings.width, small.settings.height) = (48, 36);
    write_suite(&sub("wrong_size"), Some(&flat(&small)), Some(&aa_ref), student_rules());
    write_suite(&sub("truncated"), Some(&flat_ref), Some(&aa_ref), student_rules());
    let bytes = std::fs::read(sub("truncated").join("aa.png")).unwrap();
    std::fs::write(sub("truncated").join("aa.png"), &bytes[..bytes.len() / 2]).unwrap();
    write_suite(&sub("other_sampler"), Some(&flat_ref), Some(&aa(&s, SamplerKind::Sobol, 16)), student_rules());
    let not_a_dir = class.join("no_such_student");

    let names = ["perfect", "shifted", "missing", "wrong_size", "truncated", "other_sampler"];
    let mut submissions: Vec<PathBuf> = names.iter().map(|n| sub(n)).collect();
    submissions.push(not_a_dir);
    let out = root.join("grades");
    let grades = grade::grade_class(&reference, &submissions, &out, false).unwrap();
    assert!(!grades.all_pass());

    let csv = std::fs::read_to_string(out.join("grades.csv")).unwrap();
    eprintln!("{csv}");
    let rows: Vec<Vec<String>> = csv.lines().skip(1).map(split_csv).collect();
    let got: Vec<(String, String, String, String)> =
        rows.iter().map(|r| (r[0].clone(), r[1].clone(), r[2].clone(), r[10].clone())).collect();
    let expected = [
        ("perfect", "flat", "PASS", "false"),
        ("perfect", "aa", "PASS", "false"),
        ("shifted", "flat", "FAIL", "false"),
        ("shifted", "aa", "FAIL", "false"),
        ("missing", "flat", "FAIL", "true"),
        ("missing", "aa", "PASS", "false"),
        ("wrong_size", "flat", "FAIL", "false"),
        ("wrong_size", "aa", "PASS", "false"),
        ("truncated", "flat", "PASS", "false"),
        ("truncated", "aa", "FAIL", "false"),
        ("other_sampler", "flat", "PASS", "false"),
        ("other_sampler", "aa", "PASS", "false"),
        ("no_such_student", "flat", "FAIL", "true"),
        ("no_such_student", "aa", "FAIL", "true"),
    ];
    let expected: Vec<(String, String, String, String)> =
        expected.iter().map(|(a, b, c, d)| (a.to_string(), b.to_string(), c.to_string(), d.to_string())).collect();
    assert_eq!(got, expected);
    let reason = |student: &str, image: &str| {
        rows.iter().find(|r| r[0] == student && r[1] == image).map(|r| r[11].clone()).unwrap()
    };
    assert!(reason("shifted", "flat").contains("off by more than one level"), "{}", reason("shifted", "flat"));
    assert!(reason("shifted", "aa").contains("against the converged image"), "{}", reason("shifted", "aa"));
    assert!(reason("missing", "flat").starts_with("missing"), "{}", reason("missing", "flat"));
    assert_eq!(reason("wrong_size", "flat"), "wrong size: 48×36, the reference is 64×48");
    assert!(reason("truncated", "aa").starts_with("unreadable"), "{}", reason("truncated", "aa"));
    assert!(reason("no_such_student", "aa").contains("not a directory"));
    // The limits and numbers are in the CSV: the converged rule's max error and rays.
    let perfect_aa = rows.iter().find(|r| r[0] == "perfect" && r[1] == "aa").unwrap();
    let number = |i: usize| perfect_aa[i].parse::<f64>().unwrap_or_else(|_| panic!("column {i}: {perfect_aa:?}"));
    assert!(number(6) <= number(7) && number(8) <= number(9), "{perfect_aa:?}");

    // The report shows each student's reference, image and heat map.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("7 submissions, 2 images each: 2 passed every image, 5 did not."), "summary");
    assert!(html.contains("report/students/shifted/flat.heatmap.png") && html.contains("report/reference/aa.png"));
    assert!(out.join("report/students/shifted/flat.heatmap.png").is_file());
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn a_reference_without_suite_json_is_an_error() {
    let dir = std::env::temp_dir().join(format!("rt-class-noref-{}", std::process::id()));
    let err =
        grade::grade_class(&dir.join("nothing"), std::slice::from_ref(&dir), &dir.join("out"), false).unwrap_err();
    assert!(err.contains("suite.json") && err.contains("cannot read"), "{err}");
}
