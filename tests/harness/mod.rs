//! Shared by the hardening tests (call matrix, fuzzing, serialization, threads, memory):
//! the packaged FMU's C ABI loaded once, instances with a recording logger, the variable
//! table read from the FMU's own model description, the FMI 2.0 co-simulation state
//! table written from the standard, the serialized-state frame and a seeded PRNG.
//!
//! Include it next to `common` (`mod common; #[macro_use] mod harness;`).

#![allow(dead_code, non_snake_case)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::{Mutex, OnceLock};

pub use fmi_sys::fmi2 as sys;

use crate::common;

pub const OK: u32 = sys::fmi2Status_fmi2OK;
pub const WARNING: u32 = sys::fmi2Status_fmi2Warning;
pub const DISCARD: u32 = sys::fmi2Status_fmi2Discard;
pub const ERROR: u32 = sys::fmi2Status_fmi2Error;
pub const FATAL: u32 = sys::fmi2Status_fmi2Fatal;

macro_rules! api {
    ($($name:ident : $ty:ident),* $(,)?) => {
        /// Every exported function of the FMU's binary.
        #[allow(non_snake_case)]
        pub struct Api {
            _lib: libloading::Library,
            $(pub $name: sys::$ty,)*
        }
        /// The FMU's binary, loaded once per process.
        pub fn api() -> &'static Api {
            static API: OnceLock<Api> = OnceLock::new();
            API.get_or_init(|| unsafe {
                let lib = libloading::Library::new(common::binary()).expect("load the FMU's binary");
                $(
                    let $name: sys::$ty = *lib
                        .get::<sys::$ty>(concat!(stringify!($name), "\0").as_bytes())
                        .expect(concat!("the FMU exports ", stringify!($name)));
                    assert!($name.is_some());
                )*
                Api { _lib: lib, $($name,)* }
            })
        }
    };
}

api! {
    fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    fmi2GetVersion: fmi2GetVersionTYPE,
    fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    fmi2Instantiate: fmi2InstantiateTYPE,
    fmi2FreeInstance: fmi2FreeInstanceTYPE,
    fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
    fmi2GetReal: fmi2GetRealTYPE,
    fmi2GetInteger: fmi2GetIntegerTYPE,
    fmi2GetBoolean: fmi2GetBooleanTYPE,
    fmi2GetString: fmi2GetStringTYPE,
    fmi2SetReal: fmi2SetRealTYPE,
    fmi2SetInteger: fmi2SetIntegerTYPE,
    fmi2SetBoolean: fmi2SetBooleanTYPE,
    fmi2SetString: fmi2SetStringTYPE,
    fmi2GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
    fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
    fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
    fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
    fmi2DoStep: fmi2DoStepTYPE,
    fmi2CancelStep: fmi2CancelStepTYPE,
    fmi2GetStatus: fmi2GetStatusTYPE,
    fmi2GetRealStatus: fmi2GetRealStatusTYPE,
    fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
    fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
    fmi2GetStringStatus: fmi2GetStringStatusTYPE,
}

/// Calls an exported function by name.
macro_rules! call {
    ($name:ident($($arg:expr),* $(,)?)) => {
        {
            #[allow(unused_unsafe)]
            let r = unsafe { ($crate::harness::api().$name.unwrap_unchecked())($($arg),*) };
            r
        }
    };
}

// --- the importer's logger ---------------------------------------------------------------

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
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

/// The GUID, read once.
pub fn guid() -> &'static CStr {
    static GUID: OnceLock<CString> = OnceLock::new();
    GUID.get_or_init(|| CString::new(common::guid()).unwrap())
}

// --- instances ---------------------------------------------------------------------------

/// An instance with its logger; freed on drop.
pub struct Inst {
    pub c: sys::fmi2Component,
    pub log: Box<Log>,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
}

// An instance is used by one thread at a time (moved, never shared).
unsafe impl Send for Inst {}

impl Inst {
    /// A new instance named `name`; `c` is NULL if instantiation failed.
    pub fn try_new(name: &CStr, logging_on: bool) -> Inst {
        let log = Box::<Log>::default();
        let callbacks = Box::new(sys::fmi2CallbackFunctions {
            logger: logger(),
            allocateMemory: Some(calloc),
            freeMemory: Some(free),
            stepFinished: None,
            componentEnvironment: &*log as *const Log as *mut c_void,
        });
        let c = call!(fmi2Instantiate(
            name.as_ptr(),
            sys::fmi2Type_fmi2CoSimulation,
            guid().as_ptr(),
            c"file:///nonexistent".as_ptr(),
            &*callbacks,
            0,
            logging_on as i32,
        ));
        Inst { c, log, _callbacks: callbacks }
    }

