//! What is FMI 3.0-specific in the exported `fmi3*` functions
//! (`exports.rs`): the status type, the logger, instantiation, and
//! fmi3DoStep with its intermediate updates. The pointer handling both
//! versions share is [`crate::fmi::ffi`].
#![allow(clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::{c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use super::types::*;
use super::RULES;
use crate::fmi::ffi::{borrow, SendPtr};
use crate::fmi::variable::lookup;
use crate::fmi::FunctionName;
use crate::fmi::{
    escape_log_message, Category, Causality, CoSimulation, Instance, IntermediateAccess,
    IntermediateCall, IntermediateUpdate, Logger, Model, Status, StepError, StepPlan,
};

pub fn to_c(status: Status) -> fmi3Status {
    match status {
        Status::Ok => fmi3Status::fmi3OK,
        Status::Warning => fmi3Status::fmi3Warning,
        Status::Discard => fmi3Status::fmi3Discard,
        Status::Error => fmi3Status::fmi3Error,
        Status::Fatal => fmi3Status::fmi3Fatal,
    }
}

/// The fmi3 logger's type without the Option.
pub type LogMessageFn =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

/// A logger that forwards to the master's callback. FMI 3.0 messages are
/// plain text: only `#` is doubled (`#<vr>#` references a variable).
pub fn c_logger(callback: LogMessageFn, env: *mut c_void) -> Logger {
    let env = SendPtr(env);
    Box::new(move |status: Status, category: Category, message: &str| {
        let message = CString::new(escape_log_message(message, false)).unwrap_or_default();
        let category = CString::new(category.name()).unwrap_or_default();
        let env = &env;
        // SAFETY: the master's logger, called with NUL-terminated strings
        // that live for the duration of the call.
        unsafe { callback(env.0, to_c(status), category.as_ptr(), message.as_ptr()) }
    })
}

/// The logger from a possibly NULL callback.
pub fn logger(log_message: fmi3LogMessageCallback, env: *mut c_void) -> Option<Logger> {
    log_message.map(|f| c_logger(f, env))
}

/// Logs why an instantiation is refused (if there is a logger) and
/// returns NULL.
pub fn refuse(logger: &Option<Logger>, func: FunctionName, why: &str) -> fmi3Instance {
    if let Some(l) = logger {
        l(
            Status::Error,
            Category::StatusError,
            &format!("{func}: {why}"),
        );
    }
    ptr::null_mut()
}

/// The master's intermediate-update callback as a closure.
fn intermediate_update(
    f: unsafe extern "C" fn(
        fmi3InstanceEnvironment,
        fmi3Float64,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Float64,
    ),
    env: *mut c_void,
) -> IntermediateUpdate {
    let env = SendPtr(env);
    Box::new(move |call: &IntermediateCall| {
        // A byte, read as non-zero: the master writes a C bool into it.
        let mut requested: u8 = 0;
        let mut time = call.time;
        let env = &env;
        // SAFETY: the master's callback with valid out pointers.
        unsafe {
            f(
                env.0,
                call.time,
                call.access.set_requested,
                call.access.get_allowed,
                call.step_finished,
                call.can_return_early,
                &mut requested as *mut u8 as *mut fmi3Boolean,
                &mut time,
            )
        };
        (call.can_return_early && requested != 0).then_some(time)
    })
}

