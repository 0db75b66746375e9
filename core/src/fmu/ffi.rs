//! What both standards' C entry points do alike: read the importer's pointers (NULL
//! refused with a message, never dereferenced) and keep a panic from crossing the ABI.

use std::any::Any;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// `ptr[..n]`; `ptr` may be NULL when `n` is 0.
///
/// # Safety
/// Unless NULL, `ptr` points to `n` valid values.
pub unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(format!("{what} is NULL"))
    } else {
        Ok(std::slice::from_raw_parts(ptr, n))
    }
}

/// `ptr[..n]`, writable; `ptr` may be NULL when `n` is 0.
///
/// # Safety
/// Unless NULL, `ptr` points to `n` writable values.
pub unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(format!("{what} is NULL"))
    } else {
        Ok(std::slice::from_raw_parts_mut(ptr, n))
    }
}

/// `*ptr`, writable.
///
/// # Safety
/// Unless NULL, `ptr` points to a writable value.
pub unsafe fn out<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, String> {
    ptr.as_mut().ok_or_else(|| format!("{what} is NULL"))
}

/// The UTF-8 string `s` (`fmi2String`, `fmi3String`); `None` for NULL or invalid UTF-8.
///
/// # Safety
/// Unless NULL, `s` points to a NUL-terminated string.
pub unsafe fn string<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        CStr::from_ptr(s).to_str().ok()
    }
}

/// The message a panic carried.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

/// `run(instance)`, where a panic inside becomes `error` after `poison` (which marks the
/// instance broken and logs the message; a panic in there is swallowed too).
///
/// # Safety
/// `p` points to a live instance.
pub unsafe fn guarded<I, S>(
    p: *mut I,
    error: S,
    run: impl FnOnce(&mut I) -> S,
    poison: impl FnOnce(&mut I, &str),
) -> S {
    match catch_unwind(AssertUnwindSafe(|| run(&mut *p))) {
        Ok(status) => status,
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| poison(&mut *p, &message)));
            error
        }
    }
}