    /// A new instance in state Instantiated.
    pub fn new() -> Inst {
        let inst = Inst::try_new(c"test", false);
        assert!(!inst.c.is_null(), "instantiation failed: {:?}", inst.last());
        inst
    }

    /// Instantiated and initialized at t = 0 with the start values.
    pub fn initialized() -> Inst {
        let inst = Inst::new();
        inst.init();
        inst
    }

    /// fmi2SetupExperiment(t0 = 0), fmi2EnterInitializationMode, fmi2ExitInitializationMode.
    pub fn init(&self) {
        assert_eq!(call!(fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0)), OK, "{:?}", self.last());
        assert_eq!(call!(fmi2EnterInitializationMode(self.c)), OK, "{:?}", self.last());
        assert_eq!(call!(fmi2ExitInitializationMode(self.c)), OK, "{:?}", self.last());
    }

    /// Keep every message from now on (see [`Inst::messages`]).
    pub fn keep_all(self) -> Inst {
        self.log.0.lock().unwrap().keep_all = true;
        self
    }

    pub fn log_count(&self) -> usize {
        self.log.0.lock().unwrap().count
    }

    /// The last message: (status, category, text).
    pub fn last(&self) -> (u32, String, String) {
        self.log.0.lock().unwrap().last.clone()
    }

    pub fn last_message(&self) -> String {
        self.last().2
    }

    /// Every message kept (after [`Inst::keep_all`]).
    pub fn messages(&self) -> Vec<(u32, String, String)> {
        self.log.0.lock().unwrap().all.clone()
    }

    /// Messages that broke the logger's contract (none expected).
    pub fn violations(&self) -> Vec<String> {
        self.log.0.lock().unwrap().violations.clone()
    }

    pub fn set(&self, name: &str, value: f64) -> u32 {
        call!(fmi2SetReal(self.c, &var(name).vr, 1, &value))
    }

    pub fn set_int(&self, name: &str, value: i32) -> u32 {
        call!(fmi2SetInteger(self.c, &var(name).vr, 1, &value))
    }

    pub fn get(&self, name: &str) -> f64 {
        let mut v = f64::NAN;
        assert_eq!(call!(fmi2GetReal(self.c, &var(name).vr, 1, &mut v)), OK, "get {name}: {:?}", self.last());
        v
    }

    pub fn step(&self, t: f64, h: f64) -> u32 {
        call!(fmi2DoStep(self.c, t, h, 1))
    }

    /// Every output, as bits.
    pub fn output_bits(&self) -> Vec<u64> {
        let vrs = output_vrs();
        let mut v = vec![0.0; vrs.len()];
        assert_eq!(call!(fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr())), OK, "{:?}", self.last());
        v.iter().map(|x| x.to_bits()).collect()
    }

    pub fn last_successful_time(&self) -> f64 {
        let mut t = f64::NAN;
        assert_eq!(
            call!(fmi2GetRealStatus(self.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t)),
            OK,
            "{:?}",
            self.last()
        );
        t
    }

    pub fn get_state(&self) -> sys::fmi2FMUstate {
        let mut s: sys::fmi2FMUstate = null_mut();
        assert_eq!(call!(fmi2GetFMUstate(self.c, &mut s)), OK, "{:?}", self.last());
        assert!(!s.is_null());
        s
    }

    pub fn serialize(&self, s: sys::fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(call!(fmi2SerializedFMUstateSize(self.c, s, &mut size)), OK, "{:?}", self.last());
        let mut bytes = vec![0u8; size];
        assert_eq!(
            call!(fmi2SerializeFMUstate(self.c, s, bytes.as_mut_ptr() as *mut c_char, size)),
            OK,
            "{:?}",
            self.last()
        );
        bytes
    }

    /// The serialized form of the instance's current state.
    pub fn serialized(&self) -> Vec<u8> {
        let s = self.get_state();
        let bytes = self.serialize(s);
        self.free_state(s);
        bytes
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (u32, sys::fmi2FMUstate) {
        let mut s: sys::fmi2FMUstate = null_mut();
        let status = call!(fmi2DeSerializeFMUstate(self.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut s));
        (status, s)
    }

    pub fn free_state(&self, mut s: sys::fmi2FMUstate) {
        assert_eq!(call!(fmi2FreeFMUstate(self.c, &mut s)), OK, "{:?}", self.last());
        assert!(s.is_null());
    }

    /// Deserializes `bytes` and sets the instance to that state.
    pub fn restore(&self, bytes: &[u8]) {
        let (status, s) = self.deserialize(bytes);
        assert_eq!(status, OK, "{:?}", self.last());
        assert_eq!(call!(fmi2SetFMUstate(self.c, s)), OK, "{:?}", self.last());
        self.free_state(s);
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        if !self.c.is_null() {
            call!(fmi2FreeInstance(self.c));
        }
    }
}

