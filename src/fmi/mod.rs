//! The version-neutral core of the FMI shells: everything FMI 2.0 and 3.0
//! Co-Simulation share, for any model.
//!
//! - [`Model`] (in `model.rs`): what a plant provides: its table of
//!   variables, its parameters and inputs, make a simulator, step, outputs,
//!   save and restore.
//! - [`Variable`] (in `variable.rs`): one row of a model's table, with its
//!   range check; [`Declare`] (in `table.rs`) declares a table, and
//!   `table.rs` reads and sets parameters by name for any model.
//! - [`State`], [`Op`] and [`Rules`] (in `states.rs`): one set of bit flags
//!   for the states of both versions; each version gives one mask per
//!   operation and the few rules where the versions differ.
//! - [`Instance`] (in `instance.rs`): one FMU instance, generic over the
//!   model, with every rule of the standards (legality, which variable may
//!   be set when, range checks, stepping, divergence).
//! - [`Status`] (in `status.rs`): what every call answers, below the
//!   instance and the logger.
//! - `logging.rs`: log categories and escaping; `serialize.rs`: FMU states
//!   and their serialized form (with a checksum); `validate.rs`: what a
//!   deserialized state must satisfy; `token.rs`: the GUID / instantiation
//!   token.
//! - `ffi.rs`: the pointer side both C ABIs share (the instance behind a
//!   pointer, `catch_unwind`, C arrays, FMU state pointers).
//!
//! The C ABIs are `crate::fmi2` and `crate::fmi3`: thin translations of C
//! arguments onto [`Instance`]. Their exported symbols are compiled into
//! each model's cdylib crate (`cdylibs/`), not into this library, because a
//! shared library holds the symbols of one model.

pub mod ffi;
pub mod instance;
pub mod logging;
pub mod model;
pub mod serialize;
pub mod slots;
pub mod states;
pub mod status;
pub mod table;
pub mod token;
pub mod validate;
pub mod variable;

pub use instance::{
    same_time, time_tolerance, CoSimulation, Instance, IntermediateAccess, IntermediateCall,
    IntermediateUpdate, ModelPart, Status, StepPlan, MAX_INTERNAL_STEPS_PER_DO_STEP,
};
pub use logging::{category_description, escape_log_message, Category, Logger, LOG_CATEGORIES};
pub use model::{Model, StepError};
pub use serialize::{decode_state, encode_state, FmuStateDecodeError, SavedState};
pub use states::{OnDivergence, Op, Rules, State};
pub use table::{Declare, SettingError, TableBuilder};
pub use variable::{Causality, Initial, Unit, VarType, Variability, Variable};

/// The name of an exported FMI function, for its messages. A pointer to a
/// function that works the name out on first use: naming the function now
/// running costs each call one store, and only a message reads it.
#[derive(Clone, Copy)]
pub struct FunctionName(pub fn() -> &'static str);

impl FunctionName {
    /// No function (before the first call).
    pub const NONE: FunctionName = FunctionName(|| "");

    pub fn get(self) -> &'static str {
        (self.0)()
    }
}

impl std::fmt::Display for FunctionName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.get())
    }
}

impl std::fmt::Debug for FunctionName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.get())
    }
}

/// The [`FunctionName`] of the function it is expanded in: an exported
/// function names itself in its messages without spelling its name a second
/// time. Worked out on the first message only (a search of the type name on
/// every call cost a controller's loop about 200 instructions per step).
#[macro_export]
macro_rules! function_name {
    () => {{
        fn here() {}
        fn name() -> &'static str {
            static NAME: ::std::sync::OnceLock<&'static str> = ::std::sync::OnceLock::new();
            *NAME.get_or_init(|| {
                let path = ::std::any::type_name_of_val(&here);
                let path = path.strip_suffix("::here").unwrap_or(path);
                match path.rfind(':') {
                    Some(i) => &path[i + 1..],
                    None => path,
                }
            })
        }
        $crate::fmi::FunctionName(name)
    }};
}

#[cfg(test)]
mod tests {
    #[test]
    fn function_name_is_the_enclosing_function() {
        #[allow(non_snake_case)]
        fn fmi2Example() -> super::FunctionName {
            crate::function_name!()
        }
        let name = fmi2Example();
        assert_eq!(name.get(), "fmi2Example");
        // Messages print it as the name; Debug quotes it.
        assert_eq!(format!("{name}: x"), "fmi2Example: x");
        assert_eq!(format!("{name:?}"), "\"fmi2Example\"");
        assert_eq!(super::FunctionName::NONE.get(), "");
    }
}
