//! Driving a plant with a plan: the commands, the plants, the stepping loop
//! and the recorded columns.
//!
//! A plant takes one kind of command ([`Control`]): the λ model six
//! threshold lengths, the Flash stiffness model equilibrium joint angles
//! and velocities. A run's [`Drive`] is the plan of that kind (a λ plan
//! from the planner, or the equilibrium path in joint space) and gives the
//! [`Command`] at every step. The FMU plant
//! ([`crate::fmu_plant::FmuPlantOf`]) and the Rust plant ([`ModelPlant`])
//! serve any [`Driven`] model through its table, so LambdaArm and FlashArm
//! share them.

use crate::conditions::Condition;
use lambda_arm::fmi::{table, Model, StepError, Variable};
use lambda_arm::model::{flash, Parameters, MUSCLE_COUNT, MUSCLE_NAMES};
use lambda_arm::{FlashArm, LambdaArm};
use planner::{JointPlan, MinimumChange, Plan};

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

/// The kind of command a plant takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Six threshold lengths λ (LambdaArm).
    Lambda,
    /// Equilibrium joint angles and velocities (FlashArm).
    Joints,
}

/// The command for the next step, with its rate of change at the step's
/// start (the FMU's first-order input derivatives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    Lambda {
        lambda: [f64; MUSCLE_COUNT],
        rate: [f64; MUSCLE_COUNT],
    },
    /// q_eq, q̇_eq and q̈_eq: the angles ramp with the velocity, the
    /// velocities with the acceleration.
    Joints {
        angle: [f64; 2],
        velocity: [f64; 2],
        acceleration: [f64; 2],
    },
}

/// The plan of a run, of the plant's kind.
#[derive(Clone, Debug, PartialEq)]
pub enum Drive {
    /// λ via points, linear in between (planner).
    Lambda(Plan),
    /// The equilibrium path in joint space, exact at every instant.
    Joints(JointPlan),
}

impl From<Plan> for Drive {
    fn from(p: Plan) -> Drive {
        Drive::Lambda(p)
    }
}

impl Drive {
    pub fn control(&self) -> Control {
        match self {
            Drive::Lambda(_) => Control::Lambda,
            Drive::Joints(_) => Control::Joints,
        }
    }

    /// The command at `t`: λ(t) and the slope of its segment, or the joint
    /// equilibrium and its derivatives.
    pub fn command_at(&self, t: f64) -> Command {
        match self {
            Drive::Lambda(p) => Command::Lambda {
                lambda: p.lambda_at(t),
                rate: p.lambda_rate_at(t),
            },
            Drive::Joints(j) => {
                let s = j.state_at(t);
                Command::Joints {
                    angle: s.angle,
                    velocity: s.velocity,
                    acceleration: s.acceleration,
                }
            }
        }
    }

    /// The commanded equilibrium hand position, velocity and acceleration.
    pub fn equilibrium_state_at(&self, t: f64) -> [[f64; 2]; 3] {
        match self {
            Drive::Lambda(p) => p.equilibrium_state_at(t),
            Drive::Joints(j) => j.path.state_at(t),
        }
    }

    /// Where a run starts at rest.
    pub fn initial_posture(&self) -> [f64; 2] {
        match self {
            Drive::Lambda(p) => p.initial_posture(),
            Drive::Joints(j) => j.initial_posture(),
        }
    }

    /// The λ plan's closure gap (planner::Cycle); none for joint plans.
    pub fn closure_gap(&self) -> Option<f64> {
        match self {
            Drive::Lambda(p) => p.cycle.closure_gap,
            Drive::Joints(_) => None,
        }
    }

    /// The command's recorded columns (the FMU's input names).
    pub fn column_names(control: Control) -> Vec<String> {
        match control {
            Control::Lambda => MUSCLE_NAMES.iter().map(|m| format!("{m}.lambda")).collect(),
            Control::Joints => FLASH_COMMAND.iter().map(|s| s.to_string()).collect(),
        }
    }