// --- the variables, from the FMU's model description -------------------------------------

/// The get/set functions of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Base {
    Real,
    /// Integer and Enumeration.
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    Other,
}

/// One ScalarVariable.
#[derive(Debug, Clone)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub base: Base,
    pub causality: Causality,
    /// variability="tunable": a parameter that may be set between steps.
    pub tunable: bool,
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub nominal: Option<f64>,
}

impl Var {
    /// Whether `x` lies within the declared bounds.
    pub fn in_bounds(&self, x: f64) -> bool {
        self.min.is_none_or(|m| x >= m) && self.max.is_none_or(|m| x <= m)
    }
}

fn attribute<'a>(element: &'a str, attr: &str) -> Option<&'a str> {
    let key = format!(" {attr}=\"");
    let start = element.find(&key)? + key.len();
    Some(&element[start..start + element[start..].find('"')?])
}

/// Every ScalarVariable of the model description, in order.
pub fn variables() -> &'static [Var] {
    static VARS: OnceLock<Vec<Var>> = OnceLock::new();
    VARS.get_or_init(|| {
        let xml = common::model_description();
        let mut vars = Vec::new();
        let mut rest = xml.as_str();
        while let Some(i) = rest.find("<ScalarVariable ") {
            rest = &rest[i..];
            let end = rest.find("</ScalarVariable>").expect("closed ScalarVariable");
            let element = &rest[..end];
            let head = &element[..element.find('>').unwrap()];
            let body = &element[head.len()..];
            let base = if body.contains("<Real") {
                Base::Real
            } else if body.contains("<Integer") || body.contains("<Enumeration") {
                Base::Integer
            } else if body.contains("<Boolean") {
                Base::Boolean
            } else {
                Base::String
            };
            let causality = match attribute(head, "causality") {
                Some("parameter") => Causality::Parameter,
                Some("input") => Causality::Input,
                Some("output") => Causality::Output,
                _ => Causality::Other,
            };
            let num = |a: &str| attribute(body, a).and_then(|v| v.parse::<f64>().ok());
            vars.push(Var {
                name: attribute(head, "name").unwrap().to_string(),
                vr: attribute(head, "valueReference").unwrap().parse().unwrap(),
                base,
                causality,
                tunable: attribute(head, "variability") == Some("tunable"),
                start: num("start"),
                min: num("min"),
                max: num("max"),
                nominal: num("nominal"),
            });
            rest = &rest[end..];
        }
        assert!(vars.len() > 50, "read {} variables", vars.len());
        vars
    })
}

/// The variable `name`.
pub fn var(name: &str) -> &'static Var {
    variables().iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"))
}

/// The variable with this base type and value reference.
pub fn var_by_vr(base: Base, vr: u32) -> Option<&'static Var> {
    variables().iter().find(|v| v.base == base && v.vr == vr)
}

/// Value references of every output, in model description order.
pub fn output_vrs() -> &'static [u32] {
    static VRS: OnceLock<Vec<u32>> = OnceLock::new();
    VRS.get_or_init(|| variables().iter().filter(|v| v.causality == Causality::Output).map(|v| v.vr).collect())
}

// --- the co-simulation state machine of the standard -------------------------------------

/// The states of the FMI 2.0 co-simulation state machine (section 4.2.4). StepInProgress
/// and StepCanceled exist only for asynchronous slaves (canRunAsynchronuously = false
/// here), and no call of this FMU returns fmi2Fatal: those three are never reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

/// The states a test can bring an instance into.
pub const REACHABLE: [St; 6] =
    [St::Instantiated, St::InitializationMode, St::StepComplete, St::StepFailed, St::Terminated, St::Error];

/// Every fmi2 function that takes an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum F {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

