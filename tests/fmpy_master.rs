//! The FMU driven by fmpy (an independent FMI 2.0 master), and fmpy's numbers
//! checked against the plant run directly in Rust.
//!
//! fmpy lives in the venv that `./test.sh` creates (`$LAMBDA_ARM_VENV`, else
//! `.venv` in the checkout). Without it these tests fail: they never skip.

mod tools;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use lambda_arm::fmi::Model;
use lambda_arm::model::{flash, InputRates, Parameters, Simulator, MUSCLE_NAMES};
use lambda_arm::variables::{self, Causality};
use lambda_arm::{FlashArm, LambdaArm};

use tools::venv_program as venv_bin;

fn fmu() -> PathBuf {
    fmu::build_default_fmu().unwrap_or_else(|e| panic!("building the FMU: {e}"))
}

fn flash_fmu() -> PathBuf {
    fmu::build_default_fmu_of::<FlashArm>(fmu::FmiVersion::V2)
        .unwrap_or_else(|e| panic!("building FlashArm.fmu: {e}"))
}

fn flash_fmu3() -> PathBuf {
    fmu::build_default_fmu_of::<FlashArm>(fmu::FmiVersion::V3)
        .unwrap_or_else(|e| panic!("building the FMI 3.0 FlashArm.fmu: {e}"))
}

