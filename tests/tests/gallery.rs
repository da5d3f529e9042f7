//! The evolution gallery (issue 14): a small gallery (3 scenes, 64 pixels wide) is
//! generated, checked on disk, and opened from disk in headless Chromium, which must
//! show every image, one cell per (scene, stage), the numbers of `gallery.json`, a
//! working full view, and no console error; a screenshot is saved beside it.
//!
//! This file has its own test harness (libtest-mimic) so that the browser test can
//! be marked *ignored* at run time when Chromium is not installed: `cargo test` then
//! lists it as ignored and says why. Under `CI=true` a missing Chromium fails instead
//! (`.ci/run` installs it). It never passes without having run.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use libtest_mimic::{Arguments, Failed, Trial};
use serde_json::Value;
use tests::gallery::{Gallery, browser, generate, page, scenes, stages};

/// The scenes of the test gallery: the default scene (lights, mirrors, glass), the
/// course's first scene (no lights) and Whitted's (a mirror ball and a glass one).
const SCENES: &str = "default,a1-course,whitted-1980";
/// Width of the test gallery's renders.
const SIZE: u32 = 64;

fn out_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("gallery")
}

/// Generates the test gallery once (the first trial that needs it does).
fn gallery() -> Result<&'static Gallery, Failed> {
    static GALLERY: OnceLock<Result<Gallery, String>> = OnceLock::new();
    GALLERY
        .get_or_init(|| {
            let root = tests::workspace_root();
            let (specs, skipped) = scenes::select(&root, SCENES)?;
            let config = generate::Config {
                root,
                out: out_dir(),
                size: SIZE,
                scenes: specs,
                skipped,
                threads: None,
                progress: false,
                use_cache: true,
                command: format!("tests/tests/gallery.rs (--size {SIZE} --scenes {SCENES})"),
            };
            generate::generate(&config)
        })
        .as_ref()
        .map_err(|e| Failed::from(format!("generating the gallery: {e}")))
}

fn check(ok: bool, msg: impl FnOnce() -> String) -> Result<(), Failed> {
    if ok { Ok(()) } else { Err(msg().into()) }
}

