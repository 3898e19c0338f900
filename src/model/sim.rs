//! Time integration: the state, the reflex-delay history, fixed-step
//! second-order Adams–Bashforth (AB2) with sub-stepping, and the outputs
//! computed from the state and its derivative.
//!
//! Each internal step evaluates the dynamics once, at the state it starts
//! from; that evaluation also gives the delay line's sample and the
//! outputs. AB2 combines it with the previous step's derivative:
//! y₁ = y₀ + h [(1 + ω/2) f₀ − (ω/2) f₋₁], ω = h / h₋₁ (variable-step
//! form). Without a usable previous derivative (the first step, an input
//! that jumped since the previous step ended, or a step more than twice the
//! previous one) the step is a Heun step (explicit trapezoid, two
//! evaluations), which is second order as well. See docs/performance.md for
//! the accuracy against a 10× finer step and against the RK4 it replaced.
//!
//! What the state alone determines (trigonometry, muscle kinematics and
//! forces, joint torques: [`Kinetics`]) is worked out once per state and
//! kept: the end of one step is the first stage of the next, the delay
//! line's sample and the outputs. The reflex drive is kept for the time and
//! λ set it was worked out for, and the outputs until the state or the
//! inputs change.

use std::cell::{Cell, OnceCell};
use std::collections::VecDeque;

use super::arm::{
    self, joint_acceleration_with, muscle_kinematics, MuscleKinematics, MusclePaths, Trig,
};
use super::jump::{JumpConstants, MuscleJump};
use super::muscle::{
    activation, excitation, force_velocities, force_velocity, steady_force, steady_forces,
    total_force_with,
};
use super::params::{Parameters, MUSCLE_COUNT};
use super::statics::{self, StaticsError};
use super::stepping::{StepMark, Undo};

/// Inputs held over a communication step (and ramped by their derivatives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inputs {
    /// Threshold lengths λ (m), one per muscle.
    pub lambda: [f64; MUSCLE_COUNT],
    /// External force on the hand (N).
    pub hand_force: [f64; 2],
}

/// Rates of change of the inputs over the next communication step (first
/// order input derivatives; zero means hold).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputRates {
    pub lambda: [f64; MUSCLE_COUNT],
    pub hand_force: [f64; 2],
}

/// The continuous state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub q: [f64; 2],
    pub qd: [f64; 2],
    /// Developed (filtered) active force M of each muscle (N).
    pub force: [f64; MUSCLE_COUNT],
    /// Its rate Ṁ (N/s).
    pub force_rate: [f64; MUSCLE_COUNT],
}

impl State {
    fn axpy(&self, a: f64, d: &State) -> State {
        let mut s = *self;
        for j in 0..2 {
            s.q[j] += a * d.q[j];
            s.qd[j] += a * d.qd[j];
        }
        for i in 0..MUSCLE_COUNT {
            s.force[i] += a * d.force[i];
            s.force_rate[i] += a * d.force_rate[i];
        }
        s
    }

    /// self + a·d + b·e, rounded as `self.axpy(a, d).axpy(b, e)` (AB2's
    /// combination without the intermediate state).
    #[inline(always)]
    fn ab2(&self, a: f64, d: &State, b: f64, e: &State) -> State {
        let mut s = *self;
        for j in 0..2 {
            s.q[j] = (s.q[j] + a * d.q[j]) + b * e.q[j];
            s.qd[j] = (s.qd[j] + a * d.qd[j]) + b * e.qd[j];
        }
        for i in 0..MUSCLE_COUNT {
            s.force[i] = (s.force[i] + a * d.force[i]) + b * e.force[i];
            s.force_rate[i] = (s.force_rate[i] + a * d.force_rate[i]) + b * e.force_rate[i];
        }
        s
    }

    fn is_finite(&self) -> bool {
        // A sum is finite only if every term is (an iterator chain cost
        // ~200 instructions a step).
        let sum = |a: &[f64]| a.iter().fold(0.0, |s, &v| s + v * 0.0);
        (sum(&self.q) + sum(&self.qd) + sum(&self.force) + sum(&self.force_rate)).is_finite()
    }
}

/// The parts of a derivative that re-basing it onto new inputs moves
/// (`Simulator::rebased`): the joint accelerations and the force rates.
#[derive(Clone, Copy, Debug)]
struct Rebased {
    qd: [f64; 2],
    force_rate: [f64; MUSCLE_COUNT],
}

/// Muscle length and lengthening velocity at one instant, for the delay line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub time: f64,
    pub length: [f64; MUSCLE_COUNT],
    pub velocity: [f64; MUSCLE_COUNT],
}

/// Everything a master can read at the current time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outputs {
    pub angle: [f64; 2],
    pub angular_velocity: [f64; 2],
    pub angular_acceleration: [f64; 2],
    /// Net muscle torque at each joint (N m).
    pub torque: [f64; 2],
    pub hand: [f64; 2],
    pub hand_velocity: [f64; 2],
    pub hand_acceleration: [f64; 2],
    /// Force the hand exerts on the isometric constraint (N); zero when free.
    pub hand_force: [f64; 2],
    pub hand_force_derivative: [f64; 2],
    pub hand_force_second_derivative: [f64; 2],
    pub muscle_length: [f64; MUSCLE_COUNT],
    pub muscle_velocity: [f64; MUSCLE_COUNT],
    pub muscle_activation: [f64; MUSCLE_COUNT],
    pub muscle_force: [f64; MUSCLE_COUNT],
}

/// Why a simulation could not start or go on.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    Parameter(super::params::InvalidParameter),
    Statics(StaticsError),
    /// The parameters give a non-finite initial value (named).
    NotFinite(String),
    /// The state became non-finite or physically absurd at `time`; the
    /// simulator holds the last good state, at `last_good_time`.
    Diverged {
        time: f64,
        last_good_time: f64,
        what: String,
    },
}

impl std::fmt::Display for SimError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SimError::Parameter(e) => write!(f, "invalid parameter: {e}"),
            SimError::Statics(e) => write!(f, "{e}"),
            SimError::NotFinite(what) => {
                write!(f, "the parameters give a non-finite initial value of {what}")
            }
            SimError::Diverged {
                time,
                last_good_time,
                what,
            } => write!(
                f,
                "the simulation diverged at t = {time} s ({what}); the state at t = {last_good_time} s is kept"
            ),
        }
    }
}

impl std::error::Error for SimError {}

/// The previous internal step's derivative, for AB2.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Previous {
    /// Its length (s).
    step: f64,
    /// The derivative at its start.
    derivative: State,
    /// The inputs at its end (where its ramp arrived).
    end_inputs: Inputs,
}

/// The inputs over one `advance`: their values at its start `t0` and their
/// rates (a struct, not a closure behind `dyn`, so that it inlines).
#[derive(Clone, Copy)]
struct Ramp {
    t0: f64,
    start: Inputs,
    rates: InputRates,
    /// `start` with every rate +0, `None` otherwise: then
    /// start + 0·(t − t0) is start + 0 (t ≥ t0), which is `start` but for
    /// a −0 turned +0, whatever t is.
    held: Option<Inputs>,
}

impl Ramp {
    fn new(t0: f64, start: Inputs, rates: InputRates) -> Ramp {
        let zero = |r: &[f64]| r.iter().all(|r| r.to_bits() == 0);
        let held = (zero(&rates.lambda) && zero(&rates.hand_force)).then(|| Inputs {
            lambda: start.lambda.map(|x| x + 0.0),
            hand_force: start.hand_force.map(|x| x + 0.0),
        });
        Ramp {
            t0,
            start,
            rates,
            held,
        }
    }

    /// The inputs at `t` (≥ t0).
    #[inline(always)]
    fn at(&self, t: f64) -> Inputs {
        if let Some(u) = self.held {
            return u;
        }
        let mut u = self.start;
        let e = t - self.t0;
        for i in 0..MUSCLE_COUNT {
            u.lambda[i] += self.rates.lambda[i] * e;
        }
        for j in 0..2 {
            u.hand_force[j] += self.rates.hand_force[j] * e;
        }
        u
    }
}

/// How large an error continuing AB2 across an input change may make in one
/// internal step, as an angular impulse on the joints (N m s) [derived]:
/// 1 µm of hand position, 1 % of the 0.1 mm accuracy budget (issues 9 and
/// 16). An impulse P moves a joint of inertia I and stiffness K by at most
/// P/√(KI) (a mass–spring's impulse response; damping only lowers it). At
/// the default arm the elbow is the lighter joint: I = 0.064 kg m² (the
/// forearm about the elbow, docs/model.md "Skeleton"), K = 17.5 N m/rad
/// (docs/model.md "Control"), √(KI) = 1.06 N m s/rad, with the hand 0.46 m
/// from it: 0.43 m per N m s, and 1 µm is 2.3e-6 N m s (with the shoulder
/// free to follow, the elbow's effective inertia M₂₂ − M₁₂²/M₁₁ is 0.050
/// kg m² and the figure 0.49 m per N m s: 1 µm within 15 %). The errors of
/// successive steps add up only over the arm's response to one change; the
/// tests of tests/jump_accuracy.rs (controllers from 0.5 to 5 Hz, λ steps
/// of 0.1 to 10 mm) measure the total.
const EXTRAPOLATION_ALLOWANCE: f64 = 2.3e-6;

/// Whether the inputs `u` are where the previous step's ramp ended, `end`,
/// up to the rounding of the ramp's arithmetic (a master that sets λ on its
/// ramps lands within 1e-12 of their ends; re-basing across such a change
/// would move the derivative by 1e-10 of itself, below its own rounding).
#[inline]
fn same_up_to_rounding(end: &Inputs, u: &Inputs) -> bool {
    let near = |a: &f64, b: &f64| (a - b).abs() <= 1e-12 * (1.0 + a.abs());
    end.lambda.iter().zip(&u.lambda).all(|(a, b)| near(a, b))
        && end
            .hand_force
            .iter()
            .zip(&u.hand_force)
            .all(|(a, b)| near(a, b))
}

