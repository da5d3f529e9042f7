//! Grading: a submission's images against a reference suite, with a rule that
//! knows the stage (`compare --grade`, and `grade` for a whole class).
//!
//! Two rules, chosen per suite image by its stage ([`crate::suite::Grading`]):
//!
//! * **exact**, where the render is deterministic (one ray through each pixel
//!   centre, or a fixed pattern of them, as up to a3 and a5/a6 without
//!   supersampling): no pixel may differ from the reference by more than one 8-bit
//!   level ([`EXACT_MAX_FRACTION_OVER`] of the pixels excepted). One level is rounding: a
//!   submission that truncates (`(x * 255.0) as u8`) instead of rounding when it
//!   writes 8 bits is one level low on about half the channel values and passes,
//!   with a note in the report.
//! * **converged**, where the render is supersampled: a correct submission may place
//!   its samples differently (any correct sampler at the same count, another
//!   correct reading of adaptive's split test), so pixels are not compared with the
//!   reference's. Instead the submission's error against a converged image must be
//!   at most [`CONVERGED_FACTOR`] times the reference solution's own error at the
//!   same settings (and at least [`CONVERGED_FLOOR`] is allowed), and its primary
//!   rays at most [`RAY_FACTOR`] times the reference's (the course's "no redundant
//!   primary rays"). The error is [`converged_error`].
//!
//! The factors are calibrated on a corpus of correct and faulty variants
//! (`tests/tests/grading_calibration.rs`, table in `docs/grading.md`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};

use crate::compare::{self, Comparison};
use crate::image::{Image, read_image, write_atomic};
use crate::suite::{SuiteImage, SuiteJson};

/// The exact rule allows this fraction of the pixels (0.1 %) to differ by more than
/// one level: a correct render of the same scene moved 1000 units away rounds one
/// pixel in 7000 two levels off.
pub const EXACT_MAX_FRACTION_OVER: f32 = 0.001;

/// The converged rule: a submission's error may be this many times the reference's.
pub const CONVERGED_FACTOR: f32 = 2.0;

/// The converged rule always allows at least this error, in levels (so that a
/// reference that happens to be nearly converged does not demand the impossible).
pub const CONVERGED_FLOOR: f32 = 8.0;

/// The converged rule: a submission may trace this many times the reference's
/// primary rays (adaptive at a third of the tolerance takes 1.36×; unshared corners 2.3×).
pub const RAY_FACTOR: f32 = 1.75;

/// How one image is graded, as `suite.json` records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "snake_case")]
pub enum GradingRule {
    /// No pixel more than one 8-bit level from the reference's.
    Exact {
        /// The fraction of the pixels allowed to differ by more than one level.
        max_fraction_over_one_level: f32,
    },
    /// Error against a converged image within a factor of the reference's own.
    Converged(ConvergedRule),
}

/// The numbers of the converged rule. Those that need the converged image are
/// known only in a reference run (`suite --reference`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ConvergedRule {
    /// What the error is ([`converged_error`]).
    pub metric: String,
    /// A submission's error may be `factor` times the reference's…
    pub factor: f32,
    /// …and always at least `floor`.
    pub floor: f32,
    /// A submission may trace `ray_factor` times the reference's primary rays.
    pub ray_factor: f32,
    /// The stage's flags of the converged image.
    pub converged_flags: String,
    /// The converged image, relative to the suite directory (reference runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub converged: Option<String>,
    /// The reference solution's error against the converged image (reference runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_error: Option<f32>,
    /// The largest error that passes: max(factor · reference_error, floor).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_error: Option<f32>,
    /// The reference's primary rays (reference runs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_rays: Option<u64>,
    /// The most primary rays that pass: ⌊ray_factor · reference_rays⌋.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_rays: Option<u64>,
}

impl ConvergedRule {
    /// Records the reference solution's numbers (what `suite --reference` measures):
    /// the converged image's file, the reference's error against it and its primary
    /// rays, and the limits they give.
    pub fn set_reference(&mut self, converged: String, reference_error: f32, reference_rays: u64) {
        self.converged = Some(converged);
        self.reference_error = Some(reference_error);
        self.max_error = Some((self.factor * reference_error).max(self.floor));
        self.reference_rays = Some(reference_rays);
        self.max_rays = Some((f64::from(self.ray_factor) * reference_rays as f64) as u64);
    }
}

