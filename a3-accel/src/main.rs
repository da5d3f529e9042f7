//! `a3-accel`: render a scene with this stage of the ray tracer.
fn main() -> std::process::ExitCode {
    common::cli::main::<a3_accel::A1Casting>(env!("CARGO_PKG_NAME"))
}
