//! End-to-end tests of the `powerlaw` binary.

mod common;

use common::{ellipse, ellipse_log_k, fmpy_csv, hand_columns, plain_csv, tmp_path, write};
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_powerlaw"))
        .args(args)
        .output()
        .expect("run powerlaw")
}

fn run_json(args: &[&str]) -> Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "powerlaw {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&out.stdout)))
}

fn ellipse_file(name: &str, exact: bool) -> std::path::PathBuf {
    let traj = ellipse(0.10, 0.05, 0.8, 1e-3, 3.0, exact);
    write(name, &fmpy_csv(&hand_columns(&traj)))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn json_output_has_the_documented_fields() {
    let f = ellipse_file("cli-exact.csv", true);
    let v = run_json(&["--json", s(&f)]);
    for key in [
        "input",
        "beta",
        "log_k",
        "k",
        "rho",
        "alpha",
        "n",
        "n_total",
        "dropped_transient",
        "dropped_edge",
        "dropped_inflection",
        "dropped_slow",
        "units",
        "derivatives",
    ] {
        assert!(v.get(key).is_some(), "missing {key} in {v}");
    }
    let beta = v["beta"].as_f64().unwrap();
    let log_k = v["log_k"].as_f64().unwrap();
    assert!((beta - 1.0 / 3.0).abs() < 1e-9, "{v}");
    assert!((log_k - ellipse_log_k(0.10, 0.05, 0.8)).abs() < 1e-9, "{v}");
    assert!((v["k"].as_f64().unwrap() - log_k.exp()).abs() < 1e-9);
    assert_eq!(v["n_total"], 3001);
    assert_eq!(v["dropped_transient"], 1000);
    assert_eq!(v["n"], 2001);
    assert_eq!(v["units"]["speed"], "cm/s");
    assert_eq!(v["units"]["alpha"], "1/cm");
    assert_eq!(v["derivatives"], "exact velocity and acceleration");
}

#[test]
fn numeric_and_savgol_flags_ignore_exact_columns() {
    let f = ellipse_file("cli-numeric.csv", true);
    let v = run_json(&["--json", "--numeric", s(&f)]);
    assert_eq!(v["derivatives"], "central differences");
    assert!((v["beta"].as_f64().unwrap() - 1.0 / 3.0).abs() < 1e-4);
    let v = run_json(&["--json", "--savgol", "31,4", s(&f)]);
    assert_eq!(v["derivatives"], "Savitzky-Golay (window 31, order 4)");
    assert!((v["log_k"].as_f64().unwrap() - ellipse_log_k(0.10, 0.05, 0.8)).abs() < 1e-4);
    let out = run(&["--savgol", "30,4", s(&f)]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("odd"));
}

#[test]
fn plot_writes_an_svg() {
    let f = ellipse_file("cli-plot.csv", false);
    let svg = tmp_path("plot.svg");
    let out = run(&["--plot", s(&svg), s(&f)]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.starts_with("<svg"), "{}", &text[..100.min(text.len())]);
    assert!(text.trim_end().ends_with("</svg>"));
    assert!(text.matches("<circle").count() > 1000, "points drawn");
    assert!(text.contains("<polyline"), "fitted line drawn");
    assert!(text.contains("β = 0.3333"), "caption");
    assert!(text.contains("ln R* (R* in cm)"), "axis label");
    // The summary still goes to stdout.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("beta  = 0.333333"), "{stdout}");
}

#[test]
fn alpha_and_alpha_scan() {
    let f = ellipse_file("cli-alpha.csv", true);
    let v0 = run_json(&["--json", s(&f)]);
    let v = run_json(&["--json", "--alpha", "0.05", s(&f)]);
    assert_eq!(v["alpha"], 0.05);
    assert!(v["beta"].as_f64().unwrap() > v0["beta"].as_f64().unwrap() + 0.05);
    let scan = run_json(&["--json", "--alpha-scan", "0:0.05:0.01", s(&f)]);
    let fits = scan["scan"].as_array().unwrap();
    assert_eq!(fits.len(), 6);
    assert_eq!(scan["best"]["alpha"], 0.0);
    let out = run(&["--alpha-scan", "0:0.05:0.01", s(&f)]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("best alpha (largest rho): 0 1/cm"), "{text}");
}

#[test]
fn skip_from_period_or_rate() {
    let f = ellipse_file("cli-skip.csv", true);
    assert_eq!(
        run_json(&["--json", "--period", "1.25", s(&f)])["dropped_transient"],
        1250
    );
    assert_eq!(
        run_json(&["--json", "--rate-hz", "0.8", s(&f)])["dropped_transient"],
        1250
    );
    assert_eq!(
        run_json(&["--json", "--rate-hz", "0.8", "--skip", "0.5", s(&f)])["dropped_transient"],
        500
    );
}

#[test]
fn length_units() {
    // The same ellipse written in mm fits the same with --length-unit mm.
    let traj = ellipse(0.10, 0.05, 0.8, 1e-3, 3.0, false);
    let mut cols = hand_columns(&traj);
    for (_, v) in cols.iter_mut().skip(1) {
        v.iter_mut().for_each(|x| *x *= 1000.0);
    }
    let f = write("cli-mm.csv", &plain_csv(&cols));
    let v = run_json(&["--json", "--length-unit", "mm", s(&f)]);
    assert!((v["log_k"].as_f64().unwrap() - ellipse_log_k(0.10, 0.05, 0.8)).abs() < 1e-4);
    let out = run(&["--length-unit", "inch", s(&f)]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--length-unit"));
}

#[test]
fn isometric_force_columns() {
    let traj = ellipse(4.0, 2.0, 1.5, 1e-3, 3.0, true);
    let cols: Vec<(&str, Vec<f64>)> = vec![
        ("time", traj.time.clone()),
        ("hand.force.x", traj.x.clone()),
        ("hand.force.y", traj.y.clone()),
        ("hand.force_derivative.x", traj.vx.clone().unwrap()),
        ("hand.force_derivative.y", traj.vy.clone().unwrap()),
        ("hand.force_second_derivative.x", traj.ax.clone().unwrap()),
        ("hand.force_second_derivative.y", traj.ay.clone().unwrap()),
    ];
    let f = write("cli-iso.csv", &fmpy_csv(&cols));
    let v = run_json(&["--json", "--isometric", s(&f)]);
    let log_k = (2.0 * std::f64::consts::PI * 1.5 * 8f64.cbrt()).ln();
    assert!((v["log_k"].as_f64().unwrap() - log_k).abs() < 1e-9, "{v}");
    assert_eq!(v["units"]["speed"], "N/s");
    assert_eq!(v["derivatives"], "exact velocity and acceleration");
}

#[test]
fn named_columns() {
    let traj = ellipse(0.10, 0.05, 0.8, 1e-3, 3.0, true);
    let cols: Vec<(&str, Vec<f64>)> = vec![
        ("t", traj.time.clone()),
        ("px", traj.x.clone()),
        ("py", traj.y.clone()),
        ("vx", traj.vx.clone().unwrap()),
        ("vy", traj.vy.clone().unwrap()),
    ];
    let f = write("cli-named.csv", &plain_csv(&cols));
    let v = run_json(&[
        "--json",
        "--time",
        "t",
        "--x",
        "px",
        "--y",
        "py",
        "--vx",
        "vx",
        "--vy",
        "vy",
        s(&f),
    ]);
    assert_eq!(
        v["derivatives"],
        "exact velocity, acceleration by central differences"
    );
    // A named exact column must exist (--ax given, default --ay name absent too).
    let out = run(&["--time", "t", "--x", "px", "--y", "py", "--ax", "ax", s(&f)]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("missing column \"ax\""), "{err}");
}

#[test]
fn errors_go_to_stderr_with_failure_status() {
    // Missing column: named, with the available ones.
    let f = write("cli-missing.csv", "\"time\",\"hand.x\"\n0,1\n");
    let out = run(&["--json", s(&f)]);
    assert!(!out.status.success());
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("missing column \"hand.y\"; available columns: \"time\", \"hand.x\""),
        "{err}"
    );
    // Degenerate circle: an error, never NaN.
    let circle = ellipse(0.05, 0.05, 0.6, 1e-3, 3.0, true);
    let f = write("cli-circle.csv", &fmpy_csv(&hand_columns(&circle)));
    let out = run(&["--json", s(&f)]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("degenerate: curvature is constant, no power law can be fitted"),
        "{err}"
    );
    assert!(!String::from_utf8_lossy(&out.stdout).contains("NaN"));
    // Bad number: line and column.
    let f = write("cli-bad.csv", "time,hand.x,hand.y\n0,1,2\n0.1,1,two\n");
    let err = String::from_utf8_lossy(&run(&[s(&f)]).stderr).to_string();
    assert!(err.contains("line 3, column \"hand.y\""), "{err}");
}
