//! `powerlaw`: fit the speed–curvature power law to co-simulation output.
//! See docs/powerlaw.md.

use clap::Parser;
use powerlaw::{
    alpha_range, alpha_scan, analyse, best_by_rho, plot_svg, read_csv, read_header, Columns,
    Differentiation, Error, Fit, Options,
};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;

/// Fit ln V = ln K + β ln R* (R* = R / (1 + αR)) to a trajectory in a CSV file
/// (our own CSV or fmpy's). V in cm/s, R in cm, natural logs.
#[derive(Parser, Debug)]
#[command(name = "powerlaw", version, about, long_about = None)]
struct Cli {
    /// CSV file: header row of column names, then one row per sample.
    file: PathBuf,

    /// Time column (s).
    #[arg(long, default_value = "time", value_name = "COL")]
    time: String,
    /// x position column [default: hand.x, or hand.force.x with --isometric].
    #[arg(long, value_name = "COL")]
    x: Option<String>,
    /// y position column [default: hand.y, or hand.force.y with --isometric].
    #[arg(long, value_name = "COL")]
    y: Option<String>,
    /// Exact x velocity column [default: hand.velocity.x / hand.force_derivative.x, if present].
    #[arg(long, value_name = "COL", conflicts_with_all = ["numeric", "savgol"])]
    vx: Option<String>,
    /// Exact y velocity column [default: hand.velocity.y / hand.force_derivative.y, if present].
    #[arg(long, value_name = "COL", conflicts_with_all = ["numeric", "savgol"])]
    vy: Option<String>,
    /// Exact x acceleration column [default: hand.acceleration.x / hand.force_second_derivative.x].
    #[arg(long, value_name = "COL", conflicts_with_all = ["numeric", "savgol"])]
    ax: Option<String>,
    /// Exact y acceleration column [default: hand.acceleration.y / hand.force_second_derivative.y].
    #[arg(long, value_name = "COL", conflicts_with_all = ["numeric", "savgol"])]
    ay: Option<String>,

    /// Isometric data: hand force columns (N), no unit conversion.
    #[arg(long)]
    isometric: bool,
    /// Ignore exact derivative columns; differentiate positions numerically.
    #[arg(long)]
    numeric: bool,
    /// Savitzky–Golay differentiation with an odd WINDOW (samples) and polynomial
    /// ORDER >= 2, instead of central differences; needs uniform sampling. Implies --numeric.
    #[arg(long, value_name = "WINDOW,ORDER", value_parser = parse_savgol)]
    savgol: Option<(usize, usize)>,

    /// α in 1/cm (1/unit): R* = R / (1 + αR).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    alpha: f64,
    /// Fit for each α in MIN, MIN+STEP, ..., MAX and report the α with the largest ρ.
    #[arg(long, value_name = "MIN:MAX:STEP", value_parser = parse_scan, conflicts_with = "alpha")]
    alpha_scan: Option<(f64, f64, f64)>,

    /// Start-up transient to drop, in s from the first sample
    /// [default: one cycle if --period/--rate-hz is given, else 1.0].
    #[arg(long, value_name = "SECONDS")]
    skip: Option<f64>,
    /// Period of the movement in s (sets the default --skip to one cycle).
    #[arg(long, value_name = "SECONDS", conflicts_with = "rate_hz")]
    period: Option<f64>,
    /// Rate of the movement in Hz (sets the default --skip to one cycle).
    #[arg(long, value_name = "HZ")]
    rate_hz: Option<f64>,
    /// Drop points with R above this (cm, or unit), i.e. near inflections.
    #[arg(long, default_value_t = 1000.0, value_name = "R")]
    max_radius: f64,
    /// Drop points with V below this fraction of the peak V.
    #[arg(long, default_value_t = 1e-3, value_name = "FRACTION")]
    min_speed_fraction: f64,
    /// Length unit of the input: m, cm, mm, or none (no conversion, e.g. force in N)
    /// [default: m, or none with --isometric].
    #[arg(long, value_name = "UNIT")]
    length_unit: Option<String>,