/// AB2 takes the previous derivative only for steps at most this many times
/// longer than the previous one. (Adams methods are zero-stable for any
/// step ratio ω; the bound keeps the difference f₀ − f₋₁, and its
/// rounding, from being extrapolated over many times its own interval, and
/// the parasitic root ω h λ / 2 small. The 1 + √2 bound some texts give is
/// BDF2's.)
const MAX_STEP_RATIO: f64 = 2.0;

/// Joint speeds beyond this (rad/s, about 57 000 °/s) are no human movement:
/// the integration has gone unstable, so the step is refused.
pub const DIVERGENCE_SPEED: f64 = 1.0e3;

/// How far beyond a model's joint range the angles of a restored state may
/// lie (rad) [chosen]: one full turn. The dynamics have no joint limits, so
/// a simulation may leave the range (a hand force or slack muscles can swing
/// the arm past it); a joint turned a whole revolution beyond it is no arm's
/// posture, and a state that claims one was corrupted or made up.
pub const RESTORED_ANGLE_MARGIN: f64 = 2.0 * std::f64::consts::PI;

/// The angles inside `ranges` widened by [`RESTORED_ANGLE_MARGIN`] and the
/// speeds at most [`DIVERGENCE_SPEED`] (every step the simulators accept
/// stays below it): what a restored state's joints must satisfy.
pub fn check_restored_joints(
    q: [f64; 2],
    qd: [f64; 2],
    ranges: [(f64, f64); 2],
) -> Result<(), String> {
    for (j, name) in super::params::JOINT_NAMES.iter().enumerate() {
        let (lo, hi) = (
            ranges[j].0 - RESTORED_ANGLE_MARGIN,
            ranges[j].1 + RESTORED_ANGLE_MARGIN,
        );
        if !(q[j] >= lo && q[j] <= hi) {
            return Err(format!(
                "{name} angle {} rad is outside [{lo:.4}, {hi:.4}] rad (the joint range \
                 [{:.4}, {:.4}] rad and a full turn either side)",
                readable(q[j]),
                ranges[j].0,
                ranges[j].1
            ));
        }
        if qd[j].is_nan() || qd[j].abs() > DIVERGENCE_SPEED {
            return Err(format!(
                "{name} angular velocity {} rad/s: faster than {DIVERGENCE_SPEED:e} rad/s, \
                 where the simulation counts as diverged",
                readable(qd[j])
            ));
        }
    }
    Ok(())
}

/// A value for a message: exponent form when it is huge or tiny (a
/// corrupted exponent would print hundreds of digits).
pub fn readable(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e9).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The first non-finite value of `values`, as "`what`[i] = v".
fn first_non_finite(what: &str, values: &[f64]) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("{what}[{i}] = {} is not finite", values[i])),
        None => Ok(()),
    }
}

/// The longest internal step a simulator at `time` with internal step `dt`
/// may have taken: `dt` up to [`super::stepping::substep_count`]'s
/// tolerance, and the rounding of the step's ends at that time.
fn longest_internal_step(dt: f64, time: f64) -> f64 {
    dt * (1.0 + 1e-9) + 4.0 * f64::EPSILON * time.abs()
}

/// Whether the CPU runs [`Simulator::advance`]'s AVX2 and FMA build (std
/// detects the features once and keeps the answer).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(super) fn wide_vectors() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// Whether `a` and `b` agree up to rounding (the same quantity worked out
/// by two routes).
fn agree(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (a.abs() + b.abs()) + 1e-12
}

/// Delayed muscle length and velocity for all muscles at one stage time.
#[derive(Clone, Copy, Debug)]
struct Delayed {
    length: [f64; MUSCLE_COUNT],
    velocity: [f64; MUSCLE_COUNT],
}

/// What the reflex loop commands at one instant: activation and the
/// steady-state force the filter tracks.
#[derive(Clone, Copy, Debug)]
struct Drive {
    /// The activation before the cut at zero ([`super::muscle::excitation`]).
    excitation: [f64; MUSCLE_COUNT],
    activation: [f64; MUSCLE_COUNT],
    target: [f64; MUSCLE_COUNT],
}

/// What the state alone determines at one instant (with a reflex delay the
/// inputs do not enter): the trigonometry, the muscle kinematics, the muscle
/// forces and their joint torques.
#[derive(Clone, Copy, Debug)]
struct Kinetics {
    trig: Trig,
    kin: MuscleKinematics,
    muscle_force: [f64; MUSCLE_COUNT],
    /// Net muscle torque at each joint (N m), without joint viscosity.
    torque: [f64; 2],
}

impl Kinetics {
    /// Whether every quantity the outputs take from the kinetics is finite.
    /// The lengths and the torques tell: a velocity is a moment arm times a
    /// finite joint speed, and a non-finite arm or force (forces are never
    /// negative, so they cannot cancel) makes a torque non-finite. Σ v·0 is
    /// 0 for finite values and NaN otherwise, in two independent lanes
    /// (paired SSE2 operations).
    #[inline]
    fn is_finite(&self) -> bool {
        const { assert!(MUSCLE_COUNT == 6, "the lanes below name six muscles") };
        let l = &self.kin.length;
        let z = |a: f64, b: f64, c: f64, d: f64| (a * 0.0 + b * 0.0) + (c * 0.0 + d * 0.0);
        let lanes = z(l[0], l[2], l[4], self.torque[0]) + z(l[1], l[3], l[5], self.torque[1]);
        lanes.is_finite()
    }

    /// The first quantity [`Kinetics::is_finite`] found not finite, named
    /// as the output that reports it.
    fn non_finite(&self) -> String {
        let names = &super::params::MUSCLE_NAMES;
        for (what, values) in [
            ("length", &self.kin.length),
            ("velocity", &self.kin.velocity),
            ("force", &self.muscle_force),
        ] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return format!("{}.{what} = {}", names[i], values[i]);
            }
        }
        let j = self.torque.iter().position(|v| !v.is_finite()).unwrap_or(0);
        format!(
            "{}.torque = {}",
            super::params::JOINT_NAMES[j],
            self.torque[j]
        )
    }
}

/// The drive worked out for one time and λ set.
#[derive(Clone, Copy, Debug)]
struct DriveAt {
    time: f64,
    lambda: [f64; MUSCLE_COUNT],
    drive: Drive,
}

/// A value worked out from the rest of the simulator: cloned with it but
/// ignored by `==` and `Debug` (two simulators in the same state are equal
/// whatever they have worked out) and never serialized.
#[derive(Clone, Default)]
struct Derived<T>(T);

impl<T> PartialEq for Derived<T> {
    fn eq(&self, _: &Derived<T>) -> bool {
        true
    }
}

impl<T> std::fmt::Debug for Derived<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("(derived)")
    }
}

/// Initial joint angles and velocities: the held posture in isometric mode.
fn initial_posture(params: &Parameters) -> Result<([f64; 2], [f64; 2]), SimError> {
    if params.isometric.enabled {
        let q = arm::inverse_kinematics(params, params.isometric.hand).ok_or(SimError::Statics(
            StaticsError::OutOfReach(params.isometric.hand),
        ))?;
        Ok((q, [0.0, 0.0]))
    } else {
        Ok((params.initial_angles, params.initial_velocities))
    }
}

/// The λ set holding the initial posture. Without muscles able to hold it
/// (e.g. ρ = 0) there is none; the uniform co-contraction set stands in.
fn initial_equilibrium(
    params: &Parameters,
    q: [f64; 2],
) -> ([f64; MUSCLE_COUNT], Option<StaticsError>) {
    match statics::equilibrium_lambda(params, q) {
        Ok(l) => (l, None),
        Err(e) => (
            statics::cocontraction_lambda(params, q, params.cocontraction),
            Some(e),
        ),
    }
}

/// A running simulation of the arm.
#[derive(Debug, PartialEq)]
pub struct Simulator {
    params: Parameters,
    paths: MusclePaths,
    time: f64,
    inputs: Inputs,
    rates: InputRates,
    state: State,
    history: VecDeque<Sample>,
    /// The previous internal step, for AB2 (`None`: the next step is a Heun
    /// step).
    previous: Option<Previous>,
    equilibrium_lambda: [f64; MUSCLE_COUNT],
    equilibrium_error: Option<StaticsError>,
    /// The kinetics of `state` (always up to date).
    here: Derived<Kinetics>,
    /// What the jump criterion takes from the parameters.
    jump: Derived<JumpConstants>,
    /// The previous derivative re-based onto a step's inputs, for that
    /// step's AB2 (assembled in place: returned, it was copied twice).
    rebased: Derived<State>,
    /// The last drive worked out from the delay line.
    drive: Derived<Cell<Option<DriveAt>>>,
    /// The outputs that follow from the state alone, and all of them.
    state_outputs: Derived<OnceCell<Outputs>>,
    outputs: Derived<OnceCell<Outputs>>,
    /// How many internal steps were Heun steps (a diagnostic: what the
    /// jump criterion costs a controller's loop).
    heun_steps: Derived<u64>,
    /// Where the step that can be taken back started, if one is marked.
    mark: StepMark<Marked>,
}

/// A copy starts unmarked, so its delay line is trimmed as an unmarked
/// simulator's (a marked one's trimming waits for the mark to go).
impl Clone for Simulator {
    fn clone(&self) -> Simulator {
        let mut copy = Simulator {
            params: self.params.clone(),
            paths: self.paths,
            time: self.time,
            inputs: self.inputs,
            rates: self.rates,
            state: self.state,
            history: self.history.clone(),
            previous: self.previous,
            equilibrium_lambda: self.equilibrium_lambda,
            equilibrium_error: self.equilibrium_error.clone(),
            here: self.here.clone(),
            jump: self.jump.clone(),
            rebased: self.rebased.clone(),
            drive: self.drive.clone(),
            state_outputs: self.state_outputs.clone(),
            outputs: self.outputs.clone(),
            heun_steps: self.heun_steps.clone(),
            mark: StepMark::default(),
        };
        copy.trim_history();
        copy
    }
}

