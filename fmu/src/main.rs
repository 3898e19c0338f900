//! `cargo run --release -p fmu [-- --out PATH] [--profile debug|release]`:
//! builds the lambda-arm cdylib and writes the FMU (default
//! `target/fmu/LambdaArm.fmu`), then prints the path it wrote.

use std::path::PathBuf;
use std::process::ExitCode;

use fmu::Profile;

const USAGE: &str = "usage: fmu [--out PATH] [--profile debug|release]";

fn main() -> ExitCode {
    let mut out: Option<PathBuf> = None;
    let mut profile = Profile::Release;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => match args.next() {
                Some(p) => out = Some(PathBuf::from(p)),
                None => return usage("--out needs a path"),
            },
            "--profile" => match args.next().as_deref().and_then(Profile::parse) {
                Some(p) => profile = p,
                None => return usage("--profile takes debug or release"),
            },
            "-h" | "--help" => {
                println!("{USAGE}");
                return ExitCode::SUCCESS;
            }
            other => return usage(&format!("unknown argument {other:?}")),
        }
    }
    let out = out.unwrap_or_else(fmu::default_fmu_path);
    let result = fmu::build_cdylib(profile).and_then(|so| fmu::build_fmu(&so, &out));
    match result {
        Ok(path) => {
            println!("{}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("fmu: {e}");
            ExitCode::FAILURE
        }
    }
}

fn usage(msg: &str) -> ExitCode {
    eprintln!("fmu: {msg}\n{USAGE}");
    ExitCode::from(2)
}
