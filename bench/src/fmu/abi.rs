//! The FMU's C ABI: the fmi2 functions, from the shared library (libloading) or linked into
//! this binary from the rlib (for the allocation counts), and an instance driven through them.

use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::null_mut;

use brake_pressure_servo_valve::interface::{vr, GUID};

pub type Comp = *mut c_void;
type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
type FixedLogger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

#[repr(C)]
pub struct Callbacks {
    logger: Option<Logger>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    env: *mut c_void,
}

unsafe extern "C" fn log_nothing(_: *mut c_void, _: *const c_char, _: c_int, _: *const c_char, _: *const c_char) {}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

type Instantiate =
    unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Comp;
type Setup = unsafe extern "C" fn(Comp, c_int, f64, f64, c_int, f64) -> c_int;
type Plain = unsafe extern "C" fn(Comp) -> c_int;
type FreeInst = unsafe extern "C" fn(Comp);
type SetReal = unsafe extern "C" fn(Comp, *const u32, usize, *const f64) -> c_int;
type GetReal = unsafe extern "C" fn(Comp, *const u32, usize, *mut f64) -> c_int;
type SetInt = unsafe extern "C" fn(Comp, *const u32, usize, *const c_int) -> c_int;
type SetDer = unsafe extern "C" fn(Comp, *const u32, usize, *const c_int, *const f64) -> c_int;
type DoStep = unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int;
type GetState = unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int;
type StateSize = unsafe extern "C" fn(Comp, *mut c_void, *mut usize) -> c_int;

#[derive(Clone, Copy)]
pub struct Api {
    instantiate: Instantiate,
    setup: Setup,
    enter_init: Plain,
    exit_init: Plain,
    free_instance: FreeInst,
    set_real: SetReal,
    get_real: GetReal,
    set_integer: SetInt,
    set_der: SetDer,
    do_step: DoStep,
    get_state: GetState,
    free_state: GetState,
    state_size: StateSize,
}

// The same functions linked into this binary from the rlib (for the allocation counts).
#[allow(non_snake_case)]
mod linked {
    use super::*;
    extern "C" {
        pub fn fmi2Instantiate(
            a: *const c_char,
            b: c_int,
            c: *const c_char,
            d: *const c_char,
            e: *const Callbacks,
            f: c_int,
            g: c_int,
        ) -> Comp;
        pub fn fmi2SetupExperiment(c: Comp, a: c_int, b: f64, d: f64, e: c_int, f: f64) -> c_int;
        pub fn fmi2EnterInitializationMode(c: Comp) -> c_int;
        pub fn fmi2ExitInitializationMode(c: Comp) -> c_int;
        pub fn fmi2FreeInstance(c: Comp);
        pub fn fmi2SetReal(c: Comp, v: *const u32, n: usize, x: *const f64) -> c_int;
        pub fn fmi2GetReal(c: Comp, v: *const u32, n: usize, x: *mut f64) -> c_int;
        pub fn fmi2SetInteger(c: Comp, v: *const u32, n: usize, x: *const c_int) -> c_int;
        pub fn fmi2SetRealInputDerivatives(c: Comp, v: *const u32, n: usize, o: *const c_int, x: *const f64) -> c_int;
        pub fn fmi2DoStep(c: Comp, t: f64, h: f64, n: c_int) -> c_int;
        pub fn fmi2GetFMUstate(c: Comp, s: *mut *mut c_void) -> c_int;
        pub fn fmi2FreeFMUstate(c: Comp, s: *mut *mut c_void) -> c_int;
        pub fn fmi2SerializedFMUstateSize(c: Comp, s: *mut c_void, n: *mut usize) -> c_int;
    }
}

impl Api {
    pub fn load(lib: &'static libloading::Library) -> Api {
        unsafe fn sym<T: Copy>(lib: &libloading::Library, name: &str) -> T {
            *unsafe { lib.get::<T>(name.as_bytes()) }.unwrap_or_else(|e| panic!("{name}: {e}"))
        }
        unsafe {
            Api {
                instantiate: sym(lib, "fmi2Instantiate"),
                setup: sym(lib, "fmi2SetupExperiment"),
                enter_init: sym(lib, "fmi2EnterInitializationMode"),
                exit_init: sym(lib, "fmi2ExitInitializationMode"),
                free_instance: sym(lib, "fmi2FreeInstance"),
                set_real: sym(lib, "fmi2SetReal"),
                get_real: sym(lib, "fmi2GetReal"),
                set_integer: sym(lib, "fmi2SetInteger"),
                set_der: sym(lib, "fmi2SetRealInputDerivatives"),
                do_step: sym(lib, "fmi2DoStep"),
                get_state: sym(lib, "fmi2GetFMUstate"),
                free_state: sym(lib, "fmi2FreeFMUstate"),
                state_size: sym(lib, "fmi2SerializedFMUstateSize"),
            }
        }
    }

