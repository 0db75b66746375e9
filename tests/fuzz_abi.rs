//! Fuzzing of the packaged FMU's C ABI: seeded random sequences of fmi2 calls with random
//! arguments (NULL pointers, unknown value references, NaN, ±inf, huge and tiny values,
//! zero, negative and NaN step sizes, wrong communication points, random, damaged and
//! re-sealed serialized states, foreign pointers) over a few instances and FMU states at a
//! time.
//!
//! A shadow of each instance's state machine (from the standard's table in `harness`)
//! checks every answer: forbidden calls return fmi2Error with a message naming the
//! function; every fmi2Warning, fmi2Discard or fmi2Error comes with a message; no call
//! returns anything else; outputs are finite; the logger's contract holds (format "%s",
//! category matching the status, no panic inside the FMU); no call takes longer than a
//! watchdog allows.
//!
//! The suite runs a short seeded campaign. A long one:
//!
//! ```sh
//! BPSV_FUZZ_CALLS=10000000 BPSV_FUZZ_SEED=1 cargo test --release --test fuzz_abi -- --nocapture
//! ```
//!
//! (`BPSV_FUZZ_CALLS`: calls to make at least; `BPSV_FUZZ_SEED`: first sequence seed, each
//! sequence `i` uses seed + i, so a failure names the seed that reproduces it;
//! `BPSV_FUZZ_SLOWEST`: how many of the slowest calls to report, 8 by default.) Every call
//! is timed: the summary gives the wall time per function and the slowest calls, each with
//! its seed, its call number and the instance's parameters and inputs that differ from
//! their start values (asked of the instance after the call; where it refuses, those the
//! fuzzer set), as `name=value` ready to be taken into a test.

mod common;
#[macro_use]
mod harness;

use std::collections::HashMap;
use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use harness::*;

/// What the fuzzer believes about an instance or an FMU state.
#[derive(Clone, Debug)]
struct Shadow {
    state: St,
    /// The instance's time, when known.
    t: Option<f64>,
    /// Parameter values set since fmi2Instantiate / fmi2Reset, when known.
    params: Option<HashMap<u32, f64>>,
    /// Input values set since fmi2Instantiate / fmi2Reset, when known.
    inputs: Option<HashMap<u32, f64>>,
}

impl Shadow {
    fn fresh() -> Shadow {
        Shadow { state: St::Instantiated, t: Some(0.0), params: Some(HashMap::new()), inputs: Some(HashMap::new()) }
    }

    /// The parameters and inputs set, as `name=value` (shortest round-trip form, so that a
    /// test can take them over), for the slowest-call report.
    fn settings(&self) -> String {
        let value = |x: f64| if x.fract() == 0.0 && x.abs() < 1e6 { format!("{x}") } else { format!("{x:e}") };
        let name = |vr: u32, bases: &[Base]| {
            variables()
                .iter()
                .find(|v| v.vr == vr && bases.contains(&v.base))
                .map_or(format!("vr{vr}"), |v| v.name.clone())
        };
        let mut out = Vec::new();
        match &self.params {
            Some(p) => {
                out.extend(p.iter().map(|(&vr, x)| format!("{}={}", name(vr, &[Base::Real, Base::Integer]), value(*x))))
            }
            None => out.push("parameters unknown (restored state)".to_string()),
        }
        match &self.inputs {
            Some(u) => out.extend(u.iter().map(|(&vr, x)| format!("{}={}", name(vr, &[Base::Real]), value(*x)))),
            None => out.push("inputs unknown (restored state)".to_string()),
        }
        out.sort();
        out.join(" ")
    }

    fn param(&self, name: &str) -> Option<f64> {
        let v = var(name);
        match &self.params {
            Some(p) => Some(p.get(&v.vr).copied().or(v.start).unwrap_or(f64::NAN)),
            None => None,
        }
    }

    /// Some parameter is outside its bounds (as far as known).
    fn params_out_of_bounds(&self) -> bool {
        self.params
            .as_ref()
            .is_some_and(|p| p.iter().any(|(vr, x)| variables().iter().any(|v| v.vr == *vr && !v.in_bounds(*x))))
    }
}

struct Slot {
    inst: Inst,
    shadow: Shadow,
}

struct Snap {
    ptr: sys::fmi2FMUstate,
    shadow: Shadow,
}

/// One call, for the report of a failure (printed with Debug).
#[allow(dead_code)]
#[derive(Clone, Debug, Default)]
struct Trace {
    what: &'static str,
    slot: usize,
    a: f64,
    b: f64,
    n: usize,
    status: u32,
}

#[derive(Default)]
struct Stats {
    calls: u64,
    sequences: u64,
    by_status: [u64; 6],
    steps_ok: u64,
    steps_discarded: u64,
    blobs_accepted: u64,
    blobs_refused: u64,
    /// The slowest calls, slowest first, at most `keep_slowest`.
    slowest: Vec<Slow>,
    keep_slowest: usize,
    /// Per function: calls, total and longest wall time.
    by_function: HashMap<&'static str, (u64, Duration, Duration)>,
}

/// One of the slowest calls, with what reproduces it.
struct Slow {
    elapsed: Duration,
    what: &'static str,
    seed: u64,
    /// Call number within the campaign.
    call: u64,
    status: u32,
    a: f64,
    b: f64,
    /// The instance's state before the call and its time, when known.
    state: St,
    t: Option<f64>,
    /// Parameters and inputs set on the instance before the call.
    settings: String,
}

/// Progress seen by the watchdog.
struct Progress {
    calls: AtomicU64,
    seed: AtomicU64,
}

struct World<'a> {
    rng: Rng,
    seed: u64,
    slots: Vec<Option<Slot>>,
    snaps: Vec<Snap>,
    /// Serialized states made by the FMU, with what they record.
    blobs: Vec<(Vec<u8>, Shadow)>,
    trace: Vec<Trace>,
    stats: &'a mut Stats,
    progress: &'a Progress,
    /// Memory that is no FMU object: a foreign pointer must be refused, not used.
    foreign: Vec<u64>,
}

const CATEGORY_NAMES: [&CStr; 9] = [
    c"logEvents",
    c"logStatusWarning",
    c"logStatusDiscard",
    c"logStatusError",
    c"logStatusFatal",
    c"logAll",
    c"",
    c"log%s%n%x",
    c"logEventsX",
];