impl Simulator {
    /// Starts at rest (or with the initial velocities) at `start_time`, with the
    /// force filters settled on the forces the inputs produce at that posture,
    /// and the delay history filled with the initial state.
    pub fn new(
        params: &Parameters,
        inputs: &Inputs,
        start_time: f64,
    ) -> Result<Simulator, SimError> {
        params.validate().map_err(SimError::Parameter)?;
        let (q, qd) = initial_posture(params)?;
        let (equilibrium_lambda, equilibrium_error) = initial_equilibrium(params, q);
        let kin = muscle_kinematics(params, q, qd);
        let mut state = State {
            q,
            qd,
            ..State::default()
        };
        for i in 0..MUSCLE_COUNT {
            let a = activation(
                &params.law,
                kin.length[i],
                kin.velocity[i],
                inputs.lambda[i],
            );
            state.force[i] = steady_force(&params.law, &params.muscles[i], a);
        }
        let mut history = VecDeque::new();
        history.push_back(Sample {
            time: start_time,
            length: kin.length,
            velocity: kin.velocity,
        });
        let paths = MusclePaths::new(params);
        let previous = None;
        let sim = Simulator {
            here: Derived(kinetics(params, &paths, &state)),
            jump: Derived(JumpConstants::new(params)),
            rebased: Derived::default(),
            params: params.clone(),
            paths,
            time: start_time,
            inputs: *inputs,
            rates: InputRates::default(),
            state,
            history,
            previous,
            equilibrium_lambda,
            equilibrium_error,
            drive: Derived::default(),
            state_outputs: Derived::default(),
            outputs: Derived::default(),
            heun_steps: Derived::default(),
            mark: StepMark::default(),
        };
        if !state.is_finite() {
            return Err(SimError::NotFinite("the initial muscle forces".into()));
        }
        if let Some(i) = sim.equilibrium_lambda.iter().position(|l| !l.is_finite()) {
            return Err(SimError::NotFinite(format!(
                "{}.equilibrium_lambda",
                super::params::MUSCLE_NAMES[i]
            )));
        }
        Ok(sim)
    }

    pub fn params(&self) -> &Parameters {
        &self.params
    }
    #[inline]
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn state(&self) -> &State {
        &self.state
    }
    #[inline]
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    pub fn input_rates(&self) -> &InputRates {
        &self.rates
    }
    /// The outputs at the current time, worked out from the state, its
    /// derivative and the inputs (once: kept until the state or the inputs
    /// change).
    pub fn outputs(&self) -> Outputs {
        *self.full_outputs()
    }

    /// [`Simulator::outputs`] by reference.
    #[inline]
    pub fn full_outputs(&self) -> &Outputs {
        let cell = &self.outputs.0;
        if cell.get().is_none() {
            // As in state_outputs: set() saves get_or_init's copies.
            let _ = cell.set(self.compute_outputs());
        }
        cell.get_or_init(|| self.compute_outputs())
    }

    /// The outputs that follow from the state alone, without the dynamics:
    /// angles and angular velocities, the hand's position and velocity,
    /// muscle lengths, velocities and forces, joint torques. The other
    /// fields are zero. Cheaper than [`Simulator::full_outputs`], and equal
    /// to it in these fields.
    #[inline]
    pub fn state_outputs(&self) -> &Outputs {
        let cell = &self.state_outputs.0;
        if cell.get().is_none() {
            // set() inlines, where get_or_init's out-of-line initializer
            // copied the 350-byte outputs twice on their way into the cell;
            // and from what cannot reach the cell, the outputs are built in
            // it rather than copied there.
            let _ = cell.set(state_outputs_of(&self.params, &self.state, &self.here.0));
        }
        cell.get_or_init(|| state_outputs_of(&self.params, &self.state, &self.here.0))
    }

