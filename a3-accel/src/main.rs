//! `a3-accel`: render a scene with this stage of the ray tracer.
fn main() -> std::process::ExitCode {
    common::cli::main::<a3_accel::A2Shading>(env!("CARGO_PKG_NAME"))
}