impl World<'_> {
    fn fail(&self, message: String) -> ! {
        let tail: Vec<String> = self.trace.iter().rev().take(25).rev().map(|t| format!("  {t:?}")).collect();
        let logs: Vec<String> = self
            .slots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.as_ref().map(|s| format!("  slot {i} ({:?}): {:?}", s.shadow.state, s.inst.last())))
            .collect();
        panic!("seed {}: {message}\nlast calls:\n{}\nlast messages:\n{}", self.seed, tail.join("\n"), logs.join("\n"));
    }

    fn record(&mut self, what: &'static str, slot: usize, a: f64, b: f64, n: usize) {
        if self.trace.len() >= 64 {
            self.trace.drain(..32);
        }
        self.trace.push(Trace { what, slot, a, b, n, status: u32::MAX });
    }

    /// Checks one call's status against the shadow's expectations, counts it, and logs.
    /// `expect_error`: the call must fail; `allow_error`: it may.
    fn checked(&mut self, slot: usize, f: F, status: u32, logged_before: usize, expect_error: bool, elapsed: Duration) {
        self.stats.calls += 1;
        self.progress.calls.fetch_add(1, Ordering::Relaxed);
        if let Some(t) = self.trace.last_mut() {
            t.status = status;
        }
        let what = self.trace.last().map_or("", |t| t.what);
        let e = self.stats.by_function.entry(what).or_default();
        (e.0, e.1, e.2) = (e.0 + 1, e.1 + elapsed, e.2.max(elapsed));
        let keep = self.stats.keep_slowest;
        if keep > 0 && (self.stats.slowest.len() < keep || elapsed > self.stats.slowest[keep - 1].elapsed) {
            let (a, b) = self.trace.last().map_or((0.0, 0.0), |t| (t.a, t.b));
            let (state, t, settings) = match self.slots[slot].as_ref() {
                Some(s) => {
                    // Asked without a trace in the log: the checks that follow read it.
                    let saved = s.inst.log.0.lock().map(|d| (d.count, d.last.clone(), d.all.len())).unwrap();
                    let asked = asked_settings(s.inst.c);
                    let mut d = s.inst.log.0.lock().unwrap();
                    (d.count, d.last) = (saved.0, saved.1);
                    d.all.truncate(saved.2);
                    drop(d);
                    (s.shadow.state, s.shadow.t, asked.unwrap_or_else(|| s.shadow.settings()))
                }
                None => (St::Instantiated, None, String::new()),
            };
            let slow =
                Slow { elapsed, what, seed: self.seed, call: self.stats.calls, status, a, b, state, t, settings };
            let at = self.stats.slowest.partition_point(|s| s.elapsed >= elapsed);
            self.stats.slowest.insert(at, slow);
            self.stats.slowest.truncate(keep);
        }
        if status > ERROR {
            self.fail(format!("{} returned {status}", f.name()));
        }
        self.stats.by_status[status as usize] += 1;
        let Some(s) = self.slots[slot].as_ref() else { return };
        let state = s.shadow.state;
        if !allowed(Interface::CoSimulation, f, state) && status != ERROR {
            self.fail(format!("{} in {state:?} returned {status}, the standard forbids it", f.name()));
        }
        if expect_error && status != ERROR {
            self.fail(format!("{} returned {status} where fmi2Error was due", f.name()));
        }
        if status != OK {
            let (count, last) = {
                let d = s.inst.log.0.lock().unwrap();
                (d.count, d.last.clone())
            };
            if count == logged_before {
                self.fail(format!("{} returned {status} without a message", f.name()));
            }
            if status == ERROR && !last.2.starts_with(&f.name()) {
                self.fail(format!("{} failed with a message not naming it: {:?}", f.name(), last.2));
            }
            if !allowed(Interface::CoSimulation, f, state) && !last.2.contains("illegal call") {
                self.fail(format!("{} in {state:?}: message {:?}", f.name(), last.2));
            }
        }
        let violations = &s.inst.log.0.lock().unwrap().violations;
        if !violations.is_empty() {
            let v = violations.clone();
            self.fail(format!("logger contract broken: {v:?}"));
        }
    }

    // --- argument generators ---------------------------------------------------------------

    /// A value reference: mostly of a variable of `base`, sometimes unknown or of another type.
    fn vr(&mut self, base: Base) -> u32 {
        let r = &mut self.rng;
        match r.below(10) {
            0 => *r.pick(&[9999, u32::MAX, 86, 87, 1 << 31]),
            1 => r.next() as u32,
            2 => r.pick(variables()).vr,
            _ => {
                let of_base: Vec<&Var> = variables().iter().filter(|v| v.base == base).collect();
                if of_base.is_empty() {
                    r.below(100) as u32
                } else {
                    r.pick(&of_base).vr
                }
            }
        }
    }

    /// A Real value for `v` (or any): mostly plausible, sometimes out of range or nasty.
    fn real_value(&mut self, v: Option<&Var>) -> f64 {
        let r = &mut self.rng;
        match r.below(12) {
            0 => *r.pick(&NASTY),
            1 => f64::from_bits(r.next()),
            2 => match v.and_then(|v| v.min.zip(v.max)) {
                Some((lo, hi)) => {
                    if r.chance(0.5) {
                        lo - (hi - lo) * r.unit() - 1e-300
                    } else {
                        hi + (hi - lo) * r.unit() + 1e-300
                    }
                }
                None => r.range(-1e9, 1e9),
            },
            _ => match v {
                Some(v) if v.name == "current" => match r.below(6) {
                    0 => r.range(-1.0, 1.0),
                    1 => r.pick(&[0.05, -0.05, 0.0500001, 1.0, -1.0]).to_owned(),
                    _ => r.range(-0.06, 0.06),
                },
                Some(v) if v.name == "p_supply" => match r.below(5) {
                    0 => *r.pick(&[0.0, 35e6, 1.0, 1e5, 5e-324]),
                    _ => r.range(0.0, 35e6),
                },
                Some(v) if v.name == "F_load" => match r.below(5) {
                    0 => *r.pick(&[1e12, -1e12, 1e30, -1e30]),
                    _ => r.range(-2e4, 2e4),
                },
                Some(v) => match (v.min, v.max, v.start) {
                    (Some(lo), Some(hi), _) if r.chance(0.2) => r.range(lo, hi),
                    (_, _, Some(s)) if s != 0.0 => {
                        let x = s * r.log_range(0.5, 2.0);
                        let x = v.min.map_or(x, |m| x.max(m));
                        v.max.map_or(x, |m| x.min(m))
                    }
                    _ => r.range(-1.0, 1.0),
                },
                None => r.range(-10.0, 10.0),
            },
        }
    }

    fn int_value(&mut self, v: Option<&Var>) -> i32 {
        let r = &mut self.rng;
        match r.below(8) {
            0 => *r.pick(&[i32::MIN, i32::MAX, -1, 0, 3, 17, 1 << 20]),
            1 => r.next() as i32,
            _ => match v {
                Some(v) if v.name == "solver.max_steps" => *r.pick(&[1, 2, 3, 10, 100, 1000, 3000]),
                Some(v) if v.name.ends_with("segments") => 1 + r.below(5) as i32,
                Some(v) if v.name == "valve" => 1 + r.below(2) as i32,
                Some(v) => v.start.unwrap_or(1.0) as i32,
                None => r.below(5) as i32,
            },
        }
    }

    /// A list of value references of `base` and its length.
    fn vrs(&mut self, base: Base) -> Vec<u32> {
        let n = match self.rng.below(10) {
            0 => 0,
            1..=6 => 1,
            7 | 8 => 2 + self.rng.below(3),
            _ => 5 + self.rng.below(20),
        };
        (0..n).map(|_| self.vr(base)).collect()
    }

    fn null(&mut self, p: f64) -> bool {
        self.rng.chance(p)
    }

    // --- the calls -------------------------------------------------------------------------

    fn instantiate(&mut self, slot: usize) {
        if let Some(old) = self.slots[slot].take() {
            drop(old);
        }
        let mut valid = true;
        let inst = match self.rng.below(20) {
            0 => {
                // Bad arguments: refused with NULL (and a message where a logger exists).
                valid = false;
                let bad_guid = CString::new("{bad}").unwrap();
                let name = c"fuzz";
                let cb = sys::fmi2CallbackFunctions {
                    logger: logger(),
                    allocateMemory: None,
                    freeMemory: None,
                    stepFinished: None,
                    componentEnvironment: null_mut(),
                };
                let kind = self.rng.below(5);
                let c = match kind {
                    0 => call!(fmi2Instantiate(
                        null(),
                        sys::fmi2Type_fmi2CoSimulation,
                        guid().as_ptr(),
                        null(),
                        &cb,
                        0,
                        0
                    )),
                    1 => call!(fmi2Instantiate(
                        name.as_ptr(),
                        sys::fmi2Type_fmi2CoSimulation,
                        bad_guid.as_ptr(),
                        null(),
                        &cb,
                        0,
                        0
                    )),
                    2 => call!(fmi2Instantiate(
                        name.as_ptr(),
                        sys::fmi2Type_fmi2ModelExchange,
                        guid().as_ptr(),
                        null(),
                        &cb,
                        0,
                        0
                    )),
                    3 => call!(fmi2Instantiate(name.as_ptr(), 7, null(), null(), &cb, 1, 1)),
                    _ => call!(fmi2Instantiate(
                        name.as_ptr(),
                        sys::fmi2Type_fmi2CoSimulation,
                        guid().as_ptr(),
                        null(),
                        null(),
                        0,
                        0
                    )),
                };
                if !c.is_null() {
                    self.fail(format!("fmi2Instantiate with bad arguments ({kind}) gave an instance"));
                }
                None
            }
            1 => Some(Inst::try_new(c"x%s%n", true)),
            _ => Some(Inst::try_new(c"fuzz", self.rng.chance(0.1))),
        };
        self.record("fmi2Instantiate", slot, 0.0, 0.0, valid as usize);
        self.stats.calls += 1;
        self.progress.calls.fetch_add(1, Ordering::Relaxed);
        if let Some(inst) = inst {
            if inst.c.is_null() {
                self.fail("fmi2Instantiate failed".into());
            }
            self.slots[slot] = Some(Slot { inst, shadow: Shadow::fresh() });
        }
    }

    fn step(&mut self) {
        let slot = self.rng.below(self.slots.len());
        if self.slots[slot].is_none() || self.rng.chance(0.01) {
            self.instantiate(slot);
            return;
        }
        let action = self.rng.below(100);
        match action {
            0 => {
                self.record("fmi2FreeInstance", slot, 0.0, 0.0, 0);
                self.slots[slot] = None;
                self.stats.calls += 1;
            }
            1..=3 => self.transition(slot, F::EnterInitializationMode),
            4..=6 => self.transition(slot, F::ExitInitializationMode),
            7 => self.transition(slot, F::Terminate),
            8 => self.transition(slot, F::Reset),
            9 => self.transition(slot, F::CancelStep),
            10..=11 => self.setup_experiment(slot),
            12..=21 => self.set_real(slot),
            22..=24 => self.set_integer(slot),
            25 => self.set_boolean_or_string(slot),
            26..=33 => self.get(slot),
            34..=53 => self.do_step(slot),
            54..=56 => self.input_derivatives(slot),
            57..=58 => self.output_derivatives(slot),
            59..=60 => self.directional_derivative(slot),
            61..=64 => self.status(slot),
            65..=68 => self.get_fmu_state(slot),
            69..=71 => self.set_fmu_state(slot),
            72..=73 => self.free_fmu_state(slot),
            74..=77 => self.serialize(slot),
            78..=85 => self.deserialize(slot),
            86..=87 => self.debug_logging(slot),
            88..=89 => self.foreign_pointers(slot),
            _ => self.initialize_quickly(slot),
        }
    }

    fn c(&self, slot: usize) -> sys::fmi2Component {
        self.slots[slot].as_ref().unwrap().inst.c
    }

    fn logged(&self, slot: usize) -> usize {
        self.slots[slot].as_ref().map_or(0, |s| s.inst.log_count())
    }

    fn shadow(&mut self, slot: usize) -> &mut Shadow {
        &mut self.slots[slot].as_mut().unwrap().shadow
    }

    /// Runs `f` on the instance in `slot`, timed, and checks the status.
    fn run(&mut self, slot: usize, f: F, expect_error: bool, call: impl FnOnce(sys::fmi2Component) -> u32) -> u32 {
        let c = self.c(slot);
        let logged = self.logged(slot);
        let started = Instant::now();
        let status = call(c);
        let elapsed = started.elapsed();
        self.checked(slot, f, status, logged, expect_error, elapsed);
        status
    }

    fn transition(&mut self, slot: usize, f: F) {
        self.record(
            match f {
                F::EnterInitializationMode => "fmi2EnterInitializationMode",
                F::ExitInitializationMode => "fmi2ExitInitializationMode",
                F::Terminate => "fmi2Terminate",
                F::Reset => "fmi2Reset",
                _ => "fmi2CancelStep",
            },
            slot,
            0.0,
            0.0,
            0,
        );
        let expect_error = f == F::ExitInitializationMode && self.shadow(slot).params_out_of_bounds();
        let status = self.run(slot, f, expect_error, |c| match f {
            F::EnterInitializationMode => call!(fmi2EnterInitializationMode(c)),
            F::ExitInitializationMode => call!(fmi2ExitInitializationMode(c)),
            F::Terminate => call!(fmi2Terminate(c)),
            F::Reset => call!(fmi2Reset(c)),
            _ => call!(fmi2CancelStep(c)),
        });
        if status == ERROR {
            return;
        }
        let sh = self.shadow(slot);
        match f {
            F::EnterInitializationMode => sh.state = St::InitializationMode,
            F::ExitInitializationMode => sh.state = St::StepComplete,
            F::Terminate => sh.state = St::Terminated,
            F::Reset => *sh = Shadow::fresh(),
            _ => {}
        }
    }

    fn setup_experiment(&mut self, slot: usize) {
        let r = &mut self.rng;
        let start = match r.below(6) {
            0 => *r.pick(&NASTY),
            1 => r.range(-100.0, 100.0),
            _ => 0.0,
        };
        let (tol_defined, tol) = (r.below(2) as i32, if r.chance(0.5) { 1e-6 } else { *r.pick(&NASTY) });
        let (stop_defined, stop) = (r.below(2) as i32, if r.chance(0.5) { start + 3.0 } else { *r.pick(&NASTY) });
        self.record("fmi2SetupExperiment", slot, start, stop, stop_defined as usize);
        let expect_error = !start.is_finite();
        let status = self.run(slot, F::SetupExperiment, expect_error, |c| {
            call!(fmi2SetupExperiment(c, tol_defined, tol, start, stop_defined, stop))
        });
        if status != ERROR {
            self.shadow(slot).t = Some(start);
        }
    }

    fn set_real(&mut self, slot: usize) {
        let vrs = self.vrs(Base::Real);
        let values: Vec<f64> = vrs
            .iter()
            .map(|&vr| {
                let v = var_by_vr(Base::Real, vr);
                self.real_value(v)
            })
            .collect();
        let null_vr = vrs.len() > 0 && self.null(0.03);
        let null_values = vrs.len() > 0 && self.null(0.03);
        self.record(
            "fmi2SetReal",
            slot,
            values.first().copied().unwrap_or(0.0),
            vrs.first().map_or(-1.0, |&v| v as f64),
            vrs.len(),
        );
        let state = self.shadow(slot).state;
        // The standard's verdict, variable by variable, and this FMU's promise on values:
        // finite, inputs within their bounds (parameters are checked when initialization
        // ends; tunable ones in step mode at once, against their bounds).
        let tuning = state == St::StepComplete;
        let acceptable = allowed(Interface::CoSimulation, F::SetReal, state)
            && !null_vr
            && !null_values
            && vrs.iter().zip(&values).all(|(&vr, &x)| match var_by_vr(Base::Real, vr) {
                Some(v) => {
                    may_set(state, v)
                        && x.is_finite()
                        && ((v.causality != Causality::Input && !tuning) || v.in_bounds(x))
                }
                None => false,
            });
        // Within its bounds a tuned value may still be physically inconsistent
        // (relief_valve.p_set that no spring preload holds): the FMU may refuse it.
        let uncertain = tuning
            && vrs.iter().any(|&vr| var_by_vr(Base::Real, vr).is_some_and(|v| v.causality == Causality::Parameter));
        let status = self.run(slot, F::SetReal, !acceptable, |c| {
            call!(fmi2SetReal(
                c,
                maybe_null(null_vr, vrs.as_ptr()),
                vrs.len(),
                maybe_null(null_values, values.as_ptr())
            ))
        });
        if acceptable && status == ERROR && !uncertain {
            let m = self.slots[slot].as_ref().unwrap().inst.last_message();
            self.fail(format!("fmi2SetReal of acceptable values refused: {m}"));
        }
        if status != ERROR {
            let sh = self.shadow(slot);
            if let Some(p) = sh.params.as_mut() {
                for (&vr, &x) in vrs.iter().zip(&values) {
                    if var_by_vr(Base::Real, vr).is_some_and(|v| v.causality == Causality::Parameter) {
                        p.insert(vr, x);
                    }
                }
            }
            if let Some(u) = sh.inputs.as_mut() {
                for (&vr, &x) in vrs.iter().zip(&values) {
                    if var_by_vr(Base::Real, vr).is_some_and(|v| v.causality == Causality::Input) {
                        u.insert(vr, x);
                    }
                }
            }
        }
    }

    fn set_integer(&mut self, slot: usize) {
        let vrs = self.vrs(Base::Integer);
        let values: Vec<i32> = vrs
            .iter()
            .map(|&vr| {
                let v = var_by_vr(Base::Integer, vr);
                self.int_value(v)
            })
            .collect();
        let null_values = vrs.len() > 0 && self.null(0.03);
        self.record("fmi2SetInteger", slot, values.first().copied().unwrap_or(0) as f64, 0.0, vrs.len());
        let state = self.shadow(slot).state;
        let settable =
            !null_values && vrs.iter().all(|&vr| var_by_vr(Base::Integer, vr).is_some_and(|v| may_set(state, v)));
        let status = self.run(slot, F::SetInteger, !settable, |c| {
            call!(fmi2SetInteger(c, vrs.as_ptr(), vrs.len(), maybe_null(null_values, values.as_ptr())))
        });
        if status != ERROR {
            let sh = self.shadow(slot);
            if let Some(p) = sh.params.as_mut() {
                for (&vr, &x) in vrs.iter().zip(&values) {
                    p.insert(vr, x as f64);
                }
            }
        }
    }

    fn set_boolean_or_string(&mut self, slot: usize) {
        let vrs = self.vrs(Base::Boolean);
        let bools: Vec<i32> = vrs.iter().map(|_| self.rng.next() as i32).collect();
        let strings: Vec<*const c_char> =
            vrs.iter().map(|_| if self.rng.chance(0.2) { null() } else { c"text%s".as_ptr() }).collect();
        let boolean = self.rng.chance(0.5);
        self.record(if boolean { "fmi2SetBoolean" } else { "fmi2SetString" }, slot, 0.0, 0.0, vrs.len());
        // The model has neither Boolean nor String variables.
        let expect_error = !vrs.is_empty();
        if boolean {
            self.run(slot, F::SetBoolean, expect_error, |c| {
                call!(fmi2SetBoolean(c, vrs.as_ptr(), vrs.len(), bools.as_ptr()))
            });
        } else {
            self.run(slot, F::SetString, expect_error, |c| {
                call!(fmi2SetString(c, vrs.as_ptr(), vrs.len(), strings.as_ptr()))
            });
        }
    }

    fn get(&mut self, slot: usize) {
        let kind = self.rng.below(10);
        let base = match kind {
            0..=5 => Base::Real,
            6 | 7 => Base::Integer,
            8 => Base::Boolean,
            _ => Base::String,
        };
        let vrs = if base == Base::Real && self.rng.chance(0.3) { output_vrs().to_vec() } else { self.vrs(base) };
        let null_out = !vrs.is_empty() && self.null(0.03);
        let null_vr = !vrs.is_empty() && self.null(0.02);
        let known = vrs.iter().all(|&vr| var_by_vr(base, vr).is_some());
        let state = self.shadow(slot).state;
        let mut x = vec![f64::NAN; vrs.len()];
        let mut i = vec![0i32; vrs.len()];
        let mut s: Vec<*const c_char> = vec![null(); vrs.len()];
        let vp = maybe_null(null_vr, vrs.as_ptr());
        let n = vrs.len();
        self.record("fmi2GetXXX", slot, kind as f64, 0.0, n);
        let expect_error = null_out || null_vr || !known;
        let status = match base {
            Base::Real => self.run(slot, F::GetReal, expect_error, |c| {
                call!(fmi2GetReal(c, vp, n, maybe_null_mut(null_out, x.as_mut_ptr())))
            }),
            Base::Integer => self.run(slot, F::GetInteger, expect_error, |c| {
                call!(fmi2GetInteger(c, vp, n, maybe_null_mut(null_out, i.as_mut_ptr())))
            }),
            Base::Boolean => self.run(slot, F::GetBoolean, expect_error, |c| {
                call!(fmi2GetBoolean(c, vp, n, maybe_null_mut(null_out, i.as_mut_ptr())))
            }),
            Base::String => self.run(slot, F::GetString, expect_error, |c| {
                call!(fmi2GetString(c, vp, n, maybe_null_mut(null_out, s.as_mut_ptr())))
            }),
        };
        if status == OK && base == Base::Real && x.iter().any(|v| !v.is_finite()) {
            self.fail(format!("fmi2GetReal gave {x:?} for {vrs:?}"));
        }
        // Valid requests after initialization must be answered.
        if !expect_error && status == ERROR && matches!(state, St::StepComplete | St::StepFailed | St::Terminated) {
            let m = self.slots[slot].as_ref().unwrap().inst.last_message();
            self.fail(format!("a valid get was refused in {state:?}: {m}"));
        }
    }

    /// The instance's time, asked for when unknown (where the state allows it).
    fn time(&mut self, slot: usize) -> f64 {
        if let Some(t) = self.shadow(slot).t {
            return t;
        }
        let state = self.shadow(slot).state;
        if !allowed(Interface::CoSimulation, F::GetRealStatus, state) {
            return 0.0;
        }
        let mut t = f64::NAN;
        self.record("fmi2GetRealStatus(time)", slot, 0.0, 0.0, 0);
        let status = self.run(slot, F::GetRealStatus, false, |c| {
            call!(fmi2GetRealStatus(c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut t))
        });
        if status != OK || !t.is_finite() {
            self.fail(format!("fmi2LastSuccessfulTime: status {status}, {t}"));
        }
        self.shadow(slot).t = Some(t);
        t
    }

    fn do_step(&mut self, slot: usize) {
        let now = self.time(slot);
        let max_steps = self.shadow(slot).param("solver.max_steps");
        let r = &mut self.rng;
        let h = match r.below(100) {
            0..=69 => r.log_range(1e-9, 1e-4),
            70..=79 => r.log_range(1e-4, 1e-2),
            80..=81 => r.log_range(1e-2, 1.0),
            82..=84 => *r.pick(&[5e-324, 1e-300, f64::EPSILON * now.abs().max(1.0)]),
            85..=94 => *r.pick(&[0.0, -0.0, -1e-3, -1e300, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -5e-324]),
            // Huge steps only where the integrator's work is bounded by a small max_steps.
            // (Not to f64::MAX: there the integrator's step-size proposal overflows to inf
            // and the FMU state no longer deserializes, a solver issue reported apart.)
            _ if max_steps.is_some_and(|m| m <= 3000.0) => *r.pick(&[1e3, 1e200, 1e300]),
            _ => r.log_range(1e-6, 1e-3),
        };
        let (t, wrong) = match r.below(100) {
            0..=84 => (now, false),
            85..=89 => (now + now.abs() * 1e-15, false),
            _ => match r.below(6) {
                0 => (now + 1.0, true),
                1 => (now - 1e-3, true),
                2 => (f64::NAN, true),
                3 => (f64::INFINITY, true),
                4 => (now + now.abs().max(1.0) * 1e-9, true),
                _ => (r.range(-1e6, 1e6), true),
            },
        };
        // Wrong by more than rounding (at huge times `now + 1` may round to `now`).
        let wrong = !t.is_finite() || (wrong && (t - now).abs() > 1e-12 * now.abs().max(1.0));
        let bad_h = !(h > 0.0 && h.is_finite());
        let state = self.shadow(slot).state;
        let known_time = self.shadow(slot).t.is_some();
        self.record("fmi2DoStep", slot, t, h, 0);
        let expect_error = bad_h || (wrong && known_time);
        let status = self.run(slot, F::DoStep, expect_error, |c| call!(fmi2DoStep(c, t, h, 1)));
        match status {
            OK => {
                self.stats.steps_ok += 1;
                self.shadow(slot).t = Some(t + h);
                if self.rng.chance(0.05) {
                    // The step ended exactly at t + h.
                    self.shadow(slot).t = None;
                    let reached = self.time(slot);
                    if reached != t + h {
                        self.fail(format!("step from {t} by {h} ended at {reached}"));
                    }
                }
            }
            DISCARD => {
                self.stats.steps_discarded += 1;
                let sh = self.shadow(slot);
                sh.state = St::StepFailed;
                sh.t = None;
                let reached = self.time(slot);
                if !(reached >= now && reached <= t + h) {
                    self.fail(format!("discarded step from {t} by {h} stays at {reached}"));
                }
            }
            WARNING => self.shadow(slot).t = Some(t + h),
            _ => {
                let m = self.slots[slot].as_ref().unwrap().inst.last_message();
                // (Input derivatives may take an input out of its bounds over the step.)
                if state == St::StepComplete
                    && !expect_error
                    && h <= 1e-2
                    && h >= 1e-12
                    && !m.contains("extrapolated with the derivative")
                {
                    self.fail(format!("a valid step was refused: {m}"));
                }
            }
        }
    }

    fn input_derivatives(&mut self, slot: usize) {
        let vrs = self.vrs(Base::Real);
        let orders: Vec<i32> =
            vrs.iter().map(|_| if self.rng.chance(0.85) { 1 } else { *self.rng.pick(&[0, 2, -1, i32::MAX]) }).collect();
        let values: Vec<f64> = vrs
            .iter()
            .map(|_| if self.rng.chance(0.85) { self.rng.range(-1e3, 1e3) } else { *self.rng.pick(&NASTY) })
            .collect();
        let null_order = !vrs.is_empty() && self.null(0.03);
        self.record("fmi2SetRealInputDerivatives", slot, values.first().copied().unwrap_or(0.0), 0.0, vrs.len());
        let valid = !null_order
            && vrs.iter().zip(&orders).zip(&values).all(|((&vr, &o), &x)| {
                var_by_vr(Base::Real, vr).is_some_and(|v| v.causality == Causality::Input) && o == 1 && x.is_finite()
            });
        self.run(slot, F::SetRealInputDerivatives, !valid, |c| {
            call!(fmi2SetRealInputDerivatives(
                c,
                vrs.as_ptr(),
                vrs.len(),
                maybe_null(null_order, orders.as_ptr()),
                values.as_ptr()
            ))
        });
    }

    fn output_derivatives(&mut self, slot: usize) {
        let vrs = if self.rng.chance(0.5) { output_vrs().to_vec() } else { self.vrs(Base::Real) };
        let orders: Vec<i32> =
            vrs.iter().map(|_| if self.rng.chance(0.9) { 1 } else { *self.rng.pick(&[0, 2, -5]) }).collect();
        let mut d = vec![f64::NAN; vrs.len()];
        let null_out = !vrs.is_empty() && self.null(0.03);
        self.record("fmi2GetRealOutputDerivatives", slot, 0.0, 0.0, vrs.len());
        let status = self.run(slot, F::GetRealOutputDerivatives, null_out, |c| {
            call!(fmi2GetRealOutputDerivatives(
                c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                maybe_null_mut(null_out, d.as_mut_ptr())
            ))
        });
        if status == OK && d.iter().any(|v| !v.is_finite()) {
            self.fail(format!("output derivatives {d:?}"));
        }
    }

    fn directional_derivative(&mut self, slot: usize) {
        let unknowns = if self.rng.chance(0.6) { output_vrs().to_vec() } else { self.vrs(Base::Real) };
        let knowns = if self.rng.chance(0.6) {
            vec![var("current").vr, var("p_supply").vr, var("F_load").vr]
        } else {
            self.vrs(Base::Real)
        };
        let seed: Vec<f64> = knowns
            .iter()
            .map(|_| if self.rng.chance(0.9) { self.rng.range(-2.0, 2.0) } else { *self.rng.pick(&NASTY) })
            .collect();
        let mut out = vec![f64::NAN; unknowns.len()];
        let null_seed = !knowns.is_empty() && self.null(0.03);
        self.record("fmi2GetDirectionalDerivative", slot, 0.0, 0.0, unknowns.len());
        let status = self.run(slot, F::GetDirectionalDerivative, null_seed, |c| {
            call!(fmi2GetDirectionalDerivative(
                c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                maybe_null(null_seed, seed.as_ptr()),
                out.as_mut_ptr()
            ))
        });
        if status == OK && out.iter().any(|v| !v.is_finite()) {
            self.fail(format!("directional derivative {out:?} for seed {seed:?}"));
        }
    }

    fn status(&mut self, slot: usize) {
        let kind = if self.rng.chance(0.8) { self.rng.below(4) as u32 } else { self.rng.next() as u32 };
        let null_out = self.null(0.05);
        let which = self.rng.below(5);
        self.record("fmi2GetXXXStatus", slot, kind as f64, which as f64, null_out as usize);
        let mut x = f64::NAN;
        let mut i = 0i32;
        let mut s: *const c_char = null();
        let state = self.shadow(slot).state;
        let status = match which {
            0 => self.run(slot, F::GetStatus, null_out, |c| {
                call!(fmi2GetStatus(c, kind, maybe_null_mut(null_out, &mut i as *mut i32 as *mut u32)))
            }),
            1 => self.run(slot, F::GetRealStatus, null_out, |c| {
                call!(fmi2GetRealStatus(c, kind, maybe_null_mut(null_out, &mut x)))
            }),
            2 => self.run(slot, F::GetIntegerStatus, null_out, |c| {
                call!(fmi2GetIntegerStatus(c, kind, maybe_null_mut(null_out, &mut i)))
            }),
            3 => self.run(slot, F::GetBooleanStatus, null_out, |c| {
                call!(fmi2GetBooleanStatus(c, kind, maybe_null_mut(null_out, &mut i)))
            }),
            _ => self.run(slot, F::GetStringStatus, null_out, |c| {
                call!(fmi2GetStringStatus(c, kind, maybe_null_mut(null_out, &mut s)))
            }),
        };
        if which == 1 && status == OK {
            let known = self.shadow(slot).t;
            if !x.is_finite() || known.is_some_and(|t| t != x) {
                self.fail(format!("fmi2LastSuccessfulTime {x}, expected {known:?}"));
            }
        }
        if which == 3
            && status == OK
            && kind == sys::fmi2StatusKind_fmi2Terminated
            && (i == 1) != (state == St::StepFailed)
        {
            self.fail(format!("fmi2Terminated = {i} in {state:?}"));
        }
    }

    fn get_fmu_state(&mut self, slot: usize) {
        let in_place = !self.snaps.is_empty() && self.rng.chance(0.3);
        let null_slot = self.null(0.03);
        let idx = if in_place { self.rng.below(self.snaps.len()) } else { 0 };
        let mut ptr: sys::fmi2FMUstate = if in_place { self.snaps[idx].ptr } else { null_mut() };
        self.record("fmi2GetFMUstate", slot, in_place as u8 as f64, 0.0, 0);
        let status = self.run(slot, F::GetFMUstate, null_slot, |c| {
            call!(fmi2GetFMUstate(c, if null_slot { null_mut() } else { &mut ptr }))
        });
        if status == OK {
            let shadow = self.shadow(slot).clone();
            if in_place {
                if ptr != self.snaps[idx].ptr {
                    self.fail("fmi2GetFMUstate into an existing state moved it".into());
                }
                self.snaps[idx].shadow = shadow;
            } else {
                self.snaps.push(Snap { ptr, shadow });
            }
        }
    }

    fn set_fmu_state(&mut self, slot: usize) {
        if self.snaps.is_empty() || self.rng.chance(0.05) {
            let foreign = self.foreign.as_mut_ptr() as sys::fmi2FMUstate;
            let p = if self.rng.chance(0.5) { null_mut() } else { foreign };
            self.record("fmi2SetFMUstate(bad)", slot, 0.0, 0.0, 0);
            self.run(slot, F::SetFMUstate, true, |c| call!(fmi2SetFMUstate(c, p)));
            return;
        }
        let idx = self.rng.below(self.snaps.len());
        let ptr = self.snaps[idx].ptr;
        self.record("fmi2SetFMUstate", slot, idx as f64, 0.0, 0);
        let status = self.run(slot, F::SetFMUstate, false, |c| call!(fmi2SetFMUstate(c, ptr)));
        if status == OK {
            let shadow = self.snaps[idx].shadow.clone();
            *self.shadow(slot) = shadow;
        } else if allowed(Interface::CoSimulation, F::SetFMUstate, self.shadow(slot).state) {
            self.fail("fmi2SetFMUstate of a valid state refused".into());
        }
    }

    fn free_fmu_state(&mut self, slot: usize) {
        if self.snaps.is_empty() || self.rng.chance(0.1) {
            let mut p: sys::fmi2FMUstate = null_mut();
            let null_slot = self.rng.chance(0.5);
            self.record("fmi2FreeFMUstate(NULL)", slot, 0.0, 0.0, 0);
            // Freeing NULL is a no-op; a NULL slot is an error.
            self.run(slot, F::FreeFMUstate, null_slot, |c| {
                call!(fmi2FreeFMUstate(c, if null_slot { null_mut() } else { &mut p }))
            });
            return;
        }
        let idx = self.rng.below(self.snaps.len());
        let mut ptr = self.snaps[idx].ptr;
        self.record("fmi2FreeFMUstate", slot, idx as f64, 0.0, 0);
        let status = self.run(slot, F::FreeFMUstate, false, |c| call!(fmi2FreeFMUstate(c, &mut ptr)));
        if status == OK {
            if !ptr.is_null() {
                self.fail("fmi2FreeFMUstate left the pointer".into());
            }
            self.snaps.swap_remove(idx);
        }
    }

    fn serialize(&mut self, slot: usize) {
        if self.snaps.is_empty() {
            return self.get_fmu_state(slot);
        }
        let idx = self.rng.below(self.snaps.len());
        let ptr = self.snaps[idx].ptr;
        let mut size = 0usize;
        let null_size = self.null(0.03);
        self.record("fmi2SerializedFMUstateSize", slot, idx as f64, 0.0, 0);
        let status = self.run(slot, F::SerializedFMUstateSize, null_size, |c| {
            call!(fmi2SerializedFMUstateSize(c, ptr, if null_size { null_mut() } else { &mut size }))
        });
        if status != OK {
            return;
        }
        let short = self.rng.chance(0.05);
        let null_buffer = self.rng.chance(0.03);
        let n = if short { self.rng.below(size) } else { size };
        let mut bytes = vec![0u8; n];
        self.record("fmi2SerializeFMUstate", slot, idx as f64, n as f64, size);
        let status = self.run(slot, F::SerializeFMUstate, short || null_buffer, |c| {
            call!(fmi2SerializeFMUstate(c, ptr, maybe_null_mut(null_buffer, bytes.as_mut_ptr() as *mut c_char), n))
        });
        if status == OK {
            let shadow = self.snaps[idx].shadow.clone();
            if self.blobs.len() >= 6 {
                let k = self.rng.below(self.blobs.len());
                self.blobs.swap_remove(k);
            }
            self.blobs.push((bytes, shadow));
        }
    }

    /// A serialized state: real, or damaged in one of many ways. The shadow is known only
    /// for real ones.
    fn blob(&mut self) -> (Vec<u8>, Option<Shadow>, bool) {
        if self.blobs.is_empty() || self.rng.chance(0.05) {
            let n = self.rng.below(300);
            return (self.rng.bytes(n), None, false);
        }
        let (real, shadow) = self.blobs[self.rng.below(self.blobs.len())].clone();
        let r = &mut self.rng;
        match r.below(10) {
            0..=2 => (real, Some(shadow), true),
            3 => {
                let n = r.below(real.len());
                (real[..n].to_vec(), None, false)
            }
            4 => {
                let mut b = real;
                let bit = r.below(b.len() * 8);
                b[bit / 8] ^= 1 << (bit % 8);
                (b, None, false)
            }
            5 => {
                let mut b = real.clone();
                for _ in 0..1 + r.below(8) {
                    let i = r.below(b.len());
                    b[i] = r.next() as u8;
                }
                // A random byte may be the one that was there.
                let same = b == real;
                (b, same.then_some(shadow), same)
            }
            // Altered and sealed again with a correct checksum: deep in the payload.
            6 | 7 => {
                let mut b = real;
                let f = frame(&b);
                for _ in 0..1 + r.below(3) {
                    let i = f.payload.start + r.below(f.payload.len());
                    if r.chance(0.5) {
                        b[i] ^= 1 << r.below(8);
                    } else {
                        b[i] = r.next() as u8;
                    }
                }
                (reseal(b), None, true)
            }
            8 => {
                let s = *r.pick(&[
                    St::Instantiated,
                    St::InitializationMode,
                    St::StepComplete,
                    St::StepInProgress,
                    St::StepFailed,
                    St::StepCanceled,
                    St::Terminated,
                    St::Error,
                    St::Fatal,
                ]);
                (with_recorded_state(&real, s), None, true)
            }
            _ => {
                let mut b = real;
                let extra = r.below(16) + 1;
                b.extend(r.bytes(extra));
                (b, None, false)
            }
        }
    }

    fn deserialize(&mut self, slot: usize) {
        let (bytes, shadow, may_be_valid) = self.blob();
        let into_existing = !self.snaps.is_empty() && self.rng.chance(0.3);
        let idx = if into_existing { self.rng.below(self.snaps.len()) } else { 0 };
        let mut ptr: sys::fmi2FMUstate = if into_existing { self.snaps[idx].ptr } else { null_mut() };
        let null_bytes = !bytes.is_empty() && self.null(0.02);
        self.record("fmi2DeSerializeFMUstate", slot, into_existing as u8 as f64, 0.0, bytes.len());
        let status = self.run(slot, F::DeSerializeFMUstate, !may_be_valid || null_bytes, |c| {
            call!(fmi2DeSerializeFMUstate(
                c,
                maybe_null(null_bytes, bytes.as_ptr() as *const c_char),
                bytes.len(),
                &mut ptr
            ))
        });
        if status != OK {
            self.stats.blobs_refused += 1;
            if into_existing && ptr != self.snaps[idx].ptr {
                self.fail("a refused state replaced the slot's state".into());
            }
            if !into_existing && !ptr.is_null() {
                self.fail("a refused state made a state".into());
            }
            if shadow.is_some()
                && !null_bytes
                && allowed(Interface::CoSimulation, F::DeSerializeFMUstate, self.shadow(slot).state)
            {
                self.fail("a real serialized state was refused".into());
            }
            return;
        }
        self.stats.blobs_accepted += 1;
        let recorded = recorded_state(&bytes);
        if !recorded.is_some_and(|s| Interface::CoSimulation.reachable().contains(&s)) {
            self.fail(format!("a state recording {recorded:?} was accepted"));
        }
        let shadow = shadow.unwrap_or(Shadow { state: recorded.unwrap(), t: None, params: None, inputs: None });
        if into_existing {
            if ptr != self.snaps[idx].ptr {
                self.fail("fmi2DeSerializeFMUstate into an existing state moved it".into());
            }
            self.snaps[idx].shadow = shadow;
        } else {
            self.snaps.push(Snap { ptr, shadow });
        }
    }

    fn debug_logging(&mut self, slot: usize) {
        let n = self.rng.below(4);
        let names: Vec<*const c_char> = (0..n)
            .map(|_| if self.rng.chance(0.05) { null() } else { self.rng.pick(&CATEGORY_NAMES).as_ptr() })
            .collect();
        let valid = names.iter().all(|&p| !p.is_null() && CATEGORY_NAMES[..6].iter().any(|c| c.as_ptr() == p));
        let null_array = n > 0 && self.null(0.05);
        let on = self.rng.below(2) as i32;
        self.record("fmi2SetDebugLogging", slot, on as f64, 0.0, n);
        self.run(slot, F::SetDebugLogging, !valid || null_array, |c| {
            call!(fmi2SetDebugLogging(c, on, n, maybe_null(null_array, names.as_ptr())))
        });
    }

    /// NULL and foreign instance pointers: fmi2Error (nothing to log to), no crash.
    fn foreign_pointers(&mut self, slot: usize) {
        let foreign = self.foreign.as_mut_ptr() as sys::fmi2Component;
        let c = if self.rng.chance(0.5) { null_mut() } else { foreign };
        self.record("foreign instance", slot, 0.0, 0.0, 0);
        let mut x = 0.0;
        let vr = 0u32;
        let statuses = [
            call!(fmi2DoStep(c, 0.0, 1e-3, 1)),
            call!(fmi2GetReal(c, &vr, 1, &mut x)),
            call!(fmi2SetReal(c, &vr, 1, &x)),
            call!(fmi2EnterInitializationMode(c)),
            call!(fmi2Reset(c)),
            call!(fmi2GetRealStatus(c, 2, &mut x)),
        ];
        call!(fmi2FreeInstance(c));
        self.stats.calls += statuses.len() as u64 + 1;
        if statuses.iter().any(|&s| s != ERROR) {
            self.fail(format!("a foreign instance pointer was used: {statuses:?}"));
        }
    }

    /// The usual importer's path to stepComplete, with a small max_steps so that the
    /// random steps that follow stay cheap.
    fn initialize_quickly(&mut self, slot: usize) {
        if self.shadow(slot).state != St::Instantiated {
            return self.transition(slot, F::Reset);
        }
        self.record("initialize", slot, 0.0, 0.0, 0);
        let c = self.c(slot);
        let max_steps = *self.rng.pick(&[50, 500, 3000]);
        let segments = 1 + self.rng.below(4) as i32;
        let valve = 1 + self.rng.below(2) as i32;
        let ints = [
            (var("solver.max_steps").vr, max_steps),
            (var("brake_line.segments").vr, segments),
            (var("return_line.segments").vr, segments),
            (var("valve").vr, valve),
        ];
        for (vr, v) in ints {
            if call!(fmi2SetInteger(c, &vr, 1, &v)) != OK {
                self.fail("setting an Integer parameter in state instantiated".into());
            }
            self.shadow(slot).params.as_mut().map(|p| p.insert(vr, v as f64));
        }
        let current = self.rng.range(-0.06, 0.06);
        let status = [
            call!(fmi2SetReal(c, &var("current").vr, 1, &current)),
            call!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)),
            call!(fmi2EnterInitializationMode(c)),
        ];
        self.stats.calls += 7;
        if status.iter().any(|&s| s > WARNING) {
            self.fail(format!("initialization: {status:?}"));
        }
        let sh = self.shadow(slot);
        sh.state = St::InitializationMode;
        sh.t = Some(0.0);
        sh.inputs.as_mut().map(|u| u.insert(var("current").vr, current));
        self.transition(slot, F::ExitInitializationMode);
    }

    /// Frees every FMU state and instance.
    fn teardown(&mut self) {
        if !self.snaps.is_empty() {
            let helper = Inst::new();
            for snap in self.snaps.drain(..) {
                let mut p = snap.ptr;
                if call!(fmi2FreeFMUstate(helper.c, &mut p)) != OK {
                    panic!("seed {}: freeing an FMU state failed", self.seed);
                }
            }
        }
        for slot in self.slots.iter_mut() {
            if let Some(s) = slot.take() {
                let v = s.inst.violations();
                assert!(v.is_empty(), "seed {}: {v:?}", self.seed);
            }
        }
    }
}

