//! `a4-antialias`: render a scene with assignment 4's anti-aliasing.
fn main() -> std::process::ExitCode {
    common::cli::main::<a4_antialias::A4Antialias>(env!("CARGO_PKG_NAME"))
}