/// fmi3InstantiateCoSimulation: checks the arguments and makes an instance,
/// or logs why not and returns NULL.
pub unsafe fn instantiate_co_simulation<M: Model>(
    func: FunctionName,
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: bool,
    event_mode_used: bool,
    early_return_allowed: bool,
    required: *const fmi3ValueReference,
    n_required: usize,
    env: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let logger = logger(log_message, env);
        let name = if instance_name.is_null() {
            String::new()
        } else {
            CStr::from_ptr(instance_name).to_string_lossy().into_owned()
        };
        if name.trim().is_empty() {
            return refuse(&logger, func, "instanceName is NULL, empty or blank");
        }
        let expected = M::token();
        if token.is_null() {
            return refuse(
                &logger,
                func,
                &format!("instantiationToken is NULL (expected {expected})"),
            );
        }
        let got = CStr::from_ptr(token).to_string_lossy();
        if got != expected {
            return refuse(
                &logger,
                func,
                &format!(
                    "instantiationToken \"{got}\" does not match this binary's \"{expected}\""
                ),
            );
        }
        let required: Vec<u32> = if n_required == 0 {
            Vec::new()
        } else if required.is_null() {
            return refuse(
                &logger,
                func,
                &format!("requiredIntermediateVariables is NULL but nRequiredIntermediateVariables = {n_required}"),
            );
        } else {
            std::slice::from_raw_parts(required, n_required).to_vec()
        };
        for &vr in &required {
            match lookup(M::table(), vr) {
                Some(v) if matches!(v.causality, Causality::Input | Causality::Output) => {}
                Some(v) => {
                    return refuse(
                        &logger,
                        func,
                        &format!(
                            "requiredIntermediateVariables: {} (value reference {vr}) is {} \
                             and has no intermediateUpdate; only inputs and outputs have",
                            v.name,
                            v.causality.words()
                        ),
                    )
                }
                None => {
                    return refuse(
                        &logger,
                        func,
                        &format!("requiredIntermediateVariables: unknown value reference {vr}"),
                    )
                }
            }
        }
        if !required.is_empty() && update.is_none() {
            return refuse(
                &logger,
                func,
                "requiredIntermediateVariables are given but the intermediateUpdate callback is NULL",
            );
        }
        let mut inst = Instance::<M>::new(&name, logger, logging_on, &RULES);
        inst.set_cosimulation(CoSimulation {
            event_mode_used,
            early_return_allowed,
            intermediate_variables: required,
        });
        inst.set_intermediate_update(update.map(|f| intermediate_update(f, env)));
        inst.log_event(&format!("instantiated \"{name}\""));
        Box::into_raw(Box::new(inst)) as fmi3Instance
    }));
    result.unwrap_or(ptr::null_mut())
}

/// The out-arguments of fmi3DoStep (passed by value: four pointers, kept
/// in registers on the common path).
#[derive(Clone, Copy)]
pub struct StepResults {
    pub event_handling_needed: *mut fmi3Boolean,
    pub terminate_simulation: *mut fmi3Boolean,
    pub early_return: *mut fmi3Boolean,
    pub last_successful_time: *mut fmi3Float64,
}

/// fmi3DoStep. With an intermediate-update callback, the step is taken one
/// internal step at a time with the master called around each (see the
/// module documentation); the callbacks re-enter the FMU through the C ABI,
/// so no reference to the instance is alive while one runs.
#[inline(always)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    func: FunctionName,
    current: f64,
    h: f64,
    out: StepResults,
) -> fmi3Status {
    // Without a callback the whole step is this one call (each call into
    // the instance costs its own checks and moves).
    let whole = borrow::<M, _>(c, func, |inst| {
        // Whether any is NULL, as the least address (the four tests
        // written with || compiled to sixteen vector instructions).
        let least = (out.event_handling_needed as usize)
            .min(out.terminate_simulation as usize)
            .min(out.early_return as usize)
            .min(out.last_successful_time as usize);
        if least == 0 {
            return Err(null_step_result(inst, out));
        }
        if inst.has_intermediate_update() {
            return Ok(None);
        }
        let status = inst.do_step(current, h);
        Ok(Some(results(out, inst, status, false)))
    });
    let status = match whole {
        Ok(Some(status)) => status,
        Ok(None) => step_with_updates::<M>(c, func, current, h, out).unwrap_or_else(|s| s),
        Err(s) => s,
    };
    to_c(status)
}

/// The out-arguments once the step has ended (the callback back with the
/// instance, whatever happened).
unsafe fn results<M: Model>(
    out: StepResults,
    inst: &mut Instance<M>,
    status: Status,
    early_return: bool,
) -> Status {
    *out.event_handling_needed = false;
    *out.terminate_simulation = false;
    *out.early_return = early_return;
    *out.last_successful_time = inst.time();
    status
}