impl F {
    pub const ALL: [F; 31] = [
        F::SetDebugLogging,
        F::FreeInstance,
        F::SetupExperiment,
        F::EnterInitializationMode,
        F::ExitInitializationMode,
        F::Terminate,
        F::Reset,
        F::GetReal,
        F::GetInteger,
        F::GetBoolean,
        F::GetString,
        F::SetReal,
        F::SetInteger,
        F::SetBoolean,
        F::SetString,
        F::GetFMUstate,
        F::SetFMUstate,
        F::FreeFMUstate,
        F::SerializedFMUstateSize,
        F::SerializeFMUstate,
        F::DeSerializeFMUstate,
        F::GetDirectionalDerivative,
        F::SetRealInputDerivatives,
        F::GetRealOutputDerivatives,
        F::DoStep,
        F::CancelStep,
        F::GetStatus,
        F::GetRealStatus,
        F::GetIntegerStatus,
        F::GetBooleanStatus,
        F::GetStringStatus,
    ];

    /// The C name.
    pub fn name(self) -> String {
        format!("fmi2{self:?}")
    }
}

/// What the standard's table says about a function in a state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// Not allowed: the FMU must return fmi2Error.
    No,
    /// Allowed ("x", or footnotes 7 and 8: allowed, values for debugging only).
    Yes,
    /// fmi2SetXXX: allowed for some variables only (footnotes 1, 3 and 6); see [`may_set`].
    SomeVariables,
}

/// The table "State machine of calling sequence from master to slave" of FMI 2.0
/// (co-simulation, section 4.2.4), row by row, written from the standard's text and not
/// from this FMU's code. Columns: instantiated, initialization mode, stepComplete,
/// stepInProgress, stepFailed, stepCanceled, terminated, error, fatal. The start/end
/// column (fmi2GetTypesPlatform, fmi2GetVersion, fmi2Instantiate) has no instance.
pub fn standard(f: F, s: St) -> Cell {
    use Cell::{No as o, SomeVariables as v, Yes as x};
    //                                       inst init done busy fail cncl term err  fatal
    let row: [Cell; 9] = match f {
        F::SetDebugLogging => [x, x, x, x, x, x, x, x, o],
        F::FreeInstance => [x, x, x, o, x, x, x, x, o],
        F::SetupExperiment => [x, o, o, o, o, o, o, o, o],
        F::EnterInitializationMode => [x, o, o, o, o, o, o, o, o],
        F::ExitInitializationMode => [o, x, o, o, o, o, o, o, o],
        F::Terminate => [o, o, x, o, x, o, o, o, o],
        F::Reset => [x, x, x, o, x, x, x, x, o],
        // Footnote 2 (initialization mode: outputs), 8 (stepFailed), 7 (canceled, error).
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => [o, x, x, o, x, x, x, x, o],
        // Footnotes 1 (instantiated), 3 (initialization mode), 6 (stepComplete).
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => [v, v, v, o, o, o, o, o, o],
        F::GetFMUstate => [x, x, x, o, x, x, x, x, o],
        F::SetFMUstate
        | F::FreeFMUstate
        | F::SerializedFMUstateSize
        | F::SerializeFMUstate
        | F::DeSerializeFMUstate => [x, x, x, o, x, x, x, x, o],
        F::GetDirectionalDerivative => [o, x, x, o, x, x, x, x, o],
        F::SetRealInputDerivatives => [x, x, x, o, o, o, o, o, o],
        F::GetRealOutputDerivatives => [o, o, x, o, x, x, x, x, o],
        F::DoStep => [o, o, x, o, o, o, o, o, o],
        F::CancelStep => [o, o, o, x, o, o, o, o, o],
        F::GetStatus | F::GetRealStatus | F::GetIntegerStatus | F::GetBooleanStatus | F::GetStringStatus => {
            [o, o, x, x, x, o, x, o, o]
        }
    };
    let column = match s {
        St::Instantiated => 0,
        St::InitializationMode => 1,
        St::StepComplete => 2,
        St::StepInProgress => 3,
        St::StepFailed => 4,
        St::StepCanceled => 5,
        St::Terminated => 6,
        St::Error => 7,
        St::Fatal => 8,
    };
    row[column]
}

/// Footnotes 1, 3 and 6 of the table for this model (parameters are fixed or tunable, no
/// variable is constant; inputs have start values): whether fmi2SetXXX may set `v` in
/// state `s`. 1 (instantiated): variables with initial = exact or approx, and inputs;
/// 3 (initialization mode): initial = exact, or inputs; 6 (stepComplete): tunable
/// parameters and inputs. Outputs (initial = calculated) are never set.
pub fn may_set(s: St, v: &Var) -> bool {
    match (s, v.causality) {
        (St::Instantiated | St::InitializationMode, Causality::Parameter | Causality::Input) => true,
        (St::StepComplete, Causality::Input) => true,
        (St::StepComplete, Causality::Parameter) => v.tunable,
        _ => false,
    }
}

