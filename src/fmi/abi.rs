//! The 34 exported `fmi2*` functions: thin wrappers that check pointers, turn
//! C arrays into slices, call [`Instance`] and catch every panic.
//!
//! # Safety
//!
//! These functions are called by an FMI master under the FMI 2.0 contract:
//! `c` is NULL or a pointer returned by [`fmi2Instantiate`] and not yet
//! freed, array arguments point to at least `n` elements (NULL with n > 0 is
//! detected and refused), strings are NUL-terminated, FMU state pointers come
//! from this FMU, and one instance is not used by two threads at once.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use super::instance::{Category, Instance, Logger, Status};
use super::state::{decode_state, encode_state, SavedState, SAVED_STATE_TAG};
use super::types::*;

fn to_c(status: Status) -> fmi2Status {
    match status {
        Status::Ok => fmi2Status::fmi2OK,
        Status::Warning => fmi2Status::fmi2Warning,
        Status::Discard => fmi2Status::fmi2Discard,
        Status::Error => fmi2Status::fmi2Error,
        Status::Fatal => fmi2Status::fmi2Fatal,
    }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

/// A raw pointer that may move to another thread with its instance.
struct SendPtr(*mut c_void);
// SAFETY: componentEnvironment is an opaque value owned by the master, only
// passed back to the master's logger; FMI allows an instance (and so its
// environment) to be used from any thread, one at a time.
unsafe impl Send for SendPtr {}

/// A logger that forwards to the master's callback, escaping `%` and `#`.
fn c_logger(
    callback: unsafe extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        ...
    ),
    env: *mut c_void,
    name: &str,
) -> Logger {
    let env = SendPtr(env);
    let name = CString::new(name.replace('\0', "")).unwrap_or_default();
    Box::new(move |status: Status, category: Category, message: &str| {
        let message = CString::new(super::escape_log_message(message)).unwrap_or_default();
        let category = CString::new(category.name()).unwrap_or_default();
        let env = &env;
        // SAFETY: the master's logger, called with NUL-terminated strings
        // that live for the duration of the call.
        unsafe {
            callback(
                env.0,
                name.as_ptr(),
                to_c(status),
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    })
}

/// Runs `f` on the instance behind `c`, catching panics.
unsafe fn with_instance(
    c: fmi2Component,
    func: &'static str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::fmi2Error;
    }
    let inst = &mut *(c as *mut Instance);
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(status) => to_c(status),
        Err(payload) => {
            let what = panic_text(payload.as_ref());
            // The logger is the master's code: never let a second panic out.
            let _ = catch_unwind(AssertUnwindSafe(|| inst.panicked(func, &what)));
            fmi2Status::fmi2Error
        }
    }
}

/// A slice from a C array, or an error naming the argument.
unsafe fn slice<'a, T>(
    inst: &Instance,
    func: &str,
    arg: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(inst.error(func, format!("argument {arg} is NULL but n = {n}")))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(
    inst: &Instance,
    func: &str,
    arg: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(inst.error(func, format!("argument {arg} is NULL but n = {n}")))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

unsafe fn out_ptr<'a, T>(
    inst: &Instance,
    func: &str,
    arg: &str,
    p: *mut T,
) -> Result<&'a mut T, Status> {
    if p.is_null() {
        Err(inst.error(func, format!("argument {arg} is NULL")))
    } else {
        Ok(&mut *p)
    }
}

/// The saved state behind an `fmi2FMUstate`, if it is one of ours.
unsafe fn saved_state<'a>(
    inst: &Instance,
    func: &str,
    p: fmi2FMUstate,
) -> Result<&'a mut SavedState, Status> {
    if p.is_null() {
        return Err(inst.error(func, "the FMU state is NULL"));
    }
    let s = &mut *(p as *mut SavedState);
    if s.tag != SAVED_STATE_TAG {
        return Err(inst.error(func, "the FMU state is not a live state of this FMU"));
    }
    Ok(s)
}

macro_rules! tri {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(s) => return s,
        }
    };
}