/// Every (scene, stage) has its files and numbers; the JSON on disk is the gallery.
fn files_and_numbers() -> Result<(), Failed> {
    let g = gallery()?;
    let out = out_dir();
    check(g.scenes.len() == 3, || format!("3 scenes expected, got {}", g.scenes.len()))?;
    check(g.stages.len() == stages::STAGES.len(), || "one column a stage".into())?;
    let on_disk: Gallery = serde_json::from_slice(&std::fs::read(out.join("gallery.json"))?)?;
    let (disk, run) = (serde_json::to_string(&on_disk)?, serde_json::to_string(g)?);
    if disk != run {
        let at = disk.bytes().zip(run.bytes()).take_while(|(a, b)| a == b).count();
        let near = |s: &str| s.get(at.saturating_sub(80)..(at + 80).min(s.len())).unwrap_or("").to_string();
        return Err(format!(
            "gallery.json differs from the run: on disk …{}…, in the run …{}…",
            near(&disk),
            near(&run)
        )
        .into());
    }
    for name in ["index.html", "gallery.md"] {
        check(out.join(name).is_file(), || format!("{name} missing"))?;
    }
    let root = tests::workspace_root();
    for st in &g.stages {
        check(root.join(&st.doc).is_file(), || format!("{} does not exist", st.doc))?;
        let copy = out.join(page::source_page_path(st));
        check(copy.is_file(), || format!("{} missing", copy.display()))?;
    }
    // a7 re-exports a6 until it is built, and the page says so.
    let a7 = g.stages.last().ok_or("no stages")?;
    let built = !std::fs::read_to_string(root.join(&a7.doc))?.contains("pub use a6_refract::*");
    check(built == a7.renders_as.is_none(), || format!("a7 renders_as {:?}", a7.renders_as))?;
    for scene in &g.scenes {
        check(out.join(&scene.reference.image).is_file(), || format!("{} missing", scene.reference.image))?;
        check(scene.stages.len() == g.stages.len(), || format!("{}: one entry a stage", scene.name))?;
        for (i, e) in scene.stages.iter().enumerate() {
            let mut files = vec![&e.render.image, &e.error_map];
            files.extend(&e.change_map);
            files.extend(e.aovs.iter().map(|a| &a.image));
            for f in files {
                check(out.join(f).is_file(), || format!("{f} missing"))?;
            }
            check(e.change_map.is_some() == (i > 0), || {
                format!("{} {}: change map iff not first", scene.name, e.stage)
            })?;
            check(e.flip_mean.is_finite() && e.flip_mean >= 0.0 && e.rmse.is_finite(), || format!("{e:?}"))?;
            check(e.render.rays_primary > 0, || format!("{} {}: no camera rays", scene.name, e.stage))?;
            check(e.aovs.len() == 3, || format!("{} {}: cost, density, tree", scene.name, e.stage))?;
        }
        // a3 is a2 with a BVH: the same image.
        check(scene.stages[2].change_pixels == Some(0), || format!("{}: a3 changed a2's image", scene.name))?;
        // The last stage is what the reference converges to: closer than a1.
        check(scene.stages[6].flip_mean < scene.stages[0].flip_mean, || {
            format!("{}: a7 not closer than a1", scene.name)
        })?;
    }
    // a1 knows no lights and says so; a2 says when a scene has none.
    let a1 = g.cell("default", "a1").ok_or("default a1")?;
    check(a1.ignored.iter().any(|l| l.starts_with("a1-casting: ignoring 2 lights")), || format!("{:?}", a1.ignored))?;
    let unlit = g.cell("a1-course", "a2").ok_or("a1-course a2")?;
    check(unlit.notes.iter().any(|l| l.contains("no lights")), || format!("{:?}", unlit.notes))?;
    // Shadows and mirrors arrive in a5, glass in a6: their rays from there on, none before.
    let ray = |stage: &str| g.cell("default", stage).map(|e| e.render.clone()).ok_or(stage.to_string());
    let (a4, a5, a6) = (ray("a4")?, ray("a5")?, ray("a6")?);
    check(a4.rays_shadow == 0 && a5.rays_shadow > 0 && a5.rays_reflect > 0 && a5.rays_refract == 0, || {
        format!("a4 {a4:?}, a5 {a5:?}")
    })?;
    check(a6.rays_refract > 0, || format!("a6 {a6:?}"))?;
    let md = std::fs::read_to_string(out.join("gallery.md"))?;
    check(md.contains("| default |") && md.contains("| whitted-1980 |"), || format!("gallery.md: {md}"))?;
    Ok(())
}

/// A second run takes every render from the cache and gives the same numbers.
fn cache_reuses_renders() -> Result<(), Failed> {
    let first = gallery()?;
    let root = tests::workspace_root();
    let (specs, skipped) = scenes::select(&root, "default")?;
    let config = generate::Config {
        root,
        out: out_dir().with_file_name("gallery-cache-check"),
        size: SIZE,
        scenes: specs,
        skipped,
        threads: None,
        progress: false,
        use_cache: true,
        command: "cache check".into(),
    };
    let _ = generate::generate(&config)?;
    let again = generate::generate(&config)?;
    check(again.generator.rendered == 0 && again.generator.cached == 1 + stages::STAGES.len(), || {
        format!("second run rendered {} and reused {}", again.generator.rendered, again.generator.cached)
    })?;
    let a = &again.scenes[0];
    let b = first.scenes.iter().find(|s| s.name == "default").ok_or("default")?;
    for (x, y) in a.stages.iter().zip(&b.stages) {
        check(x.flip_mean == y.flip_mean && x.render.rays_total == y.render.rays_total, || {
            format!(
                "{}: cached {} / {} vs {} / {}",
                x.stage, x.flip_mean, x.render.rays_total, y.flip_mean, y.render.rays_total
            )
        })?;
    }
    Ok(())
}

const INSPECT: &str = r#"(() => ({
  images: [...document.images].map(i => ({ src: i.getAttribute('src'), w: i.naturalWidth, h: i.naturalHeight })),
  rows: [...document.querySelectorAll('#gallery tbody tr')].map(tr => tr.dataset.scene),
  columns: [...document.querySelectorAll('#gallery thead th.stage[data-stage]')].map(th => th.dataset.stage),
  docs: [...document.querySelectorAll('#gallery thead a.doc')].map(a => ({ hash: a.hash, found: !!document.getElementById(a.hash.slice(1)) })),
  sources: [...document.querySelectorAll('#gallery thead a.more')].map(a => a.href),
  plots: document.querySelectorAll('#gallery tbody svg.plot').length,
  cells: [...document.querySelectorAll('#gallery td.cell:not(.ref)')].map(td => ({
    scene: td.dataset.scene, stage: td.dataset.stage,
    numbers: Object.fromEntries([...td.querySelectorAll('[data-key]')].map(e => [e.dataset.key, e.textContent])),
  })),
}))()"#;

