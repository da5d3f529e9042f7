//! `a7-textures`: render a scene with this stage of the ray tracer.
fn main() -> std::process::ExitCode {
    common::cli::main::<a7_textures::A7Textures>(env!("CARGO_PKG_NAME"))
}
