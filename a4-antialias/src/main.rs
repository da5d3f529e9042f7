//! `a4-antialias`: render a scene with this stage of the ray tracer.
fn main() -> std::process::ExitCode {
    common::cli::main::<a4_antialias::A2Shading>(env!("CARGO_PKG_NAME"))
}
