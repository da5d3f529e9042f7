//! `a1-casting`: render a scene with assignment 1's ray caster.
fn main() -> std::process::ExitCode {
    common::cli::main::<a1_casting::A1Casting>(env!("CARGO_PKG_NAME"))
}
