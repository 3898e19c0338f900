//! One FMU instance in plain Rust: the FMI 2.0 CS state machine and the rules
//! of the standard, with no raw pointers. The `extern "C"` layer (`abi.rs`)
//! turns C arguments into slices and calls these methods.

use std::fmt::Display;

use crate::model::{InputRates, Inputs, Parameters, SimError, Simulator};
use crate::variables::{self, Causality, Field, VarType, Variable};

use super::LOG_CATEGORIES;

/// Result of a call, as in `fmi2Status` (Pending is never produced).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// A log category (the order of [`LOG_CATEGORIES`]). `All` is no message
/// category: switching it in fmi2SetDebugLogging switches every category.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
    All = 5,
}

impl Category {
    pub fn name(self) -> &'static str {
        LOG_CATEGORIES[self as usize].0
    }
}

/// The FMI 2.0 co-simulation states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MachineState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl MachineState {
    pub fn name(self) -> &'static str {
        match self {
            MachineState::Instantiated => "instantiated",
            MachineState::InitializationMode => "initializationMode",
            MachineState::StepComplete => "stepComplete",
            MachineState::StepFailed => "stepFailed",
            MachineState::StepCanceled => "stepCanceled",
            MachineState::Terminated => "terminated",
            MachineState::Error => "error",
            MachineState::Fatal => "fatal",
        }
    }

    pub(crate) fn code(self) -> u8 {
        self as u8
    }

    pub(crate) fn from_code(code: u8) -> Option<MachineState> {
        use MachineState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
        ]
        .get(code as usize)
        .copied()
    }
}

/// Receives (status, category, message) of every enabled log message.
pub type Logger = Box<dyn Fn(Status, Category, &str) + Send>;

/// Everything an FMU state holds: the model part of an instance.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelPart {
    pub(crate) state: MachineState,
    pub(crate) params: Parameters,
    /// Inputs as the master set them (after a step: the ramp's end values).
    pub(crate) inputs: Inputs,
    /// Input derivatives for the next step.
    pub(crate) rates: InputRates,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) last_successful_time: f64,
    /// Set after a Discard: the slave cannot go on from here.
    pub(crate) wants_to_terminate: bool,
    /// Status of the last fmi2DoStep (for fmi2GetStatus(fmi2DoStepStatus)).
    pub(crate) last_step_status: Status,
    /// The simulator: from fmi2ExitInitializationMode on (and, in
    /// initializationMode, built on demand for Get and dropped on Set).
    pub(crate) sim: Option<Simulator>,
}

impl ModelPart {
    fn fresh() -> ModelPart {
        ModelPart {
            state: MachineState::Instantiated,
            params: Parameters::default(),
            inputs: variables::default_inputs(),
            rates: InputRates::default(),
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            wants_to_terminate: false,
            last_step_status: Status::Ok,
            sim: None,
        }
    }
}

/// Times closer than this are the same communication point.
pub fn time_tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0) + 1e-12
}

fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= time_tolerance(a.abs().max(b.abs()))
}

fn causality_name(v: &Variable) -> &'static str {
    match v.causality {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculated parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Independent => "independent variable",
    }
}

fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Real",
        VarType::Boolean => "Boolean",
    }
}

fn range_text(v: &Variable) -> String {
    let lo = v.min.map_or("-inf".to_string(), |m| m.to_string());
    let hi = v.max.map_or("+inf".to_string(), |m| m.to_string());
    format!("[{lo}, {hi}]")
}

/// One instance of the FMU.
pub struct Instance {
    name: String,
    logger: Option<Logger>,
    enabled: [bool; LOG_CATEGORIES.len()],
    pub(crate) model: ModelPart,
}

