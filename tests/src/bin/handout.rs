//! `handout --stage aN --out DIR`: writes the student handout of assignment N (see
//! `tests::handout` and docs/handouts.md).

use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage: handout --stage aN --out DIR   (N = 1 … 7; DIR must be new or empty)";

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (mut stage, mut out) = (None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--stage" => stage = args.next(),
            "--out" => out = args.next().map(PathBuf::from),
            "-h" | "--help" => {
                println!("{USAGE}");
                return ExitCode::SUCCESS;
            }
            other => {
                eprintln!("handout: error: unexpected argument `{other}`\n{USAGE}");
                return ExitCode::from(2);
            }
        }
    }
    let (Some(stage), Some(out)) = (stage, out) else {
        eprintln!("handout: error: --stage and --out are required\n{USAGE}");
        return ExitCode::from(2);
    };
    let n = match tests::handout::stage_number(&stage) {
        Ok(n) => n,
        Err(m) => {
            eprintln!("handout: error: {m}");
            return ExitCode::from(2);
        }
    };
    match tests::handout::write_handout(&tests::workspace_root(), n, &out) {
        Ok(s) => {
            let (short, dir, _) = tests::handout::STAGES[n - 1];
            let bodies: usize = s.stripped.iter().map(|(_, k)| k).sum();
            eprintln!("handout: {dir} ({short}) → {}: {} files, {bodies} bodies to write in:", out.display(), s.files);
            for (file, k) in &s.stripped {
                eprintln!("  {} ({k})", file.display());
            }
            if !s.dropped.is_empty() {
                eprintln!("  left out (they need later stages): {}", s.dropped.len());
                for file in &s.dropped {
                    eprintln!("    {}", file.display());
                }
            }
            eprintln!("then: cd {} && cargo test --release -p tests", out.display());
            ExitCode::SUCCESS
        }
        Err(m) => {
            eprintln!("handout: error: {m}");
            ExitCode::FAILURE
        }
    }
}
