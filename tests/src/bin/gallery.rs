//! The evolution gallery: every scene through every stage, with cost and error, as a
//! static web page (see `tests::gallery`).
//!
//! ```text
//! cargo run --release -p tests --bin gallery -- --out target/gallery [--size 160] [--scenes default,a5-course] [--docs]
//! ```

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use tests::gallery::{browser, generate, page, scenes};

/// Command line of the gallery generator.
#[derive(Parser, Debug)]
#[command(
    about = "Render every scene with every stage and write the evolution gallery (index.html, gallery.json, gallery.md)"
)]
struct Args {
    /// Output folder (index.html, gallery.json, gallery.md, the images, and cache/).
    #[arg(long, default_value = "target/gallery")]
    out: PathBuf,
    /// Image width of every render in pixels; each scene keeps its aspect ratio.
    #[arg(long, default_value_t = DEFAULT_SIZE, value_parser = clap::value_parser!(u32).range(8..=4096))]
    size: u32,
    /// Comma-separated scenes: names of the default gallery (default, a1-course … a6-course,
    /// whitted-1980, cornell-box, balls_s3, mount_s5), other stems in scenes/ or the
    /// shared spd/ folder, or scene files. Default: the whole default gallery.
    #[arg(long)]
    scenes: Option<String>,
    /// Render threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Render everything anew instead of reusing cached renders.
    #[arg(long)]
    no_cache: bool,
    /// Also save a screenshot of the whole page (headless Chromium) to this PNG.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Also refresh the committed docs: docs/gallery.md, docs/gallery.png (a screenshot)
    /// and the README's table between its `gallery:begin`/`gallery:end` markers.
    #[arg(long)]
    docs: bool,
}

/// The default image width: the whole default gallery in a few minutes on 2 cores.
const DEFAULT_SIZE: u32 = 160;

fn main() -> ExitCode {
    match run(&Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gallery: error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: &Args) -> Result<(), String> {
    let root = tests::workspace_root();
    let (specs, skipped) = match &args.scenes {
        Some(list) => scenes::select(&root, list)?,
        None => scenes::default_scenes(&root),
    };
    let mut command = String::from("cargo run --release -p tests --bin gallery --");
    for a in std::env::args().skip(1) {
        command.push(' ');
        command.push_str(&a);
    }
    let config = generate::Config {
        root: root.clone(),
        out: args.out.clone(),
        size: args.size,
        scenes: specs,
        skipped,
        threads: args.threads,
        progress: true,
        use_cache: !args.no_cache,
        command,
    };
    let gallery = generate::generate(&config)?;
    let index = args.out.join("index.html");
    eprintln!(
        "gallery: {} scenes × {} stages in {:.1} s ({} rendered, {} cached): {}",
        gallery.scenes.len(),
        gallery.stages.len(),
        gallery.generator.seconds,
        gallery.generator.rendered,
        gallery.generator.cached,
        browser::file_url(&index)
    );
    let mut shots = Vec::new();
    if let Some(p) = &args.screenshot {
        shots.push((p.clone(), 1.0));
    }
    if args.docs {
        // Three quarters of the page's size: readable, and a smaller file to commit.
        shots.push((root.join("docs").join("gallery.png"), 0.75));
        let md = page::markdown(&gallery, "../");
        std::fs::write(
            root.join("docs").join("gallery.md"),
            format!("# The evolution gallery\n\n{}", docs_intro() + &md),
        )
        .map_err(|e| format!("docs/gallery.md: {e}"))?;
        refresh_readme(&root.join("README.md"), &page::markdown(&gallery, ""))?;
    }
    for (shot, scale) in shots {
        let exe = browser::find_chromium()
            .ok_or("no Chromium for the screenshot: install Debian's `chromium` (or set $CHROMIUM)")?;
        let mut b = browser::Browser::launch(&exe, 1920, 1080)?;
        b.open(&browser::file_url(&index))?;
        let (w, h) = b.screenshot(&shot, browser::Shot::Through("#gallery"), scale)?;
        for e in b.console_errors() {
            eprintln!("gallery: the page reported: {e}");
        }
        eprintln!("gallery: screenshot {} ({w} × {h})", shot.display());
    }
    Ok(())
}

fn docs_intro() -> String {
    "![The gallery page](gallery.png)\n\nThe page is made by `cargo run --release -p tests --bin gallery -- --out \
     target/gallery` (then open `target/gallery/index.html`; `--docs` refreshes this file, the screenshot and the \
     README's table). Every scene through every stage; the numbers below are from the run that made this file.\n\n"
        .to_string()
}

/// Replaces the README's text between `<!-- gallery:begin -->` and `<!-- gallery:end -->`.
fn refresh_readme(path: &std::path::Path, table: &str) -> Result<(), String> {
    let (begin, end) = ("<!-- gallery:begin -->", "<!-- gallery:end -->");
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let (Some(a), Some(b)) = (text.find(begin), text.find(end)) else {
        eprintln!("gallery: README.md has no {begin} … {end} block; its table is not refreshed");
        return Ok(());
    };
    if b < a {
        return Err(format!("README.md: {end} comes before {begin}"));
    }
    let new = format!("{}{begin}\n{table}{}", &text[..a], &text[b..]);
    std::fs::write(path, new).map_err(|e| format!("{}: {e}", path.display()))
}