// ----- common functions ---------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    with_instance(c, F, |inst| {
        let cats = tri!(slice(inst, F, "categories", categories, nCategories));
        let mut names = Vec::with_capacity(cats.len());
        for (i, &p) in cats.iter().enumerate() {
            if p.is_null() {
                return inst.error(F, format!("categories[{i}] is NULL"));
            }
            names.push(CStr::from_ptr(p).to_string_lossy().into_owned());
        }
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        inst.set_debug_logging(loggingOn != 0, &refs)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    // No resources and no user interface.
    let _ = (fmuResourceLocation, visible);
    let result = catch_unwind(AssertUnwindSafe(|| {
        // Copy the callbacks: the pointer is only valid during this call.
        let callbacks = if functions.is_null() {
            None
        } else {
            Some(*functions)
        };
        let name = if instanceName.is_null() {
            String::new()
        } else {
            CStr::from_ptr(instanceName).to_string_lossy().into_owned()
        };
        let logger = callbacks.and_then(|cb| {
            cb.logger
                .map(|l| c_logger(l, cb.componentEnvironment, &name))
        });
        let refuse = |logger: &Option<Logger>, why: String| {
            if let Some(l) = logger {
                l(
                    Status::Error,
                    Category::StatusError,
                    &format!("fmi2Instantiate: {why}"),
                );
            }
            ptr::null_mut()
        };
        if name.is_empty() {
            return refuse(&logger, "instanceName is NULL or empty".into());
        }
        if fmuType != fmi2CoSimulation {
            return refuse(
                &logger,
                format!(
                    "fmuType = {fmuType} is not supported: LambdaArm is a Co-Simulation FMU (fmi2CoSimulation = {fmi2CoSimulation})"
                ),
            );
        }
        let expected = super::guid();
        if fmuGUID.is_null() {
            return refuse(&logger, format!("fmuGUID is NULL (expected {expected})"));
        }
        let got = CStr::from_ptr(fmuGUID).to_string_lossy();
        if got != expected {
            return refuse(
                &logger,
                format!("fmuGUID \"{got}\" does not match this binary's GUID \"{expected}\""),
            );
        }
        let inst = Instance::new(&name, logger, loggingOn != 0);
        inst.log_event(&format!("instantiated \"{name}\""));
        Box::into_raw(Box::new(inst)) as fmi2Component
    }));
    result.unwrap_or(ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(Box::from_raw(c as *mut Instance));
    }));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2SetupExperiment", |inst| {
        inst.setup_experiment(
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterInitializationMode", |inst| {
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2ExitInitializationMode", |inst| {
        inst.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Terminate", |inst| inst.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Reset", |inst| inst.reset())
}

