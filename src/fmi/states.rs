//! The instance states of both FMI versions as one set of bit flags, and the
//! operations whose legality each version's mask table gives.
//!
//! A state is one bit; a mask is the set of states an operation is legal in.
//! FMI 2.0 uses instantiated, initializationMode, stepComplete (here
//! [`State::STEP_MODE`]), stepFailed, stepCanceled, terminated, error and
//! fatal; FMI 3.0 Co-Simulation uses Instantiated, Initialization Mode, Step
//! Mode, Event Mode, Intermediate Update Mode and Terminated (Configuration
//! Mode is never entered: the models have no structural parameters). The bit
//! order is also the state's code in a serialized FMU state, so the first
//! eight keep the codes FMI 2.0 states were saved with.

use std::fmt;

/// One state, or a set of states.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct State(u16);

impl State {
    pub const INSTANTIATED: State = State(1 << 0);
    pub const INITIALIZATION_MODE: State = State(1 << 1);
    /// FMI 2.0 stepComplete, FMI 3.0 Step Mode.
    pub const STEP_MODE: State = State(1 << 2);
    /// FMI 2.0 only.
    pub const STEP_FAILED: State = State(1 << 3);
    /// FMI 2.0 only (never entered: fmi2DoStep is synchronous).
    pub const STEP_CANCELED: State = State(1 << 4);
    pub const TERMINATED: State = State(1 << 5);
    /// FMI 2.0 only: after a caught panic.
    pub const ERROR: State = State(1 << 6);
    /// Never entered: nothing in these FMUs is unrecoverable.
    pub const FATAL: State = State(1 << 7);
    /// FMI 3.0 only.
    pub const EVENT_MODE: State = State(1 << 8);
    /// FMI 3.0 only: inside the intermediate-update callback of fmi3DoStep.
    pub const INTERMEDIATE_UPDATE_MODE: State = State(1 << 9);
    /// FMI 3.0 only, never entered (no structural parameters).
    pub const CONFIGURATION_MODE: State = State(1 << 10);

    pub const NONE: State = State(0);
    const ALL: [State; 11] = [
        State::INSTANTIATED,
        State::INITIALIZATION_MODE,
        State::STEP_MODE,
        State::STEP_FAILED,
        State::STEP_CANCELED,
        State::TERMINATED,
        State::ERROR,
        State::FATAL,
        State::EVENT_MODE,
        State::INTERMEDIATE_UPDATE_MODE,
        State::CONFIGURATION_MODE,
    ];

    /// The union of two masks.
    pub const fn or(self, other: State) -> State {
        State(self.0 | other.0)
    }

    /// Every state of `self` except those of `other`.
    pub const fn without(self, other: State) -> State {
        State(self.0 & !other.0)
    }

    /// Whether the mask `self` contains every state of `other`.
    pub const fn contains(self, other: State) -> bool {
        self.0 & other.0 == other.0 && other.0 != 0
    }

    /// [`State::contains`] for a single state: one bit test (for the
    /// checks of every Set and Get).
    #[inline(always)]
    pub const fn holds(self, state: State) -> bool {
        self.0 & state.0 != 0
    }

    /// The code of a single state in a serialized FMU state.
    pub fn code(self) -> u8 {
        self.0.trailing_zeros() as u8
    }

    /// The single state with this code.
    pub fn from_code(code: u8) -> Option<State> {
        State::ALL.get(code as usize).copied()
    }
}

impl fmt::Debug for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let names: Vec<String> = State::ALL
            .iter()
            .filter(|s| self.contains(**s))
            .map(|s| format!("#{}", s.code()))
            .collect();
        write!(f, "State({})", names.join("|"))
    }
}