/// fmi3DoStep with the master's intermediate-update callback.
#[inline(never)]
unsafe fn step_with_updates<M: Model>(
    c: fmi3Instance,
    func: FunctionName,
    current: f64,
    h: f64,
    out: StepResults,
) -> Result<Status, Status> {
    let (plan, mut cb, early_allowed, sets_inputs) = borrow::<M, _>(c, func, |inst| {
        let plan = inst.begin_step(current, h)?;
        let Some(callback) = inst.take_intermediate_update() else {
            return Err(inst.error("the intermediate-update callback went missing".to_string()));
        };
        let early = inst.cosimulation().early_return_allowed;
        Ok((plan, callback, early, inst.sets_intermediate_inputs()))
    })?;
    let finish = |status: Status, early_return: bool, cb: IntermediateUpdate| {
        borrow::<M, _>(c, func, |inst| {
            inst.put_intermediate_update(Some(cb));
            Ok(results(out, inst, status, early_return))
        })
    };
    let outcome = internal_steps::<M>(c, func, &plan, &mut cb, early_allowed, sets_inputs);
    let ended = outcome.and_then(|(result, early)| {
        Ok((
            borrow::<M, _>(c, func, |i| Ok(i.end_step(result, plan)))?,
            early,
        ))
    });
    match ended {
        Ok((status, early)) => finish(status, early && status == Status::Ok, cb),
        Err(s) => {
            // The callback stays with the instance whatever happened.
            let _ = finish(s, false, cb);
            Err(s)
        }
    }
}

/// The error for fmi3DoStep's first NULL out-argument.
#[cold]
fn null_step_result<M: Model>(inst: &mut Instance<M>, out: StepResults) -> Status {
    let named = [
        (
            out.event_handling_needed as *const u8,
            "eventHandlingNeeded",
        ),
        (out.terminate_simulation as *const u8, "terminateSimulation"),
        (out.early_return as *const u8, "earlyReturn"),
        (out.last_successful_time as *const u8, "lastSuccessfulTime"),
    ];
    let name = named
        .iter()
        .find(|(p, _)| p.is_null())
        .map_or("(none)", |(_, name)| name);
    inst.error(format!("argument {name} is NULL"))
}

/// The internal steps of a planned step with intermediate updates: the
/// simulation's result and whether the master asked to return early.
unsafe fn internal_steps<M: Model>(
    c: fmi3Instance,
    func: FunctionName,
    plan: &StepPlan<M>,
    cb: &mut IntermediateUpdate,
    early_allowed: bool,
    sets_inputs: bool,
) -> Result<(Result<(), StepError>, bool), Status> {
    for k in 0..plan.internal_steps {
        let end = plan.end_of(k);
        let from = borrow::<M, _>(c, func, |inst| Ok(inst.inputs()))?;
        if sets_inputs {
            // The inputs at the internal step's end, to ramp to.
            let access = IntermediateAccess {
                set_requested: true,
                get_allowed: false,
            };
            let call = IntermediateCall {
                time: end,
                access,
                step_finished: false,
                can_return_early: false,
            };
            update::<M>(c, func, cb, access, &call)?;
        }
        let result = borrow::<M, _>(c, func, |inst| Ok(inst.advance_internal_step(&from, end)))?;
        if result.is_err() {
            return Ok((result, false));
        }
        let access = IntermediateAccess {
            set_requested: false,
            get_allowed: true,
        };
        let last = k + 1 == plan.internal_steps;
        let call = IntermediateCall {
            time: end,
            access,
            step_finished: true,
            can_return_early: early_allowed && !last,
        };
        if update::<M>(c, func, cb, access, &call)?.is_some() {
            return Ok((Ok(()), true));
        }
    }
    Ok((Ok(()), false))
}

/// One intermediate update: Intermediate Update Mode around the master's
/// callback, then back to Step Mode (or Error if a call inside failed).
unsafe fn update<M: Model>(
    c: fmi3Instance,
    func: FunctionName,
    cb: &mut IntermediateUpdate,
    access: IntermediateAccess,
    call: &IntermediateCall,
) -> Result<Option<f64>, Status> {
    borrow::<M, _>(c, func, |inst| {
        inst.enter_intermediate(access);
        Ok(())
    })?;
    // No reference to the instance is alive here: the master's calls
    // during the update borrow it themselves.
    let early = cb(call);
    borrow::<M, _>(c, func, |inst| inst.leave_intermediate())?;
    Ok(early)
}