impl Instance {
    /// A new instance in the instantiated state with default parameters and
    /// inputs. `logging_on` switches the debug categories (logEvents); the
    /// status categories (warning, discard, error, fatal) start enabled even
    /// when it is false, so a master that instantiates quietly still learns
    /// why a call failed. fmi2SetDebugLogging can switch any of them off.
    pub fn new(name: &str, logger: Option<Logger>, logging_on: bool) -> Instance {
        let mut enabled = [logging_on; LOG_CATEGORIES.len()];
        for c in [
            Category::StatusWarning,
            Category::StatusDiscard,
            Category::StatusError,
            Category::StatusFatal,
        ] {
            enabled[c as usize] = true;
        }
        Instance {
            name: name.to_string(),
            logger,
            enabled,
            model: ModelPart::fresh(),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn state(&self) -> MachineState {
        self.model.state
    }

    /// The running simulator (after initialization).
    pub fn simulator(&self) -> Option<&Simulator> {
        self.model.sim.as_ref()
    }

    /// Whether messages of `category` reach the logger.
    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled[category as usize]
    }

    /// Sends a message to the logger if its category is enabled.
    pub fn log(&self, status: Status, category: Category, message: &str) {
        if let Some(logger) = &self.logger {
            if self.is_enabled(category) {
                logger(status, category, message);
            }
        }
    }

    /// Logs `"<func>: <message>"` in logStatusError and returns Error.
    pub fn error(&self, func: &str, message: impl Display) -> Status {
        self.log(
            Status::Error,
            Category::StatusError,
            &format!("{func}: {message}"),
        );
        Status::Error
    }

    fn event(&self, message: impl Display) {
        self.log(Status::Ok, Category::Events, &message.to_string());
    }

    fn illegal(&self, func: &str) -> Status {
        self.error(
            func,
            format!("illegal call sequence (state {})", self.model.state.name()),
        )
    }

    /// Checks that the instance is in one of `allowed`; logs otherwise.
    fn require(&self, func: &str, allowed: &[MachineState]) -> Result<(), Status> {
        if allowed.contains(&self.model.state) {
            Ok(())
        } else {
            Err(self.illegal(func))
        }
    }

    /// Called by the C layer after it caught a panic in `func`.
    pub fn panicked(&mut self, func: &str, what: &str) -> Status {
        if self.model.state != MachineState::Fatal {
            self.model.state = MachineState::Error;
        }
        self.error(
            func,
            format!("internal error ({what}); the instance is now in the error state"),
        )
    }

    // ----- logging -------------------------------------------------------

    /// fmi2SetDebugLogging: `categories` empty = all.
    pub fn set_debug_logging(&mut self, logging_on: bool, categories: &[&str]) -> Status {
        const F: &str = "fmi2SetDebugLogging";
        if self.model.state == MachineState::Fatal {
            return self.illegal(F);
        }
        let mut indices = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => indices.push(i),
                None => {
                    let known: Vec<_> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return self.error(
                        F,
                        format!("unknown log category \"{c}\" (known: {})", known.join(", ")),
                    );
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

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        _tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.require(F, &[MachineState::Instantiated]) {
            return s;
        }
        if !start_time.is_finite() {
            return self.error(F, format!("startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !stop.is_finite() || stop < start_time {
                return self.error(
                    F,
                    format!(
                        "stopTime = {stop} must be finite and not before startTime = {start_time}"
                    ),
                );
            }
        }
        self.model.start_time = start_time;
        self.model.last_successful_time = start_time;
        self.model.stop_time = stop_time;
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2EnterInitializationMode";
        if let Err(s) = self.require(F, &[MachineState::Instantiated]) {
            return s;
        }
        self.model.state = MachineState::InitializationMode;
        self.model.sim = None;
        self.event("entered initialization mode");
        Status::Ok
    }

    fn build_simulator(&self) -> Result<Simulator, String> {
        Simulator::new(
            &self.model.params,
            &self.model.inputs,
            self.model.start_time,
        )
        .map_err(|e| match e {
            SimError::Parameter(p) => format!("invalid parameter {p}"),
            e => format!("cannot start the simulation: {e}"),
        })
    }

    /// In initializationMode: the simulator for Get (built on demand).
    fn ensure_simulator(&mut self, func: &str) -> Result<(), Status> {
        if self.model.sim.is_none() {
            match self.build_simulator() {
                Ok(sim) => self.model.sim = Some(sim),
                Err(e) => return Err(self.error(func, e)),
            }
        }
        Ok(())
    }

    /// fmi2ExitInitializationMode: starts the simulation. Invalid parameters
    /// are an error naming them; the instance stays in initializationMode.
    pub fn exit_initialization_mode(&mut self) -> Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.require(F, &[MachineState::InitializationMode]) {
            return s;
        }
        if let Err(s) = self.ensure_simulator(F) {
            return s;
        }
        let m = &mut self.model;
        m.state = MachineState::StepComplete;
        m.last_successful_time = m.start_time;
        m.wants_to_terminate = false;
        m.last_step_status = Status::Ok;
        let t = m.start_time;
        self.event(format!("initialized at t = {t} s"));
        Status::Ok
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        const F: &str = "fmi2Terminate";
        if let Err(s) = self.require(
            F,
            &[
                MachineState::StepComplete,
                MachineState::StepFailed,
                MachineState::StepCanceled,
                MachineState::Error,
            ],
        ) {
            return s;
        }
        self.model.state = MachineState::Terminated;
        self.event("terminated");
        Status::Ok
    }

    /// fmi2Reset: back to instantiated with default parameters and inputs
    /// (the log settings stay).
    pub fn reset(&mut self) -> Status {
        const F: &str = "fmi2Reset";
        if let Err(s) = self.require(
            F,
            &[
                MachineState::Instantiated,
                MachineState::InitializationMode,
                MachineState::StepComplete,
                MachineState::StepFailed,
                MachineState::StepCanceled,
                MachineState::Terminated,
                MachineState::Error,
            ],
        ) {
            return s;
        }
        self.model = ModelPart::fresh();
        self.event("reset");
        Status::Ok
    }

    // ----- variables -----------------------------------------------------

    fn lookup(&self, func: &str, t: VarType, vr: u32) -> Result<&'static Variable, Status> {
        variables::find(t, vr).ok_or_else(|| {
            self.error(
                func,
                format!("unknown {} value reference {vr}", type_name(t)),
            )
        })
    }

    /// Whether `v` may be set in the current state; error message otherwise.
    fn settable(&self, func: &str, v: &Variable) -> Result<(), Status> {
        use MachineState::*;
        match v.causality {
            Causality::Independent | Causality::CalculatedParameter | Causality::Output => {
                Err(self.error(
                    func,
                    format!(
                        "{} is {} {} and cannot be set",
                        v.name,
                        if v.causality == Causality::Output {
                            "an"
                        } else {
                            "the"
                        },
                        causality_name(v)
                    ),
                ))
            }
            Causality::Parameter => match self.model.state {
                Instantiated | InitializationMode => Ok(()),
                StepComplete => Err(self.error(
                    func,
                    format!(
                        "{} is a fixed parameter and cannot be changed after initialization",
                        v.name
                    ),
                )),
                _ => Err(self.illegal(func)),
            },
            Causality::Input => match self.model.state {
                Instantiated | InitializationMode | StepComplete => Ok(()),
                _ => Err(self.illegal(func)),
            },
        }
    }

    fn require_set_state(&self, func: &str) -> Result<(), Status> {
        self.require(
            func,
            &[
                MachineState::Instantiated,
                MachineState::InitializationMode,
                MachineState::StepComplete,
            ],
        )
    }

    fn require_get_state(&self, func: &str) -> Result<(), Status> {
        self.require(
            func,
            &[
                MachineState::InitializationMode,
                MachineState::StepComplete,
                MachineState::StepFailed,
                MachineState::Terminated,
            ],
        )
    }

    /// Applies checked values: parameters and inputs.
    fn apply(&mut self, checked: &[(&'static Variable, f64)]) {
        let mut inputs_changed = false;
        for (v, x) in checked {
            match v.causality {
                Causality::Parameter => {
                    variables::set_parameter(&mut self.model.params, v.field, *x);
                }
                Causality::Input => {
                    variables::set_input(&mut self.model.inputs, v.field, *x);
                    inputs_changed = true;
                }
                _ => unreachable!("settable() admits parameters and inputs only"),
            }
        }
        match self.model.state {
            // The on-demand simulator of initializationMode is stale now.
            MachineState::Instantiated | MachineState::InitializationMode => self.model.sim = None,
            _ => {
                if inputs_changed {
                    if let Some(sim) = &mut self.model.sim {
                        sim.set_inputs(&self.model.inputs);
                    }
                }
            }
        }
    }

    /// fmi2SetReal: all values are checked before any is applied.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        const F: &str = "fmi2SetReal";
        if let Err(s) = self.require_set_state(F) {
            return s;
        }
        let mut checked = Vec::with_capacity(vrs.len());
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = match self.lookup(F, VarType::Real, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(s) = self.settable(F, v) {
                return s;
            }
            if !x.is_finite() {
                return self.error(
                    F,
                    format!("{} = {x} is not finite; the value is not changed", v.name),
                );
            }
            if !v.in_range(x) {
                return self.error(
                    F,
                    format!(
                        "{} = {x} is outside its range {}; the value is not changed",
                        v.name,
                        range_text(v)
                    ),
                );
            }
            checked.push((v, x));
        }
        self.apply(&checked);
        Status::Ok
    }

    /// fmi2SetBoolean (`isometric` is the only Boolean; non-zero is true).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        const F: &str = "fmi2SetBoolean";
        if let Err(s) = self.require_set_state(F) {
            return s;
        }
        let mut checked = Vec::with_capacity(vrs.len());
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = match self.lookup(F, VarType::Boolean, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(s) = self.settable(F, v) {
                return s;
            }
            checked.push((v, if x != 0 { 1.0 } else { 0.0 }));
        }
        self.apply(&checked);
        Status::Ok
    }

    /// fmi2SetInteger / fmi2SetString: there are no such variables.
    pub fn set_none(&mut self, func: &str, type_name: &str, vrs: &[u32]) -> Status {
        if let Err(s) = self.require_set_state(func) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.error(
                func,
                format!("unknown {type_name} value reference {vr} (the FMU has no {type_name} variables)"),
            ),
        }
    }