/// What a master asks an instance to do, as far as legality goes. Each FMI
/// function maps to one of these; [`Rules::mask`] says in which states it is
/// legal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    SetDebugLogging,
    /// fmi2SetupExperiment (in FMI 3.0 part of fmi3EnterInitializationMode).
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    EnterStepMode,
    UpdateDiscreteStates,
    Terminate,
    Reset,
    Get,
    Set,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetFmuState,
    SetFmuState,
    /// Sizing, serializing and de-serializing FMU states.
    SerializeFmuState,
    /// Directional and adjoint derivatives.
    PartialDerivatives,
    VariableDependencies,
}

/// What happens to the instance when fmi*DoStep diverges.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnDivergence {
    /// FMI 2.0: keep the last good internal step, go to this state and
    /// report that the slave wants to terminate.
    KeepLastGood(State),
    /// FMI 3.0: "fmi3Discard: the FMU is in the same state as before the
    /// call": the step is undone.
    Undo,
}

/// The rules of one FMI version that the shared instance follows: one mask
/// line per operation, and the few places where the versions differ.
pub struct Rules {
    /// "fmi2" or "fmi3": the prefix of function and status names.
    pub prefix: &'static str,
    /// Every state the version knows.
    pub states: State,
    /// The version's name of a state, for messages.
    pub state_name: fn(State) -> &'static str,
    /// The states in which `op` is legal.
    pub mask: fn(Op) -> State,
    /// Where a call that returns Error leaves the instance (`None`: where it
    /// was). A caught panic always goes to [`Rules::panic_state`].
    pub error_state: Option<State>,
    pub panic_state: State,
    pub on_divergence: OnDivergence,
    /// Whether error messages reach the logger even when their category was
    /// switched off (FMI 3.0: "error logging is always enabled").
    pub errors_always_logged: bool,
    /// Whether the status categories (warning, discard, error, fatal) are on
    /// after instantiation with loggingOn = false. FMI 2.0: yes (a quiet
    /// master still learns why a call failed); FMI 3.0: errors only, as the
    /// standard allows nothing else without loggingOn.
    pub quiet_logs_warnings: bool,
    /// The version's part of a serialized FMU state's magic ("FMU2").
    pub state_magic: [u8; 4],
    /// The name of [`VarType::Real`](super::variable::VarType) in messages.
    pub real_type: &'static str,
}

impl Rules {
    /// Whether `op` is legal in `state`.
    #[inline]
    pub fn allows(&self, op: Op, state: State) -> bool {
        (self.mask)(op).contains(state)
    }

    /// "Real" or "Float64" and "Boolean".
    pub fn type_name(&self, t: super::variable::VarType) -> &'static str {
        match t {
            super::variable::VarType::Real => self.real_type,
            super::variable::VarType::Boolean => "Boolean",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn holds_is_contains_for_every_single_state() {
        let masks = [
            State::NONE,
            State::STEP_MODE,
            State::INSTANTIATED.or(State::TERMINATED),
            State::ALL.iter().fold(State::NONE, |m, s| m.or(*s)),
        ];
        for m in masks {
            for s in State::ALL.iter().chain([&State::NONE]) {
                assert_eq!(m.holds(*s), m.contains(*s), "{m:?} {s:?}");
            }
        }
    }

    #[test]
    fn codes_round_trip_and_keep_the_fmi2_numbers() {
        for (code, s) in State::ALL.iter().enumerate() {
            assert_eq!(s.code() as usize, code);
            assert_eq!(State::from_code(code as u8), Some(*s));
        }
        // The FMI 2.0 FMU saved its states with these codes.
        assert_eq!(State::STEP_MODE.code(), 2);
        assert_eq!(State::TERMINATED.code(), 5);
        assert_eq!(State::FATAL.code(), 7);
        let m = State::INSTANTIATED.or(State::STEP_MODE);
        assert!(m.contains(State::STEP_MODE) && !m.contains(State::TERMINATED));
        assert!(!m.contains(State::NONE));
        assert!(!m.without(State::STEP_MODE).contains(State::STEP_MODE));
    }
}
