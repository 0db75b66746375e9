//! What the FMI 3.0 tests share: instances made through the exported fmi3 functions of the
//! library (the same code the packaged FMU's binary exports), their log, and the states of
//! the FMI 3.0 state machine an instance can be driven into.

#![allow(dead_code, unused_imports)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

pub use brake_pressure_servo_valve::fmu::fmi3_exports as f;
pub use brake_pressure_servo_valve::interface::{vr, GUID, STATES};
pub use fmi_sys::fmi3 as sys;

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
        let token = CString::new(GUID).unwrap();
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
            assert_eq!(f::fmi3SetInt32(self.c, &vr::SOLVER_MAX_STEPS, 1, &1, 1), OK);
            assert_eq!(f::fmi3SetFloat64(self.c, &vr::CURRENT, 1, &0.04, 1), OK);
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
    brake_pressure_servo_valve::interface::TIME_VR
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