    /// fmi2GetInteger / fmi2GetString: there are no such variables.
    pub fn get_none(&mut self, func: &str, type_name: &str, vrs: &[u32]) -> Status {
        if let Err(s) = self.require_get_state(func) {
            return s;
        }
        match vrs.first() {
            None => Status::Ok,
            Some(vr) => self.error(
                func,
                format!("unknown {type_name} value reference {vr} (the FMU has no {type_name} variables)"),
            ),
        }
    }

    /// fmi2GetReal: writes `out` only if every value reference is valid.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Status {
        const F: &str = "fmi2GetReal";
        if let Err(s) = self.require_get_state(F) {
            return s;
        }
        let mut vars = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            match self.lookup(F, VarType::Real, vr) {
                Ok(v) => vars.push(v),
                Err(s) => return s,
            }
        }
        let needs_sim = vars.iter().any(|v| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        });
        if needs_sim && self.model.state == MachineState::InitializationMode {
            if let Err(s) = self.ensure_simulator(F) {
                return s;
            }
        }
        let sim = self.model.sim.as_ref();
        if needs_sim && sim.is_none() {
            return self.error(F, "no simulation is running (it never started)");
        }
        let outputs = if vars.iter().any(|v| v.causality == Causality::Output) {
            sim.map(|s| s.outputs())
        } else {
            None
        };
        for (slot, v) in out.iter_mut().zip(&vars) {
            *slot = match v.causality {
                Causality::Independent => sim.map_or(self.model.start_time, |s| s.time()),
                Causality::Parameter => {
                    variables::parameter_value(&self.model.params, v.field).unwrap_or(f64::NAN)
                }
                Causality::CalculatedParameter => match (v.field, sim) {
                    (Field::EquilibriumLambda(i), Some(s)) => s.equilibrium_lambda()[i],
                    _ => f64::NAN,
                },
                Causality::Input => {
                    variables::input_value(&self.model.inputs, v.field).unwrap_or(f64::NAN)
                }
                Causality::Output => outputs
                    .as_ref()
                    .and_then(|o| variables::output_value(o, v.field))
                    .unwrap_or(f64::NAN),
            };
        }
        Status::Ok
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Status {
        const F: &str = "fmi2GetBoolean";
        if let Err(s) = self.require_get_state(F) {
            return s;
        }
        let mut vars = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            match self.lookup(F, VarType::Boolean, vr) {
                Ok(v) => vars.push(v),
                Err(s) => return s,
            }
        }
        for (slot, v) in out.iter_mut().zip(&vars) {
            let x = variables::parameter_value(&self.model.params, v.field).unwrap_or(0.0);
            *slot = (x != 0.0) as i32;
        }
        Status::Ok
    }

    /// fmi2SetRealInputDerivatives: order 1 only, inputs only.
    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        const F: &str = "fmi2SetRealInputDerivatives";
        if let Err(s) = self.require(
            F,
            &[MachineState::InitializationMode, MachineState::StepComplete],
        ) {
            return s;
        }
        let mut checked = Vec::with_capacity(vrs.len());
        for ((&vr, &order), &x) in vrs.iter().zip(orders).zip(values) {
            let v = match self.lookup(F, VarType::Real, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if v.causality != Causality::Input {
                return self.error(
                    F,
                    format!("{} is {} and not an input", v.name, causality_name(v)),
                );
            }
            if order != 1 {
                return self.error(
                    F,
                    format!(
                        "derivative order {order} of {} is not supported (only order 1)",
                        v.name
                    ),
                );
            }
            if !x.is_finite() {
                return self.error(F, format!("derivative of {} = {x} is not finite", v.name));
            }
            checked.push((v.field, x));
        }
        for (field, x) in checked {
            match field {
                Field::Lambda(i) => self.model.rates.lambda[i] = x,
                Field::ExternalForce(k) => self.model.rates.hand_force[k] = x,
                _ => unreachable!("inputs are λ and the external force"),
            }
        }
        Status::Ok
    }

    /// fmi2GetRealOutputDerivatives: maxOutputDerivativeOrder is 0.
    pub fn get_real_output_derivatives(&mut self, vrs: &[u32]) -> Status {
        const F: &str = "fmi2GetRealOutputDerivatives";
        if let Err(s) = self.require_get_state(F) {
            return s;
        }
        if vrs.is_empty() {
            return Status::Ok;
        }
        self.error(
            F,
            "output derivatives are not provided (maxOutputDerivativeOrder = 0); \
             read the exact velocity, acceleration and force-derivative outputs instead",
        )
    }

    // ----- stepping ------------------------------------------------------

    /// fmi2DoStep.
    pub fn do_step(&mut self, current: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.require(F, &[MachineState::StepComplete]) {
            return s;
        }
        let now = match &self.model.sim {
            Some(sim) => sim.time(),
            None => return self.error(F, "no simulation is running"),
        };
        if !current.is_finite() || !same_time(current, now) {
            return self.error(
                F,
                format!(
                    "currentCommunicationPoint = {current} differs from the current time {now}"
                ),
            );
        }
        if !(h > 0.0 && h.is_finite()) {
            return self.error(
                F,
                format!("communicationStepSize = {h} must be positive and finite"),
            );
        }
        let end = now + h;
        if let Some(stop) = self.model.stop_time {
            if end > stop + time_tolerance(stop) {
                return self.error(
                    F,
                    format!("the step from {now} by {h} to {end} would pass the stop time {stop}"),
                );
            }
        }
        let dt = self.model.params.integration_step;
        let internal_steps = (h / dt).ceil();
        if internal_steps > super::MAX_INTERNAL_STEPS_PER_DO_STEP {
            return self.error(
                F,
                format!(
                    "communicationStepSize = {h} s would take {internal_steps:e} internal steps of {dt} s \
                     (at most {:e} per fmi2DoStep): use shorter communication steps",
                    super::MAX_INTERNAL_STEPS_PER_DO_STEP
                ),
            );
        }
        // The ramp must stay inside each input's range.
        for v in variables::table()
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            let (u, r) = match v.field {
                Field::Lambda(i) => (self.model.inputs.lambda[i], self.model.rates.lambda[i]),
                Field::ExternalForce(k) => (
                    self.model.inputs.hand_force[k],
                    self.model.rates.hand_force[k],
                ),
                _ => continue,
            };
            let u_end = u + r * h;
            if r != 0.0 && !v.in_range(u_end) {
                return self.error(
                    F,
                    format!(
                        "the input derivative {r} would ramp {} to {u_end} at t = {end}, outside its range {}",
                        v.name,
                        range_text(v)
                    ),
                );
            }
        }
        let m = &mut self.model;
        let sim = m.sim.as_mut().expect("checked above");
        sim.set_inputs(&m.inputs);
        sim.set_input_rates(&m.rates);
        let result = sim.advance(h);
        m.inputs = *sim.inputs();
        m.rates = InputRates::default();
        match result {
            Ok(()) => {
                m.last_successful_time = sim.time();
                m.last_step_status = Status::Ok;
                Status::Ok
            }
            Err(SimError::Diverged {
                time,
                last_good_time,
                what,
            }) => {
                m.last_successful_time = last_good_time;
                m.last_step_status = Status::Discard;
                m.wants_to_terminate = true;
                m.state = MachineState::StepFailed;
                self.log(
                    Status::Discard,
                    Category::StatusDiscard,
                    &format!(
                        "{F}: the simulation diverged at t = {time} s ({what}); \
                         the last good state, at t = {last_good_time} s, is kept"
                    ),
                );
                Status::Discard
            }
            Err(e) => self.error(F, e),
        }
    }

    /// fmi2CancelStep: nothing runs asynchronously.
    pub fn cancel_step(&mut self) -> Status {
        const F: &str = "fmi2CancelStep";
        if let Err(s) = self.require(F, &[MachineState::StepComplete]) {
            return s;
        }
        self.error(
            F,
            "fmi2DoStep is synchronous and never returns fmi2Pending, so there is no step to cancel",
        )
    }

    fn require_status_state(&self, func: &str) -> Result<(), Status> {
        self.require(
            func,
            &[
                MachineState::StepComplete,
                MachineState::StepFailed,
                MachineState::StepCanceled,
                MachineState::Terminated,
            ],
        )
    }

    fn cannot_answer(&self, func: &str, kind: &str) -> Status {
        self.log(
            Status::Discard,
            Category::StatusDiscard,
            &format!("{func}: status kind {kind} cannot be given by this slave"),
        );
        Status::Discard
    }

    /// Answers a status query: `value` when `kind` is the one kind this
    /// function knows, otherwise "cannot answer" (fmi2Discard).
    fn answer_status<T: Copy>(
        &self,
        func: &str,
        kind: i32,
        known: Option<(i32, T)>,
        out: &mut T,
    ) -> Status {
        if let Err(s) = self.require_status_state(func) {
            return s;
        }
        match known {
            Some((k, value)) if k == kind => {
                *out = value;
                Status::Ok
            }
            _ => self.cannot_answer(func, &kind.to_string()),
        }
    }

    /// fmi2GetStatus: only fmi2DoStepStatus (the status of the last step).
    pub fn get_status(&mut self, kind: i32, out: &mut Status) -> Status {
        let known = Some((super::types::fmi2DoStepStatus, self.model.last_step_status));
        self.answer_status("fmi2GetStatus", kind, known, out)
    }

    /// fmi2GetRealStatus: only fmi2LastSuccessfulTime.
    pub fn get_real_status(&mut self, kind: i32, out: &mut f64) -> Status {
        let known = Some((
            super::types::fmi2LastSuccessfulTime,
            self.model.last_successful_time,
        ));
        self.answer_status("fmi2GetRealStatus", kind, known, out)
    }

    /// fmi2GetIntegerStatus: no integer status exists.
    pub fn get_integer_status(&mut self, kind: i32) -> Status {
        self.answer_status::<i32>("fmi2GetIntegerStatus", kind, None, &mut 0)
    }

    /// fmi2GetBooleanStatus: only fmi2Terminated.
    pub fn get_boolean_status(&mut self, kind: i32, out: &mut bool) -> Status {
        let known = Some((super::types::fmi2Terminated, self.model.wants_to_terminate));
        self.answer_status("fmi2GetBooleanStatus", kind, known, out)
    }

    /// fmi2GetStringStatus: fmi2PendingStatus never applies (no async step).
    pub fn get_string_status(&mut self, kind: i32) -> Status {
        self.answer_status::<i32>("fmi2GetStringStatus", kind, None, &mut 0)
    }

    /// fmi2GetDirectionalDerivative: not provided.
    pub fn get_directional_derivative(&mut self) -> Status {
        self.error(
            "fmi2GetDirectionalDerivative",
            "directional derivatives are not provided (providesDirectionalDerivative = false)",
        )
    }

    // ----- FMU states ----------------------------------------------------

    pub(crate) fn require_state_access(&self, func: &str) -> Result<(), Status> {
        self.require(
            func,
            &[
                MachineState::Instantiated,
                MachineState::InitializationMode,
                MachineState::StepComplete,
                MachineState::StepFailed,
                MachineState::StepCanceled,
                MachineState::Terminated,
            ],
        )
    }

    /// A copy of the model part (fmi2GetFMUstate).
    pub fn save(&self, func: &str) -> Result<ModelPart, Status> {
        self.require_state_access(func)?;
        Ok(self.model.clone())
    }

    /// Restores a model part (fmi2SetFMUstate); allowed also in the error state.
    pub fn restore(&mut self, func: &str, part: &ModelPart) -> Status {
        if self.model.state != MachineState::Error {
            if let Err(s) = self.require_state_access(func) {
                return s;
            }
        }
        self.model = part.clone();
        let (state, t) = (
            self.model.state,
            self.model
                .sim
                .as_ref()
                .map_or(self.model.start_time, |s| s.time()),
        );
        self.event(format!(
            "FMU state restored: state {}, t = {t} s",
            state.name()
        ));
        Status::Ok
    }

    /// Logs an event message (for the C layer).
    pub fn log_event(&self, message: &str) {
        self.event(message);
    }
}
