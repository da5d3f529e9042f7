//! Image textures (PNG, PNM, EXR through `image`, then a7's decoding to linear and its
//! size limits): any bytes decode or are a clear error.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("fuzz-texture-{}.png", std::process::id()));
    if std::fs::write(&path, data).is_ok() {
        let _ = a7_textures::load::load(&path, common::scene::texture::Encoding::Srgb);
    }
});