    fn columns_at(&self, t: f64) -> Vec<f64> {
        match self.command_at(t) {
            Command::Lambda { lambda, .. } => lambda.to_vec(),
            Command::Joints {
                angle, velocity, ..
            } => vec![angle[0], angle[1], velocity[0], velocity[1]],
        }
    }
}

/// FlashArm's command inputs, in [`Command::Joints`] order.
const FLASH_COMMAND: [&str; 4] = [
    "equilibrium.shoulder.angle",
    "equilibrium.elbow.angle",
    "equilibrium.shoulder.velocity",
    "equilibrium.elbow.velocity",
];

/// Something that simulates the arm: a model's FMU through its C ABI
/// ([`crate::fmu_plant::FmuPlant`]) or its Rust model directly
/// ([`RustPlant`], for cross-checks).
pub trait Plant {
    /// The command this plant takes; its runs are planned for it.
    fn control(&self) -> Control {
        Control::Lambda
    }
    /// Sets up a run of `cond` from rest at the plan's start, with the
    /// inputs at the plan's first command, and initializes.
    fn start(&mut self, cond: &Condition, drive: &Drive, params: &RunParams) -> Result<(), String>;
    /// Sets the inputs and their first derivatives for the next step.
    fn command(&mut self, c: &Command) -> Result<(), String>;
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
    /// The λ model's parameters of every run, the same for the planner's
    /// statics and for LambdaArm (`reproduce --set`, `--cocontraction`);
    /// each condition adds its start posture and isometric mode.
    pub parameters: Parameters,
    /// The Flash model's parameters of every run (`reproduce --plant flash
    /// --set`); each condition adds its start posture.
    pub flash: flash::Parameters,
    /// What the planner keeps smallest between via points (`--rule`).
    pub rule: MinimumChange,
}

