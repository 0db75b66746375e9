//! Messages to the importer's logger callback.
//!
//! FMI 2.0's callback is printf-like: the message always goes as the argument of a `"%s"`
//! format, never as the format itself, so a '%' in a message arrives intact. FMI 3.0's
//! takes the message as it is.
//! Messages of calls that fail (fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal) always go
//! out; informative ones (`logEvents`, `logCalls`) only when fmi2SetDebugLogging (or
//! fmi2Instantiate's `loggingOn`) enabled them.

use std::ffi::{c_char, CString};

use fmi_sys::fmi2 as sys;

/// The log categories declared in the model description (kept equal to the list in
/// `build.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// A handful per run: the experiment, state machine transitions, parameter changes
    /// between steps, FMU states restored.
    Events,
    /// Verbose: every call that succeeded, with its arguments, one message per call.
    Calls,
    /// Calls that returned fmi2Warning.
    StatusWarning,
    /// Calls that returned fmi2Discard.
    StatusDiscard,
    /// Calls that returned fmi2Error.
    StatusError,
    /// Calls that returned fmi2Fatal.
    StatusFatal,
}

impl Category {
    const ALL: [Category; 6] = [
        Category::Events,
        Category::Calls,
        Category::StatusWarning,
        Category::StatusDiscard,
        Category::StatusError,
        Category::StatusFatal,
    ];

    /// The name in `LogCategories`.
    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::Calls => "logCalls",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::StatusFatal => "logStatusFatal",
        }
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }

    /// The category a message of a call that returns `status` belongs to.
    pub fn of_status(status: sys::fmi2Status) -> Category {
        match status {
            sys::fmi2Status_fmi2Warning => Category::StatusWarning,
            sys::fmi2Status_fmi2Discard => Category::StatusDiscard,
            sys::fmi2Status_fmi2Error => Category::StatusError,
            sys::fmi2Status_fmi2Fatal => Category::StatusFatal,
            _ => Category::Events,
        }
    }
}

/// The name that switches every category on or off.
pub const LOG_ALL: &str = "logAll";

const ALL_BITS: u8 = (1 << Category::ALL.len()) - 1;

/// The importer's logger for one instance.
#[derive(Debug, Clone)]
pub struct Logger {
    callback: Callback,
    environment: sys::fmi2ComponentEnvironment,
    instance_name: CString,
    /// Categories fmi2SetDebugLogging switched on.
    enabled: u8,
}

/// The callback as each standard declares it: FMI 2.0's is printf-like and takes the
/// instance name, FMI 3.0's takes the message as it is.
#[derive(Debug, Clone, Copy)]
enum Callback {
    Fmi2(sys::fmi2CallbackLogger),
    Fmi3(fmi_sys::fmi3::fmi3LogMessageCallback),
}

// SAFETY: the environment pointer is only handed back to the importer's own callback; an
// instance is used by one thread at a time, as the standard requires.
unsafe impl Send for Logger {}

impl Logger {
    /// A logger calling `callback` with `environment`; all categories on if `logging_on`
    /// (fmi2Instantiate's argument), else only the messages of failing calls.
    pub fn new(
        callback: sys::fmi2CallbackLogger,
        environment: sys::fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        Logger {
            callback: Callback::Fmi2(callback),
            environment,
            instance_name: c_string(instance_name),
            enabled: if logging_on { ALL_BITS } else { 0 },
        }
    }

    /// A logger for an FMI 3.0 instance: `logMessage` with `instanceEnvironment`.
    pub fn fmi3(
        callback: fmi_sys::fmi3::fmi3LogMessageCallback,
        environment: fmi_sys::fmi3::fmi3InstanceEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Logger {
        Logger { callback: Callback::Fmi3(callback), ..Logger::new(None, environment, instance_name, logging_on) }
    }

    /// Whether the importer gave a callback at all.
    pub fn has_callback(&self) -> bool {
        match self.callback {
            Callback::Fmi2(c) => c.is_some(),
            Callback::Fmi3(c) => c.is_some(),
        }
    }

    /// fmi2SetDebugLogging: no categories means all of them; `Err` names an unknown one
    /// (and nothing changes).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        let mut bits = if categories.is_empty() { ALL_BITS } else { 0 };
        for &name in categories {
            bits |= match Category::ALL.iter().find(|c| c.name() == name) {
                Some(c) => c.bit(),
                None if name == LOG_ALL => ALL_BITS,
                None => return Err(format!("unknown log category \"{name}\"")),
            };
        }
        if on {
            self.enabled |= bits;
        } else {
            self.enabled &= !bits;
        }
        Ok(())
    }

    /// Whether a message of `category` would go out now.
    pub fn is_enabled(&self, category: Category) -> bool {
        !matches!(category, Category::Events | Category::Calls) || self.enabled & category.bit() != 0
    }

    /// Sends `message` to the importer under the category of `status`.
    pub fn log(&self, status: sys::fmi2Status, message: &str) {
        self.log_as(status, Category::of_status(status), message);
    }

    /// Sends `message` under `category`, if it is enabled.
    pub fn log_as(&self, status: sys::fmi2Status, category: Category, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let category = c_string(category.name());
        let message = c_string(message);
        // SAFETY: the importer guarantees the callback is valid for the instance's life;
        // every string is NUL-terminated and outlives the call.
        match self.callback {
            Callback::Fmi2(Some(callback)) => unsafe {
                callback(
                    self.environment,
                    self.instance_name.as_ptr(),
                    status,
                    category.as_ptr(),
                    c"%s".as_ptr() as *const c_char,
                    message.as_ptr(),
                );
            },
            // The status codes of both standards are the same numbers (OK 0 ... Fatal 4).
            Callback::Fmi3(Some(callback)) => unsafe {
                callback(self.environment, status, category.as_ptr(), message.as_ptr());
            },
            _ => {}
        }
    }
}

/// `s` as a C string; an interior NUL (which C cannot carry) becomes U+FFFD.
pub fn c_string(s: &str) -> CString {
    CString::new(s).unwrap_or_else(|_| CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default())
}

/// `x` as a plain number for a message: positional between 0.001 and 1e6 (`0.04`, `2500`),
/// else in exponent notation (`1e-6`, `1.5e7`).
pub fn number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-3..1e6).contains(&a) || !a.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// `x` with its unit for a message: `0.04 A`, `1e-6` (unit "1" or none).
pub fn quantity(x: f64, unit: Option<&str>) -> String {
    match unit {
        Some(u) if u != "1" => format!("{} {u}", number(x)),
        _ => number(x),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_plain() {
        assert_eq!(number(0.0), "0");
        assert_eq!(number(0.04), "0.04");
        assert_eq!(number(2500.0), "2500");
        assert_eq!(number(1e-6), "1e-6");
        assert_eq!(number(15e6), "1.5e7");
        assert_eq!(quantity(3.0, Some("s")), "3 s");
        assert_eq!(quantity(1e-6, Some("1")), "1e-6");
    }
}