    /// [`Simulator::state_outputs`] without building them: the hand's
    /// position and velocity worked out now (a few dozen instructions, not
    /// kept), the rest read in place. For a reader of a few of them, such as
    /// a controller's loop reading the hand.
    #[inline(always)]
    pub fn state_view(&self) -> StateView<'_> {
        let ([x, y], [vx, vy]) = hand_of(&self.params, &self.state, &self.here.0);
        StateView {
            state: &self.state,
            kinetics: &self.here.0,
            hand: [x, y, vx, vy],
        }
    }
    /// The λ set that holds the initial posture at rest (the uniform
    /// co-contraction set when none does: see [`Simulator::equilibrium_error`]).
    pub fn equilibrium_lambda(&self) -> &[f64; MUSCLE_COUNT] {
        &self.equilibrium_lambda
    }
    /// Why no λ set holds the initial posture, if none does.
    pub fn equilibrium_error(&self) -> Option<&StaticsError> {
        self.equilibrium_error.as_ref()
    }
    /// How many internal steps since the simulator was made or restored
    /// were Heun steps (two evaluations: the integration's start and its
    /// restarts after an input jump), the others being AB2 steps (one).
    pub fn heun_steps(&self) -> u64 {
        self.heun_steps.0
    }
    /// The delay line (oldest first).
    pub fn history(&self) -> &VecDeque<Sample> {
        &self.history
    }

    /// Sets the inputs held from now on.
    #[inline]
    pub fn set_inputs(&mut self, inputs: &Inputs) {
        self.inputs = *inputs;
        self.forget_outputs();
    }

    /// Sets the input rates used over the next `advance` only.
    #[inline]
    pub fn set_input_rates(&mut self, rates: &InputRates) {
        self.rates = *rates;
        self.forget_outputs();
    }

    /// Drops the outputs worked out with the inputs (a fresh cell: `take()`
    /// would move the 600-byte outputs out, a copy per Set).
    #[inline]
    fn forget_outputs(&mut self) {
        self.outputs.0 = OnceCell::new();
    }

    /// Drops every output worked out (the state changed).
    #[inline]
    fn forget_all_outputs(&mut self) {
        self.state_outputs.0 = OnceCell::new();
        self.outputs.0 = OnceCell::new();
    }

    /// Total mechanical energy of the free arm (kinetic; the plane is
    /// horizontal so there is no potential energy).
    pub fn kinetic_energy(&self) -> f64 {
        arm::kinetic_energy(&self.params, self.state.q, self.state.qd)
    }

    /// Advances by `h` seconds in equal sub-steps no longer than the internal
    /// step. Inputs ramp with their rates over the step; afterwards they hold
    /// their end values and the rates are reset to zero.
    ///
    /// On divergence the simulator keeps the last good sub-step (time, state,
    /// history and inputs consistent with it) and returns an error.
    #[inline]
    pub fn advance(&mut self, h: f64) -> Result<(), SimError> {
        #[cfg(target_arch = "x86_64")]
        if wide_vectors() {
            // SAFETY: the CPU has every feature `advance_wide` is built for.
            return unsafe { self.advance_wide(h) };
        }
        self.advance_narrow(h)
    }

    /// [`Simulator::advance`] with the baseline instruction set (out of
    /// line, so that the dispatch above is all a wide step pays for it).
    #[inline(never)]
    fn advance_narrow(&mut self, h: f64) -> Result<(), SimError> {
        self.advance_here::<false>(h)
    }

    /// [`Simulator::advance`] built for CPUs with AVX2 and FMA (x86-64-v3,
    /// 2013 on): the same operations in the same order, so the same
    /// results bit for bit, in a quarter fewer instructions (docs/
    /// performance.md). The compiler never fuses a multiply and an add, so
    /// FMA changes no rounding; it is enabled with AVX2 because the CPUs
    /// that have one have the other.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn advance_wide(&mut self, h: f64) -> Result<(), SimError> {
        self.advance_here::<true>(h)
    }

    /// [`Simulator::advance`] with the baseline instruction set of the
    /// build, whatever the CPU has (for the test that both agree).
    #[cfg(test)]
    pub(crate) fn advance_baseline(&mut self, h: f64) -> Result<(), SimError> {
        self.advance_here::<false>(h)
    }

    /// The body of [`Simulator::advance`], inlined into each build of it
    /// with the functions of the inner loop (`WIDE`: the AVX2 and FMA one).
    #[inline(always)]
    fn advance_here<const WIDE: bool>(&mut self, h: f64) -> Result<(), SimError> {
        // Two comparisons (`h.is_finite()` here compiled to two dozen
        // integer instructions).
        if !(h > 0.0 && h < f64::INFINITY) {
            return Ok(());
        }
        let dt = self.params.integration_step;
        let n = super::stepping::substep_count(h, dt);
        let sub = h / n as f64;
        let t0 = self.time;
        let ramp = Ramp::new(t0, self.inputs, self.rates);
        let mut result = Ok(());
        for k in 0..n {
            let ta = t0 + k as f64 * sub;
            let tb = if k + 1 == n {
                t0 + h
            } else {
                t0 + (k + 1) as f64 * sub
            };
            let step = tb - ta;
            if step <= 0.0 {
                // Too short to move the time (h of a few ulp): nothing
                // happens, and no zero-length step enters AB2's history or
                // the delay line.
                continue;
            }
            match self.step::<WIDE>(ta, step, &ramp) {
                Ok(next) => {
                    // Worked out in place (a returned value was copied in).
                    kinetics_into(&mut self.here.0, &self.params, &self.paths, &next);
                    // A finite state whose muscle kinematics, forces or
                    // torques are not (an overflow) diverged as well: the
                    // outputs report them.
                    if !self.here.0.is_finite() {
                        result = Err(self.kinetics_diverged(ta, tb));
                        break;
                    }
                    self.state = next;
                    self.time = tb;
                    self.inputs = ramp.at(tb);
                    self.record_history();
                }
                Err(what) => {
                    result = Err(SimError::Diverged {
                        time: tb,
                        last_good_time: ta,
                        what,
                    });
                    break;
                }
            }
        }
        self.rates = InputRates::default();
        self.forget_all_outputs();
        result
    }

    /// The divergence of an internal step from `ta` to `tb` whose end has
    /// non-finite kinetics (in `here`): the state at `ta` is kept, with its
    /// own kinetics, and without a previous step for AB2.
    #[cold]
    #[inline(never)]
    fn kinetics_diverged(&mut self, ta: f64, tb: f64) -> SimError {
        let what = format!("{} is not finite", self.here.0.non_finite());
        kinetics_into(&mut self.here.0, &self.params, &self.paths, &self.state);
        self.previous = None;
        SimError::Diverged {
            time: tb,
            last_good_time: ta,
            what,
        }
    }

    /// One internal step from the current state at `t` (AB2, or Heun
    /// without a usable previous step). On success it keeps the drive at the
    /// step's end if it was worked out, for the outputs and the next step
    /// (returning it made the result a 300-byte copy).
    #[inline(always)]
    fn step<const WIDE: bool>(&mut self, t: f64, h: f64, ramp: &Ramp) -> Result<State, String> {
        let te = t + h;
        let u0 = ramp.at(t);
        // With a delay the drive does not depend on the state, so it is
        // worked out once per time (often kept from the outputs read at t).
        // Without a delay it follows from the state's own kinematics: worked
        // out here once, for the derivative and the jump criterion.
        let drive0 = match self.kept_drive_mut(t, &u0) {
            Some(d) => d,
            None => self.drive(
                &self.here.0.kin.length,
                &self.here.0.kin.velocity,
                &u0.lambda,
            ),
        };
        let f0 = self.derivative_with(&self.state, &self.here.0, &drive0, &u0);
        let previous = self
            .previous
            .as_ref()
            .filter(|p| h <= MAX_STEP_RATIO * p.step);
        let mut drive_end = None;
        let previous = match previous {
            Some(p) if same_up_to_rounding(&p.end_inputs, &u0) => Some((p.step, &p.derivative)),
            Some(p) => match self.rebased::<WIDE>(p, &u0, &drive0, h) {
                Some(moved) => {
                    let d = &mut self.rebased.0;
                    d.q = p.derivative.q;
                    d.qd = moved.qd;
                    d.force = p.derivative.force;
                    d.force_rate = moved.force_rate;
                    Some((p.step, &self.rebased.0))
                }
                None => None,
            },
            None => None,
        };
        let next = match previous {
            Some((previous_step, previous_derivative)) => {
                let w = h / previous_step;
                self.state.ab2(
                    h * (1.0 + 0.5 * w),
                    &f0,
                    -h * (0.5 * w),
                    previous_derivative,
                )
            }
            None => self.heun_end(h, te, ramp, &f0, &mut drive_end),
        };
        if !next.is_finite() {
            return Err("the state became non-finite".into());
        }
        let speed = next.qd[0].abs().max(next.qd[1].abs());
        if speed > DIVERGENCE_SPEED {
            return Err(format!(
                "joint speed {speed:.3e} rad/s exceeds {DIVERGENCE_SPEED:e} rad/s"
            ));
        }
        let end_inputs = ramp.at(te);
        // In place: a new `Some(Previous)` was a 230-byte copy per step.
        match &mut self.previous {
            Some(p) => {
                p.step = h;
                p.derivative = f0;
                p.end_inputs = end_inputs;
            }
            None => {
                self.previous = Some(Previous {
                    step: h,
                    derivative: f0,
                    end_inputs,
                })
            }
        }
        if let Some(d) = drive_end {
            self.drive.0.set(Some(d));
        }
        Ok(next)
    }

    /// The end of a Heun step of length `h` from the state, whose
    /// derivative is `f0`, to `te`; the drive at its end (when delayed) goes
    /// to `drive_end`, to be kept for the next step if the step succeeds.
    #[inline(never)]
    fn heun_end(
        &mut self,
        h: f64,
        te: f64,
        ramp: &Ramp,
        f0: &State,
        drive_end: &mut Option<DriveAt>,
    ) -> State {
        self.heun_steps.0 += 1;
        let s = &self.state;
        let ue = ramp.at(te);
        let de = self.delayed_drive(te, &ue);
        let y = s.axpy(h, f0);
        let k = kinetics(&self.params, &self.paths, &y);
        let f1 = self.derivative(&y, &k, de.as_ref(), &ue);
        *drive_end = de.map(|drive| DriveAt {
            time: te,
            lambda: ue.lambda,
            drive,
        });
        s.axpy(0.5 * h, f0).axpy(0.5 * h, &f1)
    }

    /// The previous step's derivative re-based onto the inputs `u` of a
    /// step of length `h` (`drive`: the reflex drive at its start, with
    /// `u`: the parts it moves), or `None` when continuing AB2 from it would cost more than
    /// [`EXTRAPOLATION_ALLOWANCE`]: the jump criterion.
    ///
    /// The previous derivative f₋₁ was worked out with the inputs of the
    /// previous step, which ended at `end`. When `u` differs by Δu, AB2's
    /// extrapolation (ω/2) h (f₀ − f₋₁) takes the jump J Δu in f (J = ∂f/∂u)
    /// for a slope: the step integrates the change as if it had come ω h/2
    /// earlier, an error of (ω h/2) h J Δu. That is a time shift of half a
    /// step, which for a controller that sends a new piecewise-constant λ
    /// every step adds up to the hand's speed times h/2 (0.1 mm at 0.2 m/s),
    /// too much. So f₋₁ is re-based: its input terms moved by J Δu, after
    /// which AB2 extrapolates only the smooth part, as if the inputs had
    /// held at `u` on both steps (what the master asked for):
    ///
    /// - the hand force enters the joint accelerations linearly,
    ///   M⁻¹ Jᵀ ΔF, exactly re-based (up to the posture's change over one
    ///   step, second order);
    /// - λ enters only the force filters, through the steady force
    ///   M̃ = ρ (e^{cA} − 1), A = l(t−d) − λ + μ l̇(t−d): d(Ṁ)/dλ =
    ///   −c (M̃ + ρ)/τ² while the muscle is active (none while it is not).
    ///   The drive at the step's start gives M̃ and A with the new λ, so the
    ///   re-basing needs no evaluation of its own.
    ///
    /// What the linearization misses is the criterion. With x = c |Δλ|, the
    /// steady force with the old λ differs from its linear estimate by at
    /// most (M̃ + ρ)(e^x − 1 − x) ≤ (M̃ + ρ) x² (1/2 + 0.2183 x) (the series,
    /// x ≤ 1) while the muscle is active both before and after; by the whole
    /// linear term c (M̃ + ρ)|Δλ| when it switched on; by ρ (e^x′ − 1) ≤
    /// ρ x′ (1 + 0.7183 x′) when it is off now and was on before, x′ = c A′
    /// with A′ its activation then: its excitation (the activation before
    /// the cut at 0, l − λ + μ l̇ ≤ 0 now) plus Δλ, at most Δλ; nothing when
    /// it is off with both (A′ ≤ 0: an antagonist far below its threshold,
    /// whose λ a PD controller moves every step). A developed-force error e in the filter's
    /// input for ω h/2 is a force impulse (ω h/2) e at the joints through the
    /// moment arm and the force–velocity factor (at most f1 + |f2| π/2):
    /// the bound is the sum over the muscles of (ω h/2)(|r₁| + |r₂|) f_max e,
    /// against the allowance. No extra evaluation: a few operations per
    /// muscle, and none when the inputs are the previous ramp's end up to
    /// rounding (inputs held, or ramped as the master's plan).
    ///
    /// In the build of the caller (`WIDE`): inlined into the AVX2 one (whose
    /// muscle terms are intrinsics, src/model/jump.rs), out of line in the
    /// baseline one (inlined there, it made the steps that do not need it
    /// slower).
    #[inline(always)]
    fn rebased<const WIDE: bool>(
        &self,
        previous: &Previous,
        u: &Inputs,
        drive: &Drive,
        h: f64,
    ) -> Option<Rebased> {
        if WIDE {
            self.rebased_here::<true>(previous, u, drive, h)
        } else {
            self.rebased_baseline(previous, u, drive, h)
        }
    }

    #[inline(never)]
    fn rebased_baseline(
        &self,
        previous: &Previous,
        u: &Inputs,
        drive: &Drive,
        h: f64,
    ) -> Option<Rebased> {
        self.rebased_here::<false>(previous, u, drive, h)
    }

    #[inline(always)]
    fn rebased_here<const WIDE: bool>(
        &self,
        previous: &Previous,
        u: &Inputs,
        drive: &Drive,
        h: f64,
    ) -> Option<Rebased> {
        let end = &previous.end_inputs;
        let p = &self.params;
        let k = &self.here.0;
        let mut qd = previous.derivative.qd;
        let force_change = [
            u.hand_force[0] - end.hand_force[0],
            u.hand_force[1] - end.hand_force[1],
        ];
        // A zero change (the common case) is finite.
        if force_change != [0.0; 2] {
            if !(force_change[0].is_finite() && force_change[1].is_finite()) {
                return None;
            }
            if !p.isometric.enabled {
                let acc = joint_acceleration_with(p, &k.trig, [0.0; 2], [0.0; 2], force_change);
                qd[0] += acc[0];
                qd[1] += acc[1];
            }
        }
        let muscles = MuscleJump {
            lambda: &u.lambda,
            end_lambda: &end.lambda,
            excitation: &drive.excitation,
            activation: &drive.activation,
            target: &drive.target,
            moment_arm: &k.kin.moment_arm,
            force_rate: &previous.derivative.force_rate,
        };
        #[cfg(target_arch = "x86_64")]
        let terms = if WIDE {
            // SAFETY: WIDE is the AVX2 and FMA build of the step, which runs
            // only on CPUs that have them.
            unsafe { muscles.terms_wide(&self.jump.0) }
        } else {
            muscles.terms(&self.jump.0)
        };
        #[cfg(not(target_arch = "x86_64"))]
        let terms = muscles.terms(&self.jump.0);
        if terms.beyond_linear {
            return None;
        }
        let error = 0.5 * h * (h / previous.step) * terms.torque;
        // Written so that a NaN (from a λ that is not finite) restarts.
        if error <= EXTRAPOLATION_ALLOWANCE {
            Some(Rebased {
                qd,
                force_rate: terms.force_rate,
            })
        } else {
            None
        }
    }

    /// [`Simulator::delayed_drive`], taken from the one kept if it was worked
    /// out for the same time and λ set (the same bits: the result is the
    /// same).
    /// [`Simulator::kept_drive`] for the integrator, which owns the cell
    /// (no copy of the kept drive out of it to compare).
    #[inline(always)]
    fn kept_drive_mut(&mut self, t: f64, u: &Inputs) -> Option<Drive> {
        if let Some(k) = self.drive.0.get_mut() {
            if k.time == t && k.lambda == u.lambda {
                return Some(k.drive);
            }
        }
        let d = self.delayed_drive(t, u)?;
        *self.drive.0.get_mut() = Some(DriveAt {
            time: t,
            lambda: u.lambda,
            drive: d,
        });
        Some(d)
    }

    fn kept_drive(&self, t: f64, u: &Inputs) -> Option<Drive> {
        if let Some(k) = self.drive.0.get() {
            if k.time == t && k.lambda == u.lambda {
                return Some(k.drive);
            }
        }
        let d = self.delayed_drive(t, u)?;
        self.drive.0.set(Some(DriveAt {
            time: t,
            lambda: u.lambda,
            drive: d,
        }));
        Some(d)
    }

    /// Activation and steady-state force from the delayed feedback at `t`, or
    /// `None` when the feedback is current (d = 0).
    #[inline(always)]
    fn delayed_drive(&self, t: f64, u: &Inputs) -> Option<Drive> {
        self.delayed(t)
            .map(|d| self.drive(&d.length, &d.velocity, &u.lambda))
    }

    #[inline(always)]
    fn drive(
        &self,
        length: &[f64; MUSCLE_COUNT],
        velocity: &[f64; MUSCLE_COUNT],
        lambda: &[f64; MUSCLE_COUNT],
    ) -> Drive {
        let law = &self.params.law;
        let mut d = Drive {
            excitation: [0.0; MUSCLE_COUNT],
            activation: [0.0; MUSCLE_COUNT],
            target: [0.0; MUSCLE_COUNT],
        };
        for i in 0..MUSCLE_COUNT {
            d.excitation[i] = excitation(law, length[i], velocity[i], lambda[i]);
            d.activation[i] = d.excitation[i].max(0.0);
        }
        d.target = steady_forces(law, &self.params.muscles, &d.activation);
        d
    }

    /// Length and velocity at `t − d` from the delay line (cubic Hermite, which
    /// uses the stored velocities, so both are smooth and consistent). `None`
    /// when `t − d` lies after the last sample: then the current values are
    /// used (exact for d = 0).
    #[inline(always)]
    fn delayed(&self, t: f64) -> Option<Delayed> {
        let s = t - self.params.law.reflex_delay;
        let last = self.history.back()?;
        if s > last.time + 1e-12 * (1.0 + last.time.abs()) {
            return None;
        }
        let first = self.history.front()?;
        if s <= first.time {
            return Some(Delayed {
                length: first.length,
                velocity: first.velocity,
            });
        }
        // The sample before s: on a uniformly spaced line (a fixed step) the
        // guess from the line's span is it; otherwise a short walk finds it.
        let n = self.history.len();
        let span = last.time - first.time;
        let guess = if span > 0.0 {
            ((s - first.time) / span * (n - 1) as f64) as usize
        } else {
            0
        };
        let mut idx = guess.min(n - 1);
        while idx > 0 && self.history[idx].time >= s {
            idx -= 1;
        }
        while idx + 1 < n && self.history[idx + 1].time < s {
            idx += 1;
        }
        if idx + 1 >= n {
            return Some(Delayed {
                length: last.length,
                velocity: last.velocity,
            });
        }
        let (a, b) = (&self.history[idx], &self.history[idx + 1]);
        let h = b.time - a.time;
        let u = ((s - a.time) / h).clamp(0.0, 1.0);
        let (u2, u3) = (u * u, u * u * u);
        let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
        let h10 = u3 - 2.0 * u2 + u;
        let h01 = -2.0 * u3 + 3.0 * u2;
        let h11 = u3 - u2;
        let d00 = 6.0 * u2 - 6.0 * u;
        let d10 = 3.0 * u2 - 4.0 * u + 1.0;
        let d01 = -d00;
        let d11 = 3.0 * u2 - 2.0 * u;
        let mut out = Delayed {
            length: [0.0; MUSCLE_COUNT],
            velocity: [0.0; MUSCLE_COUNT],
        };
        for i in 0..MUSCLE_COUNT {
            let (l0, v0, l1, v1) = (a.length[i], a.velocity[i], b.length[i], b.velocity[i]);
            out.length[i] = h00 * l0 + h10 * h * v0 + h01 * l1 + h11 * h * v1;
            out.velocity[i] = (d00 * l0 + d01 * l1) / h + d10 * v0 + d11 * v1;
        }
        Some(out)
    }

    #[inline(always)]
    fn record_history(&mut self) {
        let kin = &self.here.0.kin;
        self.history.push_back(Sample {
            time: self.time,
            length: kin.length,
            velocity: kin.velocity,
        });
        let longest = self.mark.0.longest_untrimmed;
        if longest > 0 {
            // Marked: the trimming waits for the mark to go (see `Marked`)
            // unless the line has grown long.
            if self.history.len() <= longest {
                return;
            }
            let oldest_needed = self.time - self.params.law.reflex_delay;
            self.mark.0.drop_front(&mut self.history, oldest_needed);
        }
        self.trim_history();
    }

    /// The delay line's trimming: one sample kept at or before the oldest
    /// time any later query needs (after each pushed sample, and after a
    /// marked step's deferred trimming, at once).
    #[inline(always)]
    fn trim_history(&mut self) {
        let oldest_needed = self.time - self.params.law.reflex_delay;
        while self.history.len() >= 2 && self.history[1].time <= oldest_needed {
            self.history.pop_front();
        }
    }

    /// The drive at a stage: the delayed one, or (without a delay) the one
    /// the stage's own kinematics give.
    fn stage_drive(&self, k: &Kinetics, delayed: Option<&Drive>, u: &Inputs) -> Drive {
        match delayed {
            Some(d) => *d,
            None => self.drive(&k.kin.length, &k.kin.velocity, &u.lambda),
        }
    }

    /// The state's derivative from its kinetics and the drive.
    fn derivative(&self, s: &State, k: &Kinetics, drive: Option<&Drive>, u: &Inputs) -> State {
        let drive = self.stage_drive(k, drive, u);
        self.derivative_with(s, k, &drive, u)
    }

    /// [`Simulator::derivative`] with the stage's drive worked out.
    #[inline(always)]
    fn derivative_with(&self, s: &State, k: &Kinetics, drive: &Drive, u: &Inputs) -> State {
        let p = &self.params;
        let tau_f = p.law.force_time_constant;
        let mut d = State::default();
        for i in 0..MUSCLE_COUNT {
            // Critically damped: τ² M̈ + 2τ Ṁ + M = M̃.
            d.force[i] = s.force_rate[i];
            d.force_rate[i] =
                (drive.target[i] - s.force[i] - 2.0 * tau_f * s.force_rate[i]) / (tau_f * tau_f);
        }
        if !p.isometric.enabled {
            d.q = s.qd;
            let b = p.joint_viscosity;
            let net = [k.torque[0] - b[0] * s.qd[0], k.torque[1] - b[1] * s.qd[1]];
            d.qd = joint_acceleration_with(p, &k.trig, s.qd, net, u.hand_force);
        }
        d
    }

    fn compute_outputs(&self) -> Outputs {
        let p = &self.params;
        let s = self.state;
        let k = &self.here.0;
        let delayed = self.kept_drive(self.time, &self.inputs);
        let drive = self.stage_drive(k, delayed.as_ref(), &self.inputs);
        let derivative = self.derivative(&s, k, Some(&drive), &self.inputs);
        let hand = arm::hand_kinematics_with(p, &k.trig, s.qd);
        let j = hand.jacobian;
        let mut o = *self.state_outputs();
        o.angular_acceleration = derivative.qd;
        o.muscle_activation = drive.activation;
        let qdd = derivative.qd;
        for (a, (row, jd)) in o
            .hand_acceleration
            .iter_mut()
            .zip(j.iter().zip(hand.jacobian_dot_qdot))
        {
            *a = row[0] * qdd[0] + row[1] * qdd[1] + jd;
        }
        if p.isometric.enabled {
            // Static arm: τ_m + Jᵀ (F_ext + F_c) = 0, and the hand pushes on the
            // constraint with −F_c = J⁻ᵀ τ_m + F_ext.
            let jt = [[j[0][0], j[1][0]], [j[0][1], j[1][1]]];
            let mut dtau = [0.0; 2];
            let mut ddtau = [0.0; 2];
            for i in 0..MUSCLE_COUNT {
                if k.muscle_force[i] > 0.0 {
                    let f0 = force_velocity(&p.law, 0.0);
                    for r in 0..2 {
                        dtau[r] += k.kin.moment_arm[i][r] * s.force_rate[i] * f0;
                        ddtau[r] += k.kin.moment_arm[i][r] * derivative.force_rate[i] * f0;
                    }
                }
            }
            let f = arm::solve2(jt, k.torque);
            let df = arm::solve2(jt, dtau);
            let ddf = arm::solve2(jt, ddtau);
            for r in 0..2 {
                o.hand_force[r] = f[r] + self.inputs.hand_force[r];
                o.hand_force_derivative[r] = df[r] + self.rates.hand_force[r];
                o.hand_force_second_derivative[r] = ddf[r];
            }
        }
        o
    }
}

