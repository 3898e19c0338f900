//! The FMI 2.0 C types and function-pointer types as the master sees them.
//!
//! Statuses come back as plain `c_int` (a C enum an FMU might fill with any
//! value must not become a Rust enum unchecked); see [`crate::Status`].
#![allow(non_camel_case_types, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

pub type Component = *mut c_void;
pub type ComponentEnvironment = *mut c_void;
pub type FMUstate = *mut c_void;
pub type ValueReference = c_uint;
pub type Real = f64;
pub type Integer = c_int;
pub type Boolean = c_int;
pub type FmiString = *const c_char;
pub type Byte = c_char;
/// `fmi2Status` and `fmi2StatusKind` and `fmi2Type` travel as C ints.
pub type RawStatus = c_int;
pub type StatusKind = c_int;
pub type FmuType = c_int;

pub const FMI2_MODEL_EXCHANGE: FmuType = 0;
pub const FMI2_CO_SIMULATION: FmuType = 1;
pub const FMI2_DO_STEP_STATUS: StatusKind = 0;
pub const FMI2_PENDING_STATUS: StatusKind = 1;
pub const FMI2_LAST_SUCCESSFUL_TIME: StatusKind = 2;
pub const FMI2_TERMINATED: StatusKind = 3;

/// `fmi2CallbackLogger` (variadic in C).
pub type CallbackLogger =
    unsafe extern "C" fn(ComponentEnvironment, FmiString, RawStatus, FmiString, FmiString, ...);
pub type CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type StepFinished = unsafe extern "C" fn(ComponentEnvironment, RawStatus);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    pub logger: Option<CallbackLogger>,
    pub allocateMemory: Option<CallbackAllocateMemory>,
    pub freeMemory: Option<CallbackFreeMemory>,
    pub stepFinished: Option<StepFinished>,
    pub componentEnvironment: ComponentEnvironment,
}

pub type GetTypesPlatformFn = unsafe extern "C" fn() -> *const c_char;
pub type GetVersionFn = unsafe extern "C" fn() -> *const c_char;
pub type SetDebugLoggingFn =
    unsafe extern "C" fn(Component, Boolean, usize, *const FmiString) -> RawStatus;
pub type InstantiateFn = unsafe extern "C" fn(
    FmiString,
    FmuType,
    FmiString,
    FmiString,
    *const CallbackFunctions,
    Boolean,
    Boolean,
) -> Component;
pub type FreeInstanceFn = unsafe extern "C" fn(Component);
pub type SetupExperimentFn =
    unsafe extern "C" fn(Component, Boolean, Real, Real, Boolean, Real) -> RawStatus;
pub type ComponentFn = unsafe extern "C" fn(Component) -> RawStatus;
pub type GetRealFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut Real) -> RawStatus;
pub type GetIntegerFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut Integer) -> RawStatus;
pub type GetBooleanFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut Boolean) -> RawStatus;
pub type GetStringFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *mut FmiString) -> RawStatus;
pub type SetRealFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const Real) -> RawStatus;
pub type SetIntegerFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const Integer) -> RawStatus;
pub type SetBooleanFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const Boolean) -> RawStatus;
pub type SetStringFn =
    unsafe extern "C" fn(Component, *const ValueReference, usize, *const FmiString) -> RawStatus;
pub type GetFMUstateFn = unsafe extern "C" fn(Component, *mut FMUstate) -> RawStatus;
pub type SetFMUstateFn = unsafe extern "C" fn(Component, FMUstate) -> RawStatus;
pub type FreeFMUstateFn = unsafe extern "C" fn(Component, *mut FMUstate) -> RawStatus;
pub type SerializedFMUstateSizeFn =
    unsafe extern "C" fn(Component, FMUstate, *mut usize) -> RawStatus;
pub type SerializeFMUstateFn =
    unsafe extern "C" fn(Component, FMUstate, *mut Byte, usize) -> RawStatus;
pub type DeSerializeFMUstateFn =
    unsafe extern "C" fn(Component, *const Byte, usize, *mut FMUstate) -> RawStatus;
