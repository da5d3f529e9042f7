//! `a3-accel`: render a scene with this stage of the ray tracer (a BVH by default).
fn main() -> std::process::ExitCode {
    common::cli::main::<a3_accel::A3Accel>(env!("CARGO_PKG_NAME"))
}