/// What a step changes, kept at its start so that it can be taken back
/// ([`Simulator::mark_step_start`]). The parameters, the muscle paths and the
/// equilibrium set never change in a step; the delay line changes only at
/// its ends, so the mark keeps no copy of it: how many samples it held, the
/// pushed ones being truncated on undo.
///
/// While marked, the line's trimming waits: the samples it would drop stay
/// in front until the mark goes ([`Simulator::drop_mark`] trims them with
/// the same condition; it is monotone in time, so trimming once at the end
/// drops exactly the samples trimming at each push would have). The queries
/// in between get the same values bit for bit: [`Simulator::delayed`] finds
/// the same pair of samples after older ones, but at a query exactly at the
/// trimmed line's first sample, which it returns as it is where the longer
/// line interpolates to it with u = 1. There the weights are exactly 0 and
/// 1, so with finite samples (every sample's kinetics passed the finiteness
/// check, restored ones the restore's) and non-zero lengths the length is
/// the sample's; the velocity is too but for the sign of a zero, which
/// λ* = l − λ + μ v cannot see (l − λ is never −0 for l ≠ −0). A long step
/// grows the line past `longest_untrimmed` (about twice its length at the
/// mark): then the trimming catches up, keeping the marked samples it
/// drops in `dropped` (reserved at the mark: no allocation during a step).
#[derive(Default)]
struct Marked {
    /// The start (meaningful while marked: written field by field over the
    /// previous one, which saves building it apart and copying it in).
    start: MarkedStart,
    /// How many of the marked line's samples are still in front of the ones
    /// pushed since.
    kept_samples: usize,
    /// While marked (> 0: whether a step is marked), the longest the line
    /// grows before its trimming catches up.
    longest_untrimmed: usize,
    /// The marked line's samples dropped since the mark, oldest first (a
    /// buffer kept from mark to mark).
    dropped: Vec<Sample>,
    /// Whether the mark is copied in AVX moves.
    wide: WideVectors,
    /// The longest line the buffers have room to mark (neither shrinks).
    room_for: usize,
}

