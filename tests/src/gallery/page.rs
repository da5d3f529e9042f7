//! The gallery's pages: `index.html` (static, one file plus its images, works from
//! `file://`: no server, no network, no library), `gallery.md`, and the formatting of
//! every number shown, which the browser test checks against `gallery.json`.

use std::fmt::Write as _;
use std::path::Path;

use super::false_color;
use super::{Gallery, SceneEntry, StageEntry, StageInfo};

/// The keys of the numbers each (scene, stage) cell shows, in order: each is an
/// element `data-key="…"` whose text is [`shown`] of the cell's entry.
pub const SHOWN_KEYS: [&str; 8] = [
    "flip_mean",
    "rmse",
    "seconds_render",
    "seconds_build",
    "rays_primary",
    "rays_shadow",
    "rays_reflect",
    "rays_refract",
];

/// Milliseconds with three significant digits (at least one decimal below 100 ms).
#[must_use]
pub fn fmt_ms(seconds: f64) -> String {
    let ms = seconds * 1e3;
    if ms == 0.0 {
        "0".into()
    } else if ms < 1.0 {
        format!("{ms:.3}")
    } else if ms < 10.0 {
        format!("{ms:.2}")
    } else if ms < 100.0 {
        format!("{ms:.1}")
    } else {
        format!("{ms:.0}")
    }
}

/// A count, exact below 10 000, else with three significant digits and k or M.
#[must_use]
pub fn fmt_count(n: u64) -> String {
    let x = n as f64;
    if n < 10_000 {
        n.to_string()
    } else if n < 100_000 {
        format!("{:.1}k", x / 1e3)
    } else if n < 1_000_000 {
        format!("{:.0}k", x / 1e3)
    } else if n < 10_000_000 {
        format!("{:.2}M", x / 1e6)
    } else if n < 100_000_000 {
        format!("{:.1}M", x / 1e6)
    } else {
        format!("{:.0}M", x / 1e6)
    }
}

/// An error (FLIP, RMSE) with four decimals.
#[must_use]
pub fn fmt_error(e: f32) -> String {
    format!("{e:.4}")
}

/// The text the page shows for number `key` of a cell (one of [`SHOWN_KEYS`]).
#[must_use]
pub fn shown(key: &str, e: &StageEntry) -> Option<String> {
    let r = &e.render;
    Some(match key {
        "flip_mean" => fmt_error(e.flip_mean),
        "rmse" => fmt_error(e.rmse),
        "seconds_render" => fmt_ms(r.seconds_render),
        "seconds_build" => fmt_ms(r.seconds_build),
        "rays_primary" => fmt_count(r.rays_primary),
        "rays_shadow" => fmt_count(r.rays_shadow),
        "rays_reflect" => fmt_count(r.rays_reflect),
        "rays_refract" => fmt_count(r.rays_refract),
        _ => return None,
    })
}

/// Escapes text for HTML (element content and quoted attributes).
#[must_use]
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Where the page links to: the stages' sources, relative to the gallery folder.
pub struct Links {
    /// From the gallery folder to the workspace root, ending in `/` (empty when the
    /// two are the same; an absolute `file://` URL when no relative path exists).
    pub prefix: String,
}

impl Links {
    /// Links from a gallery in `out` to the workspace at `root`.
    #[must_use]
    pub fn new(root: &Path, out: &Path) -> Self {
        let (root, out) = (root.canonicalize().unwrap_or(root.into()), out.canonicalize().unwrap_or(out.into()));
        let prefix = match super::generate::relative(&out, &root) {
            Some(p) if p == "." => String::new(),
            Some(p) => format!("{p}/"),
            None => format!("file://{}/", root.display()),
        };
        Self { prefix }
    }

    /// A stage's documentation: its `src/lib.rs`, whose module docs say what it adds.
    #[must_use]
    pub fn doc(&self, doc: &str) -> String {
        format!("{}{doc}", self.prefix)
    }

    /// [`Links::doc`] from a folder inside the gallery folder (e.g. `src/`).
    #[must_use]
    pub fn doc_from_subfolder(&self, doc: &str) -> String {
        if self.prefix.starts_with("file://") { self.doc(doc) } else { format!("../{}", self.doc(doc)) }
    }
}

/// Where the page keeps its copy of a stage's `src/lib.rs` as HTML (a browser shows
/// a `.rs` file from disk as whatever type the system maps `.rs` to, often not text).
#[must_use]
pub fn source_page_path(st: &StageInfo) -> String {
    format!("src/{}.lib.rs.html", st.krate)
}

/// A stage's `src/lib.rs` as an HTML page: its module docs, then the whole file.
#[must_use]
pub fn source_page(st: &StageInfo, source: &str, links: &Links) -> String {
    format!(
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><link rel=\"icon\" href=\"data:,\"><title>{krate}/src/lib.rs</title><style>body {{ font: 14px/1.45 system-ui, sans-serif; max-width: 980px; margin: 16px auto; padding: 0 16px; }} pre {{ background: #f3f2ee; padding: 8px; overflow-x: auto; font-size: 12.5px; }} code {{ font-size: 0.92em; }}</style></head><body><p><a href=\"../index.html#doc-{id}\">← the gallery</a> · in the repository: <a href=\"{repo}\">{krate}/src/lib.rs</a></p><h1>{krate}/src/lib.rs</h1>{docs}<h2>The file</h2><pre>{code}</pre></body></html>\n",
        krate = esc(&st.krate),
        id = esc(&st.id),
        repo = esc(&links.doc_from_subfolder(&st.doc)),
        docs = docs_html(&module_docs(source)),
        code = esc(source)
    )
}