const VIEWER_IMAGES: &str = r#"(async () => {
  const v = document.getElementById('viewer');
  const imgs = [...v.querySelectorAll('img')];
  await Promise.all(imgs.map(i => i.complete ? 0 : new Promise(r => { i.onload = r; i.onerror = r; })));
  return { open: !v.hidden, title: document.getElementById('v-title').textContent, widths: imgs.map(i => i.naturalWidth) };
})()"#;

/// The page in headless Chromium, from disk.
fn in_browser(exe: &Path) -> Result<(), Failed> {
    gallery()?;
    let out = out_dir();
    // The numbers the page must show are gallery.json's, as written.
    let g: &Gallery = &serde_json::from_slice(&std::fs::read(out.join("gallery.json"))?)?;
    let mut b = browser::Browser::launch(exe, 1600, 1000)?;
    b.open(&browser::file_url(&out.join("index.html")))?;
    let page = b.eval(INSPECT)?;

    let images = page["images"].as_array().ok_or("no images")?;
    let expected_images = g
        .scenes
        .iter()
        .map(|s| {
            1 + s
                .stages
                .iter()
                .map(|e| {
                    2 + usize::from(e.change_map.is_some())
                        + usize::from(g.stages.iter().any(|st| st.id == e.stage && st.explains.is_some()))
                })
                .sum::<usize>()
        })
        .sum::<usize>();
    check(images.len() == expected_images, || {
        format!("{} images on the page, {expected_images} expected", images.len())
    })?;
    let broken: Vec<&Value> = images.iter().filter(|i| i["w"].as_u64().unwrap_or(0) == 0).collect();
    check(broken.is_empty(), || format!("images that did not load: {broken:?}"))?;

    let names = |v: &Value| -> Vec<String> {
        v.as_array().map(|a| a.iter().filter_map(|x| x.as_str().map(String::from)).collect()).unwrap_or_default()
    };
    let scenes: Vec<String> = g.scenes.iter().map(|s| s.name.clone()).collect();
    let stage_ids: Vec<String> = g.stages.iter().map(|s| s.id.clone()).collect();
    check(names(&page["rows"]) == scenes, || format!("rows {:?}, scenes {scenes:?}", page["rows"]))?;
    check(names(&page["columns"]) == stage_ids, || format!("columns {:?}", page["columns"]))?;
    check(page["plots"].as_u64() == Some(scenes.len() as u64), || format!("{} plots", page["plots"]))?;
    // Each column names its stage's docs (in the page) and its lib.rs (a page beside it).
    let docs = page["docs"].as_array().ok_or("no doc links")?;
    check(docs.len() == stage_ids.len() && docs.iter().all(|d| d["found"] == true), || format!("doc links {docs:?}"))?;
    let sources = names(&page["sources"]);
    check(sources.len() == stage_ids.len(), || format!("source links {sources:?}"))?;
    for href in &sources {
        let path = href.strip_prefix("file://").ok_or_else(|| format!("source link {href} is not a file"))?;
        check(Path::new(path).is_file(), || format!("source link {href} goes nowhere"))?;
    }

    let cells = page["cells"].as_array().ok_or("no cells")?;
    check(cells.len() == scenes.len() * stage_ids.len(), || format!("{} cells", cells.len()))?;
    let mut seen = BTreeSet::new();
    for c in cells {
        let (scene, stage) = (c["scene"].as_str().unwrap_or(""), c["stage"].as_str().unwrap_or(""));
        check(seen.insert((scene.to_string(), stage.to_string())), || format!("two cells for {scene} {stage}"))?;
        let entry = g.cell(scene, stage).ok_or_else(|| format!("cell {scene} {stage} is not in gallery.json"))?;
        let shown = c["numbers"].as_object().ok_or("no numbers")?;
        let keys: Vec<&str> = shown.keys().map(String::as_str).collect();
        check(keys.len() == page::SHOWN_KEYS.len(), || format!("{scene} {stage}: numbers {keys:?}"))?;
        for key in page::SHOWN_KEYS {
            let want = page::shown(key, entry).ok_or(key)?;
            let got = shown.get(key).and_then(Value::as_str).unwrap_or("(missing)");
            check(got == want, || format!("{scene} {stage}: {key} shows {got}, gallery.json has {want}"))?;
        }
    }

    // The full view: a click opens it with this stage and the one before, loaded.
    b.eval("document.querySelector('td.cell[data-scene=\"default\"][data-stage=\"a4\"]').click()")?;
    let v = b.eval(VIEWER_IMAGES)?;
    check(v["open"] == true, || "the full view did not open".into())?;
    let widths = v["widths"].as_array().ok_or("no viewer images")?;
    check(widths.len() == 2 && widths.iter().all(|w| w.as_u64().unwrap_or(0) > 0), || format!("viewer images {v}"))?;
    check(v["title"].as_str().is_some_and(|t| t.contains("a4")), || format!("viewer title {}", v["title"]))?;
    for step in [
        "document.querySelector('#v-modes button[data-mode=\"change\"]').click()",
        "document.querySelector('#v-modes button[data-mode=\"density\"]').click()",
        "document.getElementById('v-layout').click()",
        "document.getElementById('v-next').click()",
        "document.getElementById('v-toggle').click()",
    ] {
        b.eval(step)?;
        let v = b.eval(VIEWER_IMAGES)?;
        let ok = v["widths"].as_array().is_some_and(|w| w.len() == 2 && w.iter().all(|x| x.as_u64().unwrap_or(0) > 0));
        check(ok, || format!("after {step}: {v}"))?;
    }
    b.screenshot(&out.join("viewer.png"), browser::Shot::Viewport, 1.0)?;
    b.eval("document.getElementById('v-close').click()")?;
    check(b.eval("document.getElementById('viewer').hidden")? == true, || "the full view did not close".into())?;

    let shot = out.join("screenshot.png");
    let (w, h) = b.screenshot(&shot, browser::Shot::Through("#gallery"), 1.0)?;
    check(w >= 800 && h >= 400, || format!("screenshot {w} × {h}"))?;
    let img = common::image::read_image(&shot)?;
    check(img.width() == w && img.height() == h, || "screenshot size".into())?;

    // A stage's lib.rs page opens from disk too.
    b.open(&sources[0])?;
    let title = b.eval("document.title")?;
    check(title.as_str().is_some_and(|t| t.ends_with("src/lib.rs")), || format!("source page title {title}"))?;

    let errors = b.console_errors();
    check(errors.is_empty(), || format!("the console shows errors:\n{}\n{}", errors.join("\n"), b.stderr_tail()))?;
    eprintln!(
        "gallery_in_browser: {} images, {} cells checked; screenshot {}",
        images.len(),
        cells.len(),
        shot.display()
    );
    Ok(())
}

fn main() {
    let args = Arguments::from_args();
    let ci = std::env::var("CI").is_ok_and(|v| v == "true" || v == "1");
    let browser_trial = match browser::find_chromium() {
        Some(exe) => Trial::test("gallery_in_browser", move || in_browser(&exe)),
        None if ci => Trial::test("gallery_in_browser", || {
            Err("Chromium is not installed, and CI=true needs the browser test: .ci/run installs Debian's `chromium` \
                 (apt-get install -y chromium); or set $CHROMIUM to a Chromium/Chrome executable"
                .into())
        }),
        None => {
            eprintln!(
                "gallery_in_browser: SKIPPED (ignored): Chromium is not installed. Install Debian's `chromium` \
                 (apt-get install -y chromium) or set $CHROMIUM to run it; under CI=true this test fails instead."
            );
            Trial::test("gallery_in_browser", || Err("Chromium is not installed".into())).with_ignored_flag(true)
        }
    };
    let trials = vec![
        Trial::test("gallery_files_and_numbers", files_and_numbers),
        Trial::test("gallery_cache_reuses_renders", cache_reuses_renders),
        browser_trial,
    ];
    libtest_mimic::run(&args, trials).exit();
}
