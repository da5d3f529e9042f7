//! `a2-shading`: render a scene with this stage of the ray tracer.
fn main() -> std::process::ExitCode {
    common::cli::main::<a2_shading::A1Casting>(env!("CARGO_PKG_NAME"))
}
