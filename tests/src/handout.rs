//! Student handouts: a buildable copy of the workspace for assignment N
//! (`cargo run --release -p tests --bin handout -- --stage a5 --out DIR`).
//!
//! The copy holds
//! * the stages before N complete (the reference solution of earlier assignments);
//! * stage N with the body of every function that *is* the assignment replaced by
//!   `todo!("…")`, its signature and doc comments (the formulas) kept;
//! * no later stage: the workspace's members, the tests crate's dependencies, and
//!   the tests, benches, examples and binaries of the tests crate that need a later
//!   stage (directly, or through a module of `tests/src/` that does) are left out,
//!   with the reference snapshots of the test files left out;
//! * everything else (`common`, `scenes`, the docs, the stage's tests and reference
//!   snapshots), so that `cargo test -p tests` compiles and fails on the
//!   assignment's tests until the student fills the bodies in.
//!
//! # The convention (docs/handouts.md)
//!
//! In a stage's sources, the body of a function that is the assignment is fenced by
//! two comment lines, each alone on its line:
//!
//! ```text
//! pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<f32> {
//!     // assignment: begin ray/sphere intersection
//!     …the reference solution…
//!     // assignment: end
//! }
//! ```
//!
//! The handout replaces the two lines and everything between them with
//! `todo!("aN: <the words after begin>")` at the same indentation. The fenced lines
//! must be the whole body (a `todo!()` stands for any return type), fences do not
//! nest, and every begin has its end. Markers outside stage N are left in place
//! (harmless comments).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The stages, in order: (short name, crate directory, crate name as in Rust code).
pub const STAGES: [(&str, &str, &str); 7] = [
    ("a1", "a1-casting", "a1_casting"),
    ("a2", "a2-shading", "a2_shading"),
    ("a3", "a3-accel", "a3_accel"),
    ("a4", "a4-antialias", "a4_antialias"),
    ("a5", "a5-shadows-reflect", "a5_shadows_reflect"),
    ("a6", "a6-refract", "a6_refract"),
    ("a7", "a7-textures", "a7_textures"),
];

/// The opening fence (what follows it on the line is the `todo!` message).
pub const BEGIN: &str = "// assignment: begin";
/// The closing fence.
pub const END: &str = "// assignment: end";

/// The stage number (1–7) of a short name `aN` or a crate directory `aN-…`.
///
/// # Errors
/// When `name` is neither.
pub fn stage_number(name: &str) -> Result<usize, String> {
    STAGES
        .iter()
        .position(|(short, dir, _)| name == *short || name == *dir)
        .map(|i| i + 1)
        .ok_or_else(|| format!("`{name}` is not a stage (a1 … a7)"))
}

/// One fenced body in a source file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Fence {
    /// 1-based line of the begin marker.
    pub begin: usize,
    /// 1-based line of the end marker.
    pub end: usize,
    /// The words after `begin`.
    pub what: String,
}

/// The fences of one source file.
///
/// # Errors
/// A begin without its end, an end without its begin, or nested fences (the
/// message names the line).
pub fn fences(text: &str) -> Result<Vec<Fence>, String> {
    let mut out = Vec::new();
    let mut open: Option<(usize, String)> = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix(BEGIN) {
            if let Some((b, _)) = &open {
                return Err(format!("line {}: `{BEGIN}` inside the fence opened on line {b}", i + 1));
            }
            open = Some((i + 1, rest.trim().to_string()));
        } else if t.starts_with(END) {
            let Some((begin, what)) = open.take() else {
                return Err(format!("line {}: `{END}` without `{BEGIN}`", i + 1));
            };
            out.push(Fence { begin, end: i + 1, what });
        }
    }
    if let Some((b, _)) = open {
        return Err(format!("line {b}: `{BEGIN}` is never closed by `{END}`"));
    }
    Ok(out)
}

