//! The 34 exported `fmi2*` functions, for the model `super::Model`.
//!
//! Not a module of lambda-arm: each model's cdylib crate compiles this file
//! as `#[path = ".../src/fmi2/exports.rs"] pub mod fmi2;` next to
//! `pub type Model = <its model>;`, because a shared library holds the
//! symbols of one model only. cbindgen reads it for `include/LambdaArm.h`.
//! Each function checks pointers, turns C arrays into slices and calls the
//! shared instance ([`lambda_arm::fmi::Instance`]); `lambda_arm::fmi2::abi`
//! and `lambda_arm::fmi::ffi` hold what they share.
//!
//! # Safety
//!
//! As in `lambda_arm::fmi::ffi`: the FMI 2.0 contract on every argument.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::c_char;

use lambda_arm::fmi::ffi::*;
use lambda_arm::fmi::{FunctionName, Instance, Status};
use lambda_arm::fmi2::abi::{self, to_c};
use lambda_arm::fmi2::types::*;
use lambda_arm::{function_name, tri};

use super::Model;

/// The instance behind `c` for `f`, answered as an fmi2Status.
#[inline(always)]
unsafe fn call(
    c: fmi2Component,
    func: FunctionName,
    f: impl FnOnce(&mut Instance<Model>) -> Status,
) -> fmi2Status {
    to_c(with_instance::<Model>(c, func, f))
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
    call(c, function_name!(), |inst| {
        let cats = tri!(slice(inst, "categories", categories, nCategories));
        let names = tri!(category_names(inst, cats));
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
    abi::instantiate::<Model>(instanceName, fmuType, fmuGUID, functions, loggingOn)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    free_instance::<Model>(c);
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
    call(c, function_name!(), |inst| {
        inst.setup_experiment(
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(c, function_name!(), |inst| inst.enter_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    call(c, function_name!(), |inst| inst.exit_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, function_name!(), |inst| inst.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, function_name!(), |inst| inst.reset())
}

// ----- getting and setting values -------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        let out = tri!(slice_mut(inst, "value", value, nvr));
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
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        tri!(slice_mut(inst, "value", value, nvr));
        inst.get_none("Integer", vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        let out = tri!(slice_mut(inst, "value", value, nvr));
        let mut got = vec![false; vr.len()];
        let s = inst.get_boolean(vr, &mut got);
        if s == Status::Ok {
            for (o, b) in out.iter_mut().zip(got) {
                *o = if b { fmi2True } else { fmi2False };
            }
        }
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        tri!(slice_mut(inst, "value", value, nvr));
        inst.get_none("String", vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        let values = tri!(slice(inst, "value", value, nvr));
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
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        tri!(slice(inst, "value", value, nvr));
        inst.set_none("Integer", vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        let values = tri!(slice(inst, "value", value, nvr));
        let values: Vec<bool> = values.iter().map(|&x| x != 0).collect();
        inst.set_boolean(vr, &values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        tri!(slice(inst, "value", value, nvr));
        inst.set_none("String", vr)
    })
}

// ----- FMU states -----------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let slot = tri!(out_ptr(inst, "FMUstate", FMUstate));
        get_fmu_state(inst, slot)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let saved = tri!(saved_state::<Model>(inst, FMUstate));
        let part = saved.part().clone();
        inst.restore(&part)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, function_name!(), |inst| free_fmu_state(inst, FMUstate))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        serialized_fmu_state_size(inst, FMUstate, size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let out = serializedState as *mut u8;
        serialize_fmu_state(inst, FMUstate, out, size, "fmi2SerializedFMUstateSize")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        deserialize_fmu_state(inst, serializedState as *const u8, size, FMUstate)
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
    call(c, function_name!(), |inst| {
        inst.unsupported(
            None,
            "directional derivatives are not provided (providesDirectionalDerivative = false)",
        )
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
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        let order = tri!(slice(inst, "order", order, nvr));
        let values = tri!(slice(inst, "value", value, nvr));
        inst.set_input_derivatives(vr, order, values)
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
    call(c, function_name!(), |inst| {
        let vr = tri!(slice(inst, "vr", vr, nvr));
        tri!(slice(inst, "order", order, nvr));
        tri!(slice_mut(inst, "value", value, nvr));
        inst.get_output_derivatives(vr)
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
    call(c, function_name!(), |inst| {
        inst.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    call(c, function_name!(), |inst| inst.cancel_step())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let out = tri!(out_ptr(inst, "value", value));
        // *out may be uninitialized: never read it.
        let mut status = Status::Ok;
        let known = Some((fmi2DoStepStatus, inst.last_step().0));
        let r = inst.answer_status(s, known, &mut status);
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
    call(c, function_name!(), |inst| {
        let out = tri!(out_ptr(inst, "value", value));
        let known = Some((fmi2LastSuccessfulTime, inst.last_successful_time()));
        inst.answer_status(s, known, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        tri!(out_ptr(inst, "value", value));
        inst.answer_status::<i32>(s, None, &mut 0)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, function_name!(), |inst| {
        let out = tri!(out_ptr(inst, "value", value));
        let mut b = false;
        let known = Some((fmi2Terminated, inst.last_step().1));
        let r = inst.answer_status(s, known, &mut b);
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
    call(c, function_name!(), |inst| {
        tri!(out_ptr(inst, "value", value));
        // fmi2PendingStatus never applies (no asynchronous step).
        inst.answer_status::<i32>(s, None, &mut 0)
    })
}