fn status_html(st: &StageInfo) -> String {
    st.renders_as.as_ref().map_or_else(String::new, |k| {
        format!(r#" <span class="status">(not built yet: renders with {})</span>"#, esc(k))
    })
}

/// The module documentation (`//!` lines) at the top of a source file.
#[must_use]
pub fn module_docs(source: &str) -> String {
    let mut out = Vec::new();
    for line in source.lines() {
        let t = line.trim_start();
        if let Some(rest) = t.strip_prefix("//!") {
            out.push(rest.strip_prefix(' ').unwrap_or(rest).to_string());
        } else if !t.is_empty() || !out.is_empty() {
            break;
        }
    }
    out.join("\n")
}

/// Inline markdown of doc comments: `code` and [`links`] become `<code>`.
fn inline_md(s: &str) -> String {
    let s = esc(s).replace("[`", "`").replace("`]", "`");
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            out.push_str(part);
        }
    }
    out
}

/// Module docs as HTML: headings, paragraphs, bullets and code blocks.
#[must_use]
pub fn docs_html(md: &str) -> String {
    let mut html = String::new();
    let (mut in_code, mut in_list, mut para) = (false, false, Vec::<String>::new());
    let flush = |html: &mut String, para: &mut Vec<String>, in_list: &mut bool| {
        if !para.is_empty() {
            let _ = write!(html, "<p>{}</p>", inline_md(&para.join(" ")));
            para.clear();
        }
        if *in_list {
            html.push_str("</ul>");
            *in_list = false;
        }
    };
    let mut item = String::new();
    let close_item = |html: &mut String, item: &mut String| {
        if !item.is_empty() {
            let _ = write!(html, "<li>{}</li>", inline_md(item));
            item.clear();
        }
    };
    for line in md.lines() {
        if line.trim_start().starts_with("```") {
            close_item(&mut html, &mut item);
            if in_code {
                html.push_str("</pre>");
            } else {
                flush(&mut html, &mut para, &mut in_list);
                html.push_str("<pre>");
            }
            in_code = !in_code;
        } else if in_code {
            let _ = writeln!(html, "{}", esc(line));
        } else if let Some(h) = line.strip_prefix("# ") {
            close_item(&mut html, &mut item);
            flush(&mut html, &mut para, &mut in_list);
            let _ = write!(html, "<h4>{}</h4>", inline_md(h));
        } else if let Some(rest) = line.strip_prefix("* ") {
            close_item(&mut html, &mut item);
            if !para.is_empty() {
                let _ = write!(html, "<p>{}</p>", inline_md(&para.join(" ")));
                para.clear();
            }
            if !in_list {
                html.push_str("<ul>");
                in_list = true;
            }
            item.push_str(rest);
        } else if line.trim().is_empty() {
            close_item(&mut html, &mut item);
            flush(&mut html, &mut para, &mut in_list);
        } else if in_list && line.starts_with("  ") {
            item.push(' ');
            item.push_str(line.trim());
        } else {
            close_item(&mut html, &mut item);
            if in_list {
                html.push_str("</ul>");
                in_list = false;
            }
            para.push(line.trim().to_string());
        }
    }
    close_item(&mut html, &mut item);
    flush(&mut html, &mut para, &mut in_list);
    if in_code {
        html.push_str("</pre>");
    }
    html
}

