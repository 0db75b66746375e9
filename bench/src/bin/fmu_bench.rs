//! Benchmarks of the packaged FMU through its C ABI (`cargo xtask bench` runs this and
//! writes `validation/BENCHMARKS.md`).
//!
//! `fmu_bench SO_PATH` prints Markdown sections on stdout:
//! - wall time (best of several repetitions) and real-time factor of the 40 mA step over
//!   3 s (current 0 -> 40 mA at t = 0, from the equilibrium at 0 mA) with one doStep of
//!   3 s, 3000 doSteps of 1 ms and 30000 of 0.1 ms, and of the 40 mA ramp with 1 ms steps,
//!   through the shared library loaded with libloading; the integrator's work counters come
//!   from an in-process `Simulation` of the same problem (the FMU does not export them), and
//!   so does the accuracy: the largest |p_brake − p_brake_ref| over the 1 ms communication
//!   points, the reference being the same problem at rtol 1e-10;
//! - heap allocations per doStep, bytes per instance and per serialized state, counted by a
//!   global allocator around the same C ABI linked into this binary (the library as an rlib);
//! - throughput of independent instances on 1 and 2 threads;
//! - cost against the number of line segments;
//! - a time split of the 40 mA step with 3000 doSteps of 1 ms: per-call costs of the
//!   right-hand side and of the sparse factorizations and solves, timed in loops on states
//!   of the trajectory, times the run's counts, and the FMI layer as the C ABI run's wall
//!   time minus the in-process run's.
//!
//! The sections' headings are unnumbered; `cargo xtask bench` orders and numbers them.
//! `--times PATH` writes section 1's best wall times ("key seconds") and errors ("err_key
//! Pa") for `bench/scipy_bench.py`.
//!
//! `fmu_bench SO_PATH --profile` runs only the 40 mA step with 3000 doSteps of 1 ms, for
//! `valgrind --tool=callgrind`.

use std::alloc::{GlobalAlloc, Layout, System};
use std::ffi::{c_char, c_int, c_void, CString};
use std::ptr::null_mut;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use brake_pressure_servo_valve::interface::{vr, Inputs, Parameters, GUID};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;

// --- counting allocator ------------------------------------------------------------------

