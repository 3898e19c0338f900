//! FlashArm: the Flash (1987) stiffness arm ([`crate::model::flash`]) handed
//! to the FMI shells through its table ([`variables`]). The cdylib crate
//! `cdylibs/flash-arm` exports both FMI versions of it.

pub mod variables;

use std::sync::OnceLock;

use crate::fmi::{token, Model, StepError, Unit};
use crate::model::flash::{Inputs, Outputs, Parameters, SimError, Simulator};
use variables::{Field, Variable};

/// The Flash stiffness arm as an FMU model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FlashArm;

impl Model for FlashArm {
    type Field = Field;
    type Params = Parameters;
    type Inputs = Inputs;
    type Sim = Simulator;

    const MODEL_IDENTIFIER: &'static str = "FlashArm";
    const DESCRIPTION: &'static str = "Planar two-joint arm driven by joint stiffness and viscosity about an equilibrium trajectory (Flash 1987): inputs are the equilibrium joint angles and velocities";
    const STATE_TAG: [u8; 4] = *b"FLSH";

    fn table() -> &'static [Variable] {
        variables::table()
    }

    fn units() -> &'static [Unit] {
        variables::units()
    }

    fn token() -> &'static str {
        static TOKEN: OnceLock<String> = OnceLock::new();
        TOKEN.get_or_init(token::compute::<FlashArm>)
    }

    fn documentation_html() -> &'static str {
        include_str!("flash_arm.html")
    }

    fn default_params() -> Parameters {
        Parameters::default()
    }

    fn default_inputs() -> Inputs {
        variables::default_inputs()
    }

    fn zero_inputs() -> Inputs {
        Inputs::default()
    }

    // Parameters and inputs through the table's own accessors.
    crate::table_accessors!(variables);

    fn start(p: &Parameters, u: &Inputs, start_time: f64) -> Result<Simulator, String> {
        Simulator::new(p, u, start_time).map_err(|e| match e {
            SimError::Parameter(p) => format!("invalid parameter {p}"),
            e => format!("cannot start the simulation: {e}"),
        })
    }

    fn time(sim: &Simulator) -> f64 {
        sim.time()
    }

    fn internal_step(p: &Parameters) -> f64 {
        p.integration_step
    }

    fn set_sim_inputs(sim: &mut Simulator, u: &Inputs) {
        sim.set_inputs(u);
    }

    fn step(sim: &mut Simulator, u: &Inputs, rates: &Inputs, h: f64) -> Result<(), StepError> {
        sim.set_inputs(u);
        sim.set_input_rates(rates);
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

    fn sim_inputs(sim: &Simulator) -> Inputs {
        *sim.inputs()
    }

    // The Flash arm's outputs are one cheap evaluation: worked out whole
    // (or, for a Get of outputs that need no dynamics, without it), once
    // per Get.
    type Outputs<'a> = Outputs;

    #[inline]
    fn from_state(field: Field) -> bool {
        matches!(field, Field::Arm(a) if a.from_state())
    }

    #[inline]
    fn outputs(sim: &Simulator, state_only: bool) -> Outputs {
        if state_only {
            sim.state_outputs()
        } else {
            sim.outputs()
        }
    }

    #[inline]
    fn output_index(field: Field) -> Option<usize> {
        variables::output_index(field)
    }

    #[inline(always)]
    fn output_at(o: &Outputs, i: usize) -> f64 {
        variables::output_at(o, i)
    }

    fn calculated(_sim: &Simulator, _field: Field) -> Option<f64> {
        None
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