fn run(cmd: &mut Command) -> Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("running {cmd:?}: {e}"));
    if !out.status.success() {
        panic!(
            "{cmd:?} failed ({}):\n--- stdout\n{}\n--- stderr\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    out
}

/// A scratch directory for one test (under the target dir, removed on success).
fn scratch(name: &str) -> PathBuf {
    let d =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fmpy-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn fmpy_validates_the_fmu_and_lists_its_variables() {
    validates_and_lists::<LambdaArm>(&fmu());
}

#[test]
fn fmpy_validates_flash_arm_and_lists_its_variables() {
    validates_and_lists::<FlashArm>(&flash_fmu());
}

fn validates_and_lists<M: Model>(fmu: &Path) {
    let fmpy = venv_bin("fmpy");
    let out = run(Command::new(&fmpy).arg("validate").arg(fmu));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("No problems found"), "{text}");

    let out = run(Command::new(&fmpy).arg("info").arg(fmu));
    let info = String::from_utf8_lossy(&out.stdout);
    let count = format!("Variables          {}", M::table().len());
    assert!(info.contains(&count), "expected {count:?} in\n{info}");
    assert!(info.contains("Co-Simulation"), "{info}");
    assert!(
        info.lines()
            .any(|l| l.split_whitespace().collect::<Vec<_>>()
                == ["Model", "Name", M::MODEL_IDENTIFIER]),
        "{info}"
    );
    // `fmpy info` lists the inputs and outputs, cutting names to 18
    // characters ("..." + the last 15).
    for v in M::table()
        .iter()
        .filter(|v| matches!(v.causality, Causality::Input | Causality::Output))
    {
        let shown = if v.name.chars().count() <= 18 {
            v.name.clone()
        } else {
            let tail: String = v.name.chars().rev().take(15).collect();
            format!("...{}", tail.chars().rev().collect::<String>())
        };
        assert!(
            info.lines()
                .any(|l| l.trim_start().starts_with(&format!("{shown} "))),
            "{} ({shown}) not listed by fmpy info:\n{info}",
            v.name
        );
    }
}

/// Flexors shorten their λ, extensors lengthen it: the arm flexes.
const SIGNS: [f64; 6] = [-1.0, 1.0, -1.0, 1.0, -1.0, 1.0];
const RAMP_MM: f64 = 3.0;
const DT: f64 = 0.001;
const STOP_STEPS: usize = 3000;

/// The input table: (time, λ per muscle); λ holds its start value until
/// 0.5 s, ramps by ±3 mm until 2.5 s, then holds.
fn input_table() -> Vec<(f64, [f64; 6])> {
    let start = variables::default_inputs().lambda;
    let mut end = start;
    for i in 0..6 {
        end[i] += SIGNS[i] * RAMP_MM * 1e-3;
    }
    vec![(0.0, start), (0.5, start), (2.5, end), (3.0, end)]
}

/// fmpy's `Input.interpolate` for a continuous input, operation for
/// operation (so the floating-point values agree exactly): numpy's
/// `searchsorted(t, time)` (left); before the first and after the last sample
/// the end value with derivative 0; else `w0 = (t1 - time) / (t1 - t0)`,
/// `w1 = 1 - w0`, `v = w0 v0 + w1 v1` and derivative `(v1 - v0) / (t1 - t0)`
/// (at a knot: the segment to its left). The table has no repeated times, so
/// fmpy's event branch never applies. Returns (value, derivative).
fn fmpy_interpolate<const N: usize>(table: &[(f64, [f64; N])], time: f64) -> ([f64; N], [f64; N]) {
    let i0 = table.partition_point(|(t, _)| *t < time);
    if i0 == 0 {
        return (table[0].1, [0.0; N]);
    }
    if i0 == table.len() {
        return (table[table.len() - 1].1, [0.0; N]);
    }
    let (t0, v0) = table[i0 - 1];
    let (t1, v1) = table[i0];
    let w0 = (t1 - time) / (t1 - t0);
    let w1 = 1.0 - w0;
    let mut v = [0.0; N];
    let mut d = [0.0; N];
    for k in 0..N {
        v[k] = w0 * v0[k] + w1 * v1[k];
        d[k] = (v1[k] - v0[k]) / (t1 - t0);
    }
    (v, d)
}

/// The input table as CSV: time + the six `<muscle>.lambda` columns, in
/// `{:?}` form, which round-trips (numpy parses back the very same doubles).
fn input_csv(table: &[(f64, [f64; 6])]) -> String {
    let names: Vec<String> = MUSCLE_NAMES.iter().map(|m| format!("{m}.lambda")).collect();
    table_csv(&names, table)
}

/// A table with the given input names as CSV (`{:?}` numbers).
fn table_csv<const N: usize>(names: &[String], table: &[(f64, [f64; N])]) -> String {
    let mut csv = String::from("time");
    for n in names {
        csv.push_str(&format!(",{n}"));
    }
    csv.push('\n');
    for (t, v) in table {
        csv.push_str(&format!("{t:?}"));
        for x in v {
            csv.push_str(&format!(",{x:?}"));
        }
        csv.push('\n');
    }
    csv
}

/// The plant run directly in Rust, stepped as fmpy steps it: communication
/// points `0 + n * DT`, step sizes their differences, λ (and with
/// `derivatives`, its rate over the step) from [`fmpy_interpolate`] at each
/// step's start. Returns the hand position at t = 0 and after every step.
fn rust_run(table: &[(f64, [f64; 6])], derivatives: bool) -> Vec<[f64; 2]> {
    let params = Parameters::default();
    let mut sim = Simulator::new(&params, &variables::default_inputs(), 0.0).unwrap();
    let mut hand = vec![sim.outputs().hand];
    let mut time = 0.0_f64;
    for n in 0..STOP_STEPS {
        let (v, d) = fmpy_interpolate(table, time);
        let mut u = *sim.inputs();
        u.lambda = v;
        sim.set_inputs(&u);
        if derivatives {
            sim.set_input_rates(&InputRates {
                lambda: d,
                ..InputRates::default()
            });
        }
        let next = 0.0 + (n + 1) as f64 * DT;
        sim.advance(next - time).unwrap();
        time = next;
        hand.push(sim.outputs().hand);
    }
    hand
}

/// Compares hand.x/y of a CSV written by fmpy (or a script using it) with the
/// Rust run, asserting `tol` at every sample; returns the worst difference (m).
fn compare_hand(csv: &str, hand: &[[f64; 2]], tol: f64) -> f64 {
    compare_hand_every(csv, hand, tol, DT, STOP_STEPS)
}

/// [`compare_hand`] for `steps` communication steps of `dt`.
fn compare_hand_every(csv: &str, hand: &[[f64; 2]], tol: f64, dt: f64, steps: usize) -> f64 {
    let (header, rows) = parse_csv(csv);
    let col = |n: &str| {
        header
            .iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("{n} not in {header:?}"))
    };
    let (it, ix, iy) = (col("time"), col("hand.x"), col("hand.y"));
    assert_eq!(rows.len(), steps + 1, "one row per step plus t = 0");
    let mut worst = 0.0_f64;
    for (k, row) in rows.iter().enumerate() {
        let n = (row[it] / dt).round() as usize;
        assert_eq!(n, k, "row {k} at t = {}", row[it]);
        let err = (row[ix] - hand[n][0])
            .abs()
            .max((row[iy] - hand[n][1]).abs());
        assert!(
            err <= tol,
            "t = {}: fmpy hand ({}, {}) vs Rust ({}, {}): {err:e} m",
            row[it],
            row[ix],
            row[iy],
            hand[n][0],
            hand[n][1]
        );
        worst = worst.max(err);
    }
    // The comparison means something only if the arm moved.
    let moved = (hand[steps][0] - hand[0][0]).hypot(hand[steps][1] - hand[0][1]);
    assert!(moved > 5e-3, "the hand moved only {moved} m");
    eprintln!(
        "fmpy vs Rust: {} samples, worst |Δhand| = {worst:e} m, hand moved {moved:.4} m",
        rows.len()
    );
    worst
}

fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|s| s.trim().parse::<f64>().unwrap_or_else(|_| panic!("{l}")))
                .collect()
        })
        .collect();
    (header, rows)
}

/// `fmpy simulate` of `fmu` for 3 s at 1 ms with the inputs of `input`,
/// writing the hand and joint angles to `output`.
fn fmpy_simulate(fmu: &Path, input: &Path, output: &Path) {
    run(Command::new(venv_bin("fmpy"))
        .arg("simulate")
        .arg(fmu)
        .args(["--interface-type", "CoSimulation", "--input-file"])
        .arg(input)
        .arg("--output-file")
        .arg(output)
        .args([
            "--stop-time",
            "3",
            "--output-interval",
            "0.001",
            "--output-variables",
            "hand.x",
            "hand.y",
            "shoulder.angle",
            "elbow.angle",
        ]));
}

/// fmpy simulate with a CSV of λ ramps, against the same inputs run through
/// `lambda_arm::model::Simulator` directly.
///
/// What fmpy does with the inputs (fmpy 0.3.32, `simulation.py`): its command
/// line never sets input derivatives (`set_input_derivatives` defaults to
/// False and `fmpy simulate` has no option for it), even though the FMU
/// declares canInterpolateInputs. Before every doStep it sets each continuous
/// input to the table linearly interpolated at the *start* of the step, and
/// the FMU holds it over the step. Communication points are
/// `start + n * output_interval` and the step size is the difference of two
/// of them, so the Rust run below computes them the same way.
///
/// Tolerance 1e-12 m on hand.x/y: with identical semantics the two runs do
/// the same floating-point operations, so they should agree to the last bit;
/// 1e-12 m (a picometre) leaves room for nothing but rounding, while any
/// difference in input semantics (e.g. ramping instead of holding inside a
/// step, or an off-by-one step) is far larger: measured, ramping inside each
/// step instead of holding gives up to 2e-5 m, and inputs one step early
/// already 1.7e-12 m at t = 0.502 s, growing from there.
#[test]
fn fmpy_simulate_with_lambda_ramps_matches_the_rust_plant() {
    const TOL: f64 = 1e-12;
    let fmu = fmu();
    let dir = scratch("simulate");
    let table = input_table();

    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    std::fs::write(&input, input_csv(&table)).unwrap();
    fmpy_simulate(&fmu, &input, &output);
    let hand = rust_run(&table, false);
    compare_hand(&std::fs::read_to_string(&output).unwrap(), &hand, TOL);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Run 2 s, serialize the FMU state, free the instance, restore it into a new
/// one and run 3 s more: every output equals the uninterrupted 5 s run
/// bit for bit (tests/python/fmpy_state_roundtrip.py).
#[test]
fn fmpy_state_serialization_resumes_exactly() {
    let fmu = fmu();
    let python = venv_bin("python");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/fmpy_state_roundtrip.py");
    let out = run(Command::new(python).arg(script).arg(&fmu));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(report.contains("\"mismatches\": []"), "{report}");
    assert!(report.contains("\"steps_compared\": 5000"), "{report}");
    eprintln!("{report}");
}

/// canInterpolateInputs: the same λ table, with fmpy's interpolated value
/// *and* first derivative set before every step
/// (tests/python/fmpy_input_derivatives.py, fmi2SetRealInputDerivatives
/// order 1), against the Rust plant ramping λ at that rate over each step.
/// Tolerance 1e-12 m, as above: the same operations on both sides, while
/// holding instead of ramping differs by up to 2e-5 m.
#[test]
fn fmpy_input_derivatives_ramp_inputs_like_the_rust_plant() {
    const TOL: f64 = 1e-12;
    let fmu = fmu();
    let python = venv_bin("python");
    let dir = scratch("derivatives");
    let table = input_table();
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    std::fs::write(&input, input_csv(&table)).unwrap();
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/fmpy_input_derivatives.py");
    run(Command::new(python)
        .arg(script)
        .arg(&fmu)
        .arg(&input)
        .arg(&output));
    let hand = rust_run(&table, true);
    compare_hand(&std::fs::read_to_string(&output).unwrap(), &hand, TOL);
    std::fs::remove_dir_all(&dir).unwrap();
}

// ----- the FMI 3.0 FMU --------------------------------------------------------

fn fmu3() -> PathBuf {
    fmu::build_default_fmu3().unwrap_or_else(|e| panic!("building the FMI 3.0 FMU: {e}"))
}

#[test]
fn fmpy_validates_the_fmi3_fmu_and_lists_its_variables() {
    validates_fmi3::<LambdaArm>(&fmu3());
}

#[test]
fn fmpy_validates_the_fmi3_flash_arm() {
    validates_fmi3::<FlashArm>(&flash_fmu3());
}

fn validates_fmi3<M: Model>(fmu: &Path) {
    let fmpy = venv_bin("fmpy");
    let out = run(Command::new(&fmpy).arg("validate").arg(fmu));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("No problems found"), "{text}");
    let out = run(Command::new(&fmpy).arg("info").arg(fmu));
    let info = String::from_utf8_lossy(&out.stdout);
    for want in [
        "FMI Version        3.0".to_string(),
        "FMI Type           Co-Simulation".to_string(),
        format!("Variables          {}", M::table().len()),
        format!("Model Name         {}", M::MODEL_IDENTIFIER),
    ] {
        assert!(info.contains(&want), "expected {want:?} in\n{info}");
    }
}

