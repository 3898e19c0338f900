//! Driving a plant with a plan: the stepping loop and the recorded columns.

use crate::conditions::Condition;
use lambda_arm::model::{InputRates, Inputs, Parameters, Simulator, MUSCLE_COUNT, MUSCLE_NAMES};
use planner::{MinimumChange, Plan};

/// What a plant reports after each step (SI units, FMU variable meanings).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    pub hand: [f64; 2],
    pub velocity: [f64; 2],
    pub acceleration: [f64; 2],
    pub force: [f64; 2],
    pub force_derivative: [f64; 2],
    pub force_second_derivative: [f64; 2],
}

/// Something that simulates the arm: the FMU through its C ABI
/// ([`crate::fmu_plant::FmuPlant`]) or the Rust model directly
/// ([`RustPlant`], for cross-checks only).
pub trait Plant {
    /// Sets up a run of `cond` from rest at the plan's first via point, with
    /// the λ inputs at the first set, and initializes.
    fn start(&mut self, cond: &Condition, plan: &Plan, params: &RunParams) -> Result<(), String>;
    /// Sets the λ inputs and their first derivatives for the next step.
    fn set_lambda(
        &mut self,
        lambda: &[f64; MUSCLE_COUNT],
        rate: &[f64; MUSCLE_COUNT],
    ) -> Result<(), String>;
    /// One communication step from t to t + h.
    fn step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// The outputs now.
    fn sample(&mut self) -> Result<Sample, String>;
    /// Ends the run.
    fn finish(&mut self) -> Result<(), String>;
    /// A short description for reports.
    fn describe(&self) -> String;
}

/// Settings shared by every run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunParams {
    pub duration: f64,
    pub step: f64,
    /// The model parameters of every run, the same for the planner's statics
    /// and for the plant (`reproduce --set`, `--cocontraction`); each
    /// condition adds its start posture and isometric mode.
    pub parameters: Parameters,
    /// What the planner keeps smallest between via points (`--rule`).
    pub rule: MinimumChange,
}

impl Default for RunParams {
    fn default() -> Self {
        RunParams {
            duration: crate::conditions::DURATION,
            step: crate::conditions::STEP,
            parameters: Parameters::default(),
            rule: MinimumChange::Lambda,
        }
    }
}

/// FMU parameters that each condition sets itself, with the reason they
/// cannot be given with `--set`.
pub const RESERVED: [planner::settings::Reserved; 5] = [
    (
        "initial.shoulder.angle",
        "every run starts at rest at its plan's first via point",
    ),
    (
        "initial.elbow.angle",
        "every run starts at rest at its plan's first via point",
    ),
    (
        "isometric",
        "the isometric conditions set it, the others clear it",
    ),
    (
        "isometric.hand.x",
        "the isometric conditions hold the hand at (0, 0.40) m",
    ),
    (
        "isometric.hand.y",
        "the isometric conditions hold the hand at (0, 0.40) m",
    ),
];

/// The model parameters a condition runs with: the run's parameters plus
/// the start posture and the isometric mode.
pub fn parameters(cond: &Condition, plan: &Plan, rp: &RunParams) -> Parameters {
    let mut p = Parameters {
        initial_angles: plan.initial_posture(),
        ..rp.parameters.clone()
    };
    p.isometric.enabled = cond.isometric_hand.is_some();
    if let Some(h) = cond.isometric_hand {
        p.isometric.hand = h;
    }
    p
}

/// The recorded columns of one run, `time` first.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Record {
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| &self.columns[i][..])
    }

    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.len())
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes the CSV: a header of column names (FMU variable names, plus the
    /// `equilibrium.*` columns that come from the plan) and one row per sample.
    /// Each value is written as the shortest decimal that reads back to the
    /// same f64 (ryu: the same guarantee as Rust's `{:?}`, several times
    /// faster; the CSVs were a quarter of `reproduce`'s time).
    pub fn write_csv<W: std::io::Write>(&self, mut w: W) -> std::io::Result<()> {
        writeln!(w, "{}", self.names.join(","))?;
        let mut buf = ryu::Buffer::new();
        let mut line = String::new();
        for r in 0..self.len() {
            line.clear();
            for (c, col) in self.columns.iter().enumerate() {
                if c > 0 {
                    line.push(',');
                }
                line.push_str(buf.format(col[r]));
            }
            line.push('\n');
            w.write_all(line.as_bytes())?;
        }
        Ok(())
    }
}