    /// Print the result as JSON instead of the summary.
    #[arg(long)]
    json: bool,
    /// Write ln V against ln R* with the fitted line to this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

fn parse_savgol(s: &str) -> Result<(usize, usize), String> {
    let (w, o) = s
        .split_once(',')
        .ok_or_else(|| format!("expected WINDOW,ORDER (e.g. 31,4), got \"{s}\""))?;
    let w = w
        .trim()
        .parse()
        .map_err(|_| format!("window \"{w}\" is not a whole number"))?;
    let o = o
        .trim()
        .parse()
        .map_err(|_| format!("order \"{o}\" is not a whole number"))?;
    Ok((w, o))
}

fn parse_scan(s: &str) -> Result<(f64, f64, f64), String> {
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected MIN:MAX:STEP (e.g. 0:0.1:0.005), got \"{s}\""
        ));
    }
    let num = |p: &str| {
        p.trim()
            .parse::<f64>()
            .map_err(|_| format!("\"{p}\" is not a number"))
    };
    Ok((num(parts[0])?, num(parts[1])?, num(parts[2])?))
}

#[derive(Serialize)]
struct SingleReport<'a> {
    input: String,
    #[serde(flatten)]
    fit: &'a Fit,
}

#[derive(Serialize)]
struct ScanReport<'a> {
    input: String,
    best: &'a Fit,
    scan: &'a [Fit],
}

fn options(cli: &Cli) -> Result<Options, Error> {
    let unit = cli
        .length_unit
        .clone()
        .unwrap_or_else(|| if cli.isometric { "none" } else { "m" }.into());
    let (length_scale, unit_name) = match unit.as_str() {
        "m" => (100.0, "cm"),
        "cm" => (1.0, "cm"),
        "mm" => (0.1, "cm"),
        "none" | "raw" => (1.0, if cli.isometric { "N" } else { "unit" }),
        other => {
            return Err(Error::InvalidOption(format!(
                "--length-unit must be m, cm, mm or none, got \"{other}\""
            )))
        }
    };
    let skip = match (cli.skip, cli.period, cli.rate_hz) {
        (Some(s), _, _) => s,
        (None, Some(p), _) => {
            if !(p.is_finite() && p > 0.0) {
                return Err(Error::InvalidOption(format!(
                    "--period must be > 0, got {p}"
                )));
            }
            p
        }
        (None, None, Some(f)) => {
            if !(f.is_finite() && f > 0.0) {
                return Err(Error::InvalidOption(format!(
                    "--rate-hz must be > 0, got {f}"
                )));
            }
            1.0 / f
        }
        (None, None, None) => 1.0,
    };
    let differentiation = match (cli.savgol, cli.numeric) {
        (Some((window, order)), _) => Differentiation::SavitzkyGolay { window, order },
        (None, true) => Differentiation::Central,
        (None, false) => Differentiation::Exact,
    };
    Ok(Options {
        alpha: cli.alpha,
        skip,
        max_radius: cli.max_radius,
        length_scale,
        differentiation,
        min_speed_fraction: cli.min_speed_fraction,
        unit: unit_name.into(),
    })
}

/// The columns to read, and the names that must be in the file: a derivative
/// pair of which either axis was named on the command line. Default exact
/// columns that were not named are used only if present.
fn columns(cli: &Cli) -> (Columns, Vec<String>) {
    let mut cols = if cli.isometric {
        Columns::force()
    } else {
        Columns::hand()
    };
    cols.time = cli.time.clone();
    if let Some(x) = &cli.x {
        cols.x = x.clone();
    }
    if let Some(y) = &cli.y {
        cols.y = y.clone();
    }
    let mut required = Vec::new();
    for ((a, b), (fa, fb)) in [
        ((&mut cols.vx, &mut cols.vy), (&cli.vx, &cli.vy)),
        ((&mut cols.ax, &mut cols.ay), (&cli.ax, &cli.ay)),
    ] {
        if let Some(name) = fa {
            *a = Some(name.clone());
        }
        if let Some(name) = fb {
            *b = Some(name.clone());
        }
        if fa.is_some() || fb.is_some() {
            required.extend(a.iter().chain(b.iter()).cloned());
        }
    }
    if cli.numeric || cli.savgol.is_some() {
        cols = cols.without_exact();
    }
    (cols, required)
}