struct Counting;
static ALLOCS: AtomicU64 = AtomicU64::new(0);
static BYTES: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(l.size() as u64, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(l.size() as u64, Ordering::Relaxed);
        unsafe { System.alloc_zeroed(l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        BYTES.fetch_add(n.saturating_sub(l.size()) as u64, Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        BYTES.fetch_sub(l.size() as u64, Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counters() -> (u64, u64) {
    (ALLOCS.load(Ordering::SeqCst), BYTES.load(Ordering::SeqCst))
}

// --- the C ABI ---------------------------------------------------------------------------

type Comp = *mut c_void;
type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
type FixedLogger = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

#[repr(C)]
struct Callbacks {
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
struct Api {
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
    fn load(lib: &'static libloading::Library) -> Api {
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

    fn linked() -> Api {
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

struct Inst {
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
    fn new(api: Api, segments: i32) -> Inst {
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
            ok((api.setup)(c, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment");
            ok((api.enter_init)(c), "fmi2EnterInitializationMode");
            ok((api.exit_init)(c), "fmi2ExitInitializationMode");
        }
        inst
    }

    fn set_current(&self, i: f64, slope: Option<f64>) {
        unsafe {
            ok((self.api.set_real)(self.c, &vr::CURRENT, 1, &i), "fmi2SetReal");
            if let Some(s) = slope {
                ok((self.api.set_der)(self.c, &vr::CURRENT, 1, &1, &s), "fmi2SetRealInputDerivatives");
            }
        }
    }

    fn step(&self, t: f64, h: f64) {
        ok(unsafe { (self.api.do_step)(self.c, t, h, 1) }, "fmi2DoStep");
    }

    fn p_brake(&self) -> f64 {
        let mut p = f64::NAN;
        ok(unsafe { (self.api.get_real)(self.c, &vr::P_BRAKE, 1, &mut p) }, "fmi2GetReal");
        p
    }

    fn serialized_size(&self) -> usize {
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

// --- problems ----------------------------------------------------------------------------

#[derive(Clone, Copy)]
enum Problem {
    /// 0 -> 40 mA at t = 0, to 3 s, in `n` equal doSteps.
    Step(usize),
    /// 0 -> 40 mA over 1.5 s, hold 1.5 s, back over 1.5 s; 1 ms doSteps. `true`: the
    /// current's slope is passed with fmi2SetRealInputDerivatives (the exact ramp);
    /// `false`: the value at the start of each step is held (as fmpy does).
    Ramp(bool),
}

use bpsv_bench::ramp;

impl Problem {
    fn name(self) -> String {
        match self {
            Problem::Step(1) => "40 mA step, 1 doStep of 3 s".into(),
            Problem::Step(n) => format!("40 mA step, {n} doSteps of {} ms", 3000.0 / n as f64),
            Problem::Ramp(true) => "40 mA ramp, 4500 doSteps of 1 ms, input slope set".into(),
            Problem::Ramp(false) => "40 mA ramp, 4500 doSteps of 1 ms, input held per step".into(),
        }
    }
    fn key(self) -> String {
        match self {
            Problem::Step(n) => format!("step_{n}"),
            Problem::Ramp(true) => "ramp_slope".into(),
            Problem::Ramp(false) => "ramp_held".into(),
        }
    }
    fn t_end(self) -> f64 {
        match self {
            Problem::Step(_) => 3.0,
            Problem::Ramp(_) => 4.5,
        }
    }
    fn steps(self) -> usize {
        match self {
            Problem::Step(n) => n,
            Problem::Ramp(_) => 4500,
        }
    }

    /// Run on an initialized instance at t = 0; returns the final p_brake.
    fn run(self, inst: &Inst) -> f64 {
        let n = self.steps();
        let h = self.t_end() / n as f64;
        if let Problem::Step(_) = self {
            inst.set_current(0.04, None);
        }
        for k in 0..n {
            let t = k as f64 * h;
            match self {
                Problem::Step(_) => {}
                Problem::Ramp(slope) => {
                    let (i, s) = ramp(t);
                    inst.set_current(i, slope.then_some(s));
                }
            }
            inst.step(t, h);
        }
        inst.p_brake()
    }

    /// The same problem in-process, for the integrator's counters.
    fn counters(self, segments: i32) -> brake_pressure_servo_valve::solver::Statistics {
        self.in_process(segments, 1e-6, false).stats
    }

    /// Communication steps per 1 ms point of the accuracy metric (1 when a step is 1 ms or
    /// longer: then every communication point, for the single call of 3 s its end).
    fn metric_every(self) -> usize {
        let h = self.t_end() / self.steps() as f64;
        ((1e-3 / h).round() as usize).max(1)
    }

    /// The problem through an in-process `Simulation` with `rtol`, with exactly the input
    /// handling of [`Problem::run`]. With `record`: p_brake and the state at the metric's
    /// points (outside the timed part; without it the wall time is that of the bare run).
    fn in_process(self, segments: i32, rtol: f64, record: bool) -> InProcess {
        let mut params = Parameters::default();
        params.brake_line.segments = segments;
        params.return_line.segments = segments;
        params.solver.rtol = rtol;
        if rtol < 1e-6 {
            // The references: no step limit within a doStep (the one of 3 s).
            params.solver.max_steps = params.solver.max_steps.max(10_000_000);
        }
        let mut sim = Simulation::<Valve>::new(params).expect("simulation");
        sim.initialize(0.0, Inputs::default()).expect("initialize");
        let n = self.steps();
        let h = self.t_end() / n as f64;
        let every = self.metric_every();
        let (mut p_brake, mut states) = (Vec::new(), Vec::new());
        let mut excluded = Duration::ZERO;
        let t0 = Instant::now();
        if let Problem::Step(_) = self {
            sim.set_inputs(Inputs { current: 0.04, ..Inputs::default() }, Inputs::ZERO);
        }
        for k in 0..n {
            let t = k as f64 * h;
            if let Problem::Ramp(slope) = self {
                let (i, s) = ramp(t);
                let s = if slope { s } else { 0.0 };
                sim.set_inputs(Inputs { current: i, ..Inputs::default() }, Inputs { current: s, ..Inputs::ZERO });
            }
            // fmi2DoStep(t, h) ends on t + h (not always (k + 1)·h in floating point).
            sim.advance(t + h).expect("advance");
            if record && (k + 1) % every == 0 {
                let r = Instant::now();
                p_brake.push(sim.outputs().p_brake);
                states.push(sim.state().to_vec());
                excluded += r.elapsed();
            }
        }
        let wall = t0.elapsed() - excluded;
        InProcess { stats: sim.stats(), p_brake, states, wall, p_end: sim.outputs().p_brake }
    }
}

/// An in-process run (see [`Problem::in_process`]).
struct InProcess {
    stats: brake_pressure_servo_valve::solver::Statistics,
    /// p_brake [Pa] and the state at the metric's points (empty unless recorded).
    p_brake: Vec<f64>,
    states: Vec<Vec<f64>>,
    wall: Duration,
    p_end: f64,
}

/// `x` to `digits` significant digits, in plain notation from 1e-3 to 1e6.
fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        format!("{:.*}", (digits as i32 - 1 - e).max(0) as usize, x)
    } else {
        format!("{:.*e}", digits - 1, x)
    }
}

/// Largest |a − b| over the points.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// Best wall time of `reps` runs (at least one, at most as many as fit in `budget`), each
/// on a fresh instance (instantiation and initialization not timed).
fn best_time(api: Api, problem: Problem, segments: i32, budget: Duration, max_reps: usize) -> (Duration, usize, f64) {
    let started = Instant::now();
    let mut best = Duration::MAX;
    let mut reps = 0;
    let mut p_end = f64::NAN;
    while reps < max_reps && (reps == 0 || started.elapsed() < budget) {
        let inst = Inst::new(api, segments);
        let t0 = Instant::now();
        let p = problem.run(&inst);
        best = best.min(t0.elapsed());
        assert!(p.is_finite());
        p_end = p;
        reps += 1;
    }
    (best, reps, p_end)
}

fn main() {
    let so = std::env::args().nth(1).expect("usage: fmu_bench PATH/TO/BrakePressureServoValve.so [--quick]");
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    // --times PATH: the best wall times of section 1 as "key seconds" lines (for scipy_bench.py).
    let times_path = args.iter().position(|a| a == "--times").and_then(|k| args.get(k + 1)).cloned();
    let mut times = String::new();
    let budget = Duration::from_secs_f64(if quick { 0.3 } else { 2.0 });
    let lib: &'static libloading::Library =
        Box::leak(Box::new(unsafe { libloading::Library::new(&so) }.expect("load the FMU's shared library")));
    let api = Api::load(lib);
    if args.iter().any(|a| a == "--profile") {
        // One 40 mA step with 3000 doSteps of 1 ms, for `valgrind --tool=callgrind`.
        let inst = Inst::new(api, 4);
        println!("p_brake {}", Problem::Step(3000).run(&inst));
        return;
    }

    // 1. wall time through the C ABI, counters and accuracy in-process.
    println!("## Through the C ABI (rtol 1e-6, 4 + 4 line segments, TSBPSV)\n");
    println!("Wall time: best of the repetitions that fit in {:.1} s (at most 20), each on a fresh instance; instantiation and initialization not timed. Counters: an in-process `Simulation` of the same problem.", budget.as_secs_f64());
    println!("\np_brake error: the largest |p_brake − p_brake_ref| over the 1 ms communication points (1 doStep of 3 s: the final value only; 0.1 ms steps: every 10th point), of an in-process `Simulation` at rtol 1e-6 with the C ABI run's input handling, the reference being the same problem at rtol 1e-10 (the metric of the scipy comparison).\n");
    println!("| problem | wall [ms] | reps | real-time factor | per doStep [µs] | steps (rejected) | RHS | Jacobians | LU | final p_brake [MPa] | p_brake error [Pa] |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let problems =
        [Problem::Step(1), Problem::Step(3000), Problem::Step(30000), Problem::Ramp(true), Problem::Ramp(false)];
    let mut step_1ms = Duration::ZERO;
    let mut abi_vs_sim = (0.0, String::new());
    let mut ref_vs_ref: Option<f64> = None;
    for p in problems {
        let (wall, reps, p_end) = best_time(api, p, 4, budget, 20);
        times += &format!("{} {}\n", p.key(), wall.as_secs_f64());
        if let Problem::Step(3000) = p {
            step_1ms = wall;
        }
        let run = p.in_process(4, 1e-6, true);
        let reference = p.in_process(4, 1e-10, true);
        let err = max_diff(&run.p_brake, &reference.p_brake);
        times += &format!("err_{} {:e}\n", p.key(), err);
        if (run.p_end - p_end).abs() >= abi_vs_sim.0 {
            abi_vs_sim = ((run.p_end - p_end).abs(), p.name());
        }
        if let Problem::Step(3000) = p {
            // Is the reference converged? The same problem a decade tighter.
            let tighter = p.in_process(4, 1e-11, true);
            ref_vs_ref = Some(max_diff(&tighter.p_brake, &reference.p_brake));
        }
        let s = run.stats;
        println!(
            "| {} | {:.3} | {} | {:.0} | {:.2} | {} ({}) | {} | {} | {} | {:.6} | {} |",
            p.name(),
            wall.as_secs_f64() * 1e3,
            reps,
            p.t_end() / wall.as_secs_f64(),
            wall.as_secs_f64() * 1e6 / p.steps() as f64,
            s.accepted_steps,
            s.rejected_steps,
            s.rhs_evaluations,
            s.jacobian_evaluations,
            s.lu_factorizations,
            p_end / 1e6,
            sig(err, 3)
        );
        eprintln!("fmu_bench: {} done", p.name());
    }
    println!();
    println!(
        "The in-process runs at rtol 1e-6 end on the C ABI runs' final p_brake to {} Pa (the largest difference, {}){}.\n",
        sig(abi_vs_sim.0, 2),
        abi_vs_sim.1,
        ref_vs_ref.map(|d| format!("; the reference of the 1 ms step differs from the same problem at rtol 1e-11 by {} Pa at most", sig(d, 2))).unwrap_or_default()
    );
    if let Some(path) = times_path {
        std::fs::write(&path, &times).expect("write the times file");
    }

    // 3. allocations through the C ABI linked in-process.
    println!("## Heap allocations (the C ABI linked into the benchmark, counting global allocator)\n");
    let linked_api = Api::linked();
    let (a0, b0) = counters();
    let inst = Inst::new(linked_api, 4);
    let (a1, b1) = counters();
    let state_bytes = inst.serialized_size();
    let (a2, _) = counters();
    inst.set_current(0.04, None);
    let (a3, _) = counters();
    for k in 0..3000 {
        inst.step(k as f64 * 1e-3, 1e-3);
    }
    let (a4, b4) = counters();
    drop(inst);
    let inst = Inst::new(linked_api, 4);
    let (a5, _) = counters();
    for k in 0..4500 {
        let t = k as f64 * 1e-3;
        let (i, s) = ramp(t);
        inst.set_current(i, Some(s));
        inst.step(t, 1e-3);
    }
    let (a6, _) = counters();
    drop(inst);
    println!("| quantity | value |");
    println!("|---|---:|");
    println!("| heap held by one initialized instance (instantiate + initialize) [bytes] | {} |", b1 - b0);
    println!("| allocations to instantiate and initialize | {} |", a1 - a0);
    println!("| serialized FMU state (fmi2SerializedFMUstateSize) [bytes] | {state_bytes} |");
    println!("| allocations of fmi2GetFMUstate + size + free | {} |", a2 - a1);
    println!(
        "| allocations per doStep, 40 mA step, 3000 × 1 ms | {:.3} ({} in all; heap change {} bytes) |",
        (a4 - a3) as f64 / 3000.0,
        a4 - a3,
        b4 as i64 - b1 as i64
    );
    println!(
        "| allocations per doStep + fmi2SetReal + fmi2SetRealInputDerivatives, ramp, 4500 × 1 ms | {:.3} ({} in all) |",
        (a6 - a5) as f64 / 4500.0,
        a6 - a5
    );
    println!();

    // 4a. throughput on 1 and 2 threads.
    println!("## Throughput and line segments\n");
    // Rounds alternate 1 and 2 threads after a warm-up; the best round of each counts
    // (a round is short, so a slower clock or another process in one round shows up).
    let (per_thread, rounds) = if quick { (10, 2) } else { (40, 9) };
    let mut rate = [0.0f64; 2];
    let round = |threads: usize| {
        let t0 = Instant::now();
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    for _ in 0..per_thread {
                        let inst = Inst::new(api, 4);
                        Problem::Step(3000).run(&inst);
                    }
                });
            }
        });
        (threads * per_thread) as f64 / t0.elapsed().as_secs_f64()
    };
    round(2);
    for _ in 0..rounds {
        for threads in [1usize, 2] {
            rate[threads - 1] = rate[threads - 1].max(round(threads));
        }
    }
    println!("Independent instances, each the 40 mA step with 3000 doSteps of 1 ms (including instantiation), {per_thread} per thread; best of {rounds} alternating rounds after a warm-up:\n");
    println!("| threads | runs/s | simulated s per wall s | speed-up |");
    println!("|---:|---:|---:|---:|");
    for (k, r) in rate.iter().enumerate() {
        println!("| {} | {:.1} | {:.0} | {:.2} |", k + 1, r, r * 3.0, r / rate[0]);
    }
    println!();

    // 4b. line segments.
    println!("40 mA step, 3000 doSteps of 1 ms, segments per line (brake and return alike):\n");
    println!("| segments | states | wall [ms] | real-time factor | steps | RHS | Jacobians | LU | wall / wall(4) |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for seg in [1, 2, 4, 8, 16] {
        let (wall, _, _) = best_time(api, Problem::Step(3000), seg, budget, 10);
        let s = Problem::Step(3000).counters(seg);
        let states = 10 + 2 * (2 * seg as usize + 1);
        println!(
            "| {seg} | {states} | {:.3} | {:.0} | {} | {} | {} | {} | {:.2} |",
            wall.as_secs_f64() * 1e3,
            3.0 / wall.as_secs_f64(),
            s.accepted_steps,
            s.rhs_evaluations,
            s.jacobian_evaluations,
            s.lu_factorizations,
            wall.as_secs_f64() / step_1ms.as_secs_f64()
        );
    }
    println!();

    // The time split of the 40 mA step with 3000 doSteps of 1 ms.
    time_split(api, quick);
    eprintln!("fmu_bench: done");
}

// --- time split ----------------------------------------------------------------------------

/// Smallest time per call of `f` over `batches` batches of `calls` calls each.
fn per_call(batches: usize, calls: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..batches {
        let t0 = Instant::now();
        for _ in 0..calls {
            f();
        }
        best = best.min(t0.elapsed().as_secs_f64() / calls as f64);
    }
    best
}

/// `## Time split`: measured per-call costs of the right-hand side, the sparse factorizations
/// and solves on ~30 states of the 40 mA step (3000 doSteps of 1 ms), times the run's call
/// counts; the FMI layer as the C ABI run's wall time minus the in-process run's.
fn time_split(api: Api, quick: bool) {
    use brake_pressure_servo_valve::model::Valve;
    use brake_pressure_servo_valve::solver::sparse::Symbolic;
    use nalgebra::Complex;
    use std::hint::black_box;
    const GAMMA: f64 = 3.637834252744496;
    const ALPHA: f64 = 2.681082873627752;
    const BETA: f64 = 3.050430199247411;
    const H: f64 = 1e-3;

    let problem = Problem::Step(3000);
    // States along the trajectory: ~30 of the 1 ms points, spaced logarithmically in time.
    let recorded = problem.in_process(4, 1e-6, true);
    let stats = recorded.stats;
    let mut picks: Vec<usize> = (0..30).map(|k| (3000f64.powf(k as f64 / 29.0)).round() as usize - 1).collect();
    picks.dedup();
    let states: Vec<&Vec<f64>> = picks.iter().map(|&k| &recorded.states[k]).collect();
    let valve = Valve::new(Parameters::default()).expect("valve");
    let n = valve.dim();
    let u = Inputs { current: 0.04, ..Inputs::default() };
    let nominal = valve.nominal();
    let pattern = valve.jacobian_pattern();
    let sym = Symbolic::new(n, &pattern).expect("symbolic");
    let (batches, rhs_reps, la_reps) = if quick { (3, 300, 300) } else { (7, 2000, 2000) };

    // (a) the right-hand side.
    let mut dx = vec![0.0; n];
    let t_rhs = per_call(batches, rhs_reps, || {
        for x in &states {
            valve.derivatives(black_box(x), black_box(&u), &mut dx);
            black_box(&mut dx);
        }
    }) / states.len() as f64;

    // (b) the iteration matrices of those states: J by central differences on the pattern.
    let mut real_mats = Vec::new();
    let mut cplx_mats = Vec::new();
    let mut weights_of = Vec::new();
    let mut rhs_of = Vec::new();
    let mut fails = 0;
    let fr = GAMMA / H;
    let fc = Complex::new(ALPHA / H, -BETA / H);
    for x in &states {
        let w: Vec<f64> = (0..n).map(|i| nominal[i] + x[i].abs()).collect();
        let mut jac = vec![0.0; n * n]; // column-major
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        let mut xp = x.to_vec();
        for j in 0..n {
            let d = 6e-6 * w[j];
            xp[j] = x[j] + d;
            valve.derivatives(&xp, &u, &mut fp);
            xp[j] = x[j] - d;
            valve.derivatives(&xp, &u, &mut fm);
            xp[j] = x[j];
            for &(i, jj) in &pattern {
                if jj == j {
                    jac[i + j * n] = (fp[i] - fm[i]) / (2.0 * d);
                }
            }
        }
        let mut vr = vec![0.0; sym.slots()];
        let mut vc = vec![Complex::new(0.0, 0.0); sym.slots()];
        for (i, j, slot) in sym.entries() {
            vr[slot] = -jac[i + j * n];
            vc[slot] = Complex::new(-jac[i + j * n], 0.0);
        }
        for i in 0..n {
            vr[sym.diag_slot(i)] += fr;
            vc[sym.diag_slot(i)] += fc;
        }
        let mut work = vec![0.0; 2 * n];
        let (mut tr, mut tc) = (vr.clone(), vc.clone());
        if sym.factor(&mut tr, &w, &mut work).is_err() || sym.factor(&mut tc, &w, &mut work).is_err() {
            fails += 1;
            continue;
        }
        let mut f = vec![0.0; n];
        valve.derivatives(x, &u, &mut f);
        real_mats.push(vr);
        cplx_mats.push(vc);
        weights_of.push(w);
        rhs_of.push(f);
    }
    let m = real_mats.len().max(1) as f64;
    let mut work = vec![0.0; 2 * n];
    let mut vr = vec![0.0; sym.slots()];
    let mut vc = vec![Complex::new(0.0, 0.0); sym.slots()];
    let t_fr = per_call(batches, la_reps, || {
        for (a, w) in real_mats.iter().zip(&weights_of) {
            vr.copy_from_slice(a);
            let _ = black_box(sym.factor(&mut vr, w, &mut work));
        }
    }) / m;
    let t_fc = per_call(batches, la_reps, || {
        for (a, w) in cplx_mats.iter().zip(&weights_of) {
            vc.copy_from_slice(a);
            let _ = black_box(sym.factor(&mut vc, w, &mut work));
        }
    }) / m;
    // Factored once, for the solves.
    let real_lu: Vec<Vec<f64>> = real_mats
        .iter()
        .zip(&weights_of)
        .map(|(a, w)| {
            let mut v = a.clone();
            sym.factor(&mut v, w, &mut work).unwrap();
            v
        })
        .collect();
    let cplx_lu: Vec<Vec<Complex<f64>>> = cplx_mats
        .iter()
        .zip(&weights_of)
        .map(|(a, w)| {
            let mut v = a.clone();
            sym.factor(&mut v, w, &mut work).unwrap();
            v
        })
        .collect();
    let mut br = vec![0.0; n];
    let mut bc = vec![Complex::new(0.0, 0.0); n];
    let t_sr = per_call(batches, la_reps, || {
        for (lu, f) in real_lu.iter().zip(&rhs_of) {
            br.copy_from_slice(f);
            sym.solve(black_box(lu), &mut br);
            black_box(&mut br);
        }
    }) / m;
    let t_sc = per_call(batches, la_reps, || {
        for (lu, f) in cplx_lu.iter().zip(&rhs_of) {
            for (b, &v) in bc.iter_mut().zip(f) {
                *b = Complex::new(v, 0.5 * v);
            }
            sym.solve(black_box(lu), &mut bc);
            black_box(&mut bc);
        }
    }) / m;

    // (c) the FMI layer: C ABI run minus in-process run, best of `reps` each, interleaved.
    let reps = if quick { 5 } else { 15 };
    let (mut abi, mut sim) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps {
        let inst = Inst::new(api, 4);
        let t0 = Instant::now();
        black_box(problem.run(&inst));
        abi = abi.min(t0.elapsed().as_secs_f64());
        drop(inst);
        sim = sim.min(problem.in_process(4, 1e-6, false).wall.as_secs_f64());
    }

    let real_solves = stats.newton_iterations + stats.accepted_steps + stats.rejected_steps;
    let cplx_solves = stats.newton_iterations;
    let rows: Vec<(String, String, String, f64)> = vec![
        (
            "model right-hand side (`Valve::derivatives`; also those of the FD Jacobians)".into(),
            format!("{:.3}", t_rhs * 1e6),
            stats.rhs_evaluations.to_string(),
            t_rhs * stats.rhs_evaluations as f64,
        ),
        (
            "real sparse factorization, GAMMA/h I − J".into(),
            format!("{:.3}", t_fr * 1e6),
            stats.lu_factorizations.to_string(),
            t_fr * stats.lu_factorizations as f64,
        ),
        (
            "complex sparse factorization, (ALPHA − i BETA)/h I − J".into(),
            format!("{:.3}", t_fc * 1e6),
            stats.lu_factorizations.to_string(),
            t_fc * stats.lu_factorizations as f64,
        ),
        (
            "real solve (Newton iterations + accepted + rejected steps)".into(),
            format!("{:.3}", t_sr * 1e6),
            real_solves.to_string(),
            t_sr * real_solves as f64,
        ),
        (
            "complex solve (Newton iterations)".into(),
            format!("{:.3}", t_sc * 1e6),
            cplx_solves.to_string(),
            t_sc * cplx_solves as f64,
        ),
        ("FMI layer (C ABI run − in-process `Simulation` run)".into(), "—".into(), "3000 doSteps".into(), abi - sim),
    ];
    let accounted: f64 = rows.iter().map(|r| r.3).sum();
    let rest = abi - accounted;
    let linalg: f64 = rows[1..5].iter().map(|r| r.3).sum();
    println!("## Time split (measured per-call costs × calls, 40 mA step, 3000 doSteps of 1 ms)\n");
    println!(
        "Estimates, not a profile: the callgrind split above counts instructions, which understates the right-hand side (square roots and divisions, few instructions per cycle). \
         Here each part's cost per call is timed in a tight loop (best of {batches} batches) on {} states sampled along the trajectory (1 ms points spaced logarithmically from 1 ms to 3 s), \
         {rhs_reps} × {} calls of `Valve::derivatives` per batch and {la_reps} × {} of each sparse factorization (`solver::sparse::Symbolic` on `Valve::jacobian_pattern()`, weights nominal + |x|, \
         including a copy of the unfactored values) and solve, on the iteration matrices with h = 1 ms and J by central differences, and multiplied by the run's counts \
         (in-process `Simulation`, rtol 1e-6: {} accepted, {} rejected steps, {} Newton iterations, {} dense fallbacks); one LU of the counters is one real plus one complex factorization. \
         The FMI layer is the C ABI run's wall time minus the in-process run's (best of {reps} each, interleaved); the rest is the C ABI run's wall time minus all the rows above. \
         The per-call costs are those of a warm cache in a loop over few states, so the rest also absorbs the difference to the costs inside the integrator.{}\n",
        states.len(),
        states.len(),
        real_mats.len(),
        stats.accepted_steps,
        stats.rejected_steps,
        stats.newton_iterations,
        stats.dense_fallbacks,
        if fails > 0 { format!(" {fails} of the sampled states' matrices failed the sparse factorization's growth test and are left out of (b).") } else { String::new() }
    );
    println!("| part | per call [µs] | calls | time [ms] | share |");
    println!("|---|---:|---:|---:|---:|");
    for (name, pc, calls, t) in &rows {
        println!("| {name} | {pc} | {calls} | {:.3} | {:.1} % |", t * 1e3, 100.0 * t / abi);
    }
    println!(
        "| rest of the integrator (vector operations, error control) | — | — | {:.3} | {:.1} % |",
        rest * 1e3,
        100.0 * rest / abi
    );
    println!("| all: the C ABI run (best of {reps}) | — | — | {:.3} | 100 % |", abi * 1e3);
    println!();
    println!(
        "Linear algebra together: {:.3} ms ({:.1} %). The in-process run takes {:.3} ms.{}\n",
        linalg * 1e3,
        100.0 * linalg / abi,
        sim * 1e3,
        if abi - sim <= 0.0 || rest <= 0.0 {
            " A negative row is a difference of measurements below their noise: that part costs less than the timing can resolve here."
        } else {
            ""
        }
    );
}
