//! Time integration of the Flash arm: four states (q, q̇), fixed-step RK4
//! with the λ plant's sub-stepping and input ramps ([`crate::model::stepping`]).

use super::{joint_torque, Inputs, Outputs, Parameters};
use crate::model::arm::{self, joint_acceleration_with, Trig};
use crate::model::params::InvalidParameter;
use crate::model::sim::{check_restored_joints, DecodeError, DIVERGENCE_SPEED};
use crate::model::stepping::{ramp, substeps, StepMark, Undo};

/// The continuous state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub q: [f64; 2],
    pub qd: [f64; 2],
}

impl State {
    fn axpy(&self, a: f64, d: &State) -> State {
        State {
            q: [self.q[0] + a * d.q[0], self.q[1] + a * d.q[1]],
            qd: [self.qd[0] + a * d.qd[0], self.qd[1] + a * d.qd[1]],
        }
    }

    fn is_finite(&self) -> bool {
        self.q.iter().chain(&self.qd).all(|v| v.is_finite())
    }
}

/// Why a simulation could not start or go on.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    Parameter(InvalidParameter),
    /// The state became non-finite or absurd at `time`; the simulator holds
    /// the last good internal step, at `last_good_time`.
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

/// A running simulation of the Flash arm.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulator {
    params: Parameters,
    time: f64,
    inputs: Inputs,
    rates: Inputs,
    state: State,
    /// Where the step that can be taken back started, if one is marked: a
    /// copy of everything a step changes (136 bytes; the parameters never
    /// change in a step).
    mark: StepMark<Option<Marked>>,
}

/// The part of a simulator a step overwrites.
#[derive(Clone, Copy, Default)]
struct Marked {
    time: f64,
    inputs: Inputs,
    rates: Inputs,
    state: State,
}

impl Simulator {
    /// Starts at the initial angles and velocities at `start_time`.
    pub fn new(
        params: &Parameters,
        inputs: &Inputs,
        start_time: f64,
    ) -> Result<Simulator, SimError> {
        params.validate().map_err(SimError::Parameter)?;
        Ok(Simulator {
            params: *params,
            time: start_time,
            inputs: *inputs,
            rates: Inputs::default(),
            state: State {
                q: params.initial_angles,
                qd: params.initial_velocities,
            },
            mark: StepMark::default(),
        })
    }

