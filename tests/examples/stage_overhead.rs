//! What a stage costs on a scene that uses none of its features (DESIGN §7: "a later
//! stage renders a scene that uses none of its features in the same time as the
//! stage that precedes it", ≤ 1.03×), and what the features cost where they are used.
//! a6 → a7 is raced twice: on the default scene, which has no textures (a7 must take
//! a6's time and give a6's image), and, for information, on `scenes/whitted-1980.toml`,
//! whose checkerboard is a texture (a6 sees it plain; a7 filters it, trilinear).
//!
//! Each pair of stages renders the same scene alternately (interleaved, so that a
//! noisy machine slows both alike), one thread, `--runs` times each; the table gives
//! the median render times and their ratio. Then the shadow rays of the whole render:
//! the Stanford bunny with its one light, a5 against a4 (which casts none), and the
//! shadow rays per second of the time they add.
//!
//! ```text
//! cargo run --release -p tests --example stage_overhead -- [--runs 7] [--size 640x480]
//! ```

use std::time::Duration;

use a5_shadows_reflect::Options;
use common::color::Rgb;
use common::render::{RenderOptions, RenderOutput};
use common::scene::{self, Scene};

type Render = fn(&Scene) -> RenderOutput;

fn one_thread() -> RenderOptions {
    RenderOptions { threads: Some(1), ..Default::default() }
}

fn a4(scene: &Scene) -> RenderOutput {
    a4_antialias::render(scene, &a4_antialias::Options::default(), &one_thread()).expect("a4").output
}
fn a5(scene: &Scene) -> RenderOutput {
    a5_shadows_reflect::render(scene, &Options::for_scene(scene), &one_thread()).expect("a5").output
}
fn a6(scene: &Scene) -> RenderOutput {
    a6_refract::render(scene, &Options::for_scene(scene), &one_thread()).expect("a6").output
}
fn a7(scene: &Scene) -> RenderOutput {
    a7_textures::render(scene, &a7_textures::Options::for_scene(scene), &one_thread()).expect("a7").output
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median render seconds of `a` and `b` on `scene`, interleaved, and the last outputs.
fn race(scene: &Scene, a: Render, b: Render, runs: usize) -> ((f64, RenderOutput), (f64, RenderOutput)) {
    let (mut ta, mut tb) = (Vec::new(), Vec::new());
    let (mut oa, mut ob) = (a(scene), b(scene)); // warm-up
    for _ in 0..runs {
        oa = a(scene);
        ta.push(oa.seconds);
        ob = b(scene);
        tb.push(ob.seconds);
    }
    ((median(ta), oa), (median(tb), ob))
}

fn main() -> Result<(), String> {
    let mut runs = 7;
    let mut size = (640, 480);
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = args.next().and_then(|r| r.parse().ok()).ok_or("--runs N")?,
            "--size" => {
                let s = args.next().ok_or("--size WxH")?;
                let (w, h) = s.split_once('x').ok_or("--size WxH")?;
                size = (w.parse().map_err(|_| "--size WxH")?, h.parse().map_err(|_| "--size WxH")?);
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    let mut default = scene::default_scene(&mut Vec::new()).map_err(|e| e.to_string())?;
    (default.settings.width, default.settings.height) = size;
    // Without lights or mirrors: nothing for a5 to do.
    let mut plain = default.clone();
    plain.lights.clear();
    plain.materials.iter_mut().for_each(|m| m.kr = Rgb::ZERO);
    // Opaque (lights and mirrors, no glass): nothing for a6 to do.
    let mut opaque = default.clone();
    opaque.materials.iter_mut().for_each(|m| m.kt = Rgb::ZERO);

    // Textured (a checker floor to read from): what a7's lookups and differentials cost.
    let whitted_path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/whitted-1980.toml");
    let mut whitted = scene::load(&whitted_path, &mut Vec::new()).map_err(|e| e.to_string())?;
    (whitted.settings.width, whitted.settings.height) = size;

    println!("| stages | scene | earlier (s) | later (s) | later / earlier |");
    println!("|---|---|---|---|---|");
    // The stages, the scene, and whether the later stage must give the earlier one's image.
    let pairs: [(&str, &str, &Scene, Render, Render, bool); 4] = [
        ("a4 → a5", "default, no lights or mirrors", &plain, a4, a5, true),
        ("a5 → a6", "default, opaque (lights, mirrors)", &opaque, a5, a6, true),
        ("a6 → a7", "default (lights, mirrors, glass), untextured", &default, a6, a7, true),
        ("a6 → a7", "whitted-1980, textured floor (for information)", &whitted, a6, a7, false),
    ];
    for (stages, what, scene, earlier, later, same) in pairs {
        let ((te, oe), (tl, ol)) = race(scene, earlier, later, runs);
        if same {
            assert_eq!(oe.image.pixels(), ol.image.pixels(), "{stages}: the same image");
        }
        println!("| {stages} | {what} | {te:.4} | {tl:.4} | {:.3} |", tl / te);
    }

    let Some(shared) = scene::find_shared_scenes(std::path::Path::new(env!("CARGO_MANIFEST_DIR"))) else {
        println!("\n(the bunny's shadow rays need ../shared/scenes, which was not found)");
        return Ok(());
    };
    let mut bunny =
        scene::load(&shared.join("obj/bunny/stanford-bunny.obj"), &mut Vec::new()).map_err(|e| e.to_string())?;
    (bunny.settings.width, bunny.settings.height) = (1024, 1024);
    let ((t4, _), (t5, o5)) = race(&bunny, a4, a5, runs.min(5));
    let s = o5.stats;
    println!("\nStanford bunny, 1024², its one light, 1 thread (medians of {} runs):", runs.min(5));
    println!("  a4 (no shadow rays)  {t4:.3} s, {} primary rays", s.rays_primary);
    println!("  a5                   {t5:.3} s, {} shadow rays", s.rays_shadow);
    println!("  whole a5 render      {:.2} Mrays/s (primary + shadow)", s.rays_total() as f64 / t5 / 1e6);
    let added = Duration::from_secs_f64((t5 - t4).max(1e-9));
    println!(
        "  shadow rays          {:.2} M per second of the time they add",
        s.rays_shadow as f64 / added.as_secs_f64() / 1e6
    );
    Ok(())
}
