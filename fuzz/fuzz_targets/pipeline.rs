//! The whole pipeline: a TOML scene parsed, its BVH built and rendered at 16 × 16 by
//! a7 (a5/a6's recursion, glass, area lights, textures); a scene that loads must
//! render without a panic and without a NaN pixel.
#![no_main]
use libfuzzer_sys::fuzz_target;

use common::render::RenderOptions;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(mut scene) = common::scene::toml_format::parse(&text, None, &mut Vec::new()) else { return };
    scene.settings.width = 16;
    scene.settings.height = 16;
    let options = a7_textures::Options::for_scene(&scene);
    let opts = RenderOptions { threads: Some(1), max_memory: Some(1 << 30), ..RenderOptions::default() };
    if let Ok(out) = a7_textures::render(&scene, &options, &opts) {
        assert!(out.output.image.pixels().iter().all(|p| p.is_finite()), "a NaN or infinite pixel");
    }
});
