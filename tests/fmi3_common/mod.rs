//! What the FMI 3.0 tests share: the packaged FMI 3.0 FMU (`$BPSV_FMU3`, or `fmi3/` beside
//! the FMI 2.0 FMU `$BPSV_FMU`, by default `target/fmu/fmi3/BrakePressureServoValve.fmu`),
//! unpacked once per test process; its binary loaded with libloading, every fmi3 function
//! the tests call taken from it (`f`, under the names the standard gives them); the
//! instantiation token and the value references read from its modelDescription.xml (`vr`,
//! [`guid`], [`states`]); instances with their log, and the states of the FMI 3.0 state
//! machine an instance can be driven into.

#![allow(dead_code, unused_imports)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::{LazyLock, Mutex, OnceLock};

pub use fmi_sys::fmi3 as sys;

/// The FMI 3.0 `.fmu` file; panics with what to do when it is missing.
pub fn fmu3_path() -> PathBuf {
    let fmu2 = std::env::var_os("BPSV_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu/BrakePressureServoValve.fmu"));
    let path = std::env::var_os("BPSV_FMU3")
        .map(PathBuf::from)
        .unwrap_or_else(|| fmu2.parent().unwrap_or(Path::new(".")).join("fmi3").join("BrakePressureServoValve.fmu"));
    assert!(path.is_file(), "{} is missing: build it with `cargo xtask fmu`", path.display());
    path
}

/// The FMI 3.0 FMU unpacked into a fresh directory under target/tmp (once per process;
/// those of finished processes are removed).
pub fn unpacked3() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR"));
        for entry in std::fs::read_dir(root).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if let Some(pid) = name.strip_prefix("fmu3-") {
                if !Path::new("/proc").join(pid).exists() {
                    let _ = std::fs::remove_dir_all(entry.path());
                }
            }
        }
        let dir = root.join(format!("fmu3-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let file = std::fs::File::open(fmu3_path()).expect("open the FMI 3.0 FMU");
        zip::ZipArchive::new(file).expect("the FMU is a zip file").extract(&dir).expect("unzip the FMU");
        dir
    })
}

/// The FMI 3.0 FMU's modelDescription.xml.
pub fn model_description3() -> &'static str {
    static XML: OnceLock<String> = OnceLock::new();
    XML.get_or_init(|| std::fs::read_to_string(unpacked3().join("modelDescription.xml")).expect("modelDescription.xml"))
}

/// Value of the attribute `attr` in the start tag beginning `element`.
fn attribute<'a>(element: &'a str, attr: &str) -> Option<&'a str> {
    let tag = &element[..element.find('>')?];
    let key = format!(" {attr}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// The start tag of the variable `name` in the model description (and what follows it).
fn variable_element(name: &str) -> &'static str {
    let xml = model_description3();
    let key = format!(" name=\"{name}\"");
    let at = xml.find(&key).unwrap_or_else(|| panic!("no variable {name} in the FMI 3.0 model description"));
    &xml[xml[..at].rfind('<').expect("an element")..]
}

/// The value reference of the variable `name`, read from the model description.
pub fn vr_of(name: &str) -> u32 {
    attribute(variable_element(name), "valueReference").and_then(|v| v.parse().ok()).expect("valueReference")
}

/// The instantiation token, read from the model description.
pub fn guid() -> &'static str {
    let xml = model_description3();
    attribute(&xml[xml.find("<fmiModelDescription").expect("root element")..], "instantiationToken")
        .expect("instantiationToken")
}

/// A continuous state of the model description: its variable and how many values it has.
#[derive(Debug, Clone)]
pub struct State {
    pub name: String,
    pub vr: u32,
    pub size: usize,
}

