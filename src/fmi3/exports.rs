//! The 75 exported `fmi3*` functions of `fmi3Functions.h`, for the model
//! `super::Model`.
//!
//! Not a module of lambda-arm: each model's cdylib crate compiles this file
//! as `#[path = ".../src/fmi3/exports.rs"] pub mod fmi3;` next to
//! `pub type Model = <its model>;` (as for FMI 2.0). cbindgen reads it for
//! `include/LambdaArm_fmi3.h`. Each function checks pointers, turns C arrays
//! into slices and calls the shared instance; what a Co-Simulation FMU
//! without clocks, structural parameters, derivatives or other variable
//! types does not support answers NULL or fmi3Error with the reason logged.
//!
//! # Safety
//!
//! As in `lambda_arm::fmi::ffi`: the FMI 3.0 contract on every argument.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use std::ffi::c_char;

use lambda_arm::fmi::ffi::*;
use lambda_arm::fmi::{FunctionName, Instance, Model as _, Op, Status};
use lambda_arm::fmi3::abi::{self, to_c, StepResults};
use lambda_arm::fmi3::types::*;
use lambda_arm::{function_name, tri};

use super::Model;

/// The instance behind `instance` for `f`, answered as an fmi3Status.
#[inline(always)]
unsafe fn call(
    instance: fmi3Instance,
    func: FunctionName,
    f: impl FnOnce(&mut Instance<Model>) -> Status,
) -> fmi3Status {
    to_c(with_instance::<Model>(instance, func, f))
}

/// Every variable is a scalar: one value per value reference.
#[inline(always)]
fn same_count(inst: &mut Instance<Model>, n_refs: usize, n_values: usize) -> Result<(), Status> {
    if n_refs == n_values {
        Ok(())
    } else {
        Err(count_mismatch(inst, n_refs, n_values))
    }
}

/// The error of [`same_count`], out of line: its message's arguments then
/// cost the common call nothing (they were kept on its stack, ~2 a call).
#[cold]
#[inline(never)]
fn count_mismatch(inst: &mut Instance<Model>, n_refs: usize, n_values: usize) -> Status {
    inst.error(format!(
        "nValues = {n_values}, but the {n_refs} value references are scalars and need {n_refs} values"
    ))
}

/// Get of a type the FMU has no variables of.
unsafe fn get_none<T>(
    instance: fmi3Instance,
    func: FunctionName,
    type_name: &'static str,
    vrs: *const fmi3ValueReference,
    n_refs: usize,
    values: *mut T,
    n_values: usize,
) -> fmi3Status {
    call(instance, func, |inst| {
        let vr = tri!(slice(inst, "valueReferences", vrs, n_refs));
        tri!(slice_mut(inst, "values", values, n_values));
        tri!(same_count(inst, n_refs, n_values));
        inst.get_none(type_name, vr)
    })
}

/// Set of a type the FMU has no variables of.
unsafe fn set_none<T>(
    instance: fmi3Instance,
    func: FunctionName,
    type_name: &'static str,
    vrs: *const fmi3ValueReference,
    n_refs: usize,
    values: *const T,
    n_values: usize,
) -> fmi3Status {
    call(instance, func, |inst| {
        let vr = tri!(slice(inst, "valueReferences", vrs, n_refs));
        tri!(slice(inst, "values", values, n_values));
        tri!(same_count(inst, n_refs, n_values));
        inst.set_none(type_name, vr)
    })
}

/// A function for a capability the FMU does not have: legal in `op`'s
/// states (if given), then fmi3Error with `why`.
unsafe fn unsupported(
    instance: fmi3Instance,
    func: FunctionName,
    op: Option<Op>,
    why: &str,
) -> fmi3Status {
    call(instance, func, |inst| inst.unsupported(op, why))
}

const NO_CLOCKS: &str = "the FMU has no clocks";
const MODEL_EXCHANGE_ONLY: &str =
    "this is a Model Exchange function, and the instance is a Co-Simulation one (the FMU supports Co-Simulation only)";

// ----- inquire version numbers, logging -------------------------------------

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let cats = tri!(slice(inst, "categories", categories, nCategories));
        let names = tri!(category_names(inst, cats));
        let refs: Vec<&str> = names.iter().map(String::as_str).collect();
        inst.set_debug_logging(loggingOn, &refs)
    })
}