/// Whether `f` is allowed in `s` (for fmi2SetXXX: for some variables).
pub fn allowed(f: F, s: St) -> bool {
    standard(f, s) != Cell::No
}

// --- the serialized state ------------------------------------------------------------------

/// Width of the frame's checksum (CRC-32, little endian, at the end).
pub const CHECKSUM_LEN: usize = 4;

/// `bytes` with a recomputed checksum (for deliberately altered states), computed with the
/// `crc32fast` crate rather than the FMU's own code.
pub fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    if bytes.len() >= CHECKSUM_LEN {
        let n = bytes.len() - CHECKSUM_LEN;
        let sum = crc32fast::hash(&bytes[..n]);
        bytes[n..].copy_from_slice(&sum.to_le_bytes());
    }
    bytes
}

/// The fields of a serialized state's frame (magic, version, GUID, payload, checksum).
pub struct Frame {
    pub version_at: usize,
    pub guid: std::ops::Range<usize>,
    pub payload: std::ops::Range<usize>,
}

/// The frame of a well-formed serialized state.
pub fn frame(bytes: &[u8]) -> Frame {
    assert_eq!(&bytes[..8], b"FMI2STAT");
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let guid = 16..16 + guid_len;
    let len = u64::from_le_bytes(bytes[guid.end..guid.end + 8].try_into().unwrap()) as usize;
    let payload = guid.end + 8..guid.end + 8 + len;
    assert_eq!(payload.end + CHECKSUM_LEN, bytes.len());
    Frame { version_at: 8, guid, payload }
}

/// The instance state recorded in a serialized state (the payload's first field: the
/// state's flag, 1 << index in the order of [`St`]).
pub fn recorded_state(bytes: &[u8]) -> Option<St> {
    let f = frame(bytes);
    let bit = u32::from_le_bytes(bytes[f.payload.start..f.payload.start + 4].try_into().unwrap());
    const ORDER: [St; 9] = [
        St::Instantiated,
        St::InitializationMode,
        St::StepComplete,
        St::StepInProgress,
        St::StepFailed,
        St::StepCanceled,
        St::Terminated,
        St::Error,
        St::Fatal,
    ];
    ORDER.iter().enumerate().find(|(i, _)| bit == 1 << i).map(|(_, s)| *s)
}

/// `bytes` with the recorded instance state replaced by `s`, checksum recomputed.
pub fn with_recorded_state(bytes: &[u8], s: St) -> Vec<u8> {
    let f = frame(bytes);
    let bit: u32 = match s {
        St::Instantiated => 1,
        St::InitializationMode => 2,
        St::StepComplete => 4,
        St::StepInProgress => 8,
        St::StepFailed => 16,
        St::StepCanceled => 32,
        St::Terminated => 64,
        St::Error => 128,
        St::Fatal => 256,
    };
    let mut out = bytes.to_vec();
    out[f.payload.start..f.payload.start + 4].copy_from_slice(&bit.to_le_bytes());
    reseal(out)
}

// --- a seeded PRNG ---------------------------------------------------------------------------

/// SplitMix64: small, fast, reproducible from its seed.
#[derive(Clone)]
pub struct Rng(pub u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9e37_79b9_7f4a_7c15)
    }
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next() >> 32) * n as u64 >> 32) as usize
    }
    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
    /// Log-uniform in [a, b) (a, b > 0).
    pub fn log_range(&mut self, a: f64, b: f64) -> f64 {
        (a.ln() + (b.ln() - a.ln()) * self.unit()).exp()
    }
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
    pub fn bytes(&mut self, n: usize) -> Vec<u8> {
        (0..n).map(|_| self.next() as u8).collect()
    }
}

/// Values that break naive code: non-finite, extreme, signed zeros, subnormals.
pub const NASTY: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    5e-324,
    0.0,
    -0.0,
    1e300,
    -1e300,
    1e-300,
    f64::EPSILON,
];

/// NULL when `p`, else `ptr`.
pub fn maybe_null<T>(null_it: bool, ptr: *const T) -> *const T {
    if null_it {
        null()
    } else {
        ptr
    }
}

/// NULL when `p`, else `ptr`.
pub fn maybe_null_mut<T>(null_it: bool, ptr: *mut T) -> *mut T {
    if null_it {
        null_mut()
    } else {
        ptr
    }
}