/// The continuous states, in the order of ModelStructure's ContinuousStateDerivative
/// elements (each names a derivative, whose `derivative` attribute is its state's value
/// reference); an array's size is its Dimension's start.
pub fn states() -> &'static [State] {
    static STATES: OnceLock<Vec<State>> = OnceLock::new();
    STATES.get_or_init(|| {
        let xml = model_description3();
        let by_vr = |vr: &str| {
            let key = format!(" valueReference=\"{vr}\"");
            let at = xml.find(&key).unwrap_or_else(|| panic!("no variable of value reference {vr}"));
            &xml[xml[..at].rfind('<').expect("an element")..]
        };
        let mut states = Vec::new();
        for piece in xml.split("<ContinuousStateDerivative").skip(1) {
            let derivative = by_vr(attribute(piece, "valueReference").expect("valueReference"));
            let state = by_vr(attribute(derivative, "derivative").expect("a derivative's state"));
            let name = attribute(state, "name").expect("name").to_string();
            let body = &state[..state.find("</").unwrap_or(state.len())];
            let self_closed = state[..state.find('>').expect("closed")].ends_with('/');
            let size = match body.find("<Dimension ") {
                Some(d) if !self_closed => attribute(&body[d..], "start").and_then(|v| v.parse().ok()).expect("size"),
                _ => 1,
            };
            states.push(State { vr: attribute(state, "valueReference").unwrap().parse().unwrap(), name, size });
        }
        states
    })
}

/// The number of continuous state values (what fmi3GetNumberOfContinuousStates reports).
pub fn n_states() -> usize {
    states().iter().map(|s| s.size).sum()
}

/// The value references the tests use, read from the model description by name.
#[allow(non_snake_case)]
pub mod vr {
    macro_rules! vrs {
        ($($name:ident = $var:literal),* $(,)?) => {
            $(pub fn $name() -> u32 { super::vr_of($var) })*
        };
    }
    vrs! {
        CURRENT = "current",
        P_SUPPLY = "p_supply",
        F_LOAD = "F_load",
        P_BRAKE = "p_brake",
        Q_BRAKE = "Q_brake",
        BRAKE_LINE_P_0 = "brake_line.p",
        DER_SPOOL_X = "der(spool.x)",
        SPOOL_V = "spool.v",
        SOLVER_MAX_STEPS = "solver.max_steps",
        VALVE = "valve",
    }
}

/// The FMU's binary, loaded once per process.
fn library() -> &'static libloading::Library {
    static LIB: OnceLock<libloading::Library> = OnceLock::new();
    LIB.get_or_init(|| {
        let so = unpacked3().join("binaries/x86_64-linux/BrakePressureServoValve.so");
        unsafe { libloading::Library::new(&so) }.unwrap_or_else(|e| panic!("load {}: {e}", so.display()))
    })
}

/// The function pointer inside an `Option` of bindgen's `fmi3...TYPE`.
pub trait Pointer {
    type F: Copy;
}
impl<F: Copy> Pointer for Option<F> {
    type F = F;
}

/// `name` from the FMU's binary.
fn symbol<F: Copy>(name: &str) -> F {
    unsafe { *library().get::<F>(name.as_bytes()).unwrap_or_else(|e| panic!("the FMU exports {name}: {e}")) }
}

macro_rules! exports {
    ($($name:ident : $ty:ident),* $(,)?) => {
        /// The fmi3 functions the tests call, from the packaged FMU's binary; called as
        /// `f::fmi3DoStep(...)` (each a pointer loaded at its first use).
        #[allow(non_upper_case_globals)]
        pub mod f {
            use super::{sys, Pointer, LazyLock};
            $(pub static $name: LazyLock<<sys::$ty as Pointer>::F> = LazyLock::new(|| super::symbol(stringify!($name)));)*
        }
    };
}

