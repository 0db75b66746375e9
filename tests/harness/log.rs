//! The importer's logger: records what each instance logs and checks the logger's
//! contract on every message.

use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::{Mutex, OnceLock};

use super::{sys, DISCARD, ERROR, FATAL, OK, WARNING};
use crate::common;

/// What the logger of one instance received.
#[derive(Default, Debug)]
pub struct LogData {
    /// Messages received.
    pub count: usize,
    /// The last one: (status, category, message).
    pub last: (u32, String, String),
    /// Every message, when `keep_all` is set.
    pub all: Vec<(u32, String, String)>,
    pub keep_all: bool,
    /// Messages that break the logger's contract: a format other than "%s", a category
    /// that does not fit the status, a NULL instance name, a panic inside the FMU.
    pub violations: Vec<String>,
}

/// The environment the FMU passes back to the logger.
#[derive(Default)]
pub struct Log(pub Mutex<LogData>);

const CATEGORIES: [&str; 6] =
    ["logEvents", "logCalls", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal"];

/// Declared with the two arguments the FMU passes (format and one string): the x86-64
/// calling convention passes them in the same registers as a variadic call.
unsafe extern "C" fn log_callback(
    env: sys::fmi2ComponentEnvironment,
    instance: sys::fmi2String,
    status: sys::fmi2Status,
    category: sys::fmi2String,
    format: sys::fmi2String,
    arg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let log = &*(env as *const Log);
    let mut d = log.0.lock().unwrap_or_else(|e| e.into_inner());
    let text = |p: *const c_char| {
        if p.is_null() {
            String::from("<NULL>")
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    let format = text(format);
    let category = text(category);
    let message = if format == "%s" { text(arg) } else { String::new() };
    if format != "%s" {
        d.violations.push(format!("format is not %s: {format}"));
    }
    if instance.is_null() {
        d.violations.push("instance name is NULL".into());
    }
    let expected = match status {
        WARNING => "logStatusWarning",
        DISCARD => "logStatusDiscard",
        ERROR => "logStatusError",
        FATAL => "logStatusFatal",
        _ => "logEvents",
    };
    // Informative messages (fmi2OK) go under logEvents or, one per call, logCalls.
    let fits = category == expected || (status == OK && category == "logCalls");
    if !fits || !CATEGORIES.contains(&category.as_str()) {
        d.violations.push(format!("status {status} under category {category}: {message}"));
    }
    if message.contains("internal error") {
        d.violations.push(format!("panic inside the FMU: {message}"));
    }
    d.count += 1;
    if d.keep_all {
        d.all.push((status, category.clone(), message.clone()));
    }
    d.last = (status, category, message);
}

type Variadic = unsafe extern "C" fn(
    sys::fmi2ComponentEnvironment,
    sys::fmi2String,
    sys::fmi2Status,
    sys::fmi2String,
    sys::fmi2String,
    ...
);
type Fixed = unsafe extern "C" fn(
    sys::fmi2ComponentEnvironment,
    sys::fmi2String,
    sys::fmi2Status,
    sys::fmi2String,
    sys::fmi2String,
    *const c_char,
);

/// The logger callback.
pub fn logger() -> sys::fmi2CallbackLogger {
    // SAFETY: see `log_callback`; the FMU always calls it with exactly one vararg.
    Some(unsafe { std::mem::transmute::<Fixed, Variadic>(log_callback as Fixed) })
}

extern "C" {
    pub(super) fn calloc(n: usize, size: usize) -> *mut c_void;
    pub(super) fn free(p: *mut c_void);
}

/// The GUID, read once.
pub fn guid() -> &'static CStr {
    static GUID: OnceLock<CString> = OnceLock::new();
    GUID.get_or_init(|| CString::new(common::guid()).unwrap())
}