impl GradingRule {
    /// The exact rule with the calibrated allowance.
    #[must_use]
    pub fn exact() -> Self {
        Self::Exact { max_fraction_over_one_level: EXACT_MAX_FRACTION_OVER }
    }

    /// The converged rule with the calibrated factors, before the reference's numbers are known.
    #[must_use]
    pub fn converged(converged_flags: &str) -> Self {
        Self::Converged(ConvergedRule {
            metric: METRIC.into(),
            factor: CONVERGED_FACTOR,
            floor: CONVERGED_FLOOR,
            ray_factor: RAY_FACTOR,
            converged_flags: converged_flags.into(),
            converged: None,
            reference_error: None,
            max_error: None,
            reference_rays: None,
            max_rays: None,
        })
    }

    /// One line saying what the rule demands.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::Exact { max_fraction_over_one_level: f } => {
                format!("exact: at most {} % of the pixels off by more than one 8-bit level", 100.0 * f)
            }
            Self::Converged(c) => {
                let error = c.max_error.map_or_else(
                    || format!("≤ max({} × the reference's, {})", c.factor, c.floor),
                    |m| {
                        format!(
                            "≤ {m:.3} (reference {:.3} × {}, floor {})",
                            c.reference_error.unwrap_or(0.0),
                            c.factor,
                            c.floor
                        )
                    },
                );
                let rays = c.max_rays.map_or_else(
                    || format!("≤ {} × the reference's", c.ray_factor),
                    |m| format!("≤ {m} ({} × {})", c.ray_factor, c.reference_rays.unwrap_or(0)),
                );
                format!("converged: {} against the converged image {error}; primary rays {rays}", c.metric)
            }
        }
    }
}

/// What [`converged_error`] measures, as recorded in `suite.json`.
pub const METRIC: &str = "largest difference of a 4×4 block's mean colour, in 8-bit sRGB levels";

/// The side of the blocks [`converged_error`] averages over.
pub const BLOCK: u32 = 4;

/// The error of `image` against the converged `converged`: over the image's
/// [`BLOCK`] × [`BLOCK`] blocks of pixels (smaller ones at the right and bottom
/// edges), the largest difference of a block's mean colour (linear, each pixel
/// clamped to [0, 1] as displayed, the mean then encoded to sRGB on the 0–255 scale,
/// the largest of the three channels).
///
/// A correct supersampler's errors are zero-mean noise that the block mean averages
/// away (an unbiased estimate of each pixel *is* the converged pixel on average); a
/// fault's error — a highlight of the wrong size, a shifted edge, a wrong index of
/// refraction — is a bias that survives it, and the largest block finds it however
/// small the part of the image it touches.
///
/// # Errors
/// If the sizes differ or the images are empty.
pub fn converged_error(image: &Image, converged: &Image) -> Result<f32, String> {
    let (w, h) = (image.width(), image.height());
    if (w, h) != (converged.width(), converged.height()) {
        return Err(format!(
            "image sizes differ: {w}×{h} against the converged {}×{}",
            converged.width(),
            converged.height()
        ));
    }
    if w == 0 || h == 0 {
        return Err("cannot grade an empty image".into());
    }
    let mean = |img: &Image, x0: u32, y0: u32| {
        let (x1, y1) = ((x0 + BLOCK).min(w), (y0 + BLOCK).min(h));
        let mut sum = crate::color::Rgb::ZERO;
        for y in y0..y1 {
            for x in x0..x1 {
                sum += img.get(x, y).clamp(crate::color::Rgb::ZERO, crate::color::Rgb::ONE);
            }
        }
        sum / ((x1 - x0) * (y1 - y0)) as f32
    };
    let mut worst = 0.0f32;
    for y0 in (0..h).step_by(BLOCK as usize) {
        for x0 in (0..w).step_by(BLOCK as usize) {
            let (a, b) = (mean(image, x0, y0), mean(converged, x0, y0));
            for k in 0..3 {
                let d = 255.0 * (crate::color::linear_to_srgb(a[k]) - crate::color::linear_to_srgb(b[k]));
                worst = worst.max(d.abs());
            }
        }
    }
    Ok(worst)
}