exports! {
    fmi3GetVersion: fmi3GetVersionTYPE,
    fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE,
    fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE,
    fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE,
    fmi3FreeInstance: fmi3FreeInstanceTYPE,
    fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE,
    fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE,
    fmi3EnterEventMode: fmi3EnterEventModeTYPE,
    fmi3Terminate: fmi3TerminateTYPE,
    fmi3Reset: fmi3ResetTYPE,
    fmi3GetFloat32: fmi3GetFloat32TYPE,
    fmi3GetFloat64: fmi3GetFloat64TYPE,
    fmi3GetInt32: fmi3GetInt32TYPE,
    fmi3GetInt64: fmi3GetInt64TYPE,
    fmi3SetFloat64: fmi3SetFloat64TYPE,
    fmi3SetInt32: fmi3SetInt32TYPE,
    fmi3GetClock: fmi3GetClockTYPE,
    fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE,
    fmi3GetFMUState: fmi3GetFMUStateTYPE,
    fmi3SetFMUState: fmi3SetFMUStateTYPE,
    fmi3FreeFMUState: fmi3FreeFMUStateTYPE,
    fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE,
    fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE,
    fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE,
    fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE,
    fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE,
    fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE,
    fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE,
    fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE,
    fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE,
    fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE,
    fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE,
    fmi3SetTime: fmi3SetTimeTYPE,
    fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE,
    fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE,
    fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE,
    fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE,
    fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE,
    fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE,
    fmi3EnterStepMode: fmi3EnterStepModeTYPE,
    fmi3DoStep: fmi3DoStepTYPE,
}

pub const OK: u32 = sys::fmi3Status_fmi3OK;
pub const WARNING: u32 = sys::fmi3Status_fmi3Warning;
pub const DISCARD: u32 = sys::fmi3Status_fmi3Discard;
pub const ERROR: u32 = sys::fmi3Status_fmi3Error;

/// Messages received: (status, category, message).
#[derive(Default)]
pub struct Log(pub Mutex<Vec<(u32, String, String)>>);

unsafe extern "C" fn log_message(env: *mut c_void, status: u32, category: *const c_char, message: *const c_char) {
    let log = &*(env as *const Log);
    let text = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    log.0.lock().unwrap().push((status, text(category), text(message)));
}

/// The states an instance can be driven into, with the interface they belong to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum At {
    Instantiated,
    InitializationMode,
    /// Model Exchange.
    EventMode,
    /// Model Exchange.
    ContinuousTimeMode,
    /// Co-simulation.
    StepMode,
    /// Co-simulation, after a step that returned fmi3Discard.
    StepDiscarded,
    Terminated,
}

/// An FMI 3.0 instance and its log; freed on drop.
pub struct Inst {
    pub c: sys::fmi3Instance,
    pub log: Box<Log>,
    pub me: bool,
}

impl Inst {
    /// A new instance for Model Exchange (`me`) or co-simulation.
    pub fn new(me: bool) -> Inst {
        let log = Box::<Log>::default();
        let env = &*log as *const Log as *mut c_void;
        let name = CString::new("test").unwrap();
        let token = CString::new(guid()).unwrap();
        let c = unsafe {
            if me {
                f::fmi3InstantiateModelExchange(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    false,
                    false,
                    env,
                    Some(log_message),
                )
            } else {
                f::fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    token.as_ptr(),
                    null(),
                    false,
                    false,
                    false,
                    false,
                    null(),
                    0,
                    env,
                    Some(log_message),
                    None,
                )
            }
        };
        assert!(!c.is_null(), "instantiated");
        Inst { c, log, me }
    }

    /// A new instance of the interface `at` belongs to (co-simulation for the common
    /// states unless `me`), driven into `at`.
    pub fn at(at: At, me: bool) -> Inst {
        let me = me || matches!(at, At::EventMode | At::ContinuousTimeMode);
        let inst = Inst::new(me && !matches!(at, At::StepMode | At::StepDiscarded));
        let c = inst.c;
        unsafe {
            if at == At::Instantiated {
                return inst;
            }
            assert_eq!(f::fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0), OK);
            if at == At::InitializationMode {
                return inst;
            }
            assert_eq!(f::fmi3ExitInitializationMode(c), OK);
            match at {
                At::ContinuousTimeMode => assert_eq!(f::fmi3EnterContinuousTimeMode(c), OK),
                At::StepDiscarded => inst.discard_a_step(),
                At::Terminated => assert_eq!(f::fmi3Terminate(c), OK),
                _ => {}
            }
        }
        inst
    }

    /// A step the integrator cannot finish within one step attempt: fmi3Discard.
    fn discard_a_step(&self) {
        let (mut event, mut terminate, mut early, mut last) = (true, false, true, -1.0);
        unsafe {
            assert_eq!(f::fmi3SetInt32(self.c, &vr::SOLVER_MAX_STEPS(), 1, &1, 1), OK);
            assert_eq!(f::fmi3SetFloat64(self.c, &vr::CURRENT(), 1, &0.04, 1), OK);
            let status = f::fmi3DoStep(self.c, 0.0, 1.0, true, &mut event, &mut terminate, &mut early, &mut last);
            assert_eq!(status, DISCARD);
        }
        assert!(terminate && !event && !early, "terminateSimulation after the discarded step");
        assert!((0.0..1.0).contains(&last), "lastSuccessfulTime {last} before the step's end");
    }

    /// The instance's time, through the independent variable.
    pub fn time(&self) -> f64 {
        let mut t = f64::NAN;
        let status = unsafe { f::fmi3GetFloat64(self.c, &vr_time(), 1, &mut t, 1) };
        assert_eq!(status, OK);
        t
    }

    /// Messages of `status` logged so far.
    pub fn messages(&self, status: u32) -> Vec<String> {
        self.log.0.lock().unwrap().iter().filter(|m| m.0 == status).map(|m| m.2.clone()).collect()
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { f::fmi3FreeInstance(self.c) };
    }
}

