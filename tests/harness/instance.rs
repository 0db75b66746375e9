//! An instance of the packaged FMU with its recording logger, and the calls the tests
//! make through it.

use std::ffi::{c_char, c_void, CStr};
use std::ptr::null_mut;

use super::log::{calloc, free};
use super::{guid, logger, output_vrs, sys, var, Interface, Log, OK};

/// An instance with its logger; freed on drop.
pub struct Inst {
    pub c: sys::fmi2Component,
    /// The interface it was instantiated for.
    pub interface: Interface,
    pub log: Box<Log>,
    _callbacks: Box<sys::fmi2CallbackFunctions>,
}

// An instance is used by one thread at a time (moved, never shared).
unsafe impl Send for Inst {}

impl Inst {
    /// A new co-simulation instance named `name`; `c` is NULL if instantiation failed.
    pub fn try_new(name: &CStr, logging_on: bool) -> Inst {
        Inst::try_new_for(Interface::CoSimulation, name, logging_on)
    }

    /// A new instance of `interface` named `name`; `c` is NULL if instantiation failed.
    pub fn try_new_for(interface: Interface, name: &CStr, logging_on: bool) -> Inst {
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
            interface.fmu_type(),
            guid().as_ptr(),
            c"file:///nonexistent".as_ptr(),
            &*callbacks,
            0,
            logging_on as i32,
        ));
        Inst { c, interface, log, _callbacks: callbacks }
    }

    /// A new co-simulation instance in state Instantiated.
    pub fn new() -> Inst {
        Inst::new_for(Interface::CoSimulation)
    }

    /// A new Model Exchange instance in state Instantiated.
    pub fn model_exchange() -> Inst {
        Inst::new_for(Interface::ModelExchange)
    }

    /// A new instance of `interface` in state Instantiated.
    pub fn new_for(interface: Interface) -> Inst {
        let inst = Inst::try_new_for(interface, c"test", false);
        assert!(!inst.c.is_null(), "instantiation failed: {:?}", inst.last());
        inst
    }

    /// Instantiated and initialized at t = 0 with the start values.
    pub fn initialized() -> Inst {
        let inst = Inst::new();
        inst.init();
        inst
    }

    /// fmi2SetupExperiment(t0 = 0), fmi2EnterInitializationMode, fmi2ExitInitializationMode
    /// (to StepComplete, or for Model Exchange to EventMode).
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

/// Model Exchange: the continuous states and their derivatives.
impl Inst {
    /// fmi2EnterContinuousTimeMode (from EventMode).
    pub fn enter_continuous_time_mode(&self) {
        assert_eq!(call!(fmi2EnterContinuousTimeMode(self.c)), OK, "{:?}", self.last());
    }

    /// fmi2GetContinuousStates of all `nx` states.
    pub fn continuous_states(&self) -> Vec<f64> {
        let mut x = vec![f64::NAN; super::number_of_states()];
        assert_eq!(call!(fmi2GetContinuousStates(self.c, x.as_mut_ptr(), x.len())), OK, "{:?}", self.last());
        x
    }

    /// fmi2GetDerivatives of all `nx` states: the status and the values.
    pub fn derivatives(&self) -> (u32, Vec<f64>) {
        let mut dx = vec![f64::NAN; super::number_of_states()];
        let status = call!(fmi2GetDerivatives(self.c, dx.as_mut_ptr(), dx.len()));
        (status, dx)
    }

    /// fmi2SetContinuousStates.
    pub fn set_continuous_states(&self, x: &[f64]) -> u32 {
        call!(fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()))
    }

    /// fmi2SetTime.
    pub fn set_time(&self, t: f64) -> u32 {
        call!(fmi2SetTime(self.c, t))
    }
}
