//! One FMU instance in plain Rust, for any [`Model`] and either FMI version:
//! the state machine (legality from the version's [`Rules`]), the values a
//! master sets before and after initialization, the simulator, the stop time,
//! the last successful time and the log settings. The C layers (`fmi2`,
//! `fmi3`) turn C arguments into slices and call these methods; no raw
//! pointer reaches this file.

use std::fmt::Display;

use super::logging::{Category, Logger, LOG_CATEGORIES};
use super::model::{Model, StepError};
use super::slots::{Place, Reads, Slots};
use super::states::{OnDivergence, Op, Rules, State};
pub use super::status::Status;
use super::variable::{lookup, Causality, VarType, Variable};
use super::FunctionName;
use crate::model::Undo as _;

/// The most internal steps one fmi*DoStep may take: 10⁶, i.e. 2000 s of
/// simulated time at a 2 ms step, a few seconds of computation. A longer step
/// (say h = 1e6 s) would keep the master blocked for hours, so it is refused
/// with a message; any h up to this works.
pub const MAX_INTERNAL_STEPS_PER_DO_STEP: f64 = 1e6;

/// Times closer than this are the same communication point.
pub fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0) + 1e-12
}

pub fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= time_tolerance(a.abs().max(b.abs()))
}

/// Everything an FMU state holds: the model part of an instance.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelPart<M: Model> {
    pub(crate) state: State,
    pub(crate) params: M::Params,
    /// Inputs as the master set them (after a step: the ramp's end values).
    pub(crate) inputs: M::Inputs,
    /// Input derivatives for the next step (FMI 2.0).
    pub(crate) rates: M::Inputs,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) last_successful_time: f64,
    /// Set after an FMI 2.0 Discard: the slave cannot go on from here.
    pub(crate) wants_to_terminate: bool,
    /// Status of the last step (for fmi2GetStatus(fmi2DoStepStatus)).
    pub(crate) last_step_status: Status,
    /// The simulator: from ExitInitializationMode on (and, before it, built
    /// on demand for Get and dropped on Set).
    pub(crate) sim: Option<M::Sim>,
}

impl<M: Model> ModelPart<M> {
    fn fresh() -> ModelPart<M> {
        ModelPart {
            state: State::INSTANTIATED,
            params: M::default_params(),
            inputs: M::default_inputs(),
            rates: M::zero_inputs(),
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            wants_to_terminate: false,
            last_step_status: Status::Ok,
            sim: None,
        }
    }

    /// The state machine state.
    pub fn state(&self) -> State {
        self.state
    }
}

/// What the master said at instantiation about Co-Simulation (FMI 3.0; the
/// FMI 2.0 shell leaves the defaults).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoSimulation {
    /// After initialization the instance is in Event Mode, and the master
    /// may enter it at communication points.
    pub event_mode_used: bool,
    pub early_return_allowed: bool,
    /// The variables the master sets (inputs) or gets during intermediate
    /// updates.
    pub intermediate_variables: Vec<u32>,
}

/// What the master may do during one intermediate update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntermediateAccess {
    pub set_requested: bool,
    pub get_allowed: bool,
}

/// One intermediate update the FMU asks the master for (FMI 3.0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntermediateCall {
    pub time: f64,
    pub access: IntermediateAccess,
    pub step_finished: bool,
    pub can_return_early: bool,
}

/// The master's intermediate-update callback: `Some(t)` asks the FMU to
/// return early (at or before `t`).
pub type IntermediateUpdate = Box<dyn FnMut(&IntermediateCall) -> Option<f64> + Send>;

/// What a step with intermediate updates changes besides its simulator,
/// kept to undo it (the simulator marks its own start: no copy of it; the
/// parameters and the state machine state do not change during a step). A
/// whole step needs none of it: nothing but the simulator changes before
/// it ends ([`Instance::advance`]).
pub(crate) struct Before<M: Model> {
    inputs: M::Inputs,
    rates: M::Inputs,
    last_successful_time: f64,
    last_step_status: Status,
}

impl<M: Model> Before<M> {
    fn of(m: &ModelPart<M>) -> Before<M> {
        Before {
            inputs: m.inputs,
            rates: m.rates,
            last_successful_time: m.last_successful_time,
            last_step_status: m.last_step_status,
        }
    }

    fn restore(self, m: &mut ModelPart<M>) {
        m.inputs = self.inputs;
        m.rates = self.rates;
        m.last_successful_time = self.last_successful_time;
        m.last_step_status = self.last_step_status;
    }
}

/// A step split into internal steps, for intermediate updates.
pub struct StepPlan<M: Model> {
    pub start: f64,
    pub h: f64,
    /// The number of internal steps (as the simulator would take them).
    pub internal_steps: u64,
    /// Whether the instance kept what the step is undone to on divergence
    /// (FMI 3.0).
    pub(crate) undo: bool,
    model: std::marker::PhantomData<fn() -> M>,
}

impl<M: Model> StepPlan<M> {
    /// The end time of internal step `k` (0-based); the last ends at
    /// exactly start + h.
    pub fn end_of(&self, k: u64) -> f64 {
        if k + 1 >= self.internal_steps {
            self.start + self.h
        } else {
            self.start + (k + 1) as f64 * (self.h / self.internal_steps as f64)
        }
    }
}

/// The states in which [`Instance::set_real`], [`Instance::get_real`] and
/// [`Instance::set_input_derivatives`] may skip the general checks: where
/// the operation is legal, outside an intermediate update (whose access
/// rules only the general path knows).
#[derive(Clone, Copy, Debug)]
struct FastStates {
    set: State,
    get: State,
    rates: State,
    /// Where a doStep is legal at all (its mask, read without calling the
    /// rules' function on every step).
    step: State,
}