/// The value reference of `time`.
pub fn vr_time() -> u32 {
    vr_of("time")
}

/// A NULL instance, for the functions that must refuse it.
pub fn null_instance() -> sys::fmi3Instance {
    null_mut()
}

/// The standard's legality of `name` in `at` for an instance of Model Exchange (`me`) or
/// co-simulation; `None` for what this FMU does not provide (always fmi3Error).
pub fn legal(name: &str, at: At, me: bool) -> Option<bool> {
    use At::*;
    let after_init = matches!(at, EventMode | ContinuousTimeMode | StepMode | StepDiscarded | Terminated);
    Some(match name {
        "fmi3EnterInitializationMode" => at == Instantiated,
        "fmi3ExitInitializationMode" => at == InitializationMode,
        // Co-simulation has Event Mode only with eventModeUsed, which this FMU refuses.
        "fmi3EnterEventMode" => at == ContinuousTimeMode,
        "fmi3Terminate" => matches!(at, EventMode | ContinuousTimeMode | StepMode | StepDiscarded),
        "fmi3Reset" | "fmi3GetFMUState" => true,
        "fmi3GetFloat64" | "fmi3GetInt32" | "fmi3GetInt64" => at == InitializationMode || after_init,
        "fmi3SetFloat64" => matches!(at, Instantiated | InitializationMode | EventMode | ContinuousTimeMode | StepMode),
        // solver.max_steps is a tunable parameter: not in Continuous-Time Mode.
        "fmi3SetInt32" => matches!(at, Instantiated | InitializationMode | EventMode | StepMode),
        "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
            matches!(at, InitializationMode | EventMode | ContinuousTimeMode | StepMode | Terminated)
        }
        "fmi3EnterContinuousTimeMode" | "fmi3UpdateDiscreteStates" => me && at == EventMode,
        "fmi3CompletedIntegratorStep" | "fmi3SetContinuousStates" => me && at == ContinuousTimeMode,
        "fmi3SetTime" => me && matches!(at, EventMode | ContinuousTimeMode),
        "fmi3GetContinuousStateDerivatives"
        | "fmi3GetContinuousStates"
        | "fmi3GetNominalsOfContinuousStates"
        | "fmi3GetEventIndicators" => {
            me && matches!(at, InitializationMode | EventMode | ContinuousTimeMode | Terminated)
        }
        "fmi3GetNumberOfContinuousStates" => me,
        "fmi3GetOutputDerivatives" => !me && matches!(at, StepMode | StepDiscarded | Terminated),
        "fmi3DoStep" => !me && at == StepMode,
        _ => return None,
    })
}

/// A small seeded generator (xorshift64*), for reproducible random calls.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}
