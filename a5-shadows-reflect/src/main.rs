//! `a5-shadows-reflect`: render a scene with this stage of the ray tracer.
fn main() -> std::process::ExitCode {
    common::cli::main::<a5_shadows_reflect::A5ShadowsReflect>(env!("CARGO_PKG_NAME"))
}