/// PASS or FAIL.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// Within the rule.
    Pass,
    /// Outside it, or not gradeable (missing, unreadable, wrong size).
    Fail,
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Pass => "PASS",
            Verdict::Fail => "FAIL",
        })
    }
}

/// The grade of one image.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImageGrade {
    /// PASS or FAIL.
    pub verdict: Verdict,
    /// Why (the failed limits, or what is wrong with the file), plus notes.
    pub reason: String,
    /// The comparison with the reference image, when the image could be read.
    pub comparison: Option<Comparison>,
    /// The converged rule's error, when it applies.
    pub error: Option<f32>,
    /// The submission's primary rays, when its `suite.json` says.
    pub rays: Option<u64>,
    /// Whether the image was missing (for the CSV's `missing` column).
    pub missing: bool,
}

impl ImageGrade {
    /// A FAIL that could not be measured.
    #[must_use]
    pub fn ungradeable(reason: impl Into<String>, missing: bool) -> Self {
        Self { verdict: Verdict::Fail, reason: reason.into(), comparison: None, error: None, rays: None, missing }
    }
}

/// Grades `test` against `reference` under `rule`. `converged` is the converged
/// image (needed by the converged rule) and `rays` the submission's primary rays
/// (from its `suite.json`; the converged rule fails without them).
///
/// # Errors
/// If the converged rule lacks its reference numbers or converged image (the
/// reference suite was not written with `--reference`): a problem of the
/// reference, not of the submission.
pub fn grade_image(
    reference: &Image,
    test: &Image,
    rule: &GradingRule,
    converged: Option<&Image>,
    rays: Option<u64>,
) -> Result<ImageGrade, String> {
    let (rw, rh) = (reference.width(), reference.height());
    if (test.width(), test.height()) != (rw, rh) {
        return Ok(ImageGrade {
            rays,
            ..ImageGrade::ungradeable(
                format!("wrong size: {}×{}, the reference is {rw}×{rh}", test.width(), test.height()),
                false,
            )
        });
    }
    let c = compare::compare(reference, test)?;
    let mut failures = Vec::new();
    let mut error = None;
    match rule {
        GradingRule::Exact { max_fraction_over_one_level: f } => {
            if c.fraction_over_one_level() > *f {
                failures.push(format!(
                    "{} of {} pixels ({:.2} %) off by more than one level (at most {} % may be), up to {} levels",
                    c.pixels_over_one_level,
                    c.pixel_count(),
                    100.0 * c.fraction_over_one_level(),
                    100.0 * f,
                    c.max_difference
                ));
            }
        }
        GradingRule::Converged(r) => {
            let (Some(max_error), Some(max_rays), Some(converged)) = (r.max_error, r.max_rays, converged) else {
                return Err(
                    "the reference has no converged image or limits for this image (write it with `suite --reference`)"
                        .into(),
                );
            };
            let e = converged_error(test, converged)?;
            error = Some(e);
            if e > max_error {
                failures.push(format!("error {e:.3} against the converged image exceeds {max_error:.3}"));
            }
            match rays {
                Some(n) if n > max_rays => failures.push(format!("{n} primary rays exceed {max_rays}")),
                Some(_) => {}
                None => failures.push("the submission's suite.json does not give its primary rays".into()),
            }
        }
    }
    let mut notes = failures.clone();
    if failures.is_empty() {
        if let Some(note) = one_level_bias(reference, test) {
            notes.push(note);
        }
    }
    Ok(ImageGrade {
        verdict: if failures.is_empty() { Verdict::Pass } else { Verdict::Fail },
        reason: notes.join("; "),
        comparison: Some(c),
        error,
        rays,
        missing: false,
    })
}

/// A note when `test` is systematically one level below (or above) `reference`, as
/// truncating instead of rounding to 8 bits makes it.
fn one_level_bias(reference: &Image, test: &Image) -> Option<String> {
    let (a, b) = (reference.to_srgb8(), test.to_srgb8());
    let signed: i64 = a.iter().zip(&b).map(|(&x, &y)| i64::from(y) - i64::from(x)).sum();
    let mean = signed as f64 / a.len().max(1) as f64;
    (mean.abs() >= 0.25).then(|| {
        format!(
            "note: on average {:.2} levels {} than the reference (truncating instead of rounding to 8 bits?)",
            mean.abs(),
            if mean < 0.0 { "darker" } else { "brighter" }
        )
    })
}

