//! `reproduce`: the paper in one command. Builds (or finds) LambdaArm.fmu,
//! runs the 20 conditions through its C ABI, analyses them and writes
//! CSV, results.json, results.md and figures into `--out`.

use clap::{Parser, ValueEnum};
use experiments::run::{Plant, RunParams, RustPlant};
use experiments::{conditions, fmu_plant, reproduce};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum PlantKind {
    /// LambdaArm.fmu through its C ABI (the reproduction).
    Fmu,
    /// The Rust model directly, without FMI (a cross-check, not the reproduction).
    Rust,
}

#[derive(Parser, Debug)]
#[command(
    name = "reproduce",
    version,
    about = "Gribble & Ostry (1996) in one command: 20 conditions through LambdaArm.fmu"
)]
struct Cli {
    /// Output directory.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Use this FMU instead of building target/fmu/LambdaArm.fmu.
    #[arg(long, value_name = "FILE.fmu")]
    fmu: Option<PathBuf>,
    /// Which plant to drive.
    #[arg(long, value_enum, default_value_t = PlantKind::Fmu)]
    plant: PlantKind,
    /// Only the conditions whose name contains this text.
    #[arg(long, value_name = "TEXT")]
    only: Option<String>,
    /// Co-contraction of the first λ set (m) [default: the model's].
    #[arg(long)]
    cocontraction: Option<f64>,
    /// Worker threads (conditions run in parallel, one FMU instance each)
    /// [default: the available cores].
    #[arg(long)]
    jobs: Option<usize>,
}

fn run(cli: &Cli, started: Instant) -> Result<(), String> {
    let mut rp = RunParams::default();
    if let Some(c) = cli.cocontraction {
        rp.cocontraction = c;
    }
    let conds: Vec<_> = conditions::all()
        .into_iter()
        .filter(|c| {
            cli.only
                .as_ref()
                .map_or(true, |s| c.name.contains(s.as_str()))
        })
        .collect();
    if conds.is_empty() {
        return Err("no condition matches --only".into());
    }
    let jobs = cli
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let written = match cli.plant {
        PlantKind::Fmu => {
            let path = fmu_plant::locate_fmu(cli.fmu.as_deref())?;
            eprintln!("reproduce: FMU {}", path.display());
            let fmu = host::Fmu::load(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let make = || -> Result<Box<dyn Plant + '_>, String> {
                Ok(Box::new(fmu_plant::FmuPlant::new(&fmu, &path)?))
            };
            reproduce(&make, &conds, &rp, &cli.out, started, jobs)?
        }
        PlantKind::Rust => {
            let make = || -> Result<Box<dyn Plant>, String> { Ok(Box::new(RustPlant::default())) };
            reproduce(&make, &conds, &rp, &cli.out, started, jobs)?
        }
    };
    println!("{}", written.markdown);
    println!(
        "reproduce: {} conditions, {} files in {}",
        written.results.len(),
        written.files.len(),
        cli.out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let started = Instant::now();
    let cli = Cli::parse();
    let r = run(&cli, started);
    println!(
        "reproduce: wall time {:.2} s",
        started.elapsed().as_secs_f64()
    );
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("reproduce: error: {e}");
            ExitCode::FAILURE
        }
    }
}