/// One λ stepped: biceps_long's threshold 10 mm shorter from 0.5 s on (two
/// rows at 0.5 s: a discontinuity, which fmpy treats as an input event).
fn step_table() -> Vec<(f64, f64)> {
    let l0 = variables::default_inputs().lambda[2];
    vec![(0.0, l0), (0.5, l0), (0.5, l0 - 0.010), (3.0, l0 - 0.010)]
}

/// fmpy's `Input.interpolate` for a continuous input with `after_event`
/// (its FMI 3.0 Co-Simulation loop without Event Mode passes
/// `after_event=True`): at a repeated time, the value after it; elsewhere
/// the same operations as [`fmpy_interpolate`].
fn fmpy_value_after_event(table: &[(f64, f64)], time: f64) -> f64 {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs());
    let mut i0 = table.partition_point(|(t, _)| *t < time);
    if i0 == 0 {
        return table[0].1;
    }
    if i0 == table.len() {
        return table[table.len() - 1].1;
    }
    if close(time, table[i0].0) && i0 < table.len() - 1 && close(table[i0].0, table[i0 + 1].0) {
        while i0 < table.len() - 1 && close(table[i0].0, table[i0 + 1].0) {
            i0 += 1;
        }
        return table[i0].1;
    }
    let ((t0, v0), (t1, v1)) = (table[i0 - 1], table[i0]);
    let w0 = (t1 - time) / (t1 - t0);
    w0 * v0 + (1.0 - w0) * v1
}

