//! What writing a render's PNG costs: the 8-bit sRGB encoding of every channel
//! (`Image::to_srgb8`, by the table of `encode_srgb8`) against the same bytes
//! from the formula with `powf`, and the whole `encode_png` (deflate included).
//!
//! ```sh
//! cargo run --release -p common --example encode_png      # 1024², ROUNDS=7 rounds
//! ```
//!
//! The image is a smooth gradient over [0, 1.2] in every channel, so every 8-bit
//! level and the clamp are exercised. Medians of interleaved rounds, one thread.

use std::time::Instant;

use common::color::encode_srgb8_by_formula;
use common::image::{Image, encode_png};
use common::math::Vec3;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let size: u32 = std::env::var("SIZE").ok().and_then(|s| s.parse().ok()).unwrap_or(1024);
    let rounds: usize = std::env::var("ROUNDS").ok().and_then(|s| s.parse().ok()).unwrap_or(7);
    let mut image = Image::new(size, size);
    let n = f64::from(size * size);
    for (i, p) in image.pixels_mut().iter_mut().enumerate() {
        let t = (i as f64 / n * 1.2) as f32;
        *p = Vec3::new(t, 1.2 - t, (t * 7.0).fract());
    }
    let (mut table, mut formula, mut png) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        let start = Instant::now();
        let bytes = image.to_srgb8();
        table.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        let mut reference = Vec::with_capacity(3 * image.pixels().len());
        for c in image.pixels() {
            reference.extend_from_slice(&[c.x, c.y, c.z].map(encode_srgb8_by_formula));
        }
        formula.push(start.elapsed().as_secs_f64());
        assert_eq!(bytes, reference, "the table encodes as the formula");
        let start = Instant::now();
        let encoded = encode_png(&image);
        png.push(start.elapsed().as_secs_f64());
        std::hint::black_box(encoded);
    }
    let (t, f, p) = (median(table), median(formula), median(png));
    println!("{size}×{size}, medians of {rounds} rounds");
    println!("8-bit sRGB by the table       {:.1} ms", t * 1e3);
    println!("8-bit sRGB by powf            {:.1} ms  ({:.2}× the table's time)", f * 1e3, f / t);
    println!("encode_png (table + deflate)  {:.1} ms", p * 1e3);
}