/// Loads what grading one suite image needs from the reference directory.
struct ReferenceImage {
    entry: SuiteImage,
    image: Image,
    converged: Option<Image>,
}

fn load_reference(dir: &Path, entry: &SuiteImage) -> Result<ReferenceImage, String> {
    let image = read_image(dir.join(&entry.file)).map_err(|e| format!("reference: {e}"))?;
    let converged = match &entry.grading {
        GradingRule::Converged(r) => {
            let file = r.converged.as_ref().ok_or_else(|| {
                format!(
                    "{}: {} has no converged image: write the reference with `suite --reference`",
                    dir.join("suite.json").display(),
                    entry.name
                )
            })?;
            Some(read_image(dir.join(file)).map_err(|e| format!("reference: {e}"))?)
        }
        GradingRule::Exact { .. } => None,
    };
    Ok(ReferenceImage { entry: entry.clone(), image, converged })
}

/// Grades the image `test` against the reference `reference` the way the suite
/// beside `reference` says (its `suite.json` entry for that file name), or by the
/// exact rule when there is none: what `compare --grade` does. `rays` are the
/// submission's primary rays, if known (from the `suite.json` beside `test`).
///
/// # Errors
/// If an image cannot be read, or the reference suite lacks what its rule needs.
pub fn grade_files(reference: &Path, test: &Path) -> Result<(ImageGrade, GradingRule), String> {
    let ref_dir = reference.parent().unwrap_or(Path::new("."));
    let file = reference.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    let entry = SuiteJson::read(ref_dir).ok().and_then(|s| s.images.into_iter().find(|i| i.file == file));
    let test_image = read_image(test).map_err(|e| e.to_string())?;
    let Some(entry) = entry else {
        let image = read_image(reference).map_err(|e| e.to_string())?;
        let rule = GradingRule::exact();
        if (image.width(), image.height()) != (test_image.width(), test_image.height()) {
            return Err(compare::compare(&image, &test_image).err().unwrap_or_default());
        }
        return Ok((grade_image(&image, &test_image, &rule, None, None)?, rule));
    };
    let r = load_reference(ref_dir, &entry)?;
    if (r.image.width(), r.image.height()) != (test_image.width(), test_image.height()) {
        return Err(compare::compare(&r.image, &test_image).err().unwrap_or_default());
    }
    let test_dir = test.parent().unwrap_or(Path::new("."));
    let rays = SuiteJson::read(test_dir).ok().and_then(|s| s.image(&entry.name).map(|i| i.rays.rays_primary));
    Ok((grade_image(&r.image, &test_image, &entry.grading, r.converged.as_ref(), rays)?, entry.grading))
}

/// One row of `grades.csv`: a submission's grade for one image.
#[derive(Clone, Debug, Serialize)]
pub struct GradeRow {
    /// The submission (its directory's name).
    pub student: String,
    /// The suite image.
    pub image: String,
    /// Its grade.
    pub grade: ImageGrade,
}

/// The grades of a class.
#[derive(Clone, Debug, Default)]
pub struct ClassGrades {
    /// One row per submission × image, submissions in the order given.
    pub rows: Vec<GradeRow>,
}

impl ClassGrades {
    /// Whether every image of every submission passed.
    #[must_use]
    pub fn all_pass(&self) -> bool {
        self.rows.iter().all(|r| r.grade.verdict == Verdict::Pass)
    }
}

