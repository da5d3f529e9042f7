//! `a2-shading`: render a scene with assignment 2's Phong shading.
fn main() -> std::process::ExitCode {
    common::cli::main::<a2_shading::A2Shading>(env!("CARGO_PKG_NAME"))
}