/// Whether the CPU runs the AVX2 and FMA builds ([`wide_vectors`], asked
/// once when made).
struct WideVectors(bool);

impl Default for WideVectors {
    fn default() -> WideVectors {
        #[cfg(target_arch = "x86_64")]
        return WideVectors(wide_vectors());
        #[cfg(not(target_arch = "x86_64"))]
        WideVectors(false)
    }
}

/// The part of a simulator a step overwrites.
#[derive(Clone, Copy)]
struct MarkedStart {
    time: f64,
    inputs: Inputs,
    rates: InputRates,
    state: State,
    previous: Option<Previous>,
    heun_steps: u64,
}

impl Default for MarkedStart {
    fn default() -> MarkedStart {
        MarkedStart {
            time: 0.0,
            inputs: Inputs {
                lambda: [0.0; MUSCLE_COUNT],
                hand_force: [0.0; 2],
            },
            rates: InputRates::default(),
            state: State::default(),
            previous: None,
            heun_steps: 0,
        }
    }
}

impl Marked {
    /// [`Simulator::record_history`]'s trimming of the delay line's front
    /// (the same condition) for the samples it held at the mark, each
    /// dropped one kept. Apart from the unmarked trimming loop, which stays
    /// as it was: a hook inside it cost stepping alone 12 instructions.
    #[inline]
    fn drop_front(&mut self, line: &mut VecDeque<Sample>, oldest_needed: f64) {
        while self.kept_samples > 0 && line.len() >= 2 && line[1].time <= oldest_needed {
            if let Some(sample) = line.pop_front() {
                self.dropped.push(sample);
            }
            self.kept_samples -= 1;
        }
    }
}

/// What the step mark of [`Undo`] (below) is made of.
impl Simulator {
    /// The mark's copy of what a step overwrites (half a kilobyte).
    #[inline(always)]
    fn keep_start(&mut self) {
        let start = &mut self.mark.0.start;
        start.time = self.time;
        start.inputs = self.inputs;
        start.rates = self.rates;
        start.state = self.state;
        start.previous = self.previous;
        start.heun_steps = self.heun_steps.0;
    }

    /// [`Simulator::keep_start`] in the 32-byte moves of AVX, where the CPU
    /// has them (as [`Simulator::advance`]): half the instructions.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn keep_start_wide(&mut self) {
        self.keep_start();
    }

    /// A mark made over another: its deferred trimming first, and its
    /// dropped samples forgotten (`drop_mark` and `undo_to_mark` leave
    /// none).
    #[cold]
    #[inline(never)]
    fn trim_marked_history(&mut self) {
        self.trim_history();
        self.mark.0.dropped.clear();
    }

    /// Room for a marked step over a line of `n` samples (once: the
    /// buffers are kept from mark to mark).
    #[cold]
    #[inline(never)]
    fn reserve_for_mark(&mut self, n: usize) {
        self.history.reserve(n + 3);
        let m = &mut self.mark.0;
        m.dropped.reserve(n);
        m.room_for = n;
    }

    /// Whether a step start is marked.
    pub fn is_marked(&self) -> bool {
        self.mark.0.longest_untrimmed > 0
    }

    /// How many samples in front of the delay line its trimming would drop
    /// now (none but while a step is marked).
    fn stale_samples(&self) -> usize {
        let oldest_needed = self.time - self.params.law.reflex_delay;
        let h = &self.history;
        (1..h.len())
            .take_while(|&k| h[k].time <= oldest_needed)
            .count()
    }
}

impl Undo for Simulator {
    /// While marked, the delay line ([`Simulator::history`], `==`) keeps in
    /// front the samples its trimming drops when the mark goes (see
    /// `Marked`); a copy and the serialized bytes leave them out.
    fn mark_step_start(&mut self) {
        if self.mark.0.longest_untrimmed > 0 {
            self.trim_marked_history();
        }
        #[cfg(target_arch = "x86_64")]
        if self.mark.0.wide.0 {
            // SAFETY: the CPU has every feature `keep_start_wide` is built for.
            unsafe { self.keep_start_wide() };
        } else {
            self.keep_start();
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.keep_start();
        let n = self.history.len();
        let m = &mut self.mark.0;
        m.kept_samples = n;
        m.longest_untrimmed = 2 * n + 2;
        // No allocation during the step (none at all once both have held
        // a step's worth): the line grows to one past `longest_untrimmed`,
        // and at most its marked samples are dropped.
        if n > m.room_for {
            self.reserve_for_mark(n);
        }
    }

    /// Forgets the mark: the steps since stay (and the delay line's
    /// deferred trimming is done).
    #[inline]
    fn drop_mark(&mut self) {
        let m = &mut self.mark.0;
        m.kept_samples = 0;
        m.longest_untrimmed = 0;
        m.dropped.clear();
        self.trim_history();
    }

    /// What is worked out from the state (its kinetics) is worked out
    /// again, the other caches start empty.
    fn undo_to_mark(&mut self) -> bool {
        let m = &mut self.mark.0;
        if m.longest_untrimmed == 0 {
            return false;
        }
        let start = m.start;
        self.history.truncate(m.kept_samples);
        for sample in m.dropped.drain(..).rev() {
            self.history.push_front(sample);
        }
        m.kept_samples = 0;
        m.longest_untrimmed = 0;
        self.time = start.time;
        self.inputs = start.inputs;
        self.rates = start.rates;
        self.state = start.state;
        self.previous = start.previous;
        self.heun_steps.0 = start.heun_steps;
        self.here.0 = kinetics(&self.params, &self.paths, &self.state);
        self.drive.0.set(None);
        self.state_outputs.0.take();
        self.outputs.0.take();
        true
    }
}

/// The hand's position and velocity in state `s`, `k` its kinetics.
#[inline(always)]
fn hand_of(p: &Parameters, s: &State, k: &Kinetics) -> ([f64; 2], [f64; 2]) {
    let hand = arm::hand_kinematics_with(p, &k.trig, s.qd);
    let velocity = hand.jacobian.map(|row| row[0] * s.qd[0] + row[1] * s.qd[1]);
    (hand.position, velocity)
}

/// The outputs that follow from the state `s` alone, `k` its kinetics
/// ([`Simulator::state_outputs`]).
#[inline(always)]
fn state_outputs_of(p: &Parameters, s: &State, k: &Kinetics) -> Outputs {
    let (hand, hand_velocity) = hand_of(p, s, k);
    Outputs {
        angle: s.q,
        angular_velocity: s.qd,
        torque: k.torque,
        hand,
        hand_velocity,
        muscle_length: k.kin.length,
        muscle_velocity: k.kin.velocity,
        muscle_force: k.muscle_force,
        ..Outputs::default()
    }
}

/// The outputs that follow from the state alone, read where they live
/// (the state and its kinetics), but for the hand's position and velocity,
/// worked out when the view is made ([`Simulator::state_view`]). Each field
/// equals [`Simulator::state_outputs`]' own, bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct StateView<'a> {
    state: &'a State,
    kinetics: &'a Kinetics,
    /// The hand's x, y, vx, vy: together, so that a reader of the hand
    /// indexes one array.
    hand: [f64; 4],
}

