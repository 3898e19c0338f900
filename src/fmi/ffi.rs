//! The C side both ABIs share: the instance behind an instance pointer
//! (with a `catch_unwind` around every call), C arrays as slices, and FMU
//! state pointers. Everything here is generic over the model and the FMI
//! version; the version's own types and logger live in `fmi2`/`fmi3`.
//!
//! # Safety
//!
//! These functions are called under the FMI contract: an instance pointer
//! is NULL or one returned by instantiation and not yet freed, array
//! arguments point to at least `n` elements (NULL with n > 0 is detected
//! and refused), strings are NUL-terminated, FMU state pointers come from
//! this FMU, and one instance is not used by two threads at once.
#![allow(clippy::missing_safety_doc)]

use std::ffi::{c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

use super::serialize::state_tag;
use super::{FunctionName, Instance, Model, SavedState, Status};

/// The text of a caught panic.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

/// A raw pointer that may move to another thread with its instance.
pub struct SendPtr(pub *mut c_void);
// SAFETY: the environment pointer is an opaque value owned by the master,
// only passed back to the master's callbacks; FMI allows an instance (and so
// its environment) to be used from any thread, one at a time.
unsafe impl Send for SendPtr {}

/// Runs `f` on the instance behind `c`, catching panics; `func` names the
/// function in messages. The reference to the instance lives only during
/// `f`, so callbacks into the master may come between two calls. Inlined
/// into each exported function, with `f`: a Set or Get of a controller's
/// loop is then one function, without a call per layer.
#[inline(always)]
pub unsafe fn borrow<M: Model, R>(
    c: *mut c_void,
    func: FunctionName,
    f: impl FnOnce(&mut Instance<M>) -> Result<R, Status>,
) -> Result<R, Status> {
    if c.is_null() {
        return Err(Status::Error);
    }
    let inst = &mut *(c as *mut Instance<M>);
    inst.begin(func);
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(r) => r,
        Err(payload) => caught(inst, payload),
    }
}

/// What [`borrow`] does with a caught panic, out of the way of every call.
#[cold]
#[inline(never)]
fn caught<M: Model, R>(
    inst: &mut Instance<M>,
    payload: Box<dyn std::any::Any + Send>,
) -> Result<R, Status> {
    let what = panic_text(payload.as_ref());
    // The logger is the master's code: never let a second panic out.
    let _ = catch_unwind(AssertUnwindSafe(|| inst.panicked(&what)));
    Err(Status::Error)
}

/// The error of a NULL array with n > 0, naming the argument.
#[cold]
#[inline(never)]
fn null_array<M: Model>(inst: &mut Instance<M>, arg: &str, n: usize) -> Status {
    inst.error(format!("argument {arg} is NULL but n = {n}"))
}

/// [`borrow`] for a call that answers with a status.
#[inline(always)]
pub unsafe fn with_instance<M: Model>(
    c: *mut c_void,
    func: FunctionName,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    borrow::<M, Status>(c, func, |inst| Ok(f(inst))).unwrap_or_else(|s| s)
}

/// A slice from a C array, or an error naming the argument.
#[inline(always)]
pub unsafe fn slice<'a, T, M: Model>(
    inst: &mut Instance<M>,
    arg: &str,
    p: *const T,
    n: usize,
) -> Result<&'a [T], Status> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(null_array(inst, arg, n))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

#[inline(always)]
pub unsafe fn slice_mut<'a, T, M: Model>(
    inst: &mut Instance<M>,
    arg: &str,
    p: *mut T,
    n: usize,
) -> Result<&'a mut [T], Status> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(null_array(inst, arg, n))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

pub unsafe fn out_ptr<'a, T, M: Model>(
    inst: &mut Instance<M>,
    arg: &str,
    p: *mut T,
) -> Result<&'a mut T, Status> {
    if p.is_null() {
        Err(inst.error(format!("argument {arg} is NULL")))
    } else {
        Ok(&mut *p)
    }
}

/// The category names of an fmi*SetDebugLogging call.
pub unsafe fn category_names<M: Model>(
    inst: &mut Instance<M>,
    categories: &[*const std::ffi::c_char],
) -> Result<Vec<String>, Status> {
    let mut names = Vec::with_capacity(categories.len());
    for (i, &p) in categories.iter().enumerate() {
        if p.is_null() {
            return Err(inst.error(format!("categories[{i}] is NULL")));
        }
        names.push(CStr::from_ptr(p).to_string_lossy().into_owned());
    }
    Ok(names)
}

