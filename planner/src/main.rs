//! `plan`: write the λ(t) command for an equilibrium hand path as a CSV that
//! `fmpy simulate --input-file` reads. See docs/planner.md.

use clap::{Args, Parser, Subcommand};
use lambda_arm::model::Parameters;
use planner::{plan_ellipse, plan_via_points, read_via_csv, Ellipse, Plan};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "plan",
    version,
    about = "Equilibrium-point planner: λ(t) for a hand path"
)]
struct Cli {
    #[command(subcommand)]
    path: PathCmd,
    #[command(flatten)]
    common: Common,
}

#[derive(Args, Debug)]
struct Common {
    /// Output CSV: time and the six `<muscle>.lambda` inputs, one row per via point.
    #[arg(long, global = true, default_value = "lambda.csv", value_name = "FILE")]
    out: PathBuf,
    /// Length of the command (s); cycles repeat until then.
    #[arg(long, global = true, default_value_t = 10.0, value_name = "SECONDS")]
    duration: f64,
    /// Co-contraction of the first λ set (m of activation)
    /// [default: the model's, 0.010 m].
    #[arg(long, global = true, value_name = "METRES")]
    cocontraction: Option<f64>,
    /// Print a JSON summary (start posture, via-point count, closure gap) on stdout.
    #[arg(long, global = true)]
    json: bool,
}

#[derive(Subcommand, Debug)]
enum PathCmd {
    /// A constant-speed ellipse.
    Ellipse {
        /// Centre x,y (m).
        #[arg(long, value_parser = pair, allow_hyphen_values = true, value_name = "X,Y")]
        centre: (f64, f64),
        /// Full major,minor axis lengths (m).
        #[arg(long, value_parser = pair, value_name = "A,B")]
        axes: (f64, f64),
        /// Angle of the major axis from the frontal plane (+x), degrees.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        orientation_deg: f64,
        /// Revolutions per second.
        #[arg(long)]
        rate_hz: f64,
        /// Via points per revolution.
        #[arg(long, default_value_t = 36)]
        via_points: usize,
    },
    /// A constant-speed circle.
    Circle {
        /// Centre x,y (m).
        #[arg(long, value_parser = pair, allow_hyphen_values = true, value_name = "X,Y")]
        centre: (f64, f64),
        /// Diameter (m).
        #[arg(long)]
        diameter: f64,
        /// Revolutions per second.
        #[arg(long)]
        rate_hz: f64,
        /// Via points per revolution.
        #[arg(long, default_value_t = 36)]
        via_points: usize,
    },
    /// Via points from a CSV file with columns time,x,y (or x,y with --rate-hz).
    Csv {
        /// The via-point file.
        #[arg(long)]
        via: PathBuf,
        /// For x,y files: the list is one cycle, traced this many times per second.
        #[arg(long)]
        rate_hz: Option<f64>,
        /// For time,x,y files: repeat the list with this period (s).
        #[arg(long)]
        period: Option<f64>,
    },
}

fn pair(s: &str) -> Result<(f64, f64), String> {
    let v: Vec<&str> = s.split(',').collect();
    if v.len() != 2 {
        return Err(format!("expected two numbers X,Y, got `{s}`"));
    }
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("`{t}` is not a number"))
    };
    Ok((num(v[0])?, num(v[1])?))
}

fn run(cli: &Cli) -> Result<Plan, Box<dyn std::error::Error>> {
    let mut p = Parameters::default();
    if let Some(c) = cli.common.cocontraction {
        p.cocontraction = c;
    }
    let d = cli.common.duration;
    let plan = match &cli.path {
        PathCmd::Ellipse {
            centre,
            axes,
            orientation_deg,
            rate_hz,
            via_points,
        } => {
            let e = Ellipse {
                centre: [centre.0, centre.1],
                axes: [axes.0, axes.1],
                orientation: orientation_deg.to_radians(),
            };
            plan_ellipse(&p, &e, *rate_hz, *via_points, d)?
        }
        PathCmd::Circle {
            centre,
            diameter,
            rate_hz,
            via_points,
        } => {
            let e = Ellipse::circle([centre.0, centre.1], *diameter);
            plan_ellipse(&p, &e, *rate_hz, *via_points, d)?
        }
        PathCmd::Csv {
            via,
            rate_hz,
            period,
        } => {
            let file = std::fs::File::open(via).map_err(|e| format!("{}: {e}", via.display()))?;
            let list = read_via_csv(std::io::BufReader::new(file))?;
            plan_via_points(
                &p,
                &list.points,
                list.times.as_deref(),
                *rate_hz,
                *period,
                d,
            )?
        }
    };
    let f = std::fs::File::create(&cli.common.out)
        .map_err(|e| format!("{}: {e}", cli.common.out.display()))?;
    let mut w = std::io::BufWriter::new(f);
    plan.write_csv(&mut w)?;
    std::io::Write::flush(&mut w)?;
    Ok(plan)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(plan) => {
            let q = plan.initial_posture();
            if cli.common.json {
                let v = serde_json::json!({
                    "out": cli.common.out.display().to_string(),
                    "rows": plan.times.len(),
                    "via_points_per_cycle": plan.cycle.points.len(),
                    "period": plan.period,
                    "end_time": plan.times.last(),
                    "closure_gap": plan.cycle.closure_gap,
                    "initial.shoulder.angle": q[0],
                    "initial.elbow.angle": q[1],
                    "first_lambda": plan.lambdas[0],
                });
                println!("{v}");
            } else {
                eprintln!(
                    "plan: wrote {} ({} rows to t = {} s); start posture q = ({}, {}) rad",
                    cli.common.out.display(),
                    plan.times.len(),
                    plan.times.last().unwrap(),
                    q[0],
                    q[1]
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("plan: error: {e}");
            ExitCode::FAILURE
        }
    }
}