impl StateView<'_> {
    /// The hand's position and velocity, x, y, vx, vy.
    #[inline(always)]
    pub fn hand_state(&self) -> &[f64; 4] {
        &self.hand
    }
    #[inline(always)]
    pub fn hand(&self) -> [f64; 2] {
        [self.hand[0], self.hand[1]]
    }
    #[inline(always)]
    pub fn hand_velocity(&self) -> [f64; 2] {
        [self.hand[2], self.hand[3]]
    }
    #[inline(always)]
    pub fn angle(&self) -> &[f64; 2] {
        &self.state.q
    }
    #[inline(always)]
    pub fn angular_velocity(&self) -> &[f64; 2] {
        &self.state.qd
    }
    #[inline(always)]
    pub fn torque(&self) -> &[f64; 2] {
        &self.kinetics.torque
    }
    #[inline(always)]
    pub fn muscle_length(&self) -> &[f64; MUSCLE_COUNT] {
        &self.kinetics.kin.length
    }
    #[inline(always)]
    pub fn muscle_velocity(&self) -> &[f64; MUSCLE_COUNT] {
        &self.kinetics.kin.velocity
    }
    #[inline(always)]
    pub fn muscle_force(&self) -> &[f64; MUSCLE_COUNT] {
        &self.kinetics.muscle_force
    }
}

/// The kinetics of state `s`.
fn kinetics(p: &Parameters, paths: &MusclePaths, s: &State) -> Kinetics {
    let mut k = Kinetics {
        trig: Trig::new(s.q),
        kin: MuscleKinematics::default(),
        muscle_force: [0.0; MUSCLE_COUNT],
        torque: [0.0; 2],
    };
    kinetics_into(&mut k, p, paths, s);
    k
}

/// [`kinetics`] written into `k` (for the integrator's own, kept in the
/// simulator: a returned value was copied in).
#[inline(always)]
fn kinetics_into(k: &mut Kinetics, p: &Parameters, paths: &MusclePaths, s: &State) {
    k.trig = Trig::new(s.q);
    k.kin = paths.kinematics_with(&k.trig, s.q, s.qd);
    let fv = force_velocities(&p.law, &k.kin.velocity);
    k.torque = [0.0; 2];
    for (i, m) in p.muscles.iter().enumerate() {
        let f = total_force_with(m, s.force[i], fv[i], k.kin.length[i]);
        k.muscle_force[i] = f;
        k.torque[0] += k.kin.moment_arm[i][0] * f;
        k.torque[1] += k.kin.moment_arm[i][1] * f;
    }
}

/// Why a serialized state was refused.
#[derive(Clone, Debug, PartialEq)]
pub enum DecodeError {
    BadMagic,
    UnsupportedVersion(u32),
    Truncated { needed: usize, available: usize },
    Invalid(String),
}

impl std::fmt::Display for DecodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            DecodeError::BadMagic => write!(f, "not a lambda-arm state (bad magic bytes)"),
            DecodeError::UnsupportedVersion(v) => write!(f, "unsupported state format version {v}"),
            DecodeError::Truncated { needed, available } => {
                write!(
                    f,
                    "state is truncated: needed {needed} bytes, {available} available"
                )
            }
            DecodeError::Invalid(why) => write!(f, "invalid state: {why}"),
        }
    }
}

impl std::error::Error for DecodeError {}