impl FastStates {
    fn of(rules: &Rules) -> FastStates {
        let fast = |op| (rules.mask)(op).without(State::INTERMEDIATE_UPDATE_MODE);
        FastStates {
            // Before initialization ends a Set drops the simulator built on
            // demand (values_set): the general path's work.
            set: fast(Op::Set).without(State::INSTANTIATED.or(State::INITIALIZATION_MODE)),
            get: fast(Op::Get),
            rates: fast(Op::SetInputDerivatives),
            step: (rules.mask)(Op::DoStep),
        }
    }
}

/// One instance of an FMU.
pub struct Instance<M: Model> {
    name: String,
    logger: Option<Logger>,
    enabled: [bool; LOG_CATEGORIES.len()],
    rules: &'static Rules,
    /// The FMI function being run, for messages (set by the C layer).
    func: FunctionName,
    pub(crate) cosim: CoSimulation,
    pub(crate) access: Option<IntermediateAccess>,
    /// The master's intermediate-update callback (taken out while it runs).
    pub(crate) intermediate_update: Option<IntermediateUpdate>,
    pub(crate) model: ModelPart<M>,
    /// Where each value reference's value lives, resolved once.
    slots: Slots<M>,
    /// The states in which a controller's common Set, Get and Set of input
    /// derivatives take their one-pass paths, worked out once from the
    /// version's rules.
    fast: FastStates,
    /// What a running step with intermediate updates is undone to on
    /// divergence besides its simulator (FMI 3.0): made by
    /// [`Instance::begin_step`], taken by [`Instance::finish_step`].
    undo: Option<Before<M>>,
}

impl<M: Model> Instance<M> {
    /// A new instance in the instantiated state with default parameters and
    /// inputs. `logging_on` switches every category on; without it the
    /// version's rules say which status categories still start enabled.
    pub fn new(
        name: &str,
        logger: Option<Logger>,
        logging_on: bool,
        rules: &'static Rules,
    ) -> Instance<M> {
        let mut enabled = [logging_on; LOG_CATEGORIES.len()];
        let mut quiet_on = vec![Category::StatusError, Category::StatusFatal];
        if rules.quiet_logs_warnings {
            quiet_on.extend([Category::StatusWarning, Category::StatusDiscard]);
        }
        for c in quiet_on {
            enabled[c as usize] = true;
        }
        Instance {
            name: name.to_string(),
            logger,
            enabled,
            rules,
            func: FunctionName::NONE,
            cosim: CoSimulation::default(),
            access: None,
            intermediate_update: None,
            model: ModelPart::fresh(),
            slots: Slots::new(),
            fast: FastStates::of(rules),
            undo: None,
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn rules(&self) -> &'static Rules {
        self.rules
    }

    pub fn state(&self) -> State {
        self.model.state
    }

    /// The version's name of the current state.
    pub fn state_name(&self) -> &'static str {
        (self.rules.state_name)(self.model.state)
    }

    pub fn cosimulation(&self) -> &CoSimulation {
        &self.cosim
    }

    pub fn set_cosimulation(&mut self, cosim: CoSimulation) {
        self.cosim = cosim;
    }

    /// The running simulator (after initialization).
    pub fn simulator(&self) -> Option<&M::Sim> {
        self.model.sim.as_ref()
    }

    /// The time the instance is at: the simulator's, else the start time.
    pub fn time(&self) -> f64 {
        self.model
            .sim
            .as_ref()
            .map_or(self.model.start_time, M::time)
    }

    pub fn last_successful_time(&self) -> f64 {
        self.model.last_successful_time
    }

    /// Names the FMI function now running (messages start with it).
    pub fn begin(&mut self, func: FunctionName) {
        self.func = func;
    }

