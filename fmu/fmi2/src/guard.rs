//! The guard of every C entry point, for both standards: a NULL instance is refused, an
//! instance in state Fatal accepts nothing but its FreeInstance, and a panic becomes a Fatal
//! status with a log message instead of an abort of the host process. Also the checked
//! conversions of C arrays and strings.

use std::ffi::{CStr, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::common::Status;

/// An instance behind a C pointer.
pub trait Guarded {
    /// Whether it is in state Fatal.
    fn is_fatal(&self) -> bool;
    /// Logs that `call` is refused in state Fatal.
    fn refuse_fatal(&mut self, call: &str);
    /// Logs a caught panic and moves to state Fatal.
    fn fatal(&mut self, message: &str) -> Status;
}

/// The message of a caught panic.
pub fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".into()
    }
}

/// Runs `f` on the instance behind `c`, catching panics; returns the C status code.
///
/// # Safety
/// `c` is NULL or an instance of type `I` created by this layer and not yet freed.
pub unsafe fn with<I: Guarded>(
    c: *mut c_void,
    call: &str,
    f: impl FnOnce(&mut I) -> Status,
) -> u32 {
    if c.is_null() {
        return Status::Error.code();
    }
    let inst = unsafe { &mut *(c as *mut I) };
    if inst.is_fatal() {
        inst.refuse_fatal(call);
        return Status::Error.code();
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s.code(),
        Err(p) => inst
            .fatal(&format!(
                "{call}: internal error (panic: {}); the instance is unusable",
                panic_message(&*p)
            ))
            .code(),
    }
}

/// Frees an instance created by `Box::into_raw`, letting a running model flush (`free`)
/// unless it is in state Fatal; NULL is ignored, a panic is swallowed.
///
/// # Safety
/// `c` is NULL or an instance of type `I` created by this layer, not used afterwards.
pub unsafe fn free<I: Guarded>(c: *mut c_void, flush: impl FnOnce(&mut I)) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let mut inst = unsafe { Box::from_raw(c as *mut I) };
        if !inst.is_fatal() {
            let _ = catch_unwind(AssertUnwindSafe(|| flush(&mut inst)));
        }
        drop(inst);
    }));
}

/// A C string, if not NULL and UTF-8.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string.
pub unsafe fn cstr<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        unsafe { CStr::from_ptr(p) }.to_str().ok()
    }
}

/// A C array of `n` elements (`None`: NULL with n > 0; any pointer for n = 0).
///
/// # Safety
/// `p` is NULL or points to `n` elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A writable C array of `n` elements (`None`: NULL with n > 0).
///
/// # Safety
/// `p` is NULL or points to `n` writable elements.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// The strings of a C array of strings (NULL entries as empty strings).
///
/// # Safety
/// Every non-NULL entry is a NUL-terminated string.
pub unsafe fn strings(p: &[*const c_char]) -> Vec<String> {
    p.iter()
        .map(|s| unsafe { cstr(*s) }.unwrap_or("").to_string())
        .collect()
}

/// A boxed value behind an opaque FMU-state pointer, if it is a `T` of the given magic.
///
/// # Safety
/// `p` is NULL or was created by `Box::into_raw` of a `T` of this layer.
pub unsafe fn state_ref<'a, T>(p: *mut c_void, valid: impl Fn(&T) -> bool) -> Option<&'a mut T> {
    if p.is_null() {
        return None;
    }
    let s = unsafe { &mut *(p as *mut T) };
    valid(s).then_some(s)
}
