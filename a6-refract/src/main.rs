//! `a6-refract`: render a scene with this stage of the ray tracer.
fn main() -> std::process::ExitCode {
    common::cli::main::<a6_refract::A6Refract>(env!("CARGO_PKG_NAME"))
}