/// Runs sequences from `first_seed` until `calls` calls are made; returns the statistics.
fn campaign(first_seed: u64, calls: u64, keep_slowest: usize, progress: &Progress) -> Stats {
    let mut stats = Stats { keep_slowest, ..Stats::default() };
    let mut seed = first_seed;
    while stats.calls < calls {
        progress.seed.store(seed, Ordering::Relaxed);
        let mut rng = Rng::new(seed);
        let n_slots = 1 + rng.below(3);
        let length = 50 + rng.below(1500);
        let mut world = World {
            rng,
            seed,
            slots: (0..n_slots).map(|_| None).collect(),
            snaps: Vec::new(),
            blobs: Vec::new(),
            trace: Vec::new(),
            stats: &mut stats,
            progress,
            foreign: vec![0u64; 8192],
        };
        for _ in 0..length {
            world.step();
        }
        world.teardown();
        stats.sequences += 1;
        seed += 1;
    }
    stats
}

/// Aborts the process with the current seed if no call finishes for `limit`; stops when
/// the returned guard is dropped.
fn watchdog(progress: Arc<Progress>, limit: Duration) -> Watchdog {
    let stop = Arc::new(AtomicU64::new(0));
    let flag = stop.clone();
    let thread = std::thread::spawn(move || {
        let (mut last, mut since) = (u64::MAX, Instant::now());
        while flag.load(Ordering::Relaxed) == 0 {
            std::thread::park_timeout(Duration::from_millis(500));
            let now = progress.calls.load(Ordering::Relaxed);
            if now != last {
                (last, since) = (now, Instant::now());
            } else if since.elapsed() > limit {
                eprintln!(
                    "fuzz: no progress for {limit:?} in the sequence of seed {} (call {now}): hang",
                    progress.seed.load(Ordering::Relaxed)
                );
                std::process::abort();
            }
        }
    });
    Watchdog { stop, thread: Some(thread) }
}