/// The per-scene plot: mean FLIP against the converged image (left axis, linear) and
/// time (render + build, right axis, log) against stage, as inline SVG.
#[must_use]
pub fn plot_svg(scene: &SceneEntry) -> String {
    let (w, h) = (232.0, 132.0);
    let (left, right, top, bottom) = (34.0, 38.0, 14.0, 20.0);
    let n = scene.stages.len().max(2);
    let x = |i: usize| left + (w - left - right) * i as f64 / (n - 1) as f64;
    let flip_max = scene.stages.iter().map(|s| f64::from(s.flip_mean)).fold(0.0, f64::max).max(1e-3);
    let flip_top = nice_ceiling(flip_max);
    let y_flip = |f: f64| top + (h - top - bottom) * (1.0 - f / flip_top);
    let ms: Vec<f64> =
        scene.stages.iter().map(|s| ((s.render.seconds_render + s.render.seconds_build) * 1e3).max(1e-3)).collect();
    let (lo, hi) = (
        ms.iter().copied().fold(f64::INFINITY, f64::min).log10().floor(),
        ms.iter().copied().fold(0.0, f64::max).log10().ceil(),
    );
    let hi = if hi <= lo { lo + 1.0 } else { hi };
    let y_ms = |m: f64| top + (h - top - bottom) * (1.0 - (m.log10() - lo) / (hi - lo));
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg class="plot" viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img" aria-label="error and time against stage for {name}">"#,
        name = esc(&scene.name)
    );
    let _ = write!(
        s,
        r#"<rect x="{left}" y="{top}" width="{}" height="{}" class="frame"/>"#,
        w - left - right,
        h - top - bottom
    );
    for (i, st) in scene.stages.iter().enumerate() {
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" class="tick" text-anchor="middle">{}</text>"#,
            x(i),
            h - 6.0,
            esc(&st.stage)
        );
    }
    for k in 0..=2 {
        let f = flip_top * f64::from(k) / 2.0;
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" class="tick flip" text-anchor="end">{}</text>"#,
            left - 3.0,
            y_flip(f) + 3.0,
            trim_float(f)
        );
    }
    let mut e = lo;
    while e <= hi {
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" class="tick time">{}</text>"#,
            w - right + 3.0,
            y_ms(10f64.powf(e)) + 3.0,
            ms_label(10f64.powf(e))
        );
        e += 1.0;
    }
    let poly = |pts: Vec<(f64, f64)>| pts.iter().map(|(a, b)| format!("{a:.1},{b:.1}")).collect::<Vec<_>>().join(" ");
    let flips: Vec<(f64, f64)> =
        scene.stages.iter().enumerate().map(|(i, st)| (x(i), y_flip(f64::from(st.flip_mean)))).collect();
    let times: Vec<(f64, f64)> = ms.iter().enumerate().map(|(i, &m)| (x(i), y_ms(m))).collect();
    let _ = write!(s, r#"<polyline class="line time" points="{}"/>"#, poly(times.clone()));
    let _ = write!(s, r#"<polyline class="line flip" points="{}"/>"#, poly(flips.clone()));
    for (i, st) in scene.stages.iter().enumerate() {
        let _ = write!(
            s,
            r#"<circle class="dot time" cx="{:.1}" cy="{:.1}" r="2.5"><title>{}: {} ms</title></circle>"#,
            times[i].0,
            times[i].1,
            esc(&st.stage),
            fmt_ms(st.render.seconds_render + st.render.seconds_build)
        );
        let _ = write!(
            s,
            r#"<circle class="dot flip" cx="{:.1}" cy="{:.1}" r="2.5"><title>{}: FLIP {}</title></circle>"#,
            flips[i].0,
            flips[i].1,
            esc(&st.stage),
            fmt_error(st.flip_mean)
        );
    }
    let _ = write!(s, r#"<text x="{left}" y="10" class="legend flip">— FLIP</text>"#);
    let _ =
        write!(s, r#"<text x="{}" y="10" class="legend time" text-anchor="end">- - time (ms, log)</text>"#, w - right);
    s.push_str("</svg>");
    s
}

fn nice_ceiling(v: f64) -> f64 {
    let p = 10f64.powf(v.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * p).find(|&c| c >= v).unwrap_or(10.0 * p)
}

fn trim_float(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() { "0".into() } else { s.into() }
}

fn ms_label(ms: f64) -> String {
    if ms >= 1000.0 { format!("{}s", trim_float(ms / 1000.0)) } else { trim_float(ms) }
}

/// An "ignoring …" line, short: without the stage's name in front, and with
/// "(reflection arrives in a5-shadows-reflect)" as "→ a5".
#[must_use]
pub fn short_remark(line: &str, krate: &str) -> String {
    let line = line.strip_prefix(&format!("{krate}: ")).unwrap_or(line);
    if let Some(at) = line.rfind(" arrives in ") {
        if let (Some(open), true) = (line[..at].rfind(" ("), line.ends_with(')')) {
            let stage = &line[at + " arrives in ".len()..line.len() - 1];
            let id = stage.split('-').next().unwrap_or(stage);
            return format!("{} → {id}", &line[..open]);
        }
    }
    line.to_string()
}

fn cell_html(g: &Gallery, scene: &SceneEntry, i: usize) -> String {
    let e = &scene.stages[i];
    let info = &g.stages[i];
    let v = |k: &str| shown(k, e).unwrap_or_default();
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<td class="cell" data-scene="{sc}" data-stage="{st}" tabindex="0" title="{sc} with {krate}: click for the full view">"#,
        sc = esc(&scene.name),
        st = esc(&e.stage),
        krate = esc(&info.krate)
    );
    let _ = write!(
        s,
        r#"<img class="thumb" src="{}" width="{}" height="{}" alt="{} rendered by {}">"#,
        esc(&e.render.image),
        scene.width,
        scene.height,
        esc(&scene.name),
        esc(&info.krate)
    );
    s.push_str(r#"<div class="aux">"#);
    match &e.change_map {
        Some(m) => {
            let _ = write!(
                s,
                r#"<figure><img src="{}" alt="what {} changed"><figcaption>change</figcaption></figure>"#,
                esc(m),
                esc(&e.stage)
            );
        }
        None => s.push_str(r#"<figure class="none"><div>first stage</div><figcaption>change</figcaption></figure>"#),
    }
    let _ = write!(
        s,
        r#"<figure><img src="{}" alt="error against the converged image"><figcaption>error</figcaption></figure>"#,
        esc(&e.error_map)
    );
    if let Some(a) = info.explains.as_ref().and_then(|name| e.aovs.iter().find(|a| &a.name == name)) {
        let _ = write!(
            s,
            r#"<figure><img src="{}" alt="{} AOV"><figcaption>{}</figcaption></figure>"#,
            esc(&a.image),
            esc(&a.name),
            esc(&a.name)
        );
    }
    s.push_str("</div>");
    let _ = write!(
        s,
        r#"<div class="nums"><div><abbr title="mean FLIP against the converged image">FLIP</abbr> <b data-key="flip_mean">{}</b> · <abbr title="RMSE of linear RGB against the converged image">RMSE</abbr> <span data-key="rmse">{}</span></div>"#,
        v("flip_mean"),
        v("rmse")
    );
    let _ = write!(
        s,
        r#"<div><b data-key="seconds_render">{}</b> ms <abbr title="build time (a3's BVH) before the first ray">+ build</abbr> <span data-key="seconds_build">{}</span> ms</div>"#,
        v("seconds_render"),
        v("seconds_build")
    );
    let _ = write!(
        s,
        r#"<div class="rays"><abbr title="rays by kind: camera · shadow · reflection · refraction">rays</abbr> <span data-key="rays_primary">{}</span> · <span data-key="rays_shadow">{}</span> · <span data-key="rays_reflect">{}</span> · <span data-key="rays_refract">{}</span></div></div>"#,
        v("rays_primary"),
        v("rays_shadow"),
        v("rays_reflect"),
        v("rays_refract")
    );
    if !(e.ignored.is_empty() && e.notes.is_empty()) {
        s.push_str(r#"<ul class="remarks">"#);
        for line in &e.ignored {
            let _ = write!(
                s,
                r#"<li class="ignored" title="{}">{}</li>"#,
                esc(line),
                esc(&short_remark(line, &info.krate))
            );
        }
        for line in &e.notes {
            let _ = write!(s, r#"<li class="note">{}</li>"#, esc(line));
        }
        s.push_str("</ul>");
    }
    s.push_str("</td>");
    s
}

fn scene_header(scene: &SceneEntry) -> String {
    let file = scene.file.as_deref().map_or_else(|| "embedded default (scenes/default.toml)".to_string(), esc);
    format!(
        r#"<th class="scene" scope="row"><div class="name">{}</div><div class="file">{file}</div><div class="size">{} × {}</div>{}</th>"#,
        esc(&scene.name),
        scene.width,
        scene.height,
        plot_svg(scene)
    )
}

/// The whole `index.html`. `root` is the workspace (for the stages' module docs).
#[must_use]
pub fn html(g: &Gallery, links: &Links, root: &Path) -> String {
    let mut s = String::new();
    s.push_str("<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    s.push_str(
        r#"<meta name="viewport" content="width=device-width, initial-scale=1"><link rel="icon" href="data:,">"#,
    );
    s.push_str("<title>The evolution gallery: every scene through every stage</title><style>");
    s.push_str(&CSS.replace("VIRIDIS", &false_color::css_gradient()));
    s.push_str("</style></head><body>\n<header><h1>The evolution gallery</h1>");
    let gen_ = &g.generator;
    let _ = write!(
        s,
        r#"<p class="lead">Every scene rendered by every stage of the course's ray tracer, left to right as the assignments add to it: what each stage adds, what it costs, and how far it still is from the final picture. Click an image for the full view with the stage before it (a slider, or press <kbd>T</kbd> to toggle), its heat maps and its AOVs.</p>
<p class="meta">{} scenes × {} stages at {} pixels wide (heights keep each scene's aspect ratio). <b>Error</b>: mean FLIP (perceptual, 0 = identical) and RMSE of linear RGB against each scene's <b>converged image</b>: {}. <b>Time</b>: the stage's render loop and, separately, its build (a3's BVH), on {} threads{}. <b>Rays</b>: camera · shadow · reflection · refraction. Heat maps are FLIP's (black = no visible difference, yellow = very different); <b>change</b> compares a stage with the one before it; AOVs are drawn in viridis (black = 0; cost and tree on a log scale) with one scale per scene.</p>
<p class="meta">Made by <code>{}</code> in {:.1} s ({} renders, {} from the cache), version {}, commit {}.</p>"#,
        g.scenes.len(),
        g.stages.len(),
        gen_.size,
        esc(&g.reference),
        gen_.threads,
        if gen_.cached > 0 { "; cached renders keep the times of the run that made them" } else { "" },
        esc(&gen_.command),
        gen_.seconds,
        gen_.rendered + gen_.cached,
        gen_.cached,
        esc(&gen_.version),
        esc(&gen_.commit)
    );
    s.push_str(r#"<details class="settings"><summary>How each stage is rendered</summary><table><tr><th>stage</th><th>adds</th><th>gallery settings</th><th>explained by</th></tr>"#);
    for st in &g.stages {
        let _ = write!(
            s,
            r#"<tr><td><a href="{}">{}</a></td><td>{}</td><td>{}</td><td>{}</td></tr>"#,
            esc(&links.doc(&st.doc)),
            esc(&st.krate),
            esc(&st.adds),
            esc(&st.settings),
            st.explains.as_deref().map_or("the image".into(), |a| format!("the <code>{}</code> AOV", esc(a)))
        );
    }
    let _ = write!(s, r#"<tr><td>converged</td><td colspan="3">{}</td></tr></table></details>"#, esc(&g.reference));
    s.push_str("</header>\n<main><div class=\"scroll\"><table id=\"gallery\"><thead><tr><th class=\"corner\">scene<br><span class=\"hint\">error and time by stage</span></th>");
    for st in &g.stages {
        let _ = write!(
            s,
            r##"<th class="stage" data-stage="{id}" scope="col"><a class="doc" href="#doc-{id}" title="{krate}: its module docs (src/lib.rs) say what it adds">{id} · {title}</a><div class="adds">{adds}{status}</div><a class="more" href="{src}">{krate}/src/lib.rs</a></th>"##,
            id = esc(&st.id),
            src = esc(&source_page_path(st)),
            krate = esc(&st.krate),
            title = esc(&st.title),
            adds = esc(&st.adds),
            status = status_html(st)
        );
    }
    s.push_str(r#"<th class="stage ref" scope="col">converged<div class="adds">the final stage, many samples: what every error is measured against</div></th></tr></thead><tbody>"#);
    for scene in &g.scenes {
        let _ = write!(s, r#"<tr data-scene="{}">"#, esc(&scene.name));
        s.push_str(&scene_header(scene));
        for i in 0..scene.stages.len() {
            s.push_str(&cell_html(g, scene, i));
        }
        let _ = write!(
            s,
            r#"<td class="cell ref" data-scene="{}" data-stage="reference" tabindex="0"><img class="thumb" src="{}" width="{}" height="{}" alt="{} converged"><div class="nums"><div><b>{}</b> ms</div><div class="rays">rays {} · {} · {} · {}</div></div></td></tr>"#,
            esc(&scene.name),
            esc(&scene.reference.image),
            scene.width,
            scene.height,
            esc(&scene.name),
            fmt_ms(scene.reference.seconds_render),
            fmt_count(scene.reference.rays_primary),
            fmt_count(scene.reference.rays_shadow),
            fmt_count(scene.reference.rays_reflect),
            fmt_count(scene.reference.rays_refract)
        );
    }
    s.push_str("</tbody></table></div>");
    if !g.skipped.is_empty() {
        s.push_str(r#"<section class="skipped"><h2>Left out</h2><ul>"#);
        for k in &g.skipped {
            let _ = write!(s, "<li><b>{}</b>: {}</li>", esc(&k.scene), esc(&k.reason));
        }
        s.push_str("</ul></section>");
    }
    s.push_str(r#"<section id="docs"><h2>The stages</h2><p>Each stage's module documentation, from its <code>src/lib.rs</code> (the heading links open the file).</p>"#);
    for st in &g.stages {
        let source = std::fs::read_to_string(root.join(&st.doc)).unwrap_or_default();
        let _ = write!(
            s,
            r#"<article id="doc-{id}"><h3><a href="{src}">{krate}/src/lib.rs</a></h3><div class="gallery-settings">In the gallery: {settings}{status}. In the repository: <a href="{href}">{krate}/src/lib.rs</a>.</div>{docs}</article>"#,
            id = esc(&st.id),
            src = esc(&source_page_path(st)),
            status = status_html(st),
            href = esc(&links.doc(&st.doc)),
            krate = esc(&st.krate),
            settings = esc(&st.settings),
            docs = docs_html(&module_docs(&source))
        );
    }
    s.push_str("</section></main>\n");
    s.push_str(VIEWER);
    let json = serde_json::to_string(g).unwrap_or_else(|_| "{}".into()).replace("</", "<\\/");
    let _ = write!(s, "<script id=\"gallery-data\" type=\"application/json\">{json}</script>\n<script>{JS}</script>\n");
    s.push_str("</body></html>\n");
    s
}

/// `gallery.md`: the table of error and time, one row per scene and one column per
/// stage, then the default scene's (or the first scene's) full numbers. `prefix` goes
/// before the stages' `src/lib.rs` links (the path from where the file is read to the
/// workspace root).
#[must_use]
pub fn markdown(g: &Gallery, prefix: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Each cell: mean FLIP against the converged image · render time (ms, build excluded). {} pixels wide; a4–a7 with \
         the course's 2-level adaptive supersampling (tolerance 0.05); converged: {}. Made by `{}` in {:.0} s on {} threads \
         (commit {}).\n",
        g.generator.size,
        g.reference,
        g.generator.command,
        g.generator.seconds,
        g.generator.threads,
        g.generator.commit
    );
    s.push_str("| scene |");
    for st in &g.stages {
        let _ = write!(s, " [{}]({prefix}{}) |", st.id, st.doc);
    }
    s.push_str("\n|---|");
    for _ in &g.stages {
        s.push_str("---:|");
    }
    s.push('\n');
    for scene in &g.scenes {
        let _ = write!(s, "| {} |", scene.name);
        for e in &scene.stages {
            let _ = write!(s, " {} · {} |", fmt_error(e.flip_mean), fmt_ms(e.render.seconds_render));
        }
        s.push('\n');
    }
    if let Some(scene) = g.scenes.iter().find(|s| s.name == "default").or(g.scenes.first()) {
        let _ = writeln!(s, "\n**{}** ({} × {}), every number:\n", scene.name, scene.width, scene.height);
        s.push_str("| stage | adds | render ms | build ms | camera rays | shadow | reflection | refraction | FLIP | RMSE | change FLIP |\n");
        s.push_str("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        for (e, st) in scene.stages.iter().zip(&g.stages) {
            let r = &e.render;
            let adds = st
                .renders_as
                .as_ref()
                .map_or_else(|| st.adds.clone(), |k| format!("{} (not built yet: renders with {k})", st.adds));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                st.krate,
                adds,
                fmt_ms(r.seconds_render),
                fmt_ms(r.seconds_build),
                r.rays_primary,
                r.rays_shadow,
                r.rays_reflect,
                r.rays_refract,
                fmt_error(e.flip_mean),
                fmt_error(e.rmse),
                e.change_flip.map_or("–".into(), fmt_error)
            );
        }
        let r = &scene.reference;
        let _ = writeln!(
            s,
            "| converged | {} | {} | {} | {} | {} | {} | {} | 0 | 0 | |",
            g.reference,
            fmt_ms(r.seconds_render),
            fmt_ms(r.seconds_build),
            r.rays_primary,
            r.rays_shadow,
            r.rays_reflect,
            r.rays_refract
        );
    }
    for k in &g.skipped {
        let _ = writeln!(s, "\nLeft out: {}: {}", k.scene, k.reason);
    }
    s
}

const CSS: &str = r#"
:root { --bg: #f7f6f3; --fg: #1d1d1f; --muted: #6b6b70; --line: #dcdad4; --accent: #c2410c; --time: #1d4ed8; }
* { box-sizing: border-box; }
body { margin: 0; font: 14px/1.4 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; background: var(--bg); color: var(--fg); }
header { padding: 16px 24px 8px; max-width: 1500px; }
h1 { margin: 0 0 6px; font-size: 24px; }
.lead { font-size: 15px; margin: 4px 0 6px; }
.meta { color: var(--muted); font-size: 12.5px; margin: 4px 0; }
code, kbd { font-family: ui-monospace, "DejaVu Sans Mono", monospace; font-size: 0.92em; }
kbd { border: 1px solid var(--line); border-radius: 3px; padding: 0 3px; background: #fff; }
a { color: #0b57d0; }
details.settings { margin: 6px 0; font-size: 12.5px; }
details.settings table { border-collapse: collapse; margin-top: 4px; }
details.settings td, details.settings th { border: 1px solid var(--line); padding: 3px 6px; text-align: left; vertical-align: top; }
main { padding: 0 24px 24px; }
.scroll { overflow-x: auto; }
#gallery { border-collapse: separate; border-spacing: 4px; }
#gallery th.stage { vertical-align: top; text-align: left; width: 170px; font-weight: normal; padding: 4px; }
#gallery th.stage a.doc { font-weight: 600; font-size: 14px; text-decoration: none; }
#gallery th.stage a.doc:hover { text-decoration: underline; }
#gallery th .adds { font-size: 11.5px; color: var(--muted); margin-top: 2px; }
#gallery th .more { font-size: 11px; }
.status { color: #8a4b0f; }
#gallery th.corner { vertical-align: bottom; text-align: left; font-weight: 600; }
.hint { font-weight: normal; font-size: 11px; color: var(--muted); }
th.scene { vertical-align: top; text-align: left; font-weight: normal; padding: 4px; background: #fff; border: 1px solid var(--line); border-radius: 6px; }
th.scene .name { font-weight: 600; font-size: 15px; }
th.scene .file, th.scene .size { font-size: 11px; color: var(--muted); word-break: break-all; max-width: 232px; }
svg.plot { display: block; margin-top: 4px; font-size: 9px; }
svg.plot .frame { fill: #fafafa; stroke: var(--line); }
svg.plot .tick { fill: var(--muted); }
svg.plot .tick.flip, svg.plot .legend.flip { fill: var(--accent); }
svg.plot .tick.time, svg.plot .legend.time { fill: var(--time); }
svg.plot .line { fill: none; stroke-width: 1.6; }
svg.plot .line.flip { stroke: var(--accent); }
svg.plot .line.time { stroke: var(--time); stroke-dasharray: 4 3; }
svg.plot .dot.flip { fill: var(--accent); }
svg.plot .dot.time { fill: var(--time); }
td.cell { vertical-align: top; background: #fff; border: 1px solid var(--line); border-radius: 6px; padding: 5px; width: 170px; cursor: zoom-in; }
td.cell:hover, td.cell:focus { border-color: var(--accent); outline: none; box-shadow: 0 0 0 2px #c2410c33; }
td.cell img.thumb { display: block; width: 160px; height: auto; image-rendering: pixelated; border-radius: 2px; background: #000; }
td.cell .aux { display: flex; gap: 4px; margin-top: 4px; }
td.cell .aux figure { margin: 0; width: 50px; }
td.cell .aux img { display: block; width: 50px; height: auto; background: #000; }
td.cell .aux figure.none div { width: 50px; height: 34px; display: flex; align-items: center; justify-content: center; font-size: 9.5px; color: var(--muted); border: 1px dashed var(--line); }
td.cell .aux figcaption { font-size: 9.5px; color: var(--muted); text-align: center; }
td.cell .nums { font-size: 11.5px; margin-top: 3px; font-variant-numeric: tabular-nums; }
td.cell .nums abbr { text-decoration: none; color: var(--muted); }
td.cell .rays { color: var(--muted); }
td.cell .rays span { color: var(--fg); }
ul.remarks { margin: 3px 0 0; padding-left: 14px; font-size: 10.5px; color: #8a4b0f; }
ul.remarks li.note { color: var(--muted); }
section#docs { max-width: 1100px; }
section#docs article { background: #fff; border: 1px solid var(--line); border-radius: 6px; padding: 6px 14px; margin: 8px 0; }
section#docs h3 { margin: 6px 0; font-size: 15px; }
section#docs h4 { margin: 4px 0; font-size: 14px; }
section#docs pre { background: #f3f2ee; padding: 6px; overflow-x: auto; }
.gallery-settings { font-size: 12px; color: var(--muted); }
#viewer { position: fixed; inset: 0; background: #141416f4; color: #eee; display: flex; flex-direction: column; z-index: 10; }
#viewer[hidden] { display: none; }
#viewer .bar { display: flex; flex-wrap: wrap; gap: 6px; align-items: center; padding: 8px 12px; background: #1b1b1d; }
#viewer .bar .title { font-weight: 600; margin-right: 8px; }
#viewer button, #viewer select { background: #2c2c30; color: #eee; border: 1px solid #444; border-radius: 4px; padding: 3px 8px; font: inherit; font-size: 12.5px; cursor: pointer; }
#viewer button.on { background: var(--accent); border-color: var(--accent); }
#viewer .spacer { flex: 1; }
#viewer .area { flex: 1; display: flex; align-items: center; justify-content: center; overflow: auto; gap: 12px; padding: 10px; }
#viewer .compare { position: relative; user-select: none; cursor: ew-resize; }
#viewer .compare img { display: block; image-rendering: pixelated; }
#viewer .compare .after { position: absolute; inset: 0; }
#viewer .compare .handle { position: absolute; top: 0; bottom: 0; width: 2px; background: #fff; box-shadow: 0 0 3px #000; pointer-events: none; }
#viewer .pane { text-align: center; font-size: 12px; }
#viewer .pane img { display: block; image-rendering: pixelated; }
#viewer .labels { display: flex; justify-content: space-between; font-size: 12px; padding: 0 12px; color: #bbb; }
#viewer .info { padding: 6px 12px 10px; font-size: 12.5px; background: #1b1b1d; max-height: 30vh; overflow: auto; }
#viewer .info table { border-collapse: collapse; }
#viewer .info td { padding: 1px 10px 1px 0; font-variant-numeric: tabular-nums; }
#viewer .legend { display: inline-block; width: 120px; height: 10px; background: VIRIDIS; vertical-align: middle; border: 1px solid #555; }
"#;

const VIEWER: &str = r#"<div id="viewer" hidden role="dialog" aria-modal="true" aria-label="full view">
<div class="bar"><span class="title" id="v-title"></span>
<span id="v-modes"></span>
<label>compare with <select id="v-before"><option value="previous">the previous stage</option><option value="reference">the converged image</option></select></label>
<button id="v-layout" title="slider or side by side (S)">side by side</button>
<button id="v-toggle" title="show the other image (T)">toggle</button>
<span class="spacer"></span>
<button id="v-prev" title="previous stage (←)">◀ stage</button><button id="v-next" title="next stage (→)">stage ▶</button>
<button id="v-up" title="scene above (↑)">▲</button><button id="v-down" title="scene below (↓)">▼</button>
<button id="v-close" title="close (Esc)">✕</button></div>
<div class="labels"><span id="v-label-before"></span><span id="v-label-after"></span></div>
<div class="area" id="v-area"></div>
<div class="info" id="v-info"></div>
</div>
"#;

const JS: &str = r#"
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('gallery-data').textContent);
  const stages = data.stages;
  const viewer = document.getElementById('viewer');
  const area = document.getElementById('v-area');
  const state = { scene: 0, stage: 0, mode: 'image', before: 'previous', layout: 'slider', split: 0.5, flipped: false };
  const MODES = [['image', 'image'], ['change', 'change heat map'], ['error', 'error heat map'], ['cost', 'cost'], ['density', 'density'], ['tree', 'tree']];
  const modesBox = document.getElementById('v-modes');
  for (const [m, label] of MODES) {
    const b = document.createElement('button');
    b.textContent = label; b.dataset.mode = m;
    b.addEventListener('click', () => { state.mode = m; show(); });
    modesBox.appendChild(b);
  }
  function fmtMs(s) { const ms = s * 1e3; if (ms === 0) return '0'; if (ms < 1) return ms.toFixed(3); if (ms < 10) return ms.toFixed(2); if (ms < 100) return ms.toFixed(1); return ms.toFixed(0); }
  function esc(t) { return String(t).replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;'); }
  function aov(entry, name) { return entry.aovs.find(a => a.name === name); }
  // The image a view shows for (scene, stage index or -1 for the converged image).
  function source(scene, i, mode) {
    if (i < 0) return { src: scene.reference.image, label: 'converged' };
    const e = scene.stages[i], id = stages[i].id;
    if (mode === 'image') return { src: e.render.image, label: id };
    if (mode === 'change') return e.change_map ? { src: e.change_map, label: id + ': change against ' + stages[i - 1].id } : null;
    if (mode === 'error') return { src: e.error_map, label: id + ': error against the converged image' };
    const a = aov(e, mode);
    return a ? { src: a.image, label: id + ': ' + mode + ' (max ' + a.max + ')' } : null;
  }
  function scaleFor(scene) {
    const w = window.innerWidth - 40, h = window.innerHeight - 260;
    const panes = state.layout === 'side' ? 2 : 1;
    const s = Math.floor(Math.min(w / panes / scene.width, h / scene.height));
    return Math.max(1, Math.min(s, 8));
  }
  function img(src, w, h, alt) {
    const im = new Image(); im.src = src; im.width = w; im.height = h; im.alt = alt; im.draggable = false; return im;
  }
  function show() {
    const scene = data.scenes[state.scene], i = state.stage, e = scene.stages[i], st = stages[i];
    document.getElementById('v-title').textContent = scene.name + ' · ' + st.id + ' ' + st.title;
    for (const b of modesBox.children) {
      b.classList.toggle('on', b.dataset.mode === state.mode);
      b.disabled = !source(scene, i, b.dataset.mode);
    }
    if (!source(scene, i, state.mode)) state.mode = 'image';
    const beforeIndex = state.before === 'reference' || i === 0 ? -1 : i - 1;
    const mode = state.mode;
    let after = source(scene, i, mode);
    let before = beforeIndex < 0 ? source(scene, -1, 'image') : (source(scene, beforeIndex, mode) || source(scene, beforeIndex, 'image'));
    if (mode === 'change' || mode === 'error') before = source(scene, i, 'image');
    if (state.flipped) { const t = before; before = after; after = t; }
    const k = scaleFor(scene), w = scene.width * k, h = scene.height * k;
    area.replaceChildren();
    document.getElementById('v-label-before').textContent = '◀ ' + before.label;
    document.getElementById('v-label-after').textContent = after.label + ' ▶';
    document.getElementById('v-layout').textContent = state.layout === 'slider' ? 'side by side' : 'slider';
    if (state.layout === 'side') {
      for (const s of [before, after]) {
        const pane = document.createElement('div'); pane.className = 'pane';
        pane.appendChild(img(s.src, w, h, s.label));
        area.appendChild(pane);
      }
    } else {
      const box = document.createElement('div'); box.className = 'compare'; box.style.width = w + 'px'; box.style.height = h + 'px';
      const a = img(after.src, w, h, after.label); a.className = 'after';
      const handle = document.createElement('div'); handle.className = 'handle';
      box.append(img(before.src, w, h, before.label), a, handle);
      const place = () => { a.style.clipPath = 'inset(0 0 0 ' + (state.split * 100) + '%)'; handle.style.left = (state.split * w - 1) + 'px'; };
      const move = ev => { const r = box.getBoundingClientRect(); state.split = Math.min(1, Math.max(0, (ev.clientX - r.left) / r.width)); place(); };
      box.addEventListener('pointermove', move);
      box.addEventListener('pointerdown', move);
      place();
      area.appendChild(box);
    }
    const rows = [
      ['mean FLIP / RMSE against converged', e.flip_mean.toFixed(4) + ' / ' + e.rmse.toFixed(4) + (e.psnr === null ? '' : ' (PSNR ' + e.psnr.toFixed(1) + ' dB)')],
      ['change against the previous stage', e.change_flip === null ? '(first stage)' : 'FLIP ' + e.change_flip.toFixed(4) + ', ' + e.change_pixels + ' pixels differ by more than one level'],
      ['render / build', fmtMs(e.render.seconds_render) + ' ms / ' + fmtMs(e.render.seconds_build) + ' ms' + (e.render.cached ? ' (cached)' : '')],
      ['rays: camera (hits) · shadow · reflection · refraction', e.render.rays_primary + ' (' + e.render.hits_primary + ') · ' + e.render.rays_shadow + ' · ' + e.render.rays_reflect + ' · ' + e.render.rays_refract],
      ['traversal work (nodes + primitive tests)', String(e.render.work)],
      ['AOVs (mean / max a pixel)', e.aovs.map(a => a.name + ' ' + a.mean.toFixed(2) + ' / ' + a.max).join(', ') + ' <span class="legend"></span> 0 … scene max'],
      ['adds', esc(st.adds)],
      ['gallery settings', esc(st.settings)],
    ];
    const lines = e.ignored.concat(e.notes);
    if (lines.length) rows.push(['remarks', lines.map(esc).join('<br>')]);
    document.getElementById('v-info').innerHTML = '<table>' + rows.map(r => '<tr><td>' + r[0] + '</td><td>' + r[1] + '</td></tr>').join('') + '</table>';
  }
  function open(sceneName, stageId) {
    const si = data.scenes.findIndex(s => s.name === sceneName);
    if (si < 0) return;
    state.scene = si;
    state.stage = stageId === 'reference' ? stages.length - 1 : Math.max(0, stages.findIndex(s => s.id === stageId));
    if (stageId === 'reference') state.before = 'reference';
    document.getElementById('v-before').value = state.before;
    state.flipped = false;
    viewer.hidden = false;
    show();
  }
  function close() { viewer.hidden = true; }
  for (const td of document.querySelectorAll('td.cell')) {
    td.addEventListener('click', () => open(td.dataset.scene, td.dataset.stage));
    td.addEventListener('keydown', ev => { if (ev.key === 'Enter') open(td.dataset.scene, td.dataset.stage); });
  }
  const step = (ds, dv) => {
    state.stage = Math.min(stages.length - 1, Math.max(0, state.stage + ds));
    state.scene = Math.min(data.scenes.length - 1, Math.max(0, state.scene + dv));
    state.flipped = false; show();
  };
  document.getElementById('v-prev').addEventListener('click', () => step(-1, 0));
  document.getElementById('v-next').addEventListener('click', () => step(1, 0));
  document.getElementById('v-up').addEventListener('click', () => step(0, -1));
  document.getElementById('v-down').addEventListener('click', () => step(0, 1));
  document.getElementById('v-close').addEventListener('click', close);
  document.getElementById('v-toggle').addEventListener('click', () => { state.flipped = !state.flipped; show(); });
  document.getElementById('v-layout').addEventListener('click', () => { state.layout = state.layout === 'slider' ? 'side' : 'slider'; show(); });
  document.getElementById('v-before').addEventListener('change', ev => { state.before = ev.target.value; show(); });
  document.addEventListener('keydown', ev => {
    if (viewer.hidden) return;
    if (ev.key === 'Escape') close();
    else if (ev.key === 'ArrowLeft') step(-1, 0);
    else if (ev.key === 'ArrowRight') step(1, 0);
    else if (ev.key === 'ArrowUp') { ev.preventDefault(); step(0, -1); }
    else if (ev.key === 'ArrowDown') { ev.preventDefault(); step(0, 1); }
    else if (ev.key === 't' || ev.key === 'T') { state.flipped = !state.flipped; show(); }
    else if (ev.key === 's' || ev.key === 'S') { state.layout = state.layout === 'slider' ? 'side' : 'slider'; show(); }
  });
  window.addEventListener('resize', () => { if (!viewer.hidden) show(); });
  // index.html#view=SCENE/STAGE opens the full view (e.g. #view=default/a5).
  const m = /^#view=([^/]+)\/(.+)$/.exec(decodeURIComponent(location.hash));
  if (m) open(m[1], m[2]);
  window.gallery = { open: open, close: close, state: state };
})();
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_formatted_as_shown() {
        assert_eq!(fmt_ms(0.0), "0");
        assert_eq!(fmt_ms(0.000_123_4), "0.123");
        assert_eq!(fmt_ms(0.001_234), "1.23");
        assert_eq!(fmt_ms(0.012_34), "12.3");
        assert_eq!(fmt_ms(1.234_6), "1235");
        assert_eq!(fmt_count(9999), "9999");
        assert_eq!(fmt_count(12_345), "12.3k");
        assert_eq!(fmt_count(123_456), "123k");
        assert_eq!(fmt_count(1_234_567), "1.23M");
        assert_eq!(fmt_count(12_345_678), "12.3M");
        assert_eq!(fmt_error(0.012_34), "0.0123");
    }

    #[test]
    fn remarks_are_shortened() {
        assert_eq!(
            short_remark("a1-casting: ignoring 2 lights (shading arrives in a2-shading)", "a1-casting"),
            "ignoring 2 lights → a2"
        );
        assert_eq!(
            short_remark(
                "a4-antialias: ignoring 1 area lights' sizes (each is a point light at its centre) (soft shadows arrives in a5-shadows-reflect)",
                "a4-antialias"
            ),
            "ignoring 1 area lights' sizes (each is a point light at its centre) → a5"
        );
        assert_eq!(short_remark("something else", "a1-casting"), "something else");
    }

    #[test]
    fn module_docs_become_html() {
        let src = "//! # Title\n//!\n//! Adds:\n//! * [`a`]: one\n//!   more;\n//! * `b`: two\n//!\n//! ```text\n//! x < y\n//! ```\n\nuse x;\n//! not docs\n";
        let md = module_docs(src);
        assert!(md.starts_with("# Title") && !md.contains("not docs"), "{md}");
        assert_eq!(
            docs_html(&md),
            "<h4>Title</h4><p>Adds:</p><ul><li><code>a</code>: one more;</li><li><code>b</code>: two</li></ul><pre>x &lt; y\n</pre>"
        );
    }

    #[test]
    fn relative_paths() {
        use super::super::generate::relative;
        assert_eq!(relative(Path::new("/w/target/gallery"), Path::new("/w")).as_deref(), Some("../.."));
        assert_eq!(relative(Path::new("/w"), Path::new("/w/a/b")).as_deref(), Some("a/b"));
        assert_eq!(relative(Path::new("/w"), Path::new("/w")).as_deref(), Some("."));
    }
}