/// Names of the recorded columns for a run (isometric runs add the force).
pub fn column_names(isometric: bool) -> Vec<String> {
    let mut n: Vec<String> = [
        "time",
        "hand.x",
        "hand.y",
        "hand.velocity.x",
        "hand.velocity.y",
        "hand.acceleration.x",
        "hand.acceleration.y",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    n.extend(MUSCLE_NAMES.iter().map(|m| format!("{m}.lambda")));
    n.extend(
        [
            "equilibrium.x",
            "equilibrium.y",
            "equilibrium.velocity.x",
            "equilibrium.velocity.y",
            "equilibrium.acceleration.x",
            "equilibrium.acceleration.y",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    if isometric {
        n.extend(
            [
                "hand.force.x",
                "hand.force.y",
                "hand.force_derivative.x",
                "hand.force_derivative.y",
                "hand.force_second_derivative.x",
                "hand.force_second_derivative.y",
            ]
            .iter()
            .map(|s| s.to_string()),
        );
    }
    n
}

/// Runs `cond` on `plant`: from rest at the first via point, communication
/// step `rp.step`; before each step the λ inputs are set to the plan's value
/// at the step start and their derivatives to the plan's rate there, so the
/// plant ramps λ exactly along the plan (within a step that crosses a via
/// point the ramp keeps the slope of the segment the step started in; the
/// next step starts on the plan again).
pub fn simulate(
    plant: &mut dyn Plant,
    cond: &Condition,
    plan: &Plan,
    rp: &RunParams,
) -> Result<Record, String> {
    let iso = cond.isometric_hand.is_some();
    let names = column_names(iso);
    let steps = (rp.duration / rp.step).round() as usize;
    let mut cols: Vec<Vec<f64>> = (0..names.len())
        .map(|_| Vec::with_capacity(steps + 1))
        .collect();
    plant.start(cond, plan, rp)?;
    let mut push = |t: f64, s: &Sample| {
        let lam = plan.lambda_at(t);
        let eq = plan.equilibrium_state_at(t);
        let mut row = vec![
            t,
            s.hand[0],
            s.hand[1],
            s.velocity[0],
            s.velocity[1],
            s.acceleration[0],
            s.acceleration[1],
        ];
        row.extend_from_slice(&lam);
        for v in eq {
            row.extend_from_slice(&v);
        }
        if iso {
            for v in [s.force, s.force_derivative, s.force_second_derivative] {
                row.extend_from_slice(&v);
            }
        }
        for (c, v) in cols.iter_mut().zip(row) {
            c.push(v);
        }
    };
    push(0.0, &plant.sample()?);
    for i in 0..steps {
        let t = i as f64 * rp.step;
        plant.set_lambda(&plan.lambda_at(t), &plan.lambda_rate_at(t))?;
        plant
            .step(t, rp.step)
            .map_err(|e| format!("step at t = {t} s: {e}"))?;
        let t1 = (i + 1) as f64 * rp.step;
        push(t1, &plant.sample()?);
    }
    plant.finish()?;
    Ok(Record {
        names,
        columns: cols,
    })
}

/// The Rust model driven directly (no FFI). Not the reproduction: it exists
/// to cross-check the FMU path and the host.
#[derive(Default)]
pub struct RustPlant {
    sim: Option<Simulator>,
}

impl Plant for RustPlant {
    fn start(&mut self, cond: &Condition, plan: &Plan, rp: &RunParams) -> Result<(), String> {
        let p = parameters(cond, plan, rp);
        let inputs = Inputs {
            lambda: plan.lambdas[0],
            hand_force: [0.0; 2],
        };
        self.sim = Some(Simulator::new(&p, &inputs, 0.0).map_err(|e| e.to_string())?);
        Ok(())
    }

    fn set_lambda(
        &mut self,
        lambda: &[f64; MUSCLE_COUNT],
        rate: &[f64; MUSCLE_COUNT],
    ) -> Result<(), String> {
        let sim = self.sim.as_mut().ok_or("not started")?;
        sim.set_inputs(&Inputs {
            lambda: *lambda,
            hand_force: [0.0; 2],
        });
        sim.set_input_rates(&InputRates {
            lambda: *rate,
            hand_force: [0.0; 2],
        });
        Ok(())
    }

    fn step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let sim = self.sim.as_mut().ok_or("not started")?;
        sim.advance(h).map_err(|e| e.to_string())
    }

    fn sample(&mut self) -> Result<Sample, String> {
        let o = self.sim.as_ref().ok_or("not started")?.outputs();
        Ok(Sample {
            hand: o.hand,
            velocity: o.hand_velocity,
            acceleration: o.hand_acceleration,
            force: o.hand_force,
            force_derivative: o.hand_force_derivative,
            force_second_derivative: o.hand_force_second_derivative,
        })
    }

    fn finish(&mut self) -> Result<(), String> {
        self.sim = None;
        Ok(())
    }

    fn describe(&self) -> String {
        "Rust model (lambda_arm::model::Simulator, no FMI)".into()
    }
}

#[cfg(test)]
mod tests {
    use super::Record;

    #[test]
    fn csv_values_read_back_bit_for_bit() {
        let values = vec![
            0.1,
            -0.0,
            1e-7,
            1.0 / 3.0,
            std::f64::consts::PI * 1e300,
            5e-324,
            123_456_789.0,
            -2.5e-5,
            1e16,
            0.30000000000000004,
        ];
        let record = Record {
            names: vec!["a".into(), "b".into()],
            columns: vec![values.clone(), values.iter().map(|v| -v * 7.0).collect()],
        };
        let mut out = Vec::new();
        record.write_csv(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some("a,b"));
        for (r, line) in lines.enumerate() {
            let read: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            for (c, x) in read.iter().enumerate() {
                assert_eq!(
                    x.to_bits(),
                    record.columns[c][r].to_bits(),
                    "row {r} column {c}: {line}"
                );
            }
        }
        assert_eq!(text.lines().count(), values.len() + 1);
    }
}
