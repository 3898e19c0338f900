//! LambdaArm: the λ-model plant ([`crate::model`]) handed to the FMI shells
//! through its table of variables ([`crate::variables`]). This file is the
//! whole of what the shells need to know about the model; the cdylib crate
//! `cdylibs/lambda-arm` exports both FMI versions of it.

use std::sync::OnceLock;

use crate::fmi::{token, Model, StepError, Unit};
use crate::model::{
    InputRates, Inputs, Outputs, Parameters, SimError, Simulator, StateView, MUSCLE_COUNT,
};
use crate::variables::{self, Field, Variable};

/// What a Get of LambdaArm reads its outputs from.
#[derive(Clone, Copy, Debug)]
pub enum LambdaOutputs<'a> {
    /// Those that follow from the state alone, read in place.
    State(StateView<'a>),
    /// All of them, worked out once per state and inputs.
    All(&'a Outputs),
}

/// The λ-model arm as an FMU model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LambdaArm;

impl Model for LambdaArm {
    type Field = Field;
    type Params = Parameters;
    type Inputs = Inputs;
    type Sim = Simulator;

    const MODEL_IDENTIFIER: &'static str = "LambdaArm";
    const DESCRIPTION: &'static str = "Planar two-joint, six-muscle arm under the λ model of the equilibrium-point hypothesis (Gribble & Ostry 1996): inputs are the muscles' central threshold lengths λ";
    const STATE_TAG: [u8; 4] = *b"LARM";

    #[inline]
    fn table() -> &'static [Variable] {
        variables::table()
    }

    fn units() -> &'static [Unit] {
        &variables::UNITS
    }

    fn token() -> &'static str {
        static TOKEN: OnceLock<String> = OnceLock::new();
        TOKEN.get_or_init(token::compute::<LambdaArm>)
    }

    fn documentation_html() -> &'static str {
        include_str!("lambda_arm.html")
    }

    fn default_params() -> Parameters {
        Parameters::default()
    }

    fn default_inputs() -> Inputs {
        variables::default_inputs()
    }

    #[inline]
    fn zero_inputs() -> Inputs {
        Inputs {
            lambda: [0.0; MUSCLE_COUNT],
            hand_force: [0.0; 2],
        }
    }

    // Parameters and inputs through the table's own accessors.
    crate::table_accessors!(variables);

    fn start(p: &Parameters, u: &Inputs, start_time: f64) -> Result<Simulator, String> {
        Simulator::new(p, u, start_time).map_err(|e| match e {
            SimError::Parameter(p) => format!("invalid parameter {p}"),
            e => format!("cannot start the simulation: {e}"),
        })
    }

    #[inline]
    fn time(sim: &Simulator) -> f64 {
        sim.time()
    }

    #[inline]
    fn internal_step(p: &Parameters) -> f64 {
        p.integration_step
    }

    #[inline]
    fn set_sim_inputs(sim: &mut Simulator, u: &Inputs) {
        sim.set_inputs(u);
    }

    fn step(sim: &mut Simulator, u: &Inputs, rates: &Inputs, h: f64) -> Result<(), StepError> {
        sim.set_inputs(u);
        sim.set_input_rates(&InputRates {
            lambda: rates.lambda,
            hand_force: rates.hand_force,
        });
        sim.advance(h).map_err(|e| match e {
            SimError::Diverged {
                time,
                last_good_time,
                what,
            } => StepError::Diverged {
                time,
                last_good_time,
                what,
            },
            e => StepError::Failed(e.to_string()),
        })
    }

    #[inline]
    fn sim_inputs(sim: &Simulator) -> Inputs {
        *sim.inputs()
    }

    type Outputs<'a> = LambdaOutputs<'a>;

    #[inline]
    fn from_state(field: Field) -> bool {
        variables::follows_from_state(field)
    }

    // A controller reading the hand's position and velocity needs no
    // evaluation of the dynamics, and no outputs built: the state's are
    // read in place.
    #[inline]
    fn outputs(sim: &Simulator, state_only: bool) -> LambdaOutputs<'_> {
        if state_only {
            LambdaOutputs::State(sim.state_view())
        } else {
            LambdaOutputs::All(sim.full_outputs())
        }
    }

    #[inline]
    fn output_index(field: Field) -> Option<usize> {
        variables::output_index(field)
    }

    // Inlined into the Get loop: a jump on the number, no call per value.
    #[inline(always)]
    fn output_at(o: &LambdaOutputs<'_>, i: usize) -> f64 {
        match o {
            LambdaOutputs::State(v) => variables::state_output_at(v, i),
            LambdaOutputs::All(o) => variables::output_at(o, i),
        }
    }

    fn calculated(sim: &Simulator, field: Field) -> Option<f64> {
        match field {
            Field::EquilibriumLambda(i) => Some(sim.equilibrium_lambda()[i]),
            _ => None,
        }
    }

    fn save(sim: &Simulator, out: &mut Vec<u8>) {
        sim.serialize(out);
    }

    fn restore(p: &Parameters, bytes: &[u8]) -> Result<(Simulator, usize), String> {
        Simulator::deserialize(p, bytes).map_err(|e| e.to_string())
    }

    fn check_restored(sim: &Simulator) -> Result<(), String> {
        sim.check_restored()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Causality;

    /// In motion (not only at rest, where the velocities are zero), the
    /// state's outputs read in place equal the built ones bit for bit, and
    /// the view answers NaN for the outputs that do not follow from the
    /// state.
    #[test]
    fn state_view_reads_what_state_outputs_build() {
        let p = Parameters::default();
        let mut u = variables::default_inputs();
        let mut sim = Simulator::new(&p, &u, 0.0).unwrap();
        u.lambda[0] -= 0.01;
        u.lambda[3] += 0.01;
        sim.set_inputs(&u);
        sim.advance(0.05).unwrap();
        let built = *sim.state_outputs();
        let view = LambdaArm::outputs(&sim, true);
        let all = LambdaArm::outputs(&sim, false);
        let mut moving = false;
        for v in variables::table() {
            if v.causality != Causality::Output {
                continue;
            }
            let n = LambdaArm::output_index(v.field).unwrap();
            let x = LambdaArm::output_at(&view, n);
            if LambdaArm::from_state(v.field) {
                assert_eq!(
                    x.to_bits(),
                    variables::output_at(&built, n).to_bits(),
                    "{}",
                    v.name
                );
                assert_eq!(
                    x.to_bits(),
                    LambdaArm::output_at(&all, n).to_bits(),
                    "{}",
                    v.name
                );
                moving |= v.name.starts_with("hand.velocity") && x != 0.0;
            } else {
                assert!(x.is_nan(), "{} = {x}", v.name);
            }
        }
        assert!(moving, "the hand should move after the λ change");
    }
}