impl Default for RunParams {
    fn default() -> Self {
        RunParams {
            duration: crate::conditions::DURATION,
            step: crate::conditions::STEP,
            parameters: Parameters::default(),
            flash: flash::Parameters::default(),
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

/// What the Flash runs set themselves.
pub const FLASH_RESERVED: [planner::settings::Reserved; 2] = [
    (
        "initial.shoulder.angle",
        "every run starts at rest at its equilibrium path's first point",
    ),
    (
        "initial.elbow.angle",
        "every run starts at rest at its equilibrium path's first point",
    ),
];

/// The λ model's parameters a condition runs with: the run's parameters
/// plus the start posture and the isometric mode.
pub fn parameters(cond: &Condition, drive: &Drive, rp: &RunParams) -> Parameters {
    parameters_at(cond, drive.initial_posture(), rp)
}

/// [`parameters`] starting at the posture `q0`.
pub fn parameters_at(cond: &Condition, q0: [f64; 2], rp: &RunParams) -> Parameters {
    let mut p = Parameters {
        initial_angles: q0,
        ..rp.parameters.clone()
    };
    p.isometric.enabled = cond.isometric_hand.is_some();
    if let Some(h) = cond.isometric_hand {
        p.isometric.hand = h;
    }
    p
}

/// A model the runs can drive: its command inputs, its parameters for a
/// run, the outputs a [`Sample`] reads.
pub trait Driven: Model {
    const CONTROL: Control;
    /// The parameters of a run of `cond`.
    fn run_parameters(cond: &Condition, drive: &Drive, rp: &RunParams) -> Self::Params;
    /// The command's input names, values and rates.
    fn command_inputs(c: &Command) -> Result<Vec<(&'static str, f64, f64)>, String>;
}

/// The outputs a [`Sample`] reads, in its order; a model without one reads
/// it as zero.
pub(crate) const SAMPLE_OUTPUTS: [&str; 12] = [
    "hand.x",
    "hand.y",
    "hand.velocity.x",
    "hand.velocity.y",
    "hand.acceleration.x",
    "hand.acceleration.y",
    "hand.force.x",
    "hand.force.y",
    "hand.force_derivative.x",
    "hand.force_derivative.y",
    "hand.force_second_derivative.x",
    "hand.force_second_derivative.y",
];

const LAMBDA_INPUTS: [&str; MUSCLE_COUNT] = [
    "pectoralis.lambda",
    "deltoid.lambda",
    "biceps_long.lambda",
    "triceps_lateral.lambda",
    "biceps_short.lambda",
    "triceps_long.lambda",
];

fn wrong(model: &str, want: &str, c: &Command) -> String {
    format!("{model} is driven by {want}, not by {c:?}")
}

impl Driven for LambdaArm {
    const CONTROL: Control = Control::Lambda;

    fn run_parameters(cond: &Condition, drive: &Drive, rp: &RunParams) -> Parameters {
        parameters(cond, drive, rp)
    }

    fn command_inputs(c: &Command) -> Result<Vec<(&'static str, f64, f64)>, String> {
        match c {
            Command::Lambda { lambda, rate } => Ok((0..MUSCLE_COUNT)
                .map(|i| (LAMBDA_INPUTS[i], lambda[i], rate[i]))
                .collect()),
            c => Err(wrong("LambdaArm", "λ", c)),
        }
    }
}

impl Driven for FlashArm {
    const CONTROL: Control = Control::Joints;

    /// From rest at the path's first point.
    fn run_parameters(_cond: &Condition, drive: &Drive, rp: &RunParams) -> flash::Parameters {
        flash::Parameters {
            initial_angles: drive.initial_posture(),
            ..rp.flash
        }
    }

    fn command_inputs(c: &Command) -> Result<Vec<(&'static str, f64, f64)>, String> {
        match c {
            Command::Joints {
                angle,
                velocity,
                acceleration,
            } => Ok(vec![
                (FLASH_COMMAND[0], angle[0], velocity[0]),
                (FLASH_COMMAND[1], angle[1], velocity[1]),
                (FLASH_COMMAND[2], velocity[0], acceleration[0]),
                (FLASH_COMMAND[3], velocity[1], acceleration[1]),
            ]),
            c => Err(wrong("FlashArm", "equilibrium joint angles", c)),
        }
    }
}

pub(crate) fn var<M: Model>(name: &str) -> Result<&'static Variable<M::Field>, String> {
    table::by_name::<M>(name)
        .ok_or_else(|| format!("{} has no variable `{name}`", M::MODEL_IDENTIFIER))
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

/// Names of the recorded columns for a run of a λ plant (isometric runs
/// add the force).
pub fn column_names(isometric: bool) -> Vec<String> {
    column_names_for(Control::Lambda, isometric)
}

/// Names of the recorded columns for a run with commands of `control`.
pub fn column_names_for(control: Control, isometric: bool) -> Vec<String> {
    // time, the hand's outputs, the command, the equilibrium path, the force.
    let (hand, force) = SAMPLE_OUTPUTS.split_at(6);
    let mut n: Vec<String> = std::iter::once("time")
        .chain(hand.iter().copied())
        .map(|s| s.to_string())
        .collect();
    n.extend(Drive::column_names(control));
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
        n.extend(force.iter().map(|s| s.to_string()));
    }
    n
}

/// Runs `cond` on `plant`: from rest at the plan's start, communication
/// step `rp.step`; before each step the inputs are set to the plan's
/// command at the step start and their derivatives to its rates there, so
/// the plant ramps them along the plan (a λ ramp that crosses a via point
/// keeps the slope of the segment the step started in; the next step
/// starts on the plan again).
pub fn simulate(
    plant: &mut dyn Plant,
    cond: &Condition,
    drive: &Drive,
    rp: &RunParams,
) -> Result<Record, String> {
    if plant.control() != drive.control() {
        return Err(format!(
            "{} takes {:?} commands, the plan gives {:?}",
            plant.describe(),
            plant.control(),
            drive.control()
        ));
    }
    let iso = cond.isometric_hand.is_some();
    let names = column_names_for(drive.control(), iso);
    let steps = (rp.duration / rp.step).round() as usize;
    let mut cols: Vec<Vec<f64>> = (0..names.len())
        .map(|_| Vec::with_capacity(steps + 1))
        .collect();
    plant.start(cond, drive, rp)?;
    let mut push = |t: f64, s: &Sample| {
        let eq = drive.equilibrium_state_at(t);
        let mut row = vec![
            t,
            s.hand[0],
            s.hand[1],
            s.velocity[0],
            s.velocity[1],
            s.acceleration[0],
            s.acceleration[1],
        ];
        row.extend(drive.columns_at(t));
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
        plant.command(&drive.command_at(t))?;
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

pub(crate) fn sample_from(v: &[f64; 12]) -> Sample {
    Sample {
        hand: [v[0], v[1]],
        velocity: [v[2], v[3]],
        acceleration: [v[4], v[5]],
        force: [v[6], v[7]],
        force_derivative: [v[8], v[9]],
        force_second_derivative: [v[10], v[11]],
    }
}

/// A failed step in the words of the simulators' own errors.
fn step_error(e: StepError) -> String {
    match e {
        StepError::Diverged {
            time,
            last_good_time,
            what,
        } => format!(
            "the simulation diverged at t = {time} s ({what}); the state at t = {last_good_time} s is kept"
        ),
        StepError::Failed(s) => s,
    }
}

/// A model's Rust simulator driven directly through `fmi::Model` (the code
/// the FMU's doStep runs, without FMI). Not the reproduction: it exists to
/// cross-check the FMU path and the host.
pub struct ModelPlant<M: Driven> {
    sim: Option<M::Sim>,
    inputs: M::Inputs,
    rates: M::Inputs,
}

/// LambdaArm's Rust model.
pub type RustPlant = ModelPlant<LambdaArm>;
/// FlashArm's Rust model.
pub type FlashRustPlant = ModelPlant<FlashArm>;

impl<M: Driven> Default for ModelPlant<M> {
    fn default() -> Self {
        ModelPlant {
            sim: None,
            inputs: M::zero_inputs(),
            rates: M::zero_inputs(),
        }
    }
}

impl<M: Driven> ModelPlant<M> {
    /// Writes the command's values into `inputs` and its rates into `rates`.
    fn apply(c: &Command, inputs: &mut M::Inputs, rates: &mut M::Inputs) -> Result<(), String> {
        for (name, value, rate) in M::command_inputs(c)? {
            let f = var::<M>(name)?.field;
            M::set_input(inputs, f, value);
            M::set_input(rates, f, rate);
        }
        Ok(())
    }
}

impl<M: Driven> Plant for ModelPlant<M> {
    fn control(&self) -> Control {
        M::CONTROL
    }

    fn start(&mut self, cond: &Condition, drive: &Drive, rp: &RunParams) -> Result<(), String> {
        let p = M::run_parameters(cond, drive, rp);
        let mut u = M::zero_inputs();
        Self::apply(&drive.command_at(0.0), &mut u, &mut M::zero_inputs())?;
        self.sim = Some(M::start(&p, &u, 0.0)?);
        self.inputs = u;
        self.rates = M::zero_inputs();
        Ok(())
    }

    fn command(&mut self, c: &Command) -> Result<(), String> {
        Self::apply(c, &mut self.inputs, &mut self.rates)
    }

    fn step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        let sim = self.sim.as_mut().ok_or("not started")?;
        M::step(sim, &self.inputs, &self.rates, h).map_err(step_error)?;
        // Rates apply to one step, as FMI 2.0 input derivatives do.
        self.inputs = M::sim_inputs(sim);
        self.rates = M::zero_inputs();
        Ok(())
    }

    fn sample(&mut self) -> Result<Sample, String> {
        let sim = self.sim.as_ref().ok_or("not started")?;
        let mut all = [0.0; 12];
        for (k, name) in SAMPLE_OUTPUTS.iter().enumerate() {
            if let Ok(v) = var::<M>(name) {
                all[k] = M::output(sim, v.field).expect("an output");
            }
        }
        Ok(sample_from(&all))
    }

    fn finish(&mut self) -> Result<(), String> {
        self.sim = None;
        Ok(())
    }

    fn describe(&self) -> String {
        format!(
            "Rust model of {} (lambda_arm, through fmi::Model, no FMI)",
            M::MODEL_IDENTIFIER
        )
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