/// The saved state behind an FMU state pointer, if it is a live one of this
/// model and FMI version (`tag`).
pub unsafe fn saved_state<'a, M: Model>(
    inst: &mut Instance<M>,
    p: *mut c_void,
) -> Result<&'a mut SavedState<M>, Status> {
    if p.is_null() {
        return Err(inst.error("the FMU state is NULL"));
    }
    let s = &mut *(p as *mut SavedState<M>);
    if s.tag != state_tag::<M>(inst.rules()) {
        return Err(inst.error("the FMU state is not a live state of this FMU"));
    }
    Ok(s)
}

/// Stores the instance's model part into `*slot`: a new saved state, or the
/// one `*slot` already points to (its memory is reused).
pub unsafe fn get_fmu_state<M: Model>(inst: &mut Instance<M>, slot: &mut *mut c_void) -> Status {
    let part = match inst.save() {
        Ok(p) => p,
        Err(s) => return s,
    };
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(SavedState::new(part, inst.rules()))) as *mut c_void;
    } else {
        match saved_state(inst, *slot) {
            Ok(saved) => saved.part = part,
            Err(s) => return s,
        }
    }
    Status::Ok
}

/// Frees the saved state `*slot` points to and sets it to NULL.
pub unsafe fn free_fmu_state<M: Model>(inst: &mut Instance<M>, slot: *mut *mut c_void) -> Status {
    if slot.is_null() || (*slot).is_null() {
        return Status::Ok;
    }
    let saved = match saved_state(inst, *slot) {
        Ok(s) => s,
        Err(s) => return s,
    };
    saved.tag = 0;
    drop(Box::from_raw(saved as *mut SavedState<M>));
    *slot = ptr::null_mut();
    Status::Ok
}

/// The serialized bytes of a saved state, refused if `size` is too small.
pub unsafe fn serialize_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    state: *mut c_void,
    out: *mut u8,
    size: usize,
    sizer: &str,
) -> Status {
    if let Err(s) = inst.require_state_access() {
        return s;
    }
    let saved = match saved_state(inst, state) {
        Ok(s) => s,
        Err(s) => return s,
    };
    let bytes = crate::fmi::encode_state(inst.rules(), saved);
    if size < bytes.len() {
        return inst.error(format!(
            "size = {size} is too small: the state needs {} bytes ({sizer})",
            bytes.len()
        ));
    }
    let out = match slice_mut(inst, "serializedState", out, size) {
        Ok(o) => o,
        Err(s) => return s,
    };
    out[..bytes.len()].copy_from_slice(&bytes);
    Status::Ok
}

/// The size of a saved state's serialized form.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    inst: &mut Instance<M>,
    state: *mut c_void,
    size: *mut usize,
) -> Status {
    if let Err(s) = inst.require_state_access() {
        return s;
    }
    let size = match out_ptr(inst, "size", size) {
        Ok(p) => p,
        Err(s) => return s,
    };
    match saved_state(inst, state) {
        Ok(saved) => {
            *size = crate::fmi::encode_state(inst.rules(), saved).len();
            Status::Ok
        }
        Err(s) => s,
    }
}

/// A new saved state from serialized bytes, into `*slot`.
pub unsafe fn deserialize_fmu_state<M: Model>(
    inst: &mut Instance<M>,
    bytes: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> Status {
    if let Err(s) = inst.require_state_access() {
        return s;
    }
    let slot = match out_ptr(inst, "FMUstate", slot) {
        Ok(p) => p,
        Err(s) => return s,
    };
    let bytes = match slice(inst, "serializedState", bytes, size) {
        Ok(b) => b,
        Err(s) => return s,
    };
    match crate::fmi::decode_state::<M>(inst.rules(), bytes) {
        Ok(saved) => {
            *slot = Box::into_raw(Box::new(saved)) as *mut c_void;
            Status::Ok
        }
        Err(e) => inst.error(format!("the serialized state is refused: {e}")),
    }
}

/// fmi*FreeInstance: NULL does nothing.
pub unsafe fn free_instance<M: Model>(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        drop(Box::from_raw(c as *mut Instance<M>));
    }));
}

/// `Ok(v) => v, Err(status) => return status`, for the exported functions.
#[macro_export]
#[doc(hidden)]
macro_rules! tri {
    ($e:expr) => {
        match $e {
            Ok(v) => v,
            Err(s) => return s,
        }
    };
}