    /// Whether messages of `category` reach the logger.
    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled[category as usize]
    }

    /// Sends a message to the logger if its category is enabled.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        if let Some(logger) = &self.logger {
            let always = self.rules.errors_always_logged && status >= Status::Error;
            if always || self.is_enabled(category) {
                logger(status, category, message);
            }
        }
    }

    /// Logs `"<function>: <message>"` in logStatusError, moves the instance
    /// where the version's rules put it after an error, and returns Error.
    pub fn error(&mut self, message: impl Display) -> Status {
        let text = format!("{}: {message}", self.func);
        self.log(Status::Error, Category::StatusError, &text);
        if let Some(s) = self.rules.error_state {
            if self.model.state != State::FATAL {
                self.model.state = s;
            }
        }
        Status::Error
    }

    fn event(&self, message: impl Display) {
        self.log(Status::Ok, Category::Events, &message.to_string());
    }

    /// Logs an event message (for the C layers).
    pub fn log_event(&self, message: &str) {
        self.event(message);
    }

    fn illegal(&mut self) -> Status {
        let state = self.state_name();
        self.error(format!("illegal call sequence (state {state})"))
    }

    /// Checks that `op` is legal in the current state; logs otherwise.
    pub fn require(&mut self, op: Op) -> Result<(), Status> {
        if self.rules.allows(op, self.model.state) {
            Ok(())
        } else {
            Err(self.illegal())
        }
    }

    /// Called by the C layer after it caught a panic.
    pub fn panicked(&mut self, what: &str) -> Status {
        if self.model.state != State::FATAL {
            self.model.state = self.rules.panic_state;
        }
        let state = self.state_name();
        let text = format!(
            "{}: internal error ({what}); the instance is now in the {state} state",
            self.func
        );
        self.log(Status::Error, Category::StatusError, &text);
        Status::Error
    }

    // ----- logging -------------------------------------------------------

    /// fmi*SetDebugLogging: `categories` empty = all.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Status {
        if let Err(s) = self.require(Op::SetDebugLogging) {
            return s;
        }
        let mut indices = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => indices.push(i),
                None => {
                    let known: Vec<_> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return self.error(format!(
                        "unknown log category \"{c}\" (known: {})",
                        known.join(", ")
                    ));
                }
            }
        }
        // No category, or logAll: switch every category.
        if indices.is_empty() || indices.contains(&(Category::All as usize)) {
            self.enabled = [logging_on; LOG_CATEGORIES.len()];
        } else {
            for i in indices {
                self.enabled[i] = logging_on;
            }
        }
        Status::Ok
    }

    // ----- life cycle ----------------------------------------------------

    /// fmi2SetupExperiment (and the first half of fmi3EnterInitializationMode).
    pub fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        if let Err(s) = self.require(Op::SetupExperiment) {
            return s;
        }
        if !start_time.is_finite() {
            return self.error(format!("startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.error(format!(
                    "stopTime = {stop} must be finite and not before startTime = {start_time}"
                ));
            }
        }
        self.model.start_time = start_time;
        self.model.last_successful_time = start_time;
        self.model.stop_time = stop_time;
        Status::Ok
    }

    /// fmi*EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require(Op::EnterInitializationMode) {
            return s;
        }
        self.model.state = State::INITIALIZATION_MODE;
        self.model.sim = None;
        self.event("entered initialization mode");
        Status::Ok
    }

    fn build_simulator(&self) -> Result<M::Sim, String> {
        let m = &self.model;
        let sim = M::start(&m.params, &m.inputs, m.start_time)?;
        // A start whose outputs are not finite is refused, naming the output.
        if let Some(v) = M::table()
            .iter()
            .find(|v| M::output(&sim, v.field).is_some_and(|x| !x.is_finite()))
        {
            return Err(format!(
                "cannot start the simulation: the parameters give a non-finite initial value of {}",
                v.name
            ));
        }
        Ok(sim)
    }

    /// Before initialization is complete: the simulator for Get (built on
    /// demand).
    fn ensure_simulator(&mut self) -> Result<(), Status> {
        if self.model.sim.is_none() {
            match self.build_simulator() {
                Ok(sim) => self.model.sim = Some(sim),
                Err(e) => return Err(self.error(e)),
            }
        }
        Ok(())
    }

    /// fmi*ExitInitializationMode: starts the simulation. Invalid parameters
    /// are an error naming them.
    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.require(Op::ExitInitializationMode) {
            return s;
        }
        if let Err(s) = self.ensure_simulator() {
            return s;
        }
        let m = &mut self.model;
        m.state = if self.cosim.event_mode_used {
            State::EVENT_MODE
        } else {
            State::STEP_MODE
        };
        m.last_successful_time = m.start_time;
        m.wants_to_terminate = false;
        m.last_step_status = Status::Ok;
        let t = m.start_time;
        self.event(format!("initialized at t = {t} s"));
        Status::Ok
    }

    /// fmi3EnterEventMode: at a communication point, for discrete changes of
    /// the inputs (the FMU itself never needs an event).
    pub fn enter_event_mode(&mut self) -> Status {
        if let Err(s) = self.require(Op::EnterEventMode) {
            return s;
        }
        if !self.cosim.event_mode_used {
            return self.error(
                "the instance was instantiated with eventModeUsed = false, so Event Mode must not be entered",
            );
        }
        self.model.state = State::EVENT_MODE;
        Status::Ok
    }

    /// fmi3EnterStepMode.
    pub fn enter_step_mode(&mut self) -> Status {
        if let Err(s) = self.require(Op::EnterStepMode) {
            return s;
        }
        self.model.state = State::STEP_MODE;
        Status::Ok
    }

    /// fmi3UpdateDiscreteStates: there are no discrete states, clocks or time
    /// events, so the event iteration ends at once.
    pub fn update_discrete_states(&mut self) -> Result<(), Status> {
        self.require(Op::UpdateDiscreteStates)
    }

    /// fmi*Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.require(Op::Terminate) {
            return s;
        }
        self.model.state = State::TERMINATED;
        self.event("terminated");
        Status::Ok
    }

    /// fmi*Reset: back to instantiated with default parameters and inputs
    /// (the log settings and instantiation arguments stay).
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.require(Op::Reset) {
            return s;
        }
        self.model = ModelPart::fresh();
        self.event("reset");
        Status::Ok
    }

    // ----- variables -----------------------------------------------------

    /// The variable of type `t` with value reference `vr`, or an error
    /// naming what `vr` is.
    #[inline]
    fn find(&mut self, t: VarType, vr: u32) -> Result<&'static Variable<M::Field>, Status> {
        match lookup(M::table(), vr) {
            Some(v) if v.var_type == t => Ok(v),
            other => Err(self.unknown(t, vr, other)),
        }
    }

    /// The error of [`Instance::find`], out of the way of the lookup that
    /// every Get and Set makes per variable.
    #[cold]
    #[inline(never)]
    fn unknown(&mut self, t: VarType, vr: u32, other: Option<&Variable<M::Field>>) -> Status {
        let want = self.rules.type_name(t);
        let what = self.other_variable(other);
        self.error(format!("unknown {want} value reference {vr}{what}"))
    }

    /// ": it is <name>, a <type> variable" for a value reference of another
    /// type, else nothing.
    fn other_variable(&self, v: Option<&Variable<M::Field>>) -> String {
        v.map_or(String::new(), |v| {
            format!(
                ": it is {}, a {} variable",
                v.name,
                self.rules.type_name(v.var_type)
            )
        })
    }

    /// Checks that every value reference names a variable of type `t`
    /// (without keeping them: a buffer would be allocated on every call).
    fn check_all(&mut self, t: VarType, vrs: &[u32]) -> Result<(), Status> {
        for &vr in vrs {
            self.find(t, vr)?;
        }
        Ok(())
    }

    /// The variables of `vrs`, once [`Instance::check_all`] has passed.
    fn checked(vrs: &[u32]) -> impl Iterator<Item = &'static Variable<M::Field>> + '_ {
        vrs.iter()
            .map(|&vr| lookup(M::table(), vr).expect("checked before"))
    }

    /// During an intermediate update: whether `v` is one the master listed,
    /// and the access the FMU granted for this update.
    fn intermediate_allowed(&mut self, v: &Variable<M::Field>, set: bool) -> Result<(), Status> {
        let access = self.access.unwrap_or(IntermediateAccess {
            set_requested: false,
            get_allowed: false,
        });
        let granted = if set {
            access.set_requested
        } else {
            access.get_allowed
        };
        let listed = self
            .cosim
            .intermediate_variables
            .contains(&v.value_reference);
        if listed && granted && (!set || v.causality == Causality::Input) {
            Ok(())
        } else {
            let what = if set { "set" } else { "read" };
            let why = if !listed {
                "it is not among the requiredIntermediateVariables of fmi3InstantiateCoSimulation"
            } else if set && v.causality != Causality::Input {
                "only inputs can be set"
            } else if set {
                "this update does not request inputs (intermediateVariableSetRequested = false)"
            } else {
                "this update does not allow reading (intermediateVariableGetAllowed = false)"
            };
            Err(self.error(format!(
                "{} cannot be {what} during this intermediate update: {why}",
                v.name
            )))
        }
    }

    /// Whether `v` may be set in the current state; error message otherwise.
    #[inline]
    fn settable(&mut self, v: &Variable<M::Field>) -> Result<(), Status> {
        let state = self.model.state;
        let ok = match v.causality {
            Causality::Input => state != State::INTERMEDIATE_UPDATE_MODE,
            Causality::Parameter => State::INSTANTIATED
                .or(State::INITIALIZATION_MODE)
                .contains(state),
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            self.not_settable(v)
        }
    }

    /// [`Instance::settable`] for everything but the plain cases.
    #[cold]
    #[inline(never)]
    fn not_settable(&mut self, v: &Variable<M::Field>) -> Result<(), Status> {
        let state = self.model.state;
        match v.causality {
            Causality::Independent | Causality::CalculatedParameter | Causality::Output => {
                let article = if v.causality == Causality::Output {
                    "an"
                } else {
                    "the"
                };
                Err(self.error(format!(
                    "{} is {article} {} and cannot be set",
                    v.name,
                    v.causality.words()
                )))
            }
            Causality::Parameter => {
                if State::INSTANTIATED
                    .or(State::INITIALIZATION_MODE)
                    .contains(state)
                {
                    Ok(())
                } else if State::STEP_MODE
                    .or(State::EVENT_MODE)
                    .or(State::INTERMEDIATE_UPDATE_MODE)
                    .contains(state)
                {
                    Err(self.error(format!(
                        "{} is a fixed parameter and cannot be changed after initialization",
                        v.name
                    )))
                } else {
                    Err(self.illegal())
                }
            }
            Causality::Input => {
                if state == State::INTERMEDIATE_UPDATE_MODE {
                    self.intermediate_allowed(v, true)
                } else {
                    Ok(())
                }
            }
        }
    }

    /// Applies values checked by [`Instance::check_set`]: parameters and
    /// inputs.
    fn apply(&mut self, t: VarType, vrs: &[u32], values: &[f64]) {
        let mut inputs_changed = false;
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = lookup(M::table(), vr)
                .filter(|v| v.var_type == t)
                .expect("checked before");
            match v.causality {
                Causality::Parameter => {
                    M::set_parameter(&mut self.model.params, v.field, x);
                }
                Causality::Input => {
                    M::set_input(&mut self.model.inputs, v.field, x);
                    inputs_changed = true;
                }
                _ => unreachable!("settable() admits parameters and inputs only"),
            }
        }
        self.values_set(inputs_changed);
    }

    /// After a Set: the on-demand simulator is stale before initialization
    /// ends; afterwards the running one holds changed inputs from now on.
    fn values_set(&mut self, inputs_changed: bool) {
        let m = &mut self.model;
        if State::INSTANTIATED
            .or(State::INITIALIZATION_MODE)
            .contains(m.state)
        {
            m.sim = None;
        } else if inputs_changed {
            if let Some(sim) = &mut m.sim {
                M::set_sim_inputs(sim, &m.inputs);
            }
        }
    }

    /// The common Set of a controller's loop, in one pass: inputs only, with
    /// a simulator running, outside an intermediate update, every value
    /// finite and in range. Each is written into a copy of the inputs, which
    /// replaces them (and the simulator's) only if all pass, so nothing
    /// changes on a bad value. `None` for anything else: the general path
    /// then checks (and names) it the same way.
    #[inline(always)]
    fn set_inputs_at_once(&mut self, t: VarType, vrs: &[u32], values: &[f64]) -> Option<Status> {
        if t != VarType::Real || !self.fast.set.holds(self.model.state) {
            return None;
        }
        let sim = self.model.sim.as_mut()?;
        let mut inputs = self.model.inputs;
        for (&vr, &x) in vrs.iter().zip(values) {
            let i = self.slots.input_accepting(vr, x)?;
            *M::input_at_mut(&mut inputs, i) = x;
        }
        self.model.inputs = inputs;
        M::set_sim_inputs(sim, &inputs);
        Some(Status::Ok)
    }

    /// Checks every (variable, value) before any is applied (the variables
    /// are looked up again to apply them, rather than kept in a buffer that
    /// would be allocated on every call).
    fn check_set(&mut self, t: VarType, vrs: &[u32], values: &[f64]) -> Result<(), Status> {
        self.require(Op::Set)?;
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.find(t, vr)?;
            self.settable(v)?;
            if !x.is_finite() {
                return Err(self.error(format!(
                    "{} = {x} is not finite; the value is not changed",
                    v.name
                )));
            }
            if !v.in_range(x) {
                return Err(self.error(format!(
                    "{} = {x} is outside its range {}; the value is not changed",
                    v.name,
                    v.range_text()
                )));
            }
        }
        Ok(())
    }

    #[inline(always)]
    fn set_values(&mut self, t: VarType, vrs: &[u32], values: &[f64]) -> Status {
        match self.set_inputs_at_once(t, vrs, values) {
            Some(status) => status,
            None => self.set_values_checked(t, vrs, values),
        }
    }

    /// [`Instance::set_values`] but for the common case: every check, and
    /// its message.
    #[inline(never)]
    fn set_values_checked(&mut self, t: VarType, vrs: &[u32], values: &[f64]) -> Status {
        match self.check_set(t, vrs, values) {
            Ok(()) => {
                self.apply(t, vrs, values);
                Status::Ok
            }
            Err(s) => s,
        }
    }

    /// fmi2SetReal / fmi3SetFloat64: all values are checked before any is
    /// applied.
    #[inline(always)]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_values(VarType::Real, vrs, values)
    }

    /// fmi*SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Status {
        let values: Vec<f64> = values.iter().map(|&b| b as u8 as f64).collect();
        self.set_values(VarType::Boolean, vrs, &values)
    }

    /// A value reference of a type the model has no variable of.
    fn no_such_variable(&mut self, type_name: &str, vr: u32) -> Status {
        let what = self.other_variable(lookup(M::table(), vr));
        self.error(format!(
            "unknown {type_name} value reference {vr} (the FMU has no {type_name} variables){what}"
        ))
    }

    /// Set of a type without variables (Integer, String, Int32, Binary, ...).
    pub fn set_none(&mut self, type_name: &str, vrs: &[u32]) -> Status {
        if let Err(s) = self.require(Op::Set) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(&vr) => self.no_such_variable(type_name, vr),
        }
    }

    /// Get of a type without variables.
    pub fn get_none(&mut self, type_name: &str, vrs: &[u32]) -> Status {
        if let Err(s) = self.require(Op::Get) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(&vr) => self.no_such_variable(type_name, vr),
        }
    }

    /// Checks Get of `vrs` (type `t`) in the current state, and makes the
    /// simulator if the outputs need one.
    fn prepare_get(&mut self, t: VarType, vrs: &[u32]) -> Result<(), Status> {
        self.check_all(t, vrs)?;
        if self.model.state == State::INTERMEDIATE_UPDATE_MODE {
            for v in Self::checked(vrs) {
                self.intermediate_allowed(v, false)?;
            }
        }
        let needs_sim = Self::checked(vrs).any(|v| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        });
        // Before initialization ends (and in a Terminated reached by an
        // error before it), outputs come from a simulator built on demand.
        let on_demand = State::INSTANTIATED
            .or(State::INITIALIZATION_MODE)
            .or(State::TERMINATED);
        if needs_sim && on_demand.contains(self.model.state) {
            self.ensure_simulator()?;
        }
        if needs_sim && self.model.sim.is_none() {
            return Err(self.error("no simulation is running (it never started)"));
        }
        Ok(())
    }

    /// fmi2GetReal / fmi3GetFloat64. On an error, `out` holds no valid
    /// values (the common case may have written some before the general
    /// path refused a value reference).
    #[inline(always)]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        // The commonest Get: with a simulator running, in a state that
        // allows Get outside an intermediate update, outputs that follow from
        // the state alone. Each value is read at its slot's number among
        // those outputs, without a test of the slot's kind: any other slot
        // reads NaN there (Model::output_at), and a value that is not finite
        // sends the whole Get to the general path, which reads what is there
        // or names the problem.
        if let Some(sim) = &self.model.sim {
            if self.fast.get.holds(self.model.state) {
                let o = M::outputs(sim, true);
                // The slots' table held in registers through the loop.
                let slots = self.slots.table();
                let mut finite = 0.0;
                for (value, &vr) in out.iter_mut().zip(vrs) {
                    *value = M::output_at(&o, Slots::<M>::state_output_number(slots, vr));
                    finite += *value * 0.0;
                }
                if finite == 0.0 {
                    return Status::Ok;
                }
                let reads = self.slots.reads(vrs);
                return self.get_real_of(vrs, out, reads);
            }
        }
        self.get_real_of(vrs, out, Reads::UNKNOWN)
    }

    /// [`Instance::get_real`] of anything but outputs alone, checked unless
    /// `reads` (of the slots) found every value reference a Real one's in a
    /// state that allows reading them all.
    #[inline(never)]
    fn get_real_of(&mut self, vrs: &[u32], out: &mut [f64], reads: Reads) -> Status {
        let state_only = if reads.all_real() {
            reads.from_state()
        } else {
            if let Err(s) = self.prepare_get_real(vrs) {
                return s;
            }
            false
        };
        if self.read_real(vrs, out, state_only) {
            Status::Ok
        } else {
            self.non_finite_value(vrs, out)
        }
    }

    /// Every check of a Get of Reals, for all but the common case.
    fn prepare_get_real(&mut self, vrs: &[u32]) -> Result<(), Status> {
        self.require(Op::Get)?;
        self.prepare_get(VarType::Real, vrs)
    }

    /// Reads the Real variables of `vrs` (checked by the caller) into `out`;
    /// whether every value is finite. `state_only`: every output among them
    /// follows from the state alone.
    #[inline(always)]
    fn read_real(&self, vrs: &[u32], out: &mut [f64], state_only: bool) -> bool {
        let m = &self.model;
        let sim = m.sim.as_ref();
        // Never a non-finite value with Ok: Σ x·0 is 0 for finite values and
        // NaN otherwise (a few instructions over what is returned, nothing
        // recomputed; as in get_real).
        let mut finite = 0.0;
        // Worked out on the first output read, for all.
        let mut outputs = None;
        for (out, &vr) in out.iter_mut().zip(vrs) {
            *out = match self.slots.place(vr) {
                Place::Output { index, .. } => match sim {
                    Some(s) => M::output_at(
                        outputs.get_or_insert_with(|| M::outputs(s, state_only)),
                        index,
                    ),
                    None => f64::NAN,
                },
                Place::Input(i) => M::input_at(&m.inputs, i),
                Place::Time => sim.map_or(m.start_time, M::time),
                Place::Parameter(p) => {
                    M::parameter(&m.params, M::table()[p].field).unwrap_or(f64::NAN)
                }
                Place::Calculated(p) => sim
                    .and_then(|s| M::calculated(s, M::table()[p].field))
                    .unwrap_or(f64::NAN),
                Place::Other => unreachable!("the slots or prepare_get admit Real variables only"),
            };
            finite += *out * 0.0;
        }
        finite == 0.0
    }

    /// The error of [`Instance::get_real`] for a value that is not finite,
    /// naming its variable.
    #[cold]
    #[inline(never)]
    fn non_finite_value(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        let (v, x) = Self::checked(vrs)
            .zip(values)
            .find(|(_, x)| !x.is_finite())
            .expect("a value is not finite");
        let state = self.state_name();
        self.error(format!(
            "{} = {x} is not finite (state {state}, t = {} s); no value is valid",
            v.name,
            self.time()
        ))
    }

    /// fmi*GetBoolean (Boolean variables are parameters).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> Status {
        if let Err(s) = self.require(Op::Get) {
            return s;
        }
        if let Err(s) = self.prepare_get(VarType::Boolean, vrs) {
            return s;
        }
        for (slot, v) in out.iter_mut().zip(Self::checked(vrs)) {
            let x = M::parameter(&self.model.params, v.field).unwrap_or(0.0);
            *slot = x != 0.0;
        }
        Status::Ok
    }

    /// fmi2SetRealInputDerivatives: order 1 only, inputs only.
    #[inline(always)]
    pub fn set_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        // The common case in one pass, into a copy of the rates that replaces
        // them only if every value passes (else the general path names it).
        if self.fast.rates.holds(self.model.state) {
            let mut rates = self.model.rates;
            // Σ x·0 is 0 for finite values and NaN otherwise: two
            // instructions per value instead of a test of the bits.
            let mut finite = 0.0;
            let inputs_of_order_1 =
                vrs.iter()
                    .zip(orders)
                    .zip(values)
                    .all(|((&vr, &order), &x)| match self.slots.input(vr) {
                        Some(i) if order == 1 => {
                            *M::input_at_mut(&mut rates, i) = x;
                            finite += x * 0.0;
                            true
                        }
                        _ => false,
                    });
            if inputs_of_order_1 && finite == 0.0 {
                self.model.rates = rates;
                return Status::Ok;
            }
        }
        self.set_input_derivatives_checked(vrs, orders, values)
    }

    /// [`Instance::set_input_derivatives`] but for the common case: every
    /// check, and its message.
    #[inline(never)]
    fn set_input_derivatives_checked(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        if let Err(s) = self.require(Op::SetInputDerivatives) {
            return s;
        }
        // Every value is checked before any is applied.
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let v = match self.find(VarType::Real, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Input {
                return self.error(format!(
                    "{} is {} and not an input",
                    v.name,
                    v.causality.words()
                ));
            }
            if order != 1 {
                return self.error(format!(
                    "derivative order {order} of {} is not supported (only order 1)",
                    v.name
                ));
            }
            if !x.is_finite() {
                return self.error(format!("derivative of {} = {x} is not finite", v.name));
            }
        }
        for (v, &x) in Self::checked(vrs).zip(values) {
            M::set_input(&mut self.model.rates, v.field, x);
        }
        Status::Ok
    }

    /// fmi*Get(Real)OutputDerivatives: maxOutputDerivativeOrder is 0.
    pub fn get_output_derivatives(&mut self, vrs: &[u32]) -> Status {
        if let Err(s) = self.require(Op::GetOutputDerivatives) {
            return s;
        }
        if vrs.is_empty() {
            return Status::Ok;
        }
        self.error(
            "output derivatives are not provided (maxOutputDerivativeOrder = 0); \
             read the exact velocity, acceleration and force-derivative outputs instead",
        )
    }

    // ----- stepping ------------------------------------------------------

    /// The checks of fmi*DoStep before anything is simulated: the state, the
    /// communication point, h, the stop time, the number of internal steps,
    /// and that input ramps stay inside their ranges.
    pub fn check_step(&mut self, current: f64, h: f64) -> Result<(), Status> {
        if !self.fast.step.holds(self.model.state) {
            return Err(self.illegal());
        }
        let now = match &self.model.sim {
            Some(sim) => M::time(sim),
            None => return Err(self.error("no simulation is running")),
        };
        if !current.is_finite() || !same_time(current, now) {
            return Err(self.error(format!(
                "currentCommunicationPoint = {current} differs from the current time {now}"
            )));
        }
        // Two comparisons and a multiplication: h·0 is 0 for finite h only
        // (`h.is_finite()`, or `h < ∞`, compiled to a dozen or more integer
        // instructions here).
        if !(h > 0.0 && h * 0.0 == 0.0) {
            return Err(self.error(format!(
                "communicationStepSize = {h} must be positive and finite"
            )));
        }
        let end = now + h;
        if let Some(stop) = self.model.stop_time {
            if end > stop + time_tolerance(stop) {
                return Err(self.error(format!(
                    "the step from {now} by {h} to {end} would pass the stop time {stop}"
                )));
            }
        }
        let dt = M::internal_step(&self.model.params);
        // ⌈h/dt⌉ > MAX ⟺ h/dt > MAX (MAX is a whole number).
        if h / dt > MAX_INTERNAL_STEPS_PER_DO_STEP {
            let internal_steps = (h / dt).ceil();
            return Err(self.error(format!(
                "communicationStepSize = {h} s would take {internal_steps:e} internal steps of {dt} s \
                 (at most {MAX_INTERNAL_STEPS_PER_DO_STEP:e} per {}): use shorter communication steps",
                self.func
            )));
        }
        // The ramp must stay inside each input's range (no rates, no ramp:
        // the usual doStep without input derivatives skips the loop).
        if Self::all_zero(&self.model.rates) {
            return Ok(());
        }
        // Every input at once, without a branch per input (a rate of zero
        // leaves its input where it is); the message finds the first.
        if self
            .slots
            .ramps_inside(&self.model.inputs, &self.model.rates, h)
        {
            return Ok(());
        }
        Err(self.ramp_outside(h, end))
    }

    /// Whether every input of `rates` is zero: one pass without a branch
    /// per input, inlined (the derived `==` was a call and a loop).
    #[inline(always)]
    fn all_zero(rates: &M::Inputs) -> bool {
        let mut zero = true;
        for i in 0..M::INPUT_COUNT {
            zero &= M::input_at(rates, i) == 0.0;
        }
        zero
    }

    /// The error of [`Instance::check_step`] for the first input whose ramp
    /// leaves its range.
    #[cold]
    #[inline(never)]
    fn ramp_outside(&mut self, h: f64, end: f64) -> Status {
        for i in 0..M::INPUT_COUNT {
            let r = M::input_at(&self.model.rates, i);
            if r == 0.0 {
                continue;
            }
            let u_end = M::input_at(&self.model.inputs, i) + r * h;
            if !self.slots.input_accepts(i, u_end) {
                let v = self.slots.input_variable(i);
                return self.error(format!(
                    "the input derivative {r} would ramp {} to {u_end} at t = {end}, outside its range {}",
                    v.name,
                    v.range_text()
                ));
            }
        }
        unreachable!("Slots::ramps_inside found a ramp outside its range")
    }

    /// Advances the running simulator by `h` from the held inputs (ramping
    /// at their rates), without checks; the inputs afterwards are the ramps'
    /// end values and the rates are zero. A step that diverged and is to be
    /// undone (`undo`) leaves the instance as it was: its simulator alone
    /// is taken back.
    #[inline]
    pub(crate) fn advance(&mut self, h: f64, undo: bool) -> Result<(), StepError> {
        let m = &mut self.model;
        let sim = m.sim.as_mut().expect("check_step found a simulator");
        let result = M::step(sim, &m.inputs, &m.rates, h);
        match &result {
            Ok(()) => {
                m.inputs = M::sim_inputs(sim);
                m.rates = M::zero_inputs();
                m.last_successful_time = M::time(sim);
                m.last_step_status = Status::Ok;
            }
            Err(StepError::Diverged { .. }) if undo => {}
            Err(_) => {
                m.inputs = M::sim_inputs(sim);
                m.rates = M::zero_inputs();
            }
        }
        result
    }

    /// fmi2DoStep / fmi3DoStep without intermediate updates.
    pub fn do_step(&mut self, current: f64, h: f64) -> Status {
        if let Err(s) = self.check_step(current, h) {
            return s;
        }
        let undo = self.mark_step();
        if undo {
            // An earlier step's, left by a step abandoned in an intermediate
            // update.
            self.undo = None;
        }
        let result = self.advance(h, undo);
        if result.is_ok() {
            // The common end, without finish_step's clearing of an undo this
            // step never kept (cleared above).
            if undo {
                if let Some(sim) = &mut self.model.sim {
                    sim.drop_mark();
                }
            }
            return Status::Ok;
        }
        self.finish_step(result, undo)
    }

    /// With the version's undo rule, marks the simulator's start of the step
    /// to take it back to on divergence; whether it did.
    #[inline]
    fn mark_step(&mut self) -> bool {
        match self.rules.on_divergence {
            OnDivergence::Undo => {
                if let Some(sim) = &mut self.model.sim {
                    sim.mark_step_start();
                }
                true
            }
            OnDivergence::KeepLastGood(_) => false,
        }
    }

    /// Takes the step back to its mark: the simulator, and what a step with
    /// intermediate updates changed besides; `false`, and nothing changes,
    /// if the simulator holds no mark.
    fn undo_step(&mut self) -> bool {
        let before = self.undo.take();
        let m = &mut self.model;
        let Some(sim) = &mut m.sim else {
            return false;
        };
        if !sim.undo_to_mark() {
            return false;
        }
        if let Some(before) = before {
            before.restore(m);
        }
        true
    }

    /// After a step's simulation: Ok, or the version's answer to divergence
    /// (`undo`: whether the simulator's start of the step was marked, for
    /// [`OnDivergence::Undo`]).
    pub(crate) fn finish_step(&mut self, result: Result<(), StepError>, undo: bool) -> Status {
        match result {
            Ok(()) => {
                if undo {
                    self.keep_step();
                }
                Status::Ok
            }
            Err(StepError::Diverged {
                time,
                last_good_time,
                what,
            }) => {
                let undone = undo && self.undo_step();
                let kept = if undone {
                    let m = &mut self.model;
                    m.last_step_status = Status::Discard;
                    format!(
                        "the step is undone: the FMU is back at t = {} s",
                        m.last_successful_time
                    )
                } else {
                    let m = &mut self.model;
                    m.last_successful_time = last_good_time;
                    m.last_step_status = Status::Discard;
                    m.wants_to_terminate = true;
                    if let OnDivergence::KeepLastGood(s) = self.rules.on_divergence {
                        m.state = s;
                    }
                    format!("the last good state, at t = {last_good_time} s, is kept")
                };
                self.log(
                    Status::Discard,
                    Category::StatusDiscard,
                    &format!(
                        "{}: the simulation diverged at t = {time} s ({what}); {kept}",
                        self.func
                    ),
                );
                Status::Discard
            }
            Err(StepError::Failed(e)) => {
                if undo {
                    self.keep_step();
                }
                self.error(e)
            }
        }
    }

    /// The step stays: what it would have been undone to goes, and the
    /// simulator forgets its mark.
    fn keep_step(&mut self) {
        self.undo = None;
        if let Some(sim) = &mut self.model.sim {
            sim.drop_mark();
        }
    }

    /// Checks a step and plans it in internal steps (for intermediate
    /// updates); with the version's undo rule, keeps the state to go back to.
    pub fn begin_step(&mut self, current: f64, h: f64) -> Result<StepPlan<M>, Status> {
        self.check_step(current, h)?;
        let dt = M::internal_step(&self.model.params);
        let undo = self.mark_step();
        self.undo = undo.then(|| Before::of(&self.model));
        Ok(StepPlan {
            start: self.time(),
            h,
            // As the simulator splits a step: equal internal steps <= dt.
            internal_steps: crate::model::stepping::substep_count(h, dt),
            undo,
            model: std::marker::PhantomData,
        })
    }

    /// One internal step of a planned step, ending at `end`: each input
    /// ramps from `from` (its value at the internal step's start) to the
    /// value the master set for `end` (FMI 3.0 intermediate update).
    pub fn advance_internal_step(&mut self, from: &M::Inputs, end: f64) -> Result<(), StepError> {
        let m = &mut self.model;
        let sim = m.sim.as_mut().expect("begin_step found a simulator");
        let dt = end - M::time(sim);
        let target = m.inputs;
        let mut rates = M::zero_inputs();
        for i in 0..M::INPUT_COUNT {
            *M::input_at_mut(&mut rates, i) = (M::input_at(&target, i) - M::input_at(from, i)) / dt;
        }
        let result = M::step(sim, from, &rates, dt);
        // The ramp ends at the master's values (up to rounding): hold them.
        M::set_sim_inputs(sim, &target);
        if result.is_ok() {
            m.last_successful_time = M::time(sim);
            m.last_step_status = Status::Ok;
        }
        result
    }

    /// Ends a planned step after [`Instance::advance_internal_step`]s.
    pub fn end_step(&mut self, result: Result<(), StepError>, plan: StepPlan<M>) -> Status {
        self.finish_step(result, plan.undo)
    }

    /// The inputs as the master set them.
    pub fn inputs(&self) -> M::Inputs {
        self.model.inputs
    }

    /// Enters Intermediate Update Mode for one callback.
    pub fn enter_intermediate(&mut self, access: IntermediateAccess) {
        self.model.state = State::INTERMEDIATE_UPDATE_MODE;
        self.access = Some(access);
    }

    /// Back to Step Mode after a callback; an error during the callback
    /// (which moved the instance to Terminated) ends the step with Error.
    pub fn leave_intermediate(&mut self) -> Result<(), Status> {
        self.access = None;
        if self.model.state == State::INTERMEDIATE_UPDATE_MODE {
            self.model.state = State::STEP_MODE;
            Ok(())
        } else {
            let state = self.state_name();
            Err(self.error(format!(
                "a call during the intermediate update failed; the step is abandoned (state {state})"
            )))
        }
    }

    /// Takes the master's intermediate-update callback out for a call (put
    /// it back with [`Instance::put_intermediate_update`]).
    pub fn take_intermediate_update(&mut self) -> Option<IntermediateUpdate> {
        self.intermediate_update.take()
    }

    pub fn put_intermediate_update(&mut self, cb: Option<IntermediateUpdate>) {
        if cb.is_some() {
            self.intermediate_update = cb;
        }
    }

    /// Whether the master passed an intermediate-update callback.
    pub fn has_intermediate_update(&self) -> bool {
        self.intermediate_update.is_some()
    }

    pub fn set_intermediate_update(&mut self, cb: Option<IntermediateUpdate>) {
        self.intermediate_update = cb;
    }

    /// Whether an input is among the variables the master sets during
    /// intermediate updates.
    pub fn sets_intermediate_inputs(&self) -> bool {
        self.cosim
            .intermediate_variables
            .iter()
            .any(|&vr| lookup(M::table(), vr).is_some_and(|v| v.causality == Causality::Input))
    }

    /// fmi2CancelStep: nothing runs asynchronously.
    pub fn cancel_step(&mut self) -> Status {
        if let Err(s) = self.require(Op::CancelStep) {
            return s;
        }
        self.error(
            "fmi2DoStep is synchronous and never returns fmi2Pending, so there is no step to cancel",
        )
    }

    fn cannot_answer(&self, kind: &str) -> Status {
        self.log(
            Status::Discard,
            Category::StatusDiscard,
            &format!(
                "{}: status kind {kind} cannot be given by this slave",
                self.func
            ),
        );
        Status::Discard
    }

    /// Answers an FMI 2.0 status query: `value` when `kind` is the one kind
    /// this function knows, otherwise "cannot answer" (fmi2Discard).
    pub fn answer_status<T: Copy>(
        &mut self,
        kind: i32,
        known: Option<(i32, T)>,
        out: &mut T,
    ) -> Status {
        if let Err(s) = self.require(Op::GetStatus) {
            return s;
        }
        match known {
            Some((k, value)) if k == kind => {
                *out = value;
                Status::Ok
            }
            _ => self.cannot_answer(&kind.to_string()),
        }
    }

    /// The status of the last step and whether the slave wants to terminate
    /// (FMI 2.0 status functions).
    pub fn last_step(&self) -> (Status, bool) {
        (self.model.last_step_status, self.model.wants_to_terminate)
    }

    /// A function for a capability the FMU does not have: the state must
    /// still be legal for `op` (if given), then Error with the reason.
    pub fn unsupported(&mut self, op: Option<Op>, why: impl Display) -> Status {
        if let Some(op) = op {
            if let Err(s) = self.require(op) {
                return s;
            }
        }
        self.error(why)
    }

    // ----- FMU states ----------------------------------------------------

    /// Checks that FMU states may be sized, serialized or de-serialized now.
    pub fn require_state_access(&mut self) -> Result<(), Status> {
        self.require(Op::SerializeFmuState)
    }

    /// A copy of the model part (fmi*GetFMUstate).
    pub fn save(&mut self) -> Result<ModelPart<M>, Status> {
        self.require(Op::GetFmuState)?;
        Ok(self.model.clone())
    }

    /// Restores a model part (fmi*SetFMUstate).
    pub fn restore(&mut self, part: &ModelPart<M>) -> Status {
        if let Err(s) = self.require(Op::SetFmuState) {
            return s;
        }
        if part.state == State::EVENT_MODE && !self.cosim.event_mode_used {
            return self.error(
                "the FMU state was taken in Event Mode, but this instance was instantiated with eventModeUsed = false",
            );
        }
        self.model = part.clone();
        let (state, t) = (self.state_name(), self.time());
        self.event(format!("FMU state restored: state {state}, t = {t} s"));
        Status::Ok
    }
}