/// `text` with every fenced body replaced by `todo!("<stage>: <what>")`.
///
/// # Errors
/// As [`fences`].
pub fn strip(text: &str, stage: &str) -> Result<String, String> {
    let fences = fences(text)?;
    let mut out = String::new();
    let lines: Vec<&str> = text.lines().collect();
    let mut i = 0;
    for f in &fences {
        while i + 1 < f.begin {
            out.push_str(lines[i]);
            out.push('\n');
            i += 1;
        }
        let indent: String = lines[i].chars().take_while(|c| c.is_whitespace()).collect();
        let what = if f.what.is_empty() { "this is the assignment".to_string() } else { f.what.clone() };
        let _ = writeln!(out, "{indent}todo!(\"{stage}: {}\")", what.replace('\\', "\\\\").replace('"', "\\\""));
        i = f.end;
    }
    for line in &lines[i..] {
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

/// The fences in every `.rs` file under `dir`, by path (files without any are left out).
///
/// # Errors
/// A file that cannot be read, or misplaced fences (the message names the file).
pub fn fences_under(dir: &Path) -> Result<BTreeMap<PathBuf, Vec<Fence>>, String> {
    let mut out = BTreeMap::new();
    for path in files_under(dir)? {
        if path.extension().is_some_and(|e| e == "rs") {
            let text = read(&path)?;
            let f = fences(&text).map_err(|m| format!("{}: {m}", path.display()))?;
            if !f.is_empty() {
                out.insert(path, f);
            }
        }
    }
    Ok(out)
}

fn read(path: &Path) -> Result<String, String> {
    std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: cannot create: {e}", parent.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

/// Every file under `dir`, sorted, skipping `target/`, hidden entries and the
/// snapshot tests' leftovers (`*.failed.png`, `*.heatmap.png`, `*.snap.new`).
fn files_under(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let entries = std::fs::read_dir(&d).map_err(|e| format!("{}: cannot list: {e}", d.display()))?;
        for entry in entries {
            let entry = entry.map_err(|e| format!("{}: {e}", d.display()))?;
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') || name == "target" {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else if !(name.ends_with(".failed.png") || name.ends_with(".heatmap.png") || name.ends_with(".snap.new"))
            {
                out.push(path);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// The latest stage (1–7) a Rust file mentions by crate name, 0 for none.
fn stage_used(text: &str) -> usize {
    STAGES.iter().rposition(|(_, _, krate)| mentions(text, krate)).map_or(0, |i| i + 1)
}

/// Whether `word` occurs in `text` as a whole identifier.
fn mentions(text: &str, word: &str) -> bool {
    let ident = |c: char| c.is_alphanumeric() || c == '_';
    text.match_indices(word).any(|(i, _)| {
        let before = text[..i].chars().next_back();
        let after = text[i + word.len()..].chars().next();
        !before.is_some_and(ident) && !after.is_some_and(ident)
    })
}

/// What [`write_handout`] did, for its summary.
#[derive(Clone, Debug, Default)]
pub struct HandoutSummary {
    /// Files copied (stripped ones included).
    pub files: usize,
    /// Bodies replaced by `todo!`, by file (relative to the workspace).
    pub stripped: Vec<(PathBuf, usize)>,
    /// Files of the tests crate left out because they need a later stage, or would
    /// give the assignment away (the reference renderer's test).
    pub dropped: Vec<PathBuf>,
}

/// The independent reference renderer of `tests/tests/design_reference.rs` (its folder)
/// solves a1's intersections, a2's shading, a5's shadows and mirrors, a6's refraction
/// and a7's textures in Python: no handout has it or its test.
const DESIGN_REFERENCE: (&str, &str) = ("tests/design_reference", "tests/tests/design_reference.rs");

/// Writes the handout of stage `stage` (1–7) of the workspace at `root` into `out`
/// (which must not exist yet, or be empty).
///
/// # Errors
/// An unreadable or unwritable file, misplaced fences, a stage without any, or a
/// non-empty `out`.
pub fn write_handout(root: &Path, stage: usize, out: &Path) -> Result<HandoutSummary, String> {
    if !(1..=STAGES.len()).contains(&stage) {
        return Err(format!("stage {stage} is not 1 … {}", STAGES.len()));
    }
    if out.exists() && std::fs::read_dir(out).map_err(|e| format!("{}: {e}", out.display()))?.next().is_some() {
        return Err(format!("{} is not empty: the handout goes into a new directory", out.display()));
    }
    let (short, stage_dir, _) = STAGES[stage - 1];
    let later: Vec<&str> = STAGES[stage..].iter().map(|s| s.1).collect();
    let mut summary = HandoutSummary::default();

    // The tests crate: which of its files need a later stage.
    let tests_dir = root.join("tests");
    let mut dropped = tests_files_to_drop(&tests_dir, stage)?;
    let reference_test = root.join(DESIGN_REFERENCE.1);
    if reference_test.is_file() && !dropped.contains(&reference_test) {
        dropped.push(reference_test);
    }
    let dropped_tests: Vec<String> = dropped
        .iter()
        .filter(|p| p.parent().is_some_and(|d| d.ends_with("tests/tests")))
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();

    for path in files_under(root)? {
        let rel = path.strip_prefix(root).map_err(|e| e.to_string())?.to_path_buf();
        let first = rel.components().next().map(|c| c.as_os_str().to_string_lossy().into_owned()).unwrap_or_default();
        if later.contains(&first.as_str()) || dropped.contains(&path) {
            continue;
        }
        if rel.starts_with(DESIGN_REFERENCE.0) {
            continue;
        }
        // A later stage's reference snapshots, or those of a dropped test file.
        if rel.starts_with("tests/tests/snapshots") {
            let name = rel.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            if dropped_tests.iter().any(|t| name.starts_with(&format!("{t}__"))) {
                continue;
            }
        }
        // The handout tool itself is not part of a handout.
        if rel == Path::new("tests/src/bin/handout.rs") {
            continue;
        }
        let dest = out.join(&rel);
        let is_text = path.extension().is_some_and(|e| e == "rs" || e == "toml");
        if !is_text {
            if let Some(parent) = dest.parent() {
                std::fs::create_dir_all(parent).map_err(|e| format!("{}: cannot create: {e}", parent.display()))?;
            }
            std::fs::copy(&path, &dest).map_err(|e| format!("{}: cannot copy: {e}", path.display()))?;
            summary.files += 1;
            continue;
        }
        let mut text = read(&path)?;
        if rel == Path::new("Cargo.toml") {
            text = workspace_manifest(&text, &later, stage_dir);
        } else if rel == Path::new("tests/Cargo.toml") {
            text = tests_manifest(&text, &later, &dropped);
        } else if rel == Path::new("tests/src/lib.rs") {
            text = without_modules(&text, &tests_dir.join("src"), &dropped);
        } else if first == stage_dir && path.extension().is_some_and(|e| e == "rs") {
            let n = fences(&text).map_err(|m| format!("{}: {m}", path.display()))?.len();
            if n > 0 {
                text = strip(&text, short).map_err(|m| format!("{}: {m}", path.display()))?;
                summary.stripped.push((rel.clone(), n));
                if rel.ends_with("src/lib.rs") {
                    text = with_handout_allows(&text);
                }
            }
        }
        write(&dest, &text)?;
        summary.files += 1;
    }
    if summary.stripped.is_empty() {
        return Err(format!("{stage_dir} has no `{BEGIN}` … `{END}` fences: nothing to hand out"));
    }
    // The stripped stage's lib.rs gets the allowances even when only other files had fences.
    let lib = out.join(stage_dir).join("src/lib.rs");
    let lib_text = read(&lib)?;
    if !lib_text.contains("handout: unused") {
        write(&lib, &with_handout_allows(&lib_text))?;
    }
    summary.dropped = dropped.iter().filter_map(|p| p.strip_prefix(root).ok().map(Path::to_path_buf)).collect();
    Ok(summary)
}

/// The files of the tests crate that use a stage after `stage`, directly or through a
/// module of `tests/src/` that does (the crate's `lib.rs` itself is kept). A module is
/// a file `src/NAME.rs` or a directory `src/NAME/`: all its files go together.
fn tests_files_to_drop(tests_dir: &Path, stage: usize) -> Result<Vec<PathBuf>, String> {
    let files: Vec<PathBuf> =
        files_under(tests_dir)?.into_iter().filter(|p| p.extension().is_some_and(|e| e == "rs")).collect();
    let texts: Vec<(PathBuf, String)> =
        files.iter().map(|p| read(p).map(|t| (p.clone(), t))).collect::<Result<_, _>>()?;
    let src = tests_dir.join("src");
    let module_of = |p: &Path| library_module(&src, p);
    // Modules of the library and the stage each needs: the latest any of its files names.
    let mut modules: BTreeMap<String, usize> = BTreeMap::new();
    for (p, t) in &texts {
        if let Some(m) = module_of(p) {
            let need = modules.entry(m).or_insert(0);
            *need = (*need).max(stage_used(t));
        }
    }
    // A module that uses another (`crate::stress`) needs what that one needs.
    for _ in 0..modules.len() {
        let snapshot = modules.clone();
        for (p, t) in &texts {
            let Some(name) = module_of(p) else { continue };
            let via = snapshot
                .iter()
                .filter(|(m, _)| **m != name && (mentions(t, &format!("crate::{m}")) || uses_module(t, "crate", m)))
                .map(|(_, s)| *s)
                .max()
                .unwrap_or(0);
            if let Some(need) = modules.get_mut(&name) {
                *need = (*need).max(via);
            }
        }
    }
    let mut drop = Vec::new();
    for (p, t) in &texts {
        if p.ends_with("src/lib.rs") {
            continue;
        }
        let need = match module_of(p) {
            Some(m) => modules.get(&m).copied().unwrap_or(0),
            // Tests, benches, examples and binaries: what they name and the modules they use.
            None => {
                let via = modules
                    .iter()
                    .filter(|(m, _)| mentions(t, &format!("tests::{m}")) || uses_module(t, "tests", m))
                    .map(|(_, s)| *s)
                    .max()
                    .unwrap_or(0);
                stage_used(t).max(via)
            }
        };
        if need > stage {
            drop.push(p.clone());
        }
    }
    Ok(drop)
}

/// The library module (`src/NAME.rs` or a file under `src/NAME/`) a file of the
/// tests crate belongs to; `None` for `lib.rs`, binaries and files outside `src/`.
fn library_module(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_string_lossy().into_owned();
    match first.as_str() {
        "lib.rs" | "bin" => None,
        _ => Some(first.strip_suffix(".rs").unwrap_or(&first).to_string()),
    }
}

/// Whether `text` imports module `m` of the tests library in a `use tests::{…}` (or,
/// inside the library, `use crate::{…}`) list.
fn uses_module(text: &str, krate: &str, m: &str) -> bool {
    text.match_indices(&format!("use {krate}::{{")).any(|(i, _)| {
        let rest = &text[i..];
        let list = &rest[..rest.find('}').unwrap_or(rest.len())];
        mentions(list, m)
    })
}

/// The workspace manifest without the later stages, the newest kept stage the default member.
fn workspace_manifest(text: &str, later: &[&str], stage_dir: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let t = line.trim();
        if later.iter().any(|s| t == format!("\"{s}\",") || t.starts_with(&format!("{s} = "))) {
            continue;
        }
        if t.starts_with("default-members") {
            let _ = writeln!(out, "default-members = [\"{stage_dir}\"]");
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    out
}

/// The tests crate's manifest without the later stages' dependencies and without the
/// `[[bench]]`/`[[example]]`/`[[bin]]`/`[[test]]` tables of dropped files.
fn tests_manifest(text: &str, later: &[&str], dropped: &[PathBuf]) -> String {
    let dropped_names: Vec<String> =
        dropped.iter().filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned())).collect();
    let mut out = String::new();
    let mut tables: Vec<(String, Vec<String>)> = vec![(String::new(), Vec::new())];
    for line in text.lines() {
        if line.starts_with('[') {
            tables.push((line.to_string(), Vec::new()));
        }
        if let Some(last) = tables.last_mut() {
            if !line.starts_with('[') {
                last.1.push(line.to_string());
            }
        }
    }
    for (header, lines) in tables {
        let is_target = ["[[bench]]", "[[example]]", "[[bin]]", "[[test]]"].contains(&header.trim());
        if is_target {
            let name = lines.iter().find_map(|l| {
                let l = l.trim();
                l.strip_prefix("name").map(|r| r.trim_start_matches([' ', '=']).trim_matches('"').to_string())
            });
            if name.is_some_and(|n| dropped_names.contains(&n)) {
                continue;
            }
        }
        if !header.is_empty() {
            out.push_str(&header);
            out.push('\n');
        }
        for l in lines {
            if later.iter().any(|s| l.trim().starts_with(&format!("{s}."))) {
                continue;
            }
            out.push_str(&l);
            out.push('\n');
        }
    }
    out
}

/// The tests library's `lib.rs` without the `pub mod` lines of dropped modules.
fn without_modules(text: &str, src: &Path, dropped: &[PathBuf]) -> String {
    let names: Vec<String> = dropped.iter().filter_map(|p| library_module(src, p)).collect();
    text.lines().filter(|l| !names.iter().any(|n| l.trim() == format!("pub mod {n};"))).fold(
        String::new(),
        |mut s, l| {
            s.push_str(l);
            s.push('\n');
            s
        },
    )
}

/// Inserts, after the inner doc comment of a stripped stage's `lib.rs`, the
/// allowances that keep the `todo!` bodies from drowning the build in warnings.
fn with_handout_allows(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let at = lines.iter().position(|l| !l.starts_with("//!")).unwrap_or(lines.len());
    let mut out = String::new();
    for l in &lines[..at] {
        out.push_str(l);
        out.push('\n');
    }
    out.push_str(
        "\n// handout: unused imports, variables and helpers are expected while the bodies are `todo!()`;\n\
         // delete this attribute once the assignment is done, to get those warnings back.\n\
         #![allow(unused_imports, unused_variables, unused_mut, dead_code, unreachable_code)]\n",
    );
    for l in &lines[at..] {
        out.push_str(l);
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = "/// Doc: the formula.\npub fn f(x: f32) -> f32 {\n    // assignment: begin the \"formula\"\n    x * 2.0\n    // assignment: end\n}\n";

    #[test]
    fn strips_the_fenced_body_and_keeps_the_docs() {
        let s = strip(SOURCE, "a9").unwrap();
        assert_eq!(s, "/// Doc: the formula.\npub fn f(x: f32) -> f32 {\n    todo!(\"a9: the \\\"formula\\\"\")\n}\n");
    }

    #[test]
    fn misplaced_fences_are_errors() {
        assert!(fences("// assignment: begin\n").unwrap_err().contains("never closed"));
        assert!(fences("// assignment: end\n").unwrap_err().contains("without"));
        assert!(fences("// assignment: begin\n// assignment: begin\n").unwrap_err().contains("inside"));
    }

    #[test]
    fn stage_use_is_found_by_whole_identifiers() {
        assert_eq!(stage_used("use a5_shadows_reflect::spawn;\nuse a2_shading::x;"), 5);
        assert_eq!(stage_used("let a5_shadows_reflectx = 1;"), 0);
        assert_eq!(stage_number("a4").unwrap(), 4);
        assert_eq!(stage_number("a6-refract").unwrap(), 6);
        assert!(stage_number("a8").is_err());
    }

    #[test]
    fn a_directory_module_goes_with_its_files() {
        let src = Path::new("/w/tests/src");
        assert_eq!(library_module(src, Path::new("/w/tests/src/gallery/stages.rs")).as_deref(), Some("gallery"));
        assert_eq!(library_module(src, Path::new("/w/tests/src/stress.rs")).as_deref(), Some("stress"));
        assert_eq!(library_module(src, Path::new("/w/tests/src/bin/gallery.rs")), None);
        assert_eq!(library_module(src, Path::new("/w/tests/src/lib.rs")), None);
        let lib = "pub mod gallery;\npub mod stress;\n";
        let dropped = [PathBuf::from("/w/tests/src/gallery/stages.rs")];
        assert_eq!(without_modules(lib, src, &dropped), "pub mod stress;\n");
    }

    #[test]
    fn manifests_lose_the_later_stages() {
        let ws = "members = [\n    \"a5-shadows-reflect\",\n    \"a6-refract\",\n]\ndefault-members = [\"a6-refract\"]\na6-refract = { path = \"a6-refract\" }\n";
        assert_eq!(
            workspace_manifest(ws, &["a6-refract"], "a5-shadows-reflect"),
            "members = [\n    \"a5-shadows-reflect\",\n]\ndefault-members = [\"a5-shadows-reflect\"]\n"
        );
        let t = "[dependencies]\na5-shadows-reflect.workspace = true\na6-refract.workspace = true\n\n[[bench]]\nname = \"robustness_kernels\"\nharness = false\n";
        let kept = tests_manifest(t, &["a6-refract"], &[PathBuf::from("tests/benches/robustness_kernels.rs")]);
        assert_eq!(kept, "[dependencies]\na5-shadows-reflect.workspace = true\n\n");
    }
}