struct Watchdog {
    stop: Arc<AtomicU64>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.stop.store(1, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

/// The parameters and inputs that differ from their start values, as `name=value`, asked of
/// the instance itself (fmi2GetReal and fmi2GetInteger of parameters and inputs change
/// nothing); `None` where it refuses (the shadow's record is used then).
fn asked_settings(c: sys::fmi2Component) -> Option<String> {
    let value = |x: f64| if x.fract() == 0.0 && x.abs() < 1e6 { format!("{x}") } else { format!("{x:e}") };
    let mut out = Vec::new();
    for v in variables().iter().filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input)) {
        let x = match v.base {
            Base::Real => {
                let mut x = f64::NAN;
                (call!(fmi2GetReal(c, &v.vr, 1, &mut x)) == OK).then_some(x)?
            }
            Base::Integer => {
                let mut i = 0;
                (call!(fmi2GetInteger(c, &v.vr, 1, &mut i)) == OK).then_some(i as f64)?
            }
            _ => continue,
        };
        if v.start.is_none_or(|s| s.to_bits() != x.to_bits()) {
            out.push(format!("{}={}", v.name, value(x)));
        }
    }
    Some(out.join(" "))
}

/// Wall time per function (calls, mean, longest) and the slowest calls with the seed, the
/// call number, and the parameters and inputs set on the instance before each.
fn slowest_report(stats: &Stats) -> String {
    let mut out = String::from("fuzz: wall time per function (calls, mean, longest):\n");
    let mut by: Vec<_> = stats.by_function.iter().collect();
    by.sort_by(|a, b| b.1 .2.cmp(&a.1 .2));
    for (what, (n, total, max)) in by {
        out += &format!("  {what:<32} {n:>9} {:>10.1?} {max:>10.1?}\n", *total / (*n).max(1) as u32);
    }
    out += &format!("fuzz: the {} slowest calls:\n", stats.slowest.len());
    for s in &stats.slowest {
        let t = s.t.map_or("?".to_string(), |t| t.to_string());
        out += &format!(
            "  {:>10.1?} {} (a {:e}, b {:e}) -> status {}, seed {} call {}, in {:?} at t = {t}\n      with: {}\n",
            s.elapsed, s.what, s.a, s.b, s.status, s.seed, s.call, s.state, s.settings
        );
    }
    out
}