    pub fn params(&self) -> &Parameters {
        &self.params
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn state(&self) -> &State {
        &self.state
    }
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    pub fn input_rates(&self) -> &Inputs {
        &self.rates
    }

    /// Sets the inputs held from now on.
    pub fn set_inputs(&mut self, inputs: &Inputs) {
        self.inputs = *inputs;
    }

    /// Sets the rates every input ramps with over the next `advance` only.
    pub fn set_input_rates(&mut self, rates: &Inputs) {
        self.rates = *rates;
    }

    /// Whether a step start is marked.
    pub fn is_marked(&self) -> bool {
        self.mark.0.is_some()
    }

    /// Kinetic energy ½ q̇ᵀ M q̇ (J).
    pub fn kinetic_energy(&self) -> f64 {
        arm::kinetic_energy(&self.params, self.state.q, self.state.qd)
    }

    /// Advances by `h` seconds in equal sub-steps no longer than the internal
    /// step; inputs ramp with their rates over the step, then hold their end
    /// values, and the rates are reset to zero. On divergence the simulator
    /// keeps the last good sub-step and returns an error.
    pub fn advance(&mut self, h: f64) -> Result<(), SimError> {
        if !(h > 0.0 && h.is_finite()) {
            return Ok(());
        }
        let (t0, u0, r) = (self.time, self.inputs, self.rates);
        let inputs_at = |t: f64| {
            let lerp =
                |a: [f64; 2], b: [f64; 2]| [ramp(a[0], b[0], t0, t), ramp(a[1], b[1], t0, t)];
            Inputs {
                angle: lerp(u0.angle, r.angle),
                velocity: lerp(u0.velocity, r.velocity),
                hand_force: lerp(u0.hand_force, r.hand_force),
            }
        };
        let mut result = Ok(());
        for (ta, tb) in substeps(t0, h, self.params.integration_step) {
            match self.rk4(ta, tb - ta, &inputs_at) {
                Ok(next) => {
                    self.state = next;
                    self.time = tb;
                    self.inputs = inputs_at(tb);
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
        self.rates = Inputs::default();
        result
    }

    fn rk4(&self, t: f64, h: f64, inputs_at: &dyn Fn(f64) -> Inputs) -> Result<State, String> {
        let (u0, um, ue) = (inputs_at(t), inputs_at(t + 0.5 * h), inputs_at(t + h));
        let s = &self.state;
        let k1 = self.derivative(s, &u0);
        let k2 = self.derivative(&s.axpy(0.5 * h, &k1), &um);
        let k3 = self.derivative(&s.axpy(0.5 * h, &k2), &um);
        let k4 = self.derivative(&s.axpy(h, &k3), &ue);
        let next = s
            .axpy(h / 6.0, &k1)
            .axpy(h / 3.0, &k2)
            .axpy(h / 3.0, &k3)
            .axpy(h / 6.0, &k4);
        if !next.is_finite() {
            return Err("the state became non-finite".into());
        }
        let speed = next.qd[0].abs().max(next.qd[1].abs());
        if speed > DIVERGENCE_SPEED {
            return Err(format!(
                "joint speed {speed:.3e} rad/s exceeds {DIVERGENCE_SPEED:e} rad/s"
            ));
        }
        Ok(next)
    }

    /// (q̇, q̈) at state `s` with inputs `u`, and the joint torque.
    fn evaluate(&self, s: &State, u: &Inputs) -> (State, [f64; 2]) {
        let torque = joint_torque(&self.params, u, s.q, s.qd);
        let qdd =
            joint_acceleration_with(&self.params, &Trig::new(s.q), s.qd, torque, u.hand_force);
        (State { q: s.qd, qd: qdd }, torque)
    }

    fn derivative(&self, s: &State, u: &Inputs) -> State {
        self.evaluate(s, u).0
    }

    /// The outputs that follow from the state and the inputs held now,
    /// without the dynamics: angles, angular velocities, torques, the hand's
    /// position and velocity. The accelerations are zero. Cheaper than
    /// [`Simulator::outputs`], and equal to it in these fields.
    pub fn state_outputs(&self) -> Outputs {
        let p = &self.params;
        let s = self.state;
        let j = arm::jacobian(p, s.q);
        Outputs {
            angle: s.q,
            angular_velocity: s.qd,
            torque: joint_torque(p, &self.inputs, s.q, s.qd),
            hand: arm::hand_position(p, s.q),
            hand_velocity: j.map(|row| row[0] * s.qd[0] + row[1] * s.qd[1]),
            ..Outputs::default()
        }
    }

    /// The outputs at the current time, from the state, its derivative and
    /// the inputs held now.
    pub fn outputs(&self) -> Outputs {
        let p = &self.params;
        let s = self.state;
        let (d, _) = self.evaluate(&s, &self.inputs);
        let j = arm::jacobian(p, s.q);
        let jdqd = arm::jacobian_dot_qdot(p, s.q, s.qd);
        let mut o = Outputs {
            angular_acceleration: d.qd,
            ..self.state_outputs()
        };
        for r in 0..2 {
            o.hand_acceleration[r] = j[r][0] * d.qd[0] + j[r][1] * d.qd[1] + jdqd[r];
        }
        o
    }
}

/// The mark is a copy of the state and inputs: the Flash arm has no delay
/// line.
impl Undo for Simulator {
    fn mark_step_start(&mut self) {
        self.mark.0 = Some(Marked {
            time: self.time,
            inputs: self.inputs,
            rates: self.rates,
            state: self.state,
        });
    }

    fn drop_mark(&mut self) {
        self.mark.0 = None;
    }

    fn undo_to_mark(&mut self) -> bool {
        let Some(m) = self.mark.0.take() else {
            return false;
        };
        self.time = m.time;
        self.inputs = m.inputs;
        self.rates = m.rates;
        self.state = m.state;
        true
    }
}

const MAGIC: &[u8; 8] = b"FLSHSTAT";
const FORMAT_VERSION: u32 = 1;
/// time, inputs (6), rates (6), q, q̇.
const VALUES: usize = 1 + 6 + 6 + 4;

impl Simulator {
    /// Appends the dynamic part (time, inputs, their rates, the state; not
    /// the parameters, which the caller keeps), little-endian after a magic
    /// and a version. Restoring it with the same parameters and continuing
    /// gives bit-identical results.
    pub fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        let (u, r, s) = (&self.inputs, &self.rates, &self.state);
        let time = [self.time];
        let values = time
            .iter()
            .chain(&u.angle)
            .chain(&u.velocity)
            .chain(&u.hand_force)
            .chain(&r.angle)
            .chain(&r.velocity)
            .chain(&r.hand_force)
            .chain(&s.q)
            .chain(&s.qd);
        for v in values {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }

    /// Reads what [`Simulator::serialize`] wrote, to run with `params`;
    /// returns the simulator and the bytes used.
    pub fn deserialize(
        params: &Parameters,
        bytes: &[u8],
    ) -> Result<(Simulator, usize), DecodeError> {
        let head = MAGIC.len() + 4;
        let used = head + 8 * VALUES;
        if bytes.len() < head {
            return Err(DecodeError::Truncated {
                needed: head,
                available: bytes.len(),
            });
        }
        if &bytes[..MAGIC.len()] != MAGIC {
            return Err(DecodeError::BadMagic);
        }
        let version = u32::from_le_bytes(bytes[MAGIC.len()..head].try_into().expect("4 bytes"));
        if version != FORMAT_VERSION {
            return Err(DecodeError::UnsupportedVersion(version));
        }
        if bytes.len() < used {
            return Err(DecodeError::Truncated {
                needed: used,
                available: bytes.len(),
            });
        }
        params
            .validate()
            .map_err(|e| DecodeError::Invalid(e.to_string()))?;
        let v: Vec<f64> = bytes[head..used]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect();
        if v.iter().any(|x| !x.is_finite()) {
            return Err(DecodeError::Invalid("a non-finite value".into()));
        }
        let two = |k: usize| [v[k], v[k + 1]];
        let sim = Simulator {
            params: *params,
            time: v[0],
            inputs: Inputs {
                angle: two(1),
                velocity: two(3),
                hand_force: two(5),
            },
            rates: Inputs {
                angle: two(7),
                velocity: two(9),
                hand_force: two(11),
            },
            state: State {
                q: two(13),
                qd: two(15),
            },
            mark: StepMark::default(),
        };
        Ok((sim, used))
    }

    /// Checks a simulator read by [`Simulator::deserialize`] against what
    /// every simulator that ran holds: finite values, the joints inside
    /// [`super::ANGLE_RANGE`] (with
    /// [`RESTORED_ANGLE_MARGIN`](crate::model::sim::RESTORED_ANGLE_MARGIN))
    /// and below the divergence speed, no input rates between steps. The
    /// error names the quantity and its value.
    pub fn check_restored(&self) -> Result<(), String> {
        let (u, s) = (&self.inputs, &self.state);
        let values = [self.time]
            .into_iter()
            .chain(u.angle)
            .chain(u.velocity)
            .chain(u.hand_force)
            .chain(s.q)
            .chain(s.qd);
        if let Some(v) = values.into_iter().find(|v| !v.is_finite()) {
            return Err(format!("a non-finite value {v}"));
        }
        if self.rates != Inputs::default() {
            return Err(format!(
                "input rates {:?}: a simulator holds none between steps",
                self.rates
            ));
        }
        check_restored_joints(s.q, s.qd, [super::ANGLE_RANGE; 2])
    }
}