/// fmpy simulate of the FMI 3.0 FMU with an input file stepping one λ,
/// against the plant run directly in Rust with fmpy's input semantics (the
/// value at each step's start, held over the step; the value after the
/// step at 0.5 s). Tolerance 1e-12 m, as for FMI 2.0 above.
#[test]
fn fmpy_simulates_the_fmi3_fmu_with_a_lambda_step_like_the_rust_plant() {
    const TOL: f64 = 1e-12;
    let fmu = fmu3();
    let dir = scratch("simulate3");
    let table = step_table();
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    let mut csv = String::from("time,biceps_long.lambda\n");
    for (t, v) in &table {
        csv.push_str(&format!("{t:?},{v:?}\n"));
    }
    std::fs::write(&input, csv).unwrap();
    fmpy_simulate(&fmu, &input, &output);
    let params = Parameters::default();
    let mut sim = Simulator::new(&params, &variables::default_inputs(), 0.0).unwrap();
    let mut hand = vec![sim.outputs().hand];
    let mut time = 0.0_f64;
    for n in 0..STOP_STEPS {
        let mut u = *sim.inputs();
        u.lambda[2] = fmpy_value_after_event(&table, time);
        sim.set_inputs(&u);
        let next = (n + 1) as f64 * DT;
        sim.advance(next - time).unwrap();
        time = next;
        hand.push(sim.outputs().hand);
    }
    compare_hand(&std::fs::read_to_string(&output).unwrap(), &hand, TOL);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// FMI 3.0's replacement of input derivatives, through fmpy: FMU3Slave with
/// the six λ as requiredIntermediateVariables and an intermediateUpdate
/// callback that sets them at each internal step's end (fmpy's interpolation
/// of the λ table there), 10 ms communication steps, so each step has ten
/// 1 ms internal steps (tests/python/fmpy_fmi3_intermediate.py). The same
/// ramps as the Rust plant ramping λ over each 10 ms step from the table's
/// value at its start to the value at its end, to within 1e-12 m (the
/// table's knots lie on step boundaries, so both follow the table itself, up
/// to rounding). FMI 2.0's input derivatives, taken at the step's start,
/// would use the segment left of a knot (measured: 1.9e-9 m off at 0.51 s).
#[test]
fn fmpy_fmi3_intermediate_updates_ramp_inputs_like_the_rust_plant() {
    const TOL: f64 = 1e-12;
    const H: f64 = 0.01;
    const STEPS: usize = 300;
    let fmu = fmu3();
    let python = venv_bin("python");
    let dir = scratch("intermediate");
    let table = input_table();
    let input = dir.join("in.csv");
    let output = dir.join("out.csv");
    std::fs::write(&input, input_csv(&table)).unwrap();
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/fmpy_fmi3_intermediate.py");
    let out = run(Command::new(python)
        .arg(script)
        .arg(&fmu)
        .arg(&input)
        .arg(&output)
        .arg(H.to_string())
        .arg(STEPS.to_string()));
    let report = String::from_utf8_lossy(&out.stdout);
    // H / integration.step internal steps in each step, each asking for
    // inputs.
    let per_step = (H / Parameters::default().integration_step).round() as usize;
    assert!(
        report.contains(&format!("asking for inputs: {}", per_step * STEPS)),
        "{report}"
    );
    let params = Parameters::default();
    let mut sim = Simulator::new(&params, &variables::default_inputs(), 0.0).unwrap();
    let mut hand = vec![sim.outputs().hand];
    for n in 0..STEPS {
        let (t0, t1) = (n as f64 * H, (n + 1) as f64 * H);
        let (v0, v1) = (
            fmpy_interpolate(&table, t0).0,
            fmpy_interpolate(&table, t1).0,
        );
        let mut u = *sim.inputs();
        u.lambda = v0;
        sim.set_inputs(&u);
        let mut rates = InputRates::default();
        for m in 0..6 {
            rates.lambda[m] = (v1[m] - v0[m]) / (t1 - t0);
        }
        sim.set_input_rates(&rates);
        sim.advance(t1 - t0).unwrap();
        hand.push(sim.outputs().hand);
    }
    compare_hand_every(
        &std::fs::read_to_string(&output).unwrap(),
        &hand,
        TOL,
        H,
        STEPS,
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

// ----- FlashArm ----------------------------------------------------------------

/// FlashArm's inputs, in `FLASH_INPUTS` order: from the start posture the
/// equilibrium reaches (+0.3, -0.4) rad along a minimum-jerk profile from
/// 0.5 s to 2.5 s, sampled every 10 ms, the velocity columns its exact
/// derivative there; held before and after.
fn flash_table() -> Vec<(f64, [f64; 4])> {
    let q0 = flash::Parameters::default().initial_angles;
    let reach = [0.3, -0.4];
    (0..=300)
        .map(|k| {
            let t = k as f64 * 0.01;
            let u = ((t - 0.5) / 2.0).clamp(0.0, 1.0);
            let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
            let ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / 2.0;
            (
                t,
                [
                    q0[0] + reach[0] * s,
                    q0[1] + reach[1] * s,
                    reach[0] * ds,
                    reach[1] * ds,
                ],
            )
        })
        .collect()
}

const FLASH_INPUTS: [&str; 4] = [
    "equilibrium.shoulder.angle",
    "equilibrium.elbow.angle",
    "equilibrium.shoulder.velocity",
    "equilibrium.elbow.velocity",
];

fn flash_csv() -> String {
    let names: Vec<String> = FLASH_INPUTS.iter().map(|s| s.to_string()).collect();
    table_csv(&names, &flash_table())
}

fn flash_inputs(v: [f64; 4]) -> flash::Inputs {
    flash::Inputs {
        angle: [v[0], v[1]],
        velocity: [v[2], v[3]],
        hand_force: [0.0; 2],
    }
}

/// FlashArm run directly in Rust, stepped as fmpy steps it (points
/// `0 + n * DT`, steps their differences): each step the table at its
/// start, and with `derivatives` its slope there as the inputs' rates.
fn flash_rust_run(table: &[(f64, [f64; 4])], derivatives: bool) -> Vec<[f64; 2]> {
    let p = flash::Parameters::default();
    let mut sim = flash::Simulator::new(&p, &FlashArm::default_inputs(), 0.0).unwrap();
    let mut hand = vec![sim.outputs().hand];
    let mut time = 0.0_f64;
    for n in 0..STOP_STEPS {
        let (v, d) = fmpy_interpolate(table, time);
        sim.set_inputs(&flash_inputs(v));
        if derivatives {
            sim.set_input_rates(&flash_inputs(d));
        }
        let next = 0.0 + (n + 1) as f64 * DT;
        sim.advance(next - time).unwrap();
        time = next;
        hand.push(sim.outputs().hand);
    }
    hand
}

/// `fmpy simulate` of FlashArm.fmu (FMI 2.0) with the reach as an input
/// file: each input held at its value at the step's start, as for
/// LambdaArm; the same hand path as the Rust plant to 1e-12 m.
#[test]
fn fmpy_simulates_flash_arm_with_an_input_file_like_the_rust_plant() {
    flash_simulate(&flash_fmu(), "flash-simulate");
}

/// The same through FMI 3.0 (fmpy's FMU3Slave loop: the table has no
/// repeated times, so the value at each step's start, held).
#[test]
fn fmpy_simulates_the_fmi3_flash_arm_with_an_input_file_like_the_rust_plant() {
    flash_simulate(&flash_fmu3(), "flash-simulate3");
}

fn flash_simulate(fmu: &Path, name: &str) {
    const TOL: f64 = 1e-12;
    let dir = scratch(name);
    let (input, output) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(&input, flash_csv()).unwrap();
    fmpy_simulate(fmu, &input, &output);
    let hand = flash_rust_run(&flash_table(), false);
    compare_hand(&std::fs::read_to_string(&output).unwrap(), &hand, TOL);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// canInterpolateInputs of FlashArm through fmpy's FMU2Slave: the four
/// equilibrium inputs with their derivatives (the table's slopes) before
/// every step, against the Rust plant ramping them alike.
#[test]
fn fmpy_input_derivatives_ramp_flash_arm_like_the_rust_plant() {
    const TOL: f64 = 1e-12;
    let python = venv_bin("python");
    let dir = scratch("flash-derivatives");
    let (input, output) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(&input, flash_csv()).unwrap();
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/fmpy_input_derivatives.py");
    run(Command::new(python)
        .arg(script)
        .arg(flash_fmu())
        .arg(&input)
        .arg(&output));
    let hand = flash_rust_run(&flash_table(), true);
    let held = flash_rust_run(&flash_table(), false);
    compare_hand(&std::fs::read_to_string(&output).unwrap(), &hand, TOL);
    // Holding instead of ramping would be seen.
    let gap = hand
        .iter()
        .zip(&held)
        .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
        .fold(0.0, f64::max);
    assert!(gap > 1e3 * TOL, "ramped and held differ by only {gap:e} m");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// FMI 3.0 intermediate updates of FlashArm through fmpy's FMU3Slave: the
/// four inputs set at every 2 ms internal step's end of 10 ms steps, as the
/// Rust plant ramping each 10 ms step from the table's value at its start to
/// the value at its end (the table's knots lie on step boundaries).
#[test]
fn fmpy_fmi3_intermediate_updates_ramp_flash_arm_like_the_rust_plant() {
    const TOL: f64 = 1e-12;
    const H: f64 = 0.01;
    const STEPS: usize = 300;
    let python = venv_bin("python");
    let dir = scratch("flash-intermediate");
    let (input, output) = (dir.join("in.csv"), dir.join("out.csv"));
    std::fs::write(&input, flash_csv()).unwrap();
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/fmpy_fmi3_intermediate.py");
    let out = run(Command::new(python)
        .arg(script)
        .arg(flash_fmu3())
        .arg(&input)
        .arg(&output)
        .arg(H.to_string())
        .arg(STEPS.to_string()));
    let report = String::from_utf8_lossy(&out.stdout);
    assert!(
        report.contains(&format!("asking for inputs: {}", 5 * STEPS)),
        "{report}"
    );
    let table = flash_table();
    let p = flash::Parameters::default();
    let mut sim = flash::Simulator::new(&p, &FlashArm::default_inputs(), 0.0).unwrap();
    let mut hand = vec![sim.outputs().hand];
    for n in 0..STEPS {
        let (t0, t1) = (n as f64 * H, (n + 1) as f64 * H);
        let (v0, v1) = (
            fmpy_interpolate(&table, t0).0,
            fmpy_interpolate(&table, t1).0,
        );
        sim.set_inputs(&flash_inputs(v0));
        let rates: [f64; 4] = std::array::from_fn(|k| (v1[k] - v0[k]) / (t1 - t0));
        sim.set_input_rates(&flash_inputs(rates));
        sim.advance(t1 - t0).unwrap();
        hand.push(sim.outputs().hand);
    }
    compare_hand_every(
        &std::fs::read_to_string(&output).unwrap(),
        &hand,
        TOL,
        H,
        STEPS,
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