fn print_fit(f: &Fit) {
    let u = &f.units;
    println!("  derivatives: {}", f.derivatives);
    println!(
        "  points: {} used of {} samples; dropped {} transient (t < start + {} s), \
         {} edge, {} slow (V <= {:.4} {}), {} inflection (R > {} {})",
        f.n,
        f.n_total,
        f.dropped_transient,
        f.skip,
        f.dropped_edge,
        f.dropped_slow,
        f.min_speed,
        u.speed,
        f.dropped_inflection,
        f.max_radius,
        u.radius
    );
    println!(
        "  ln R* spans {:.4} .. {:.4} (R* {:.4} .. {:.4} {})",
        f.log_r_star_range[0],
        f.log_r_star_range[1],
        f.log_r_star_range[0].exp(),
        f.log_r_star_range[1].exp(),
        u.radius
    );
    println!("  alpha = {} {}", f.alpha, u.alpha);
    println!("  beta  = {:.6}", f.beta);
    println!("  log K = {:.6}  (K = {:.6} {})", f.log_k, f.k, u.k);
    println!("  rho   = {:.6}", f.rho);
}

fn run(cli: &Cli) -> Result<(), Error> {
    let opts = options(cli)?;
    if cli.isometric && (cli.alpha != 0.0 || cli.alpha_scan.is_some()) {
        eprintln!("powerlaw: warning: the paper fits isometric data with R, not R* (alpha = 0)");
    }
    let (cols, required) = columns(cli);
    if !required.is_empty() {
        let header = read_header(&cli.file)?;
        if let Some(name) = required.iter().find(|n| !header.contains(n)) {
            return Err(Error::MissingColumn {
                column: name.clone(),
                available: header,
            });
        }
    }
    let traj = read_csv(&cli.file, &cols)?;
    let input = cli.file.display().to_string();
    let analysis = analyse(&traj, &opts)?;

    if let Some((min, max, step)) = cli.alpha_scan {
        let alphas = alpha_range(min, max, step)?;
        let fits = alpha_scan(&traj, &opts, &alphas)?;
        let best = best_by_rho(&fits).expect("alpha_range gives at least one value");
        if cli.json {
            let report = ScanReport {
                input: input.clone(),
                best,
                scan: &fits,
            };
            println!(
                "{}",
                serde_json::to_string_pretty(&report).expect("finite numbers")
            );
        } else {
            println!("powerlaw: {input}: alpha scan {min}:{max}:{step}");
            println!(
                "  {:>10} {:>10} {:>10} {:>10}",
                "alpha", "beta", "log K", "rho"
            );
            for f in &fits {
                println!(
                    "  {:>10.5} {:>10.6} {:>10.6} {:>10.6}",
                    f.alpha, f.beta, f.log_k, f.rho
                );
            }
            println!(
                "best alpha (largest rho): {} {}",
                best.alpha, best.units.alpha
            );
            print_fit(best);
        }
        if let Some(p) = &cli.plot {
            let mut o = opts.clone();
            o.alpha = best.alpha;
            plot_svg(p, &analyse(&traj, &o)?, Some(&input))?;
        }
        return Ok(());
    }

    if cli.json {
        let report = SingleReport {
            input: input.clone(),
            fit: &analysis.fit,
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("finite numbers")
        );
    } else {
        println!("powerlaw: {input}");
        print_fit(&analysis.fit);
    }
    if let Some(p) = &cli.plot {
        plot_svg(p, &analysis, Some(&input))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("powerlaw: error: {e}");
            ExitCode::FAILURE
        }
    }
}