const MAGIC: &[u8; 8] = b"LARMSTAT";
/// 2: the parameters are no longer part of the simulator's bytes.
/// 3: the previous internal step (AB2's derivative) follows the delay line.
const FORMAT_VERSION: u32 = 3;

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], DecodeError> {
        if self.pos + n > self.bytes.len() {
            return Err(DecodeError::Truncated {
                needed: self.pos + n,
                available: self.bytes.len(),
            });
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    fn array<const K: usize>(&mut self) -> Result<[f64; K], DecodeError> {
        let mut a = [0.0; K];
        for v in &mut a {
            *v = self.f64()?;
        }
        Ok(a)
    }
}

fn put(out: &mut Vec<u8>, values: &[f64]) {
    for v in values {
        out.extend_from_slice(&v.to_le_bytes());
    }
}

impl Simulator {
    /// Appends the simulator's dynamic part (time, inputs, state, delay
    /// history; not the parameters, which the caller keeps) to `out` in a
    /// self-describing little-endian format. Restoring it with the same
    /// parameters and continuing gives bit-identical results.
    pub fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        put(out, &[self.time]);
        put(out, &self.inputs.lambda);
        put(out, &self.inputs.hand_force);
        put(out, &self.rates.lambda);
        put(out, &self.rates.hand_force);
        let s = &self.state;
        put(out, &s.q);
        put(out, &s.qd);
        put(out, &s.force);
        put(out, &s.force_rate);
        put(out, &self.equilibrium_lambda);
        // Without the samples a marked step's trimming has yet to drop.
        let stale = self.stale_samples();
        out.extend_from_slice(&((self.history.len() - stale) as u32).to_le_bytes());
        for h in self.history.range(stale..) {
            put(out, &[h.time]);
            put(out, &h.length);
            put(out, &h.velocity);
        }
        out.extend_from_slice(&u32::from(self.previous.is_some()).to_le_bytes());
        if let Some(p) = &self.previous {
            put(out, &[p.step]);
            let d = &p.derivative;
            put(out, &d.q);
            put(out, &d.qd);
            put(out, &d.force);
            put(out, &d.force_rate);
            put(out, &p.end_inputs.lambda);
            put(out, &p.end_inputs.hand_force);
        }
    }

    /// Reads a simulator written by [`Simulator::serialize`], running with
    /// `params`; returns it and the number of bytes used.
    pub fn deserialize(
        params: &Parameters,
        bytes: &[u8],
    ) -> Result<(Simulator, usize), DecodeError> {
        let mut r = Reader { bytes, pos: 0 };
        if r.take(MAGIC.len())? != MAGIC {
            return Err(DecodeError::BadMagic);
        }
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(DecodeError::UnsupportedVersion(version));
        }
        let params = params.clone();
        params
            .validate()
            .map_err(|e| DecodeError::Invalid(e.to_string()))?;
        let time = r.f64()?;
        let inputs = Inputs {
            lambda: r.array()?,
            hand_force: r.array()?,
        };
        let rates = InputRates {
            lambda: r.array()?,
            hand_force: r.array()?,
        };
        let state = State {
            q: r.array()?,
            qd: r.array()?,
            force: r.array()?,
            force_rate: r.array()?,
        };
        let equilibrium_lambda = r.array()?;
        let count = r.u32()? as usize;
        if count == 0 || count > bytes.len() {
            return Err(DecodeError::Invalid(format!(
                "delay history of {count} samples"
            )));
        }
        let mut history = VecDeque::with_capacity(count);
        for _ in 0..count {
            history.push_back(Sample {
                time: r.f64()?,
                length: r.array()?,
                velocity: r.array()?,
            });
        }
        let previous = match r.u32()? {
            0 => None,
            1 => Some(Previous {
                step: r.f64()?,
                derivative: State {
                    q: r.array()?,
                    qd: r.array()?,
                    force: r.array()?,
                    force_rate: r.array()?,
                },
                end_inputs: Inputs {
                    lambda: r.array()?,
                    hand_force: r.array()?,
                },
            }),
            flag => {
                return Err(DecodeError::Invalid(format!(
                    "previous-step flag {flag} (0 or 1)"
                )))
            }
        };
        if previous
            .is_some_and(|p| !(p.step > 0.0 && p.step.is_finite() && p.derivative.is_finite()))
        {
            return Err(DecodeError::Invalid(
                "non-finite or non-positive previous step".into(),
            ));
        }
        if !time.is_finite() || !state.is_finite() {
            return Err(DecodeError::Invalid("non-finite time or state".into()));
        }
        // The equilibrium set is the parameters' (worked out once here: the
        // statics solve is most of a deserialization's cost).
        let (q0, _) = initial_posture(&params).map_err(|e| DecodeError::Invalid(e.to_string()))?;
        let (expected, equilibrium_error) = initial_equilibrium(&params, q0);
        if expected != equilibrium_lambda {
            return Err(DecodeError::Invalid(format!(
                "equilibrium lambda {equilibrium_lambda:?} m, where the parameters give \
                 {expected:?} m"
            )));
        }
        let paths = MusclePaths::new(&params);
        let sim = Simulator {
            here: Derived(kinetics(&params, &paths, &state)),
            jump: Derived(JumpConstants::new(&params)),
            rebased: Derived::default(),
            paths,
            params,
            time,
            inputs,
            rates,
            state,
            history,
            previous,
            equilibrium_lambda,
            equilibrium_error,
            drive: Derived::default(),
            state_outputs: Derived::default(),
            outputs: Derived::default(),
            heun_steps: Derived::default(),
            mark: StepMark::default(),
        };
        Ok((sim, r.pos))
    }

    /// Checks a simulator read by [`Simulator::deserialize`] against what
    /// every simulator that ran holds: finite values; joints inside their
    /// ranges (with [`RESTORED_ANGLE_MARGIN`]) and below the divergence
    /// speed; developed forces not below zero; no input rates between steps;
    /// in isometric mode the held posture at rest (the equilibrium λ set
    /// is the parameters', which `deserialize` checks); a delay line of increasing times, spaced by at
    /// most the internal step, spanning the reflex delay and ending with the
    /// current time and the muscles' kinematics now; a previous step no
    /// longer than the internal step, from a state below the divergence
    /// speed. The error names the quantity and its value.
    pub fn check_restored(&self) -> Result<(), String> {
        let p = &self.params;
        let s = &self.state;
        if !self.time.is_finite() {
            return Err(format!("time {} is not finite", self.time));
        }
        for (what, values) in [
            ("angle", &s.q[..]),
            ("angular velocity", &s.qd[..]),
            ("developed muscle force", &s.force[..]),
            ("developed muscle force rate", &s.force_rate[..]),
            ("input lambda", &self.inputs.lambda[..]),
            ("input hand force", &self.inputs.hand_force[..]),
            ("equilibrium lambda", &self.equilibrium_lambda[..]),
        ] {
            first_non_finite(what, values)?;
        }
        let rates = &self.rates;
        if rates
            .lambda
            .iter()
            .chain(&rates.hand_force)
            .any(|&r| r != 0.0)
        {
            return Err(format!(
                "input rates {rates:?}: a simulator holds none between steps"
            ));
        }
        check_restored_joints(
            s.q,
            s.qd,
            [super::params::SHOULDER_RANGE, super::params::ELBOW_RANGE],
        )?;
        if let Some(i) = s.force.iter().position(|&f| f < 0.0) {
            return Err(format!(
                "{}: developed force {} N is negative",
                super::params::MUSCLE_NAMES[i],
                readable(s.force[i])
            ));
        }
        let (q0, _) = initial_posture(p).map_err(|e| e.to_string())?;
        if p.isometric.enabled && (s.q != q0 || s.qd != [0.0; 2]) {
            return Err(format!(
                "isometric, but the joints are at {:?} rad moving at {:?} rad/s, not held \
                 at {q0:?} rad",
                s.q, s.qd
            ));
        }
        self.check_restored_history()?;
        if let Some(prev) = &self.previous {
            let d = &prev.derivative;
            first_non_finite("previous step's derivative", &[d.q, d.qd].concat())?;
            first_non_finite(
                "previous step's derivative",
                &[d.force, d.force_rate].concat(),
            )?;
            first_non_finite("previous step's end inputs", &prev.end_inputs.lambda)?;
            first_non_finite("previous step's end inputs", &prev.end_inputs.hand_force)?;
            let dt = p.integration_step;
            if !(prev.step > 0.0 && prev.step <= longest_internal_step(dt, self.time)) {
                return Err(format!(
                    "previous internal step {} s: not in (0, {dt}] s",
                    readable(prev.step)
                ));
            }
            // Its derivative's angle part is the joint speed the step
            // started from, which passed the divergence check.
            let speed = d.q[0].abs().max(d.q[1].abs());
            if speed.is_nan() || speed > DIVERGENCE_SPEED {
                return Err(format!(
                    "previous step from a joint speed of {} rad/s: faster than \
                     {DIVERGENCE_SPEED:e} rad/s",
                    readable(speed)
                ));
            }
            if p.isometric.enabled && (d.q != [0.0; 2] || d.qd != [0.0; 2]) {
                return Err("isometric, but the previous step moved the joints".into());
            }
        }
        Ok(())
    }

    /// Changes the parameters of a running simulator behind every check
    /// (for the tests of what the FMI shells do with a plant gone bad).
    #[cfg(test)]
    pub(crate) fn tamper_params(&mut self, f: impl FnOnce(&mut Parameters)) {
        f(&mut self.params);
        self.paths = MusclePaths::new(&self.params);
        self.jump.0 = JumpConstants::new(&self.params);
        self.here.0 = kinetics(&self.params, &self.paths, &self.state);
        self.state_outputs.0.take();
        self.outputs.0.take();
    }

    /// The delay line's part of [`Simulator::check_restored`].
    fn check_restored_history(&self) -> Result<(), String> {
        let h = &self.history;
        let Some(last) = h.back() else {
            return Err("an empty delay line".into());
        };
        for (k, sample) in h.iter().enumerate() {
            let what = format!("delay line sample {k}");
            if !sample.time.is_finite() {
                return Err(format!("{what}: time {} is not finite", sample.time));
            }
            first_non_finite(&format!("{what}: length"), &sample.length)?;
            first_non_finite(&format!("{what}: velocity"), &sample.velocity)?;
            // Every sample is the kinematics of a posture: the six lengths
            // and velocities of one (q, q̇) inside the joints' bounds.
            if let Some((q, qd)) = self.paths.posture_of(&sample.length, &sample.velocity) {
                check_restored_joints(
                    q,
                    qd,
                    [super::params::SHOULDER_RANGE, super::params::ELBOW_RANGE],
                )
                .map_err(|e| format!("{what} gives a posture with the {e}"))?;
                let kin = self.paths.kinematics(q, qd);
                for i in 0..MUSCLE_COUNT {
                    if !agree(sample.length[i], kin.length[i])
                        || !agree(sample.velocity[i], kin.velocity[i])
                    {
                        return Err(format!(
                            "{what}: {} length {} m and velocity {} m/s are no posture's \
                             (the posture the others give has {} m and {} m/s)",
                            super::params::MUSCLE_NAMES[i],
                            readable(sample.length[i]),
                            readable(sample.velocity[i]),
                            kin.length[i],
                            kin.velocity[i]
                        ));
                    }
                }
            }
        }
        // The last sample is the state now, recorded after the step that
        // reached it.
        if last.time != self.time {
            return Err(format!(
                "the delay line ends at {} s, not at the time {} s",
                readable(last.time),
                readable(self.time)
            ));
        }
        let kin = &self.here.0.kin;
        for i in 0..MUSCLE_COUNT {
            if !agree(last.length[i], kin.length[i]) || !agree(last.velocity[i], kin.velocity[i]) {
                return Err(format!(
                    "the delay line's last sample has {} length {} m and velocity {} m/s, \
                     the joints give {} m and {} m/s",
                    super::params::MUSCLE_NAMES[i],
                    readable(last.length[i]),
                    readable(last.velocity[i]),
                    kin.length[i],
                    kin.velocity[i]
                ));
            }
        }
        let dt = self.params.integration_step;
        let longest = longest_internal_step(dt, self.time);
        for (k, (a, b)) in h.iter().zip(h.iter().skip(1)).enumerate() {
            let gap = b.time - a.time;
            if !(gap > 0.0 && gap <= longest) {
                return Err(format!(
                    "delay line samples {k} and {} are {} s apart: not in (0, {dt}] s, \
                     the internal step",
                    k + 1,
                    readable(gap)
                ));
            }
        }
        // Every sample older than the one at or before t − d is dropped.
        let oldest_needed = self.time - self.params.law.reflex_delay;
        if h.len() >= 2 && h[1].time <= oldest_needed {
            return Err(format!(
                "the delay line keeps {} samples from before {oldest_needed} s = t − d: \
                 only one is kept",
                h.iter().take_while(|s| s.time <= oldest_needed).count()
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A workload that meets every path of the step: ramps (AB2 continuing),
    /// piecewise-constant λ (re-based), λ steps of 1 mm and 2 cm (Heun
    /// restarts), a hand force, communication steps of several internal
    /// steps and of a fraction of one.
    fn drive_both(p: &Parameters) {
        let q = p.initial_angles;
        let u = Inputs {
            lambda: statics::equilibrium_lambda(p, q)
                .unwrap_or_else(|_| statics::cocontraction_lambda(p, q, p.cocontraction)),
            hand_force: [0.0; 2],
        };
        let mut wide = Simulator::new(p, &u, 0.0).unwrap();
        let mut baseline = wide.clone();
        let mut t = 0.0;
        for k in 0..1500 {
            let h = match k % 7 {
                3 => 0.0035,
                5 => 0.0004,
                _ => 0.001,
            };
            let mut u = *wide.inputs();
            let mut rates = InputRates::default();
            let phase = 2.0 * std::f64::consts::PI * 0.8 * t;
            match k / 300 {
                0 => rates.lambda = std::array::from_fn(|i| 0.01 * (phase + i as f64).cos()),
                1 => u.lambda[k % MUSCLE_COUNT] += 2e-5 * phase.sin(),
                2 if k % 50 == 0 => u.lambda[k % MUSCLE_COUNT] -= 1e-3,
                3 if k % 100 == 0 => u.lambda[(k / 100) % MUSCLE_COUNT] += 0.02,
                _ => u.hand_force = [2.0 * phase.sin(), -1.0],
            }
            for sim in [&mut wide, &mut baseline] {
                sim.set_inputs(&u);
                sim.set_input_rates(&rates);
            }
            let a = wide.advance(h);
            let b = baseline.advance_baseline(h);
            assert_eq!(a, b, "step {k}");
            assert!(wide == baseline, "step {k}: the two builds differ");
            let (sw, sb) = (wide.state(), baseline.state());
            let bits = |s: &State| {
                let mut v: Vec<u64> = s.q.iter().chain(&s.qd).map(|x| x.to_bits()).collect();
                v.extend(s.force.iter().chain(&s.force_rate).map(|x| x.to_bits()));
                v
            };
            assert_eq!(bits(sw), bits(sb), "step {k}: states differ in their bits");
            assert_eq!(
                wide.full_outputs().hand.map(f64::to_bits),
                baseline.full_outputs().hand.map(f64::to_bits)
            );
            t = wide.time();
        }
        assert!(
            wide.heun_steps() > 3,
            "the workload restarted the integration"
        );
    }

    /// `advance` takes the AVX2 and FMA build on CPUs that have them; it must
    /// agree with the baseline build bit for bit.
    #[test]
    fn both_builds_of_advance_agree_bit_for_bit() {
        #[cfg(target_arch = "x86_64")]
        eprintln!(
            "this CPU {} the AVX2 and FMA build",
            if wide_vectors() { "runs" } else { "lacks" }
        );
        let mut p = Parameters::default();
        drive_both(&p);
        p.law.reflex_delay = 0.0;
        drive_both(&p);
        let mut p = Parameters::default();
        p.isometric.enabled = true;
        drive_both(&p);
    }
}
