//! The contract between a plant and the FMI shells: what an FMU's model must
//! provide so that the FMI 2.0 and 3.0 shells can serve it. Everything the
//! shells do (state machine, value references, range checks, logging, FMU
//! states) works through this trait, so a new model is its physics, its
//! table of variables and one `impl Model` (see docs/architecture.md).

use std::fmt::Debug;

use super::variable::{Unit, Variable};
use crate::model::Undo;

/// Why a step could not be completed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The state became non-finite or absurd at `time`; the simulator holds
    /// the last good internal step, at `last_good_time`.
    Diverged {
        time: f64,
        last_good_time: f64,
        what: String,
    },
    /// Anything else, as a message.
    Failed(String),
}

/// A plant served by the FMI shells. The implementing type is a marker (no
/// data): the model's data are its associated types.
pub trait Model: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// What a variable of the table reads or writes.
    type Field: Copy + Debug + PartialEq + Send + Sync + 'static;
    /// Every parameter value (immutable once the simulation runs).
    type Params: Clone + Debug + PartialEq + Send + 'static;
    /// The input values; the shells keep input derivatives (rates) in the
    /// same shape.
    type Inputs: Copy + Debug + PartialEq + Send + 'static;
    /// A running simulation: state, time, delay lines. The shell undoes a
    /// step that diverged through its [`Undo`] (FMI 3.0's rule).
    type Sim: Clone + Debug + PartialEq + Send + Undo + 'static;

    /// The `modelIdentifier`: the shared library's and the archive's name.
    const MODEL_IDENTIFIER: &'static str;
    /// The `description` of modelDescription.xml.
    const DESCRIPTION: &'static str;
    /// The model's part of a serialized FMU state's magic bytes (with the
    /// FMI version's 4 bytes after it).
    const STATE_TAG: [u8; 4];

    /// The table of variables, in modelDescription.xml order.
    fn table() -> &'static [Variable<Self::Field>];
    /// Every unit the table uses, for UnitDefinitions.
    fn units() -> &'static [Unit];
    /// The GUID / instantiationToken: [`super::token::compute`] of the
    /// table, worked out once.
    fn token() -> &'static str;
    /// The model part of documentation/index.html (HTML, after `<body>`).
    fn documentation_html() -> &'static str;

    fn default_params() -> Self::Params;
    /// The inputs' start values.
    fn default_inputs() -> Self::Inputs;
    /// Every input (or rate) zero.
    fn zero_inputs() -> Self::Inputs;

    /// The value of a parameter field (Booleans as 0/1); `None` for other
    /// fields.
    fn parameter(p: &Self::Params, field: Self::Field) -> Option<f64>;
    /// Writes a parameter field; `false` if it is none.
    fn set_parameter(p: &mut Self::Params, field: Self::Field, value: f64) -> bool;

    /// How many inputs there are: the shell numbers them 0..INPUT_COUNT
    /// and keeps their rates in the same numbering.
    const INPUT_COUNT: usize;
    /// The number of an input field among the inputs; `None` for other
    /// fields. The shell asks once per variable (`super::slots`), so that
    /// Set, Get and the ramp checks index the inputs instead of matching a
    /// field per value.
    fn input_index(field: Self::Field) -> Option<usize>;
    /// Input number `i` (`i < INPUT_COUNT`).
    fn input_at(u: &Self::Inputs, i: usize) -> f64;
    /// Where input number `i` lives (`i < INPUT_COUNT`).
    fn input_at_mut(u: &mut Self::Inputs, i: usize) -> &mut f64;

    /// The value of an input field; `None` for other fields.
    #[inline]
    fn input(u: &Self::Inputs, field: Self::Field) -> Option<f64> {
        Self::input_index(field).map(|i| Self::input_at(u, i))
    }

    /// Writes an input field; `false` if it is none.
    #[inline]
    fn set_input(u: &mut Self::Inputs, field: Self::Field, value: f64) -> bool {
        match Self::input_index(field) {
            Some(i) => {
                *Self::input_at_mut(u, i) = value;
                true
            }
            None => false,
        }
    }

    /// Makes a simulator at `start_time`; the error says why not, naming the
    /// parameter or quantity.
    fn start(p: &Self::Params, u: &Self::Inputs, start_time: f64) -> Result<Self::Sim, String>;
    fn time(sim: &Self::Sim) -> f64;
    /// The fixed internal step the simulator sub-steps with (s).
    fn internal_step(p: &Self::Params) -> f64;
    /// Holds `u` from now on (outputs read before the next step see it).
    fn set_sim_inputs(sim: &mut Self::Sim, u: &Self::Inputs);
    /// Advances by `h`, each input ramping from `u` at `rates`; afterwards
    /// the simulator holds the ramps' end values ([`Model::sim_inputs`]).
    fn step(
        sim: &mut Self::Sim,
        u: &Self::Inputs,
        rates: &Self::Inputs,
        h: f64,
    ) -> Result<(), StepError>;
    /// The inputs the simulator holds now.
    fn sim_inputs(sim: &Self::Sim) -> Self::Inputs;
    /// What a Get reads its outputs from, worked out once per Get: a
    /// reference to the simulator's own cache, or the values themselves.
    type Outputs<'a>: Copy
    where
        Self: 'a;
    /// Whether an output field follows from the state alone, so that
    /// `outputs(sim, true)` holds it (for a model whose outputs differ in
    /// cost). The shell asks once per variable.
    fn from_state(field: Self::Field) -> bool;
    /// The outputs now: at least those that follow from the state if
    /// `state_only`, else all.
    fn outputs(sim: &Self::Sim, state_only: bool) -> Self::Outputs<'_>;
    /// The number of an output field among the outputs; `None` for other
    /// fields. The shell asks once per variable (`super::slots`), so that a
    /// Get reads output number `i` without matching a field per value.
    fn output_index(field: Self::Field) -> Option<usize>;
    /// Output number `i` among `o` (`i` from [`Model::output_index`]); NaN
    /// for any other number, and for an output `o` does not hold (the
    /// shell's Get of a controller's loop then takes its general path).
    fn output_at(o: &Self::Outputs<'_>, i: usize) -> f64;

    /// The value of an output field now; `None` for other fields.
    #[inline]
    fn output(sim: &Self::Sim, field: Self::Field) -> Option<f64> {
        Self::output_index(field)
            .map(|i| Self::output_at(&Self::outputs(sim, Self::from_state(field)), i))
    }
    /// The value of a calculated parameter.
    fn calculated(sim: &Self::Sim, field: Self::Field) -> Option<f64>;

    /// Appends the simulator's dynamic part (everything but the parameters,
    /// which the shell serializes from the table) to `out`.
    fn save(sim: &Self::Sim, out: &mut Vec<u8>);
    /// Reads what [`Model::save`] wrote, with the parameters it runs with;
    /// returns the simulator and the bytes used.
    fn restore(p: &Self::Params, bytes: &[u8]) -> Result<(Self::Sim, usize), String>;
    /// Checks a simulator [`Model::restore`] made from a serialized state
    /// before the state is accepted: every quantity finite, physically
    /// possible and consistent with the rest of the simulator (each an
    /// invariant of the simulators the model itself saves). The error names
    /// the quantity and its value. What the table declares (parameter and
    /// input ranges) the shell checks itself (`super::validate`).
    fn check_restored(sim: &Self::Sim) -> Result<(), String>;
}

/// The items of `impl Model` that hand a model's parameters and inputs to
/// its table module (`parameter_value`, `set_parameter`, `INPUT_COUNT`,
/// `input_index`, `input_at`, `input_at_mut`), written once for every
/// model: `crate::table_accessors!(variables);` inside the impl.
#[macro_export]
macro_rules! table_accessors {
    ($table:ident) => {
        fn parameter(p: &Self::Params, field: Self::Field) -> Option<f64> {
            $table::parameter_value(p, field)
        }

        fn set_parameter(p: &mut Self::Params, field: Self::Field, value: f64) -> bool {
            $table::set_parameter(p, field, value)
        }

        const INPUT_COUNT: usize = $table::INPUT_COUNT;

        #[inline]
        fn input_index(field: Self::Field) -> Option<usize> {
            $table::input_index(field)
        }

        #[inline]
        fn input_at(u: &Self::Inputs, i: usize) -> f64 {
            $table::input_at(u, i)
        }

        #[inline]
        fn input_at_mut(u: &mut Self::Inputs, i: usize) -> &mut f64 {
            $table::input_at_mut(u, i)
        }
    };
}