// ----- getting and setting values -------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetReal";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        let out = tri!(slice_mut(inst, F, "value", value, nvr));
        inst.get_real(vr, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetInteger";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        tri!(slice_mut(inst, F, "value", value, nvr));
        inst.get_none(F, "Integer", vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBoolean";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        let out = tri!(slice_mut(inst, F, "value", value, nvr));
        inst.get_boolean(vr, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        tri!(slice_mut(inst, F, "value", value, nvr));
        inst.get_none(F, "String", vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetReal";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        let values = tri!(slice(inst, F, "value", value, nvr));
        inst.set_real(vr, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2SetInteger";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        tri!(slice(inst, F, "value", value, nvr));
        inst.set_none(F, "Integer", vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2SetBoolean";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        let values = tri!(slice(inst, F, "value", value, nvr));
        inst.set_boolean(vr, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        tri!(slice(inst, F, "value", value, nvr));
        inst.set_none(F, "String", vr)
    })
}

// ----- FMU states -----------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    with_instance(c, F, |inst| {
        let slot = tri!(out_ptr(inst, F, "FMUstate", FMUstate));
        let part = tri!(inst.save(F));
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(SavedState::new(part))) as fmi2FMUstate;
        } else {
            // A state returned before: its memory is reused.
            let saved = tri!(saved_state(inst, F, *slot));
            saved.part = part;
        }
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    with_instance(c, F, |inst| {
        let saved = tri!(saved_state(inst, F, FMUstate));
        let part = saved.part.clone();
        inst.restore(F, &part)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    with_instance(c, F, |inst| {
        if FMUstate.is_null() || (*FMUstate).is_null() {
            return Status::Ok;
        }
        let saved = tri!(saved_state(inst, F, *FMUstate));
        saved.tag = 0;
        drop(Box::from_raw(saved as *mut SavedState));
        *FMUstate = ptr::null_mut();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    with_instance(c, F, |inst| {
        tri!(inst.require_state_access(F));
        let size = tri!(out_ptr(inst, F, "size", size));
        let saved = tri!(saved_state(inst, F, FMUstate));
        *size = encode_state(saved).len();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    with_instance(c, F, |inst| {
        tri!(inst.require_state_access(F));
        let saved = tri!(saved_state(inst, F, FMUstate));
        let bytes = encode_state(saved);
        if size < bytes.len() {
            return inst.error(
                F,
                format!(
                    "size = {size} is too small: the state needs {} bytes (fmi2SerializedFMUstateSize)",
                    bytes.len()
                ),
            );
        }
        let out = tri!(slice_mut(inst, F, "serializedState", serializedState, size));
        for (o, b) in out.iter_mut().zip(&bytes) {
            *o = *b as fmi2Byte;
        }
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    with_instance(c, F, |inst| {
        tri!(inst.require_state_access(F));
        let slot = tri!(out_ptr(inst, F, "FMUstate", FMUstate));
        let bytes = tri!(slice(inst, F, "serializedState", serializedState, size));
        let bytes: Vec<u8> = bytes.iter().map(|&b| b as u8).collect();
        match decode_state(&bytes) {
            Ok(saved) => {
                *slot = Box::into_raw(Box::new(saved)) as fmi2FMUstate;
                Status::Ok
            }
            Err(e) => inst.error(F, format!("{e}; nothing was changed")),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let _ = (
        vUnknown_ref,
        nUnknown,
        vKnown_ref,
        nKnown,
        dvKnown,
        dvUnknown,
    );
    with_instance(c, "fmi2GetDirectionalDerivative", |inst| {
        inst.get_directional_derivative()
    })
}

// ----- co-simulation ----------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        let order = tri!(slice(inst, F, "order", order, nvr));
        let values = tri!(slice(inst, F, "value", value, nvr));
        inst.set_real_input_derivatives(vr, order, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    with_instance(c, F, |inst| {
        let vr = tri!(slice(inst, F, "vr", vr, nvr));
        tri!(slice(inst, F, "order", order, nvr));
        tri!(slice_mut(inst, F, "value", value, nvr));
        inst.get_real_output_derivatives(vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    // Every state stays restorable; the hint changes nothing.
    let _ = noSetFMUStatePriorToCurrentPoint;
    with_instance(c, "fmi2DoStep", |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2CancelStep", |inst| inst.cancel_step())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    with_instance(c, F, |inst| {
        let out = tri!(out_ptr(inst, F, "value", value));
        // *out may be uninitialized: never read it.
        let mut status = Status::Ok;
        let r = inst.get_status(s, &mut status);
        if r == Status::Ok {
            *out = to_c(status);
        }
        r
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    with_instance(c, F, |inst| {
        let out = tri!(out_ptr(inst, F, "value", value));
        inst.get_real_status(s, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    with_instance(c, F, |inst| {
        tri!(out_ptr(inst, F, "value", value));
        inst.get_integer_status(s)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    with_instance(c, F, |inst| {
        let out = tri!(out_ptr(inst, F, "value", value));
        let mut b = false;
        let r = inst.get_boolean_status(s, &mut b);
        if r == Status::Ok {
            *out = if b { fmi2True } else { fmi2False };
        }
        r
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    with_instance(c, F, |inst| {
        tri!(out_ptr(inst, F, "value", value));
        inst.get_string_status(s)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::MachineState;
    use std::sync::{Arc, Mutex};

    #[test]
    fn a_panic_is_caught_logged_and_leaves_the_error_state_usable() {
        let log = Arc::new(Mutex::new(Vec::<String>::new()));
        let sink = log.clone();
        let logger: Logger = Box::new(move |_, _, m| sink.lock().unwrap().push(m.to_string()));
        let inst = Instance::new("panics", Some(logger), true);
        let c = Box::into_raw(Box::new(inst)) as fmi2Component;
        // SAFETY: `c` is a live instance made above.
        unsafe {
            let r = with_instance(c, "fmi2Test", |_| panic!("boom"));
            assert_eq!(r, fmi2Status::fmi2Error);
            assert_eq!((*(c as *mut Instance)).state(), MachineState::Error);
            assert!(log
                .lock()
                .unwrap()
                .iter()
                .any(|m| m.contains("fmi2Test: internal error (boom)")));
            // In the error state: no step, but terminate and reset work.
            assert_eq!(fmi2DoStep(c, 0.0, 0.01, 0), fmi2Status::fmi2Error);
            assert_eq!(fmi2Terminate(c), fmi2Status::fmi2OK);
            assert_eq!(fmi2Reset(c), fmi2Status::fmi2OK);
            assert_eq!(fmi2EnterInitializationMode(c), fmi2Status::fmi2OK);
            fmi2FreeInstance(c);
        }
    }
}