fn env(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.replace('_', "").parse().ok())
}

#[test]
fn random_call_sequences() {
    let calls = env("BPSV_FUZZ_CALLS").unwrap_or(60_000);
    let seed = env("BPSV_FUZZ_SEED").unwrap_or(1);
    let progress = Arc::new(Progress { calls: AtomicU64::new(0), seed: AtomicU64::new(seed) });
    let _watchdog = watchdog(progress.clone(), Duration::from_secs(60));
    let started = Instant::now();
    let keep_slowest = env("BPSV_FUZZ_SLOWEST").unwrap_or(8) as usize;
    let stats = campaign(seed, calls, keep_slowest, &progress);
    let elapsed = started.elapsed();
    println!(
        "fuzz: {} calls in {} sequences (seeds {seed}..{}) in {:.1} s: {} OK, {} warning, {} discard, {} error; \
         {} steps done, {} discarded; serialized states: {} accepted, {} refused",
        stats.calls,
        stats.sequences,
        seed + stats.sequences,
        elapsed.as_secs_f64(),
        stats.by_status[0],
        stats.by_status[1],
        stats.by_status[2],
        stats.by_status[3],
        stats.steps_ok,
        stats.steps_discarded,
        stats.blobs_accepted,
        stats.blobs_refused,
    );
    println!("{}", slowest_report(&stats));
    assert!(stats.steps_ok > 0 && stats.blobs_accepted > 0 && stats.steps_discarded + stats.by_status[3] > 0);
}