pub type GetDirectionalDerivativeFn = unsafe extern "C" fn(
    Component,
    *const ValueReference,
    usize,
    *const ValueReference,
    usize,
    *const Real,
    *mut Real,
) -> RawStatus;
pub type SetRealInputDerivativesFn = unsafe extern "C" fn(
    Component,
    *const ValueReference,
    usize,
    *const Integer,
    *const Real,
) -> RawStatus;
pub type GetRealOutputDerivativesFn = unsafe extern "C" fn(
    Component,
    *const ValueReference,
    usize,
    *const Integer,
    *mut Real,
) -> RawStatus;
pub type DoStepFn = unsafe extern "C" fn(Component, Real, Real, Boolean) -> RawStatus;
pub type GetStatusFn = unsafe extern "C" fn(Component, StatusKind, *mut RawStatus) -> RawStatus;
pub type GetRealStatusFn = unsafe extern "C" fn(Component, StatusKind, *mut Real) -> RawStatus;
pub type GetIntegerStatusFn =
    unsafe extern "C" fn(Component, StatusKind, *mut Integer) -> RawStatus;
pub type GetBooleanStatusFn =
    unsafe extern "C" fn(Component, StatusKind, *mut Boolean) -> RawStatus;
pub type GetStringStatusFn =
    unsafe extern "C" fn(Component, StatusKind, *mut FmiString) -> RawStatus;

macro_rules! raw_functions {
    ($($field:ident : $ty:ty),* $(,)?) => {
        /// Every fmi2 function of the library, resolved at load.
        #[derive(Clone, Copy)]
        pub struct RawFunctions {
            $(pub $field: $ty,)*
        }

        impl RawFunctions {
            /// Resolves all 34 symbols; the first missing one is an error.
            ///
            /// # Safety
            /// The library must export these symbols with the FMI 2.0 types.
            pub unsafe fn load(lib: &libloading::Library) -> Result<RawFunctions, String> {
                Ok(RawFunctions {
                    $($field: *lib
                        .get::<$ty>(concat!(stringify!($field), "\0").as_bytes())
                        .map_err(|e| format!("{}: {e}", stringify!($field)))?,)*
                })
            }
        }
    };
}

raw_functions! {
    fmi2GetTypesPlatform: GetTypesPlatformFn,
    fmi2GetVersion: GetVersionFn,
    fmi2SetDebugLogging: SetDebugLoggingFn,
    fmi2Instantiate: InstantiateFn,
    fmi2FreeInstance: FreeInstanceFn,
    fmi2SetupExperiment: SetupExperimentFn,
    fmi2EnterInitializationMode: ComponentFn,
    fmi2ExitInitializationMode: ComponentFn,
    fmi2Terminate: ComponentFn,
    fmi2Reset: ComponentFn,
    fmi2GetReal: GetRealFn,
    fmi2GetInteger: GetIntegerFn,
    fmi2GetBoolean: GetBooleanFn,
    fmi2GetString: GetStringFn,
    fmi2SetReal: SetRealFn,
    fmi2SetInteger: SetIntegerFn,
    fmi2SetBoolean: SetBooleanFn,
    fmi2SetString: SetStringFn,
    fmi2GetFMUstate: GetFMUstateFn,
    fmi2SetFMUstate: SetFMUstateFn,
    fmi2FreeFMUstate: FreeFMUstateFn,
    fmi2SerializedFMUstateSize: SerializedFMUstateSizeFn,
    fmi2SerializeFMUstate: SerializeFMUstateFn,
    fmi2DeSerializeFMUstate: DeSerializeFMUstateFn,
    fmi2GetDirectionalDerivative: GetDirectionalDerivativeFn,
    fmi2SetRealInputDerivatives: SetRealInputDerivativesFn,
    fmi2GetRealOutputDerivatives: GetRealOutputDerivativesFn,
    fmi2DoStep: DoStepFn,
    fmi2CancelStep: ComponentFn,
    fmi2GetStatus: GetStatusFn,
    fmi2GetRealStatus: GetRealStatusFn,
    fmi2GetIntegerStatus: GetIntegerStatusFn,
    fmi2GetBooleanStatus: GetBooleanStatusFn,
    fmi2GetStringStatus: GetStringStatusFn,
}
