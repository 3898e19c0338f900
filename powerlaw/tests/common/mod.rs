//! Shared helpers for the integration tests: analytic trajectories and the
//! two CSV dialects (ours, unquoted; fmpy's `write_csv`, quoted, `%.16e`).
#![allow(dead_code)]

use powerlaw::Trajectory;
use std::f64::consts::PI;
use std::path::PathBuf;

/// Harmonic ellipse x = a cos ωt, y = b sin ωt (a, b in m), sampled every
/// `dt` s on [0, duration], with or without the exact derivative vectors.
pub fn ellipse(a: f64, b: f64, hz: f64, dt: f64, duration: f64, exact: bool) -> Trajectory {
    let w = 2.0 * PI * hz;
    let n = (duration / dt).round() as usize + 1;
    let time: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let map = |f: &dyn Fn(f64) -> f64| time.iter().map(|&t| f(t)).collect::<Vec<f64>>();
    Trajectory {
        x: map(&|t| a * (w * t).cos()),
        y: map(&|t| b * (w * t).sin()),
        vx: exact.then(|| map(&|t| -a * w * (w * t).sin())),
        vy: exact.then(|| map(&|t| b * w * (w * t).cos())),
        ax: exact.then(|| map(&|t| -a * w * w * (w * t).cos())),
        ay: exact.then(|| map(&|t| -b * w * w * (w * t).sin())),
        time,
    }
}

/// The paper's analytic result for the harmonic ellipse: ln K = ln(ω (ab)^(1/3))
/// with a, b in cm (inputs in m).
pub fn ellipse_log_k(a: f64, b: f64, hz: f64) -> f64 {
    (2.0 * PI * hz * (a * 100.0 * b * 100.0).cbrt()).ln()
}

/// Column names and values of a trajectory, hand-output names.
pub fn hand_columns(t: &Trajectory) -> Vec<(&'static str, Vec<f64>)> {
    let mut cols = vec![
        ("time", t.time.clone()),
        ("hand.x", t.x.clone()),
        ("hand.y", t.y.clone()),
    ];
    for (name, v) in [
        ("hand.velocity.x", &t.vx),
        ("hand.velocity.y", &t.vy),
        ("hand.acceleration.x", &t.ax),
        ("hand.acceleration.y", &t.ay),
    ] {
        if let Some(v) = v {
            cols.push((name, v.clone()));
        }
    }
    cols
}

/// fmpy's `%.16e`: 17 significant digits, exponent with sign and two digits.
pub fn fmt_e16(v: f64) -> String {
    let s = format!("{v:.16e}");
    let (mant, exp) = s.split_once('e').unwrap();
    let e: i32 = exp.parse().unwrap();
    format!("{mant}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

/// CSV as fmpy's `write_csv` writes it: quoted names, `%.16e` numbers.
pub fn fmpy_csv(cols: &[(&str, Vec<f64>)]) -> String {
    let mut s = cols
        .iter()
        .map(|(n, _)| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(",");
    s.push('\n');
    for i in 0..cols[0].1.len() {
        let row: Vec<String> = cols.iter().map(|(_, v)| fmt_e16(v[i])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Our own CSV: unquoted names, shortest round-trip numbers.
pub fn plain_csv(cols: &[(&str, Vec<f64>)]) -> String {
    let mut s = cols.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(",");
    s.push('\n');
    for i in 0..cols[0].1.len() {
        let row: Vec<String> = cols.iter().map(|(_, v)| format!("{}", v[i])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// A fresh file path under cargo's per-target temporary directory.
pub fn tmp_path(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("powerlaw-tests");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{}-{name}", std::process::id()));
    let _ = std::fs::remove_file(&p);
    p
}

pub fn write(name: &str, content: &str) -> PathBuf {
    let p = tmp_path(name);
    std::fs::write(&p, content).unwrap();
    p
}