// ----- creation and destruction ---------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
    );
    let why = format!(
        "{} is a Co-Simulation FMU: Model Exchange is not supported",
        Model::MODEL_IDENTIFIER
    );
    abi::refuse(
        &abi::logger(logMessage, instanceEnvironment),
        function_name!(),
        &why,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    // No resources and no user interface.
    let _ = (resourcePath, visible);
    abi::instantiate_co_simulation::<Model>(
        function_name!(),
        instanceName,
        instantiationToken,
        loggingOn,
        eventModeUsed,
        earlyReturnAllowed,
        requiredIntermediateVariables,
        nRequiredIntermediateVariables,
        instanceEnvironment,
        logMessage,
        intermediateUpdate,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    clockUpdate: fmi3ClockUpdateCallback,
    lockPreemption: fmi3LockPreemptionCallback,
    unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
    );
    let _ = (clockUpdate, lockPreemption, unlockPreemption);
    let why = format!(
        "{} is a Co-Simulation FMU: Scheduled Execution is not supported",
        Model::MODEL_IDENTIFIER
    );
    abi::refuse(
        &abi::logger(logMessage, instanceEnvironment),
        function_name!(),
        &why,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    free_instance::<Model>(instance);
}

// ----- initialization, events, termination, reset ---------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let s = inst.setup_experiment(
            toleranceDefined.then_some(tolerance),
            startTime,
            stopTimeDefined.then_some(stopTime),
        );
        if s != Status::Ok {
            return s;
        }
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        inst.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    call(instance, function_name!(), |inst| inst.enter_event_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    call(instance, function_name!(), |inst| inst.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    call(instance, function_name!(), |inst| inst.reset())
}

// ----- getting and setting values -------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(
        instance,
        function_name!(),
        "Float32",
        vr,
        n,
        values,
        nValues,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let vr = tri!(slice(
            inst,
            "valueReferences",
            valueReferences,
            nValueReferences
        ));
        tri!(same_count(inst, nValueReferences, nValues));
        // With the count of the references: the loop then knows the two
        // slices are as long (a zip of unequal ones cost ~13 a call).
        let out = tri!(slice_mut(inst, "values", values, nValueReferences));
        inst.get_real(vr, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "Int8", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "UInt8", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "Int16", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "UInt16", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "Int32", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "UInt32", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "Int64", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "UInt64", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let vr = tri!(slice(
            inst,
            "valueReferences",
            valueReferences,
            nValueReferences
        ));
        // Written as bytes: the master's buffer need not hold valid bools.
        let out = tri!(slice_mut(inst, "values", values as *mut u8, nValues));
        tri!(same_count(inst, nValueReferences, nValues));
        let mut got = vec![false; vr.len()];
        let s = inst.get_boolean(vr, &mut got);
        if s == Status::Ok {
            for (o, b) in out.iter_mut().zip(got) {
                *o = b as u8;
            }
        }
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "String", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = valueSizes;
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(instance, function_name!(), "Binary", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Clock,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    get_none(
        instance,
        function_name!(),
        "Clock",
        vr,
        n,
        values as *mut u8,
        n,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float32,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(
        instance,
        function_name!(),
        "Float32",
        vr,
        n,
        values,
        nValues,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let vr = tri!(slice(
            inst,
            "valueReferences",
            valueReferences,
            nValueReferences
        ));
        tri!(same_count(inst, nValueReferences, nValues));
        // As in fmi3GetFloat64.
        let values = tri!(slice(inst, "values", values, nValueReferences));
        inst.set_real(vr, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int8,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "Int8", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt8(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt8,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "UInt8", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int16,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "Int16", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt16(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt16,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "UInt16", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "Int32", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt32,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "UInt32", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "Int64", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3UInt64,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "UInt64", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let vr = tri!(slice(
            inst,
            "valueReferences",
            valueReferences,
            nValueReferences
        ));
        // Read as bytes: any non-zero byte is true.
        let bytes = tri!(slice(inst, "values", values as *const u8, nValues));
        tri!(same_count(inst, nValueReferences, nValues));
        let values: Vec<bool> = bytes.iter().map(|&b| b != 0).collect();
        inst.set_boolean(vr, &values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "String", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    let _ = valueSizes;
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(instance, function_name!(), "Binary", vr, n, values, nValues)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Clock,
) -> fmi3Status {
    let (vr, n) = (valueReferences, nValueReferences);
    set_none(
        instance,
        function_name!(),
        "Clock",
        vr,
        n,
        values as *const u8,
        n,
    )
}

// ----- variable dependencies ------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    let _ = (valueReference, nDependencies);
    unsupported(
        instance,
        function_name!(),
        Some(Op::VariableDependencies),
        "dependencies are not provided (providesPerElementDependencies = false); \
         modelDescription.xml gives none, so every output depends on every input",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    let _ = (dependent, elementIndicesOfDependent, independents);
    let _ = (elementIndicesOfIndependents, dependencyKinds, nDependencies);
    unsupported(
        instance,
        function_name!(),
        Some(Op::VariableDependencies),
        "dependencies are not provided (providesPerElementDependencies = false); \
         modelDescription.xml gives none, so every output depends on every input",
    )
}

// ----- FMU states -----------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let slot = tri!(out_ptr(inst, "FMUState", FMUState));
        get_fmu_state(inst, slot)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let saved = tri!(saved_state::<Model>(inst, FMUState));
        let part = saved.part().clone();
        inst.restore(&part)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        free_fmu_state(inst, FMUState)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        serialized_fmu_state_size(inst, FMUState, size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        serialize_fmu_state(
            inst,
            FMUState,
            serializedState,
            size,
            "fmi3SerializedFMUStateSize",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        deserialize_fmu_state(inst, serializedState, size, FMUState)
    })
}

// ----- partial derivatives --------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3GetDirectionalDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed);
    let _ = (sensitivity, nSensitivity);
    unsupported(
        instance,
        function_name!(),
        Some(Op::PartialDerivatives),
        "directional derivatives are not provided (providesDirectionalDerivatives = false)",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetAdjointDerivative(
    instance: fmi3Instance,
    unknowns: *const fmi3ValueReference,
    nUnknowns: usize,
    knowns: *const fmi3ValueReference,
    nKnowns: usize,
    seed: *const fmi3Float64,
    nSeed: usize,
    sensitivity: *mut fmi3Float64,
    nSensitivity: usize,
) -> fmi3Status {
    let _ = (unknowns, nUnknowns, knowns, nKnowns, seed, nSeed);
    let _ = (sensitivity, nSensitivity);
    unsupported(
        instance,
        function_name!(),
        Some(Op::PartialDerivatives),
        "adjoint derivatives are not provided (providesAdjointDerivatives = false)",
    )
}

// ----- configuration mode ---------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(
        instance,
        function_name!(),
        None,
        "the FMU has no structural parameters, so Configuration Mode must not be entered",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(
        instance,
        function_name!(),
        None,
        "the FMU has no structural parameters and is never in Configuration Mode",
    )
}

// ----- clocks ---------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, intervals, qualifiers);
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier,
) -> fmi3Status {
    let _ = (
        valueReferences,
        nValueReferences,
        counters,
        resolutions,
        qualifiers,
    );
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *mut fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, shifts);
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    intervals: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, intervals);
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetIntervalFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftDecimal(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    shifts: *const fmi3Float64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, shifts);
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetShiftFraction(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64,
) -> fmi3Status {
    let _ = (valueReferences, nValueReferences, counters, resolutions);
    unsupported(instance, function_name!(), None, NO_CLOCKS)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    unsupported(
        instance,
        function_name!(),
        None,
        "providesEvaluateDiscreteStates = false: the FMU has no discrete states",
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let flags = [
            (discreteStatesNeedUpdate, "discreteStatesNeedUpdate"),
            (terminateSimulation, "terminateSimulation"),
            (
                nominalsOfContinuousStatesChanged,
                "nominalsOfContinuousStatesChanged",
            ),
            (
                valuesOfContinuousStatesChanged,
                "valuesOfContinuousStatesChanged",
            ),
            (nextEventTimeDefined, "nextEventTimeDefined"),
        ];
        for (p, name) in flags {
            if p.is_null() {
                return inst.error(format!("argument {name} is NULL"));
            }
        }
        if nextEventTime.is_null() {
            return inst.error("argument nextEventTime is NULL");
        }
        tri!(inst.update_discrete_states());
        // No discrete states, no time events: the iteration ends here.
        for (p, _) in flags {
            p.write(false);
        }
        nextEventTime.write(0.0);
        Status::Ok
    })
}

// ----- Model Exchange -------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    let _ = (
        noSetFMUStatePriorToCurrentPoint,
        enterEventMode,
        terminateSimulation,
    );
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    let _ = time;
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (continuousStates, nContinuousStates);
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    instance: fmi3Instance,
    derivatives: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (derivatives, nContinuousStates);
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    let _ = (eventIndicators, nEventIndicators);
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (continuousStates, nContinuousStates);
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    instance: fmi3Instance,
    nominals: *mut fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    let _ = (nominals, nContinuousStates);
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    let _ = nEventIndicators;
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    let _ = nContinuousStates;
    unsupported(instance, function_name!(), None, MODEL_EXCHANGE_ONLY)
}

// ----- Co-Simulation --------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
    call(instance, function_name!(), |inst| inst.enter_step_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    call(instance, function_name!(), |inst| {
        let vr = tri!(slice(
            inst,
            "valueReferences",
            valueReferences,
            nValueReferences
        ));
        tri!(slice(inst, "orders", orders, nValueReferences));
        tri!(slice_mut(inst, "values", values, nValues));
        tri!(same_count(inst, nValueReferences, nValues));
        inst.get_output_derivatives(vr)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    // Every state stays restorable; the hint changes nothing.
    let _ = noSetFMUStatePriorToCurrentPoint;
    let out = StepResults {
        event_handling_needed: eventHandlingNeeded,
        terminate_simulation: terminateSimulation,
        early_return: earlyReturn,
        last_successful_time: lastSuccessfulTime,
    };
    abi::do_step::<Model>(
        instance,
        function_name!(),
        currentCommunicationPoint,
        communicationStepSize,
        out,
    )
}

// ----- Scheduled Execution --------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi3ActivateModelPartition(
    instance: fmi3Instance,
    clockReference: fmi3ValueReference,
    activationTime: fmi3Float64,
) -> fmi3Status {
    let _ = (clockReference, activationTime);
    unsupported(
        instance,
        function_name!(),
        None,
        "this is a Scheduled Execution function, and the FMU supports Co-Simulation only",
    )
}
