//! What is FMI 2.0-specific in the exported `fmi2*` functions
//! (`exports.rs`): the status type, the printf-style logger and
//! instantiation. The pointer handling both versions share is
//! [`crate::fmi::ffi`].
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use super::types::*;
use super::RULES;
use crate::fmi::ffi::SendPtr;
use crate::fmi::{escape_log_message, Category, Instance, Logger, Model, Status};

pub fn to_c(status: Status) -> fmi2Status {
    match status {
        Status::Ok => fmi2Status::fmi2OK,
        Status::Warning => fmi2Status::fmi2Warning,
        Status::Discard => fmi2Status::fmi2Discard,
        Status::Error => fmi2Status::fmi2Error,
        Status::Fatal => fmi2Status::fmi2Fatal,
    }
}

/// The fmi2 logger's type without the Option.
pub type LoggerFn = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// A logger that forwards to the master's callback, escaping `%` and `#`.
pub fn c_logger(callback: LoggerFn, env: *mut c_void, name: &str) -> Logger {
    let env = SendPtr(env);
    let name = CString::new(name.replace('\0', "")).unwrap_or_default();
    Box::new(move |status: Status, category: Category, message: &str| {
        let message = CString::new(escape_log_message(message, true)).unwrap_or_default();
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

/// fmi2Instantiate: checks the arguments and makes an instance, or logs why
/// not and returns NULL.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // Copy the callbacks: the pointer is only valid during this call.
        let callbacks = if functions.is_null() {
            None
        } else {
            Some(*functions)
        };
        let name = if instance_name.is_null() {
            String::new()
        } else {
            CStr::from_ptr(instance_name).to_string_lossy().into_owned()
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
        if fmu_type != fmi2CoSimulation {
            return refuse(
                &logger,
                format!(
                    "fmuType = {fmu_type} is not supported: {} is a Co-Simulation FMU (fmi2CoSimulation = {fmi2CoSimulation})",
                    M::MODEL_IDENTIFIER
                ),
            );
        }
        let expected = M::token();
        if fmu_guid.is_null() {
            return refuse(&logger, format!("fmuGUID is NULL (expected {expected})"));
        }
        let got = CStr::from_ptr(fmu_guid).to_string_lossy();
        if got != expected {
            return refuse(
                &logger,
                format!("fmuGUID \"{got}\" does not match this binary's GUID \"{expected}\""),
            );
        }
        let inst = Instance::<M>::new(&name, logger, logging_on != 0, &RULES);
        inst.log_event(&format!("instantiated \"{name}\""));
        Box::into_raw(Box::new(inst)) as fmi2Component
    }));
    result.unwrap_or(ptr::null_mut())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::ffi::{free_instance, with_instance};
    use crate::fmi::State;
    use crate::LambdaArm;
    use std::sync::{Arc, Mutex};

    #[test]
    fn a_panic_is_caught_logged_and_leaves_the_error_state_usable() {
        let log = Arc::new(Mutex::new(Vec::<String>::new()));
        let sink = log.clone();
        let logger: Logger = Box::new(move |_, _, m| sink.lock().unwrap().push(m.to_string()));
        let inst = Instance::<LambdaArm>::new("panics", Some(logger), true, &RULES);
        let c = Box::into_raw(Box::new(inst)) as fmi2Component;
        // SAFETY: `c` is a live instance made above.
        unsafe {
            let r = with_instance::<LambdaArm>(c, crate::fmi::FunctionName(|| "fmi2Test"), |_| {
                panic!("boom")
            });
            assert_eq!(r, Status::Error);
            let inst = &mut *(c as *mut Instance<LambdaArm>);
            assert_eq!(inst.state(), State::ERROR);
            assert!(log
                .lock()
                .unwrap()
                .iter()
                .any(|m| m.contains("fmi2Test: internal error (boom)")));
            // In the error state: no step, but terminate and reset work.
            assert_eq!(inst.do_step(0.0, 0.01), Status::Error);
            assert_eq!(inst.terminate(), Status::Ok);
            assert_eq!(inst.reset(), Status::Ok);
            assert_eq!(inst.enter_initialization_mode(), Status::Ok);
            free_instance::<LambdaArm>(c);
        }
    }
}
