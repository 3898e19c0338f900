//! The closed-loop reaching controller of examples/cpp/controller.cpp, in Rust
//! on the `host` crate (the project's own FMI master).
//!
//!   cargo run --release -p fmu                      # target/fmu/LambdaArm.fmu
//!   cargo run --release --example closed_loop_rust -- target/fmu/LambdaArm.fmu
//!
//! Every 10 ms (one communication step): dq = J(q)^-1 (target - hand),
//! lambda_i += K * T_C * (G dq)_i, G a fixed rough moment-arm matrix dl/dq
//! (see docs/examples.md). Prints the final error at each of four targets;
//! exit code 1 if one is missed by more than 2 cm.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use host::{Fmu, Status};

const T_C: f64 = 0.01;
const K: f64 = 2.0;
const HOLD: f64 = 3.0;
const REACH_TOLERANCE: f64 = 0.02;
const MUSCLES: [&str; 6] = [
    "pectoralis",
    "deltoid",
    "biceps_long",
    "triceps_lateral",
    "biceps_short",
    "triceps_long",
];
const G: [[f64; 2]; 6] = [
    [-0.03, 0.0],
    [0.02, 0.0],
    [0.0, -0.03],
    [0.0, 0.025],
    [-0.03, -0.03],
    [0.02, 0.025],
];

fn run(path: &Path) -> Result<bool, Box<dyn std::error::Error>> {
    let fmu = Fmu::load(path)?;
    let lambda_vr: Vec<u32> = MUSCLES
        .iter()
        .map(|m| fmu.vr(&format!("{m}.lambda")))
        .collect::<Result<_, _>>()?;
    let state_vr: Vec<u32> = ["hand.x", "hand.y", "shoulder.angle", "elbow.angle"]
        .iter()
        .map(|n| fmu.vr(n))
        .collect::<Result<_, _>>()?;
    let mut arm = fmu.instantiate("closed_loop_rust", true)?;
    arm.setup_experiment(0.0, None)?;
    arm.enter_initialization_mode()?;
    arm.exit_initialization_mode()?;
    let l = arm.get_real(&[fmu.vr("upper_arm.length")?, fmu.vr("forearm.length")?])?;
    let (l1, l2) = (l[0], l[1]);
    let mut lambda = arm.get_real(&lambda_vr)?;
    let s = arm.get_real(&state_vr)?;
    let (x0, y0) = (s[0], s[1]);
    println!("start hand ({x0:.4}, {y0:.4}) m");
    let targets = [
        (x0 + 0.08, y0),
        (x0 + 0.08, y0 - 0.08),
        (x0, y0 - 0.08),
        (x0, y0),
    ];
    let mut steps = 0u64;
    let mut worst: f64 = 0.0;
    for (n, (tx, ty)) in targets.iter().enumerate() {
        for _ in 0..(HOLD / T_C).round() as usize {
            let s = arm.get_real(&state_vr)?;
            let (ex, ey) = (tx - s[0], ty - s[1]);
            let (q1, q12) = (s[2], s[2] + s[3]);
            let j11 = -l1 * q1.sin() - l2 * q12.sin();
            let j12 = -l2 * q12.sin();
            let j21 = l1 * q1.cos() + l2 * q12.cos();
            let j22 = l2 * q12.cos();
            let det = j11 * j22 - j12 * j21;
            let dq = [(j22 * ex - j12 * ey) / det, (-j21 * ex + j11 * ey) / det];
            for (m, g) in G.iter().enumerate() {
                lambda[m] += K * T_C * (g[0] * dq[0] + g[1] * dq[1]);
            }
            arm.set_real(&lambda_vr, &lambda)?;
            let t = steps as f64 * T_C;
            match arm.do_step(t, T_C)? {
                Status::Ok => {}
                other => return Err(format!("fmi2DoStep at t = {t}: {other:?}").into()),
            }
            steps += 1;
        }
        let s = arm.get_real(&state_vr)?;
        let err = (tx - s[0]).hypot(ty - s[1]);
        worst = worst.max(err);
        println!(
            "target {} ({tx:.4}, {ty:.4}) m: hand ({:.4}, {:.4}) m at t = {:.2} s, error {:.2} mm",
            n + 1,
            s[0],
            s[1],
            steps as f64 * T_C,
            err * 1e3
        );
    }
    arm.terminate()?;
    println!(
        "reach: worst final error {:.3} mm (tolerance {:.0} mm)",
        worst * 1e3,
        REACH_TOLERANCE * 1e3
    );
    Ok(worst <= REACH_TOLERANCE)
}

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1).map(PathBuf::from) else {
        eprintln!("usage: closed_loop_rust LambdaArm.fmu");
        return ExitCode::from(2);
    };
    match run(&path) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