/// Grades every submission directory against the reference suite `reference`,
/// writing `grades.csv`, `report.html` and the report's images (`report/`) into
/// `out`, with a progress bar over the submissions when `progress` is set.
///
/// A missing, unreadable or wrong-size image, or a submission that is not a
/// directory, is a FAIL with its reason in the CSV and the report.
///
/// # Errors
/// If the reference suite cannot be read (no `suite.json`, an unreadable reference
/// image, a converged rule without its converged image), or `out` cannot be written.
pub fn grade_class(
    reference: &Path,
    submissions: &[PathBuf],
    out: &Path,
    progress: bool,
) -> Result<ClassGrades, String> {
    let suite = SuiteJson::read(reference)?;
    if suite.images.is_empty() {
        return Err(format!("{}: the suite lists no images", reference.join("suite.json").display()));
    }
    let refs = suite.images.iter().map(|e| load_reference(reference, e)).collect::<Result<Vec<_>, _>>()?;
    let report_dir = out.join("report");
    let mkdir = |d: &Path| std::fs::create_dir_all(d).map_err(|e| format!("{}: cannot create: {e}", d.display()));
    mkdir(&report_dir.join("reference"))?;
    for r in &refs {
        r.image.write_png(report_dir.join("reference").join(png_name(&r.entry.name))).map_err(|e| e.to_string())?;
    }
    let bar = if progress { ProgressBar::new(submissions.len() as u64) } else { ProgressBar::hidden() };
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} submissions {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut grades = ClassGrades::default();
    let mut names = Vec::new();
    for dir in submissions {
        let mut student =
            dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned());
        if names.contains(&student) {
            student = format!("{student}-{}", names.len() + 1);
        }
        names.push(student.clone());
        bar.set_message(student.clone());
        let student_dir = report_dir.join("students").join(safe_file_name(&student));
        mkdir(&student_dir)?;
        let sub_suite = if dir.is_dir() { SuiteJson::read(dir).ok() } else { None };
        for r in &refs {
            let grade = grade_submission_image(dir, sub_suite.as_ref(), r, &student_dir)?;
            grades.rows.push(GradeRow { student: student.clone(), image: r.entry.name.clone(), grade });
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    let csv_path = out.join("grades.csv");
    write_atomic(&csv_path, csv(&grades, &suite).as_bytes()).map_err(|e| e.to_string())?;
    let html_path = out.join("report.html");
    write_atomic(&html_path, html(&suite, &refs, &grades, &names).as_bytes()).map_err(|e| e.to_string())?;
    Ok(grades)
}

fn grade_submission_image(
    dir: &Path,
    sub_suite: Option<&SuiteJson>,
    r: &ReferenceImage,
    student_dir: &Path,
) -> Result<ImageGrade, String> {
    if !dir.is_dir() {
        return Ok(ImageGrade::ungradeable(format!("{} is not a directory", dir.display()), true));
    }
    let path = dir.join(&r.entry.file);
    if !path.exists() {
        return Ok(ImageGrade::ungradeable(format!("missing: {} not handed in", r.entry.file), true));
    }
    let image = match read_image(&path) {
        Ok(i) => i,
        Err(e) => return Ok(ImageGrade::ungradeable(format!("unreadable: {e}"), false)),
    };
    let sub_entry = sub_suite.and_then(|s| s.image(&r.entry.name));
    let mut grade =
        grade_image(&r.image, &image, &r.entry.grading, r.converged.as_ref(), sub_entry.map(|e| e.rays.rays_primary))?;
    if let Some(e) = sub_entry {
        if e.flags != r.entry.flags || e.size != r.entry.size || e.scene != r.entry.scene {
            grade.verdict = Verdict::Fail;
            let note = format!(
                "rendered with other settings ({} {}×{} `{}`, the suite's are {} {}×{} `{}`)",
                e.scene, e.size[0], e.size[1], e.flags, r.entry.scene, r.entry.size[0], r.entry.size[1], r.entry.flags
            );
            grade.reason = if grade.reason.is_empty() { note } else { format!("{note}; {}", grade.reason) };
        }
    }
    image.write_png(student_dir.join(png_name(&r.entry.name))).map_err(|e| e.to_string())?;
    if grade.comparison.is_some() {
        let (_, heat) = compare::compare_with_heatmap(&r.image, &image)?;
        heat.write_png(student_dir.join(format!("{}.heatmap.png", r.entry.name))).map_err(|e| e.to_string())?;
    }
    Ok(grade)
}

fn png_name(name: &str) -> String {
    format!("{}.png", safe_file_name(name))
}

/// `name` with anything but letters, digits, `-`, `_` and `.` replaced by `_`.
fn safe_file_name(name: &str) -> String {
    let s: String = name.chars().map(|c| if c.is_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect();
    if s.is_empty() || s.starts_with('.') { format!("_{s}") } else { s }
}

/// The header of `grades.csv`.
pub const CSV_HEADER: &str =
    "student,image,status,flip,over_one_level_percent,max_difference,error,max_error,rays,max_rays,missing,reason";

fn csv(grades: &ClassGrades, suite: &SuiteJson) -> String {
    let mut out = String::from(CSV_HEADER);
    out.push('\n');
    for row in &grades.rows {
        let g = &row.grade;
        let c = g.comparison.as_ref();
        let opt = |v: Option<String>| v.unwrap_or_default();
        let limits = match suite.image(&row.image).map(|e| &e.grading) {
            Some(GradingRule::Converged(r)) => {
                (r.max_error.map(|m| format!("{m:.4}")), r.max_rays.map(|m| m.to_string()))
            }
            _ => (None, None),
        };
        let fields = [
            row.student.clone(),
            row.image.clone(),
            g.verdict.to_string(),
            opt(c.map(|c| format!("{:.4}", c.flip_mean))),
            opt(c.map(|c| format!("{:.3}", 100.0 * c.fraction_over_one_level()))),
            opt(c.map(|c| c.max_difference.to_string())),
            opt(g.error.map(|e| format!("{e:.4}"))),
            opt(limits.0),
            opt(g.rays.map(|r| r.to_string())),
            opt(limits.1),
            g.missing.to_string(),
            g.reason.clone(),
        ];
        let line: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
        out.push_str(&line.join(","));
        out.push('\n');
    }
    out
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// Splits one CSV line written by [`csv_field`].
#[must_use]
pub fn split_csv(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted, mut chars) = (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    fields.push(field);
    fields
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn html(suite: &SuiteJson, refs: &[ReferenceImage], grades: &ClassGrades, students: &[String]) -> String {
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Grades: {stage}</title>\n<style>\n\
         body {{ font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }}\n\
         table {{ border-collapse: collapse; margin-bottom: 1.5em; }}\n\
         th, td {{ border: 1px solid #ccc; padding: 4px 8px; text-align: left; vertical-align: top; }}\n\
         td.PASS {{ background: #d7f5d7; }} td.FAIL {{ background: #f8d4d4; }}\n\
         img {{ width: 192px; image-rendering: pixelated; display: block; }}\n\
         .reason {{ max-width: 28em; font-size: 90%; }} h2 {{ margin-top: 1.5em; }}\n\
         </style></head><body>\n<h1>Grades: {stage} {version}</h1>\n",
        stage = escape(&suite.stage),
        version = escape(&suite.version)
    );
    let passed = |s: &str| grades.rows.iter().filter(|r| r.student == s && r.grade.verdict == Verdict::Pass).count();
    let all = students.iter().filter(|s| passed(s) == refs.len()).count();
    let _ = writeln!(
        h,
        "<p>{} submissions, {} images each: {all} passed every image, {} did not.</p>",
        students.len(),
        refs.len(),
        students.len() - all
    );
    h.push_str("<table><tr><th>student</th><th>passed</th>");
    for r in refs {
        let _ = write!(h, "<th>{}</th>", escape(&r.entry.name));
    }
    h.push_str("</tr>\n");
    for s in students {
        let _ = write!(
            h,
            "<tr><td><a href=\"#{}\">{}</a></td><td>{}/{}</td>",
            escape(&safe_file_name(s)),
            escape(s),
            passed(s),
            refs.len()
        );
        for row in grades.rows.iter().filter(|r| &r.student == s) {
            let v = row.grade.verdict;
            let _ = write!(h, "<td class=\"{v}\" title=\"{}\">{v}</td>", escape(&row.grade.reason));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</table>\n<h2>Rules</h2>\n<ul>\n");
    for r in refs {
        let flags = if r.entry.flags.is_empty() {
            "no flags".to_string()
        } else {
            format!("<code>{}</code>", escape(&r.entry.flags))
        };
        let _ = writeln!(
            h,
            "<li><b>{}</b> ({}, {}×{}, {flags}): {}</li>",
            escape(&r.entry.name),
            escape(&r.entry.scene),
            r.entry.size[0],
            r.entry.size[1],
            escape(&r.entry.grading.describe())
        );
    }
    h.push_str("</ul>\n");
    for s in students {
        let dir = format!("report/students/{}", safe_file_name(s));
        let _ = writeln!(
            h,
            "<h2 id=\"{}\">{} — {}/{} passed</h2>",
            escape(&safe_file_name(s)),
            escape(s),
            passed(s),
            refs.len()
        );
        h.push_str(
            "<table><tr><th>image</th><th>grade</th><th>reference</th><th>submission</th><th>FLIP heat map</th></tr>\n",
        );
        for (row, r) in grades.rows.iter().filter(|r| &r.student == s).zip(refs) {
            let g = &row.grade;
            let numbers = match (&g.comparison, g.error) {
                (Some(c), Some(e)) => format!("{c}<br>error against converged {e:.3}"),
                (Some(c), None) => c.to_string(),
                _ => String::new(),
            };
            let rays = g.rays.map(|n| format!("<br>{n} primary rays")).unwrap_or_default();
            let name = png_name(&r.entry.name);
            let theirs = if g.comparison.is_some() || !g.missing && g.reason.starts_with("wrong size") {
                format!("<img src=\"{dir}/{name}\" alt=\"submission\">")
            } else {
                "—".into()
            };
            let heat = if g.comparison.is_some() {
                format!("<img src=\"{dir}/{}.heatmap.png\" alt=\"heat map\">", escape(&safe_file_name(&r.entry.name)))
            } else {
                "—".into()
            };
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td class=\"{v}\"><b>{v}</b><div class=\"reason\">{}<br>{}{rays}</div></td>\
                 <td><img src=\"report/reference/{name}\" alt=\"reference\"></td><td>{theirs}</td><td>{heat}</td></tr>",
                escape(&r.entry.name),
                escape(&g.reason),
                escape(&numbers).replace("&lt;br&gt;", "<br>"),
                v = g.verdict,
            );
        }
        h.push_str("</table>\n");
    }
    h.push_str("</body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::Rgb;

    fn gradient(w: u32, h: u32) -> Image {
        let bytes: Vec<u8> = (0..w * h * 3).map(|i| (30 + (i % (w * 3)) * 180 / (w * 3)) as u8).collect();
        Image::from_srgb8(w, h, &bytes)
    }

    #[test]
    fn the_exact_rule_allows_one_level_and_notes_truncation() {
        let a = gradient(32, 16);
        let lower: Vec<u8> = a.to_srgb8().iter().map(|b| b - 1).collect();
        let g = grade_image(&a, &Image::from_srgb8(32, 16, &lower), &GradingRule::exact(), None, None).unwrap();
        assert_eq!(g.verdict, Verdict::Pass);
        assert!(g.reason.contains("truncating"), "{}", g.reason);
        let mut two = a.to_srgb8();
        two[7] += 2;
        let g = grade_image(&a, &Image::from_srgb8(32, 16, &two), &GradingRule::exact(), None, None).unwrap();
        assert_eq!(g.verdict, Verdict::Fail);
        assert!(g.reason.starts_with("1 of 512 pixels"), "{}", g.reason);
        let g = grade_image(&a, &gradient(16, 16), &GradingRule::exact(), None, None).unwrap();
        assert_eq!((g.verdict, g.reason.as_str()), (Verdict::Fail, "wrong size: 16×16, the reference is 32×16"));
    }

    #[test]
    fn the_converged_rule_needs_its_numbers_and_counts_rays() {
        let c = Image::filled(8, 8, Rgb::splat(0.5));
        let mut rule = GradingRule::converged("--spp 64");
        assert!(grade_image(&c, &c, &rule, Some(&c), Some(64)).is_err(), "no limits yet");
        if let GradingRule::Converged(r) = &mut rule {
            r.max_error = Some(1.0);
            r.max_rays = Some(100);
        }
        assert_eq!(grade_image(&c, &c, &rule, Some(&c), Some(100)).unwrap().verdict, Verdict::Pass);
        let g = grade_image(&c, &c, &rule, Some(&c), Some(101)).unwrap();
        assert!(g.verdict == Verdict::Fail && g.reason.contains("101 primary rays exceed 100"), "{}", g.reason);
        assert_eq!(grade_image(&c, &c, &rule, Some(&c), None).unwrap().verdict, Verdict::Fail);
        let off = Image::filled(8, 8, Rgb::splat(0.6));
        let g = grade_image(&c, &off, &rule, Some(&c), Some(1)).unwrap();
        assert!(g.verdict == Verdict::Fail && g.reason.contains("against the converged"), "{}", g.reason);
    }

    #[test]
    fn csv_fields_round_trip() {
        for s in ["plain", "a, b", "say \"hi\", then", ""] {
            assert_eq!(split_csv(&[csv_field(s), csv_field("x")].join(",")), vec![s.to_string(), "x".into()]);
        }
    }
}