    pub fn linked() -> Api {
        use linked::*;
        Api {
            instantiate: fmi2Instantiate,
            setup: fmi2SetupExperiment,
            enter_init: fmi2EnterInitializationMode,
            exit_init: fmi2ExitInitializationMode,
            free_instance: fmi2FreeInstance,
            set_real: fmi2SetReal,
            get_real: fmi2GetReal,
            set_integer: fmi2SetInteger,
            set_der: fmi2SetRealInputDerivatives,
            do_step: fmi2DoStep,
            get_state: fmi2GetFMUstate,
            free_state: fmi2FreeFMUstate,
            state_size: fmi2SerializedFMUstateSize,
        }
    }
}

pub struct Inst {
    api: Api,
    c: Comp,
    _cb: Box<Callbacks>,
}

// One instance is used by one thread at a time.
unsafe impl Send for Inst {}

fn ok(status: c_int, what: &str) {
    assert!(status == 0, "{what} returned {status}");
}

impl Inst {
    /// Instantiated, `segments` per line, initialized at t = 0 (0 mA, in equilibrium).
    pub fn new(api: Api, segments: i32) -> Inst {
        Inst::with_load(api, segments, 1)
    }

    /// As [`Inst::new`] with the parameter `load` (1 rig, 2 port).
    pub fn with_load(api: Api, segments: i32, load: i32) -> Inst {
        let fixed: FixedLogger = log_nothing;
        // SAFETY: the FMU calls the logger with exactly the fixed arguments and one vararg,
        // which log_nothing ignores (the C calling convention lets the callee ignore it).
        let logger = unsafe { std::mem::transmute::<FixedLogger, Logger>(fixed) };
        let cb = Box::new(Callbacks {
            logger: Some(logger),
            allocate: Some(calloc),
            free: Some(free),
            step_finished: None,
            env: null_mut(),
        });
        let name = CString::new("bench").unwrap();
        let guid = CString::new(GUID).unwrap();
        let c =
            unsafe { (api.instantiate)(name.as_ptr(), 1, guid.as_ptr(), c"file:///nonexistent".as_ptr(), &*cb, 0, 0) };
        assert!(!c.is_null(), "fmi2Instantiate failed");
        let inst = Inst { api, c, _cb: cb };
        unsafe {
            if segments != 4 {
                let vrs = [vr::BRAKE_LINE_SEGMENTS, vr::RETURN_LINE_SEGMENTS];
                ok((api.set_integer)(c, vrs.as_ptr(), 2, [segments, segments].as_ptr()), "fmi2SetInteger");
            }
            if load != 1 {
                ok((api.set_integer)(c, &vr::LOAD, 1, &load), "fmi2SetInteger");
            }
            ok((api.setup)(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
            ok((api.enter_init)(c), "fmi2EnterInitializationMode");
            ok((api.exit_init)(c), "fmi2ExitInitializationMode");
        }
        inst
    }

    pub fn set_current(&self, i: f64, slope: Option<f64>) {
        unsafe {
            ok((self.api.set_real)(self.c, &vr::CURRENT, 1, &i), "fmi2SetReal");
            if let Some(s) = slope {
                ok((self.api.set_der)(self.c, &vr::CURRENT, 1, &1, &s), "fmi2SetRealInputDerivatives");
            }
        }
    }

    pub fn step(&self, t: f64, h: f64) {
        ok(unsafe { (self.api.do_step)(self.c, t, h, 1) }, "fmi2DoStep");
    }

    /// Real variables by value reference.
    pub fn set(&self, vrs: &[u32], values: &[f64]) {
        ok(unsafe { (self.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }, "fmi2SetReal");
    }

    /// A Real variable by value reference.
    pub fn get(&self, vr: u32) -> f64 {
        let mut x = f64::NAN;
        ok(unsafe { (self.api.get_real)(self.c, &vr, 1, &mut x) }, "fmi2GetReal");
        x
    }

    pub fn p_brake(&self) -> f64 {
        let mut p = f64::NAN;
        ok(unsafe { (self.api.get_real)(self.c, &vr::P_BRAKE, 1, &mut p) }, "fmi2GetReal");
        p
    }

    pub fn serialized_size(&self) -> usize {
        let mut s = null_mut();
        let mut n = 0;
        unsafe {
            ok((self.api.get_state)(self.c, &mut s), "fmi2GetFMUstate");
            ok((self.api.state_size)(self.c, s, &mut n), "fmi2SerializedFMUstateSize");
            ok((self.api.free_state)(self.c, &mut s), "fmi2FreeFMUstate");
        }
        n
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        unsafe { (self.api.free_instance)(self.c) }
    }
}
