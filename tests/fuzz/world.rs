//! The fuzzer's world: the instances and FMU states of one sequence, the random choice
//! of the next call, and the check of every answer against the shadow state machine.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use super::report::{asked_settings, Progress, Slow, Stats};
use super::shadow::{Shadow, Slot, Snap};
use crate::harness::*;

/// One call, for the report of a failure (printed with Debug).
#[allow(dead_code)]
#[derive(Clone, Debug, Default)]
pub struct Trace {
    pub what: &'static str,
    pub slot: usize,
    pub a: f64,
    pub b: f64,
    pub n: usize,
    pub status: u32,
}

/// One sequence's instances, FMU states and serialized states.
pub struct World<'a> {
    pub rng: Rng,
    pub seed: u64,
    pub slots: Vec<Option<Slot>>,
    pub snaps: Vec<Snap>,
    /// Pointers of FMU states freed since (by the importer or with their instance).
    pub stale: Vec<sys::fmi2FMUstate>,
    /// Serialized states made by the FMU, with what they record.
    pub blobs: Vec<(Vec<u8>, Shadow)>,
    pub trace: Vec<Trace>,
    pub stats: &'a mut Stats,
    pub progress: &'a Progress,
    /// Memory that is no FMU object: a foreign pointer must be refused, not used.
    pub foreign: Vec<u64>,
}

impl World<'_> {
    pub fn fail(&self, message: String) -> ! {
        let tail: Vec<String> = self.trace.iter().rev().take(25).rev().map(|t| format!("  {t:?}")).collect();
        let logs: Vec<String> = self
            .slots
            .iter()
            .enumerate()
            .filter_map(|(i, s)| s.as_ref().map(|s| format!("  slot {i} ({:?}): {:?}", s.shadow.state, s.inst.last())))
            .collect();
        panic!("seed {}: {message}\nlast calls:\n{}\nlast messages:\n{}", self.seed, tail.join("\n"), logs.join("\n"));
    }

    pub fn record(&mut self, what: &'static str, slot: usize, a: f64, b: f64, n: usize) {
        if self.trace.len() >= 64 {
            self.trace.drain(..32);
        }
        self.trace.push(Trace { what, slot, a, b, n, status: u32::MAX });
    }

    /// Counts and times one call (per function, and among the slowest).
    fn timed(&mut self, slot: usize, status: u32, elapsed: Duration) {
        self.stats.calls += 1;
        self.progress.calls.fetch_add(1, Ordering::Relaxed);
        if let Some(t) = self.trace.last_mut() {
            t.status = status;
        }
        let what = self.trace.last().map_or("", |t| t.what);
        let e = self.stats.by_function.entry(what).or_default();
        (e.0, e.1, e.2) = (e.0 + 1, e.1 + elapsed, e.2.max(elapsed));
        let keep = self.stats.keep_slowest;
        if keep == 0 || (self.stats.slowest.len() >= keep && elapsed <= self.stats.slowest[keep - 1].elapsed) {
            return;
        }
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
        let slow = Slow { elapsed, what, seed: self.seed, call: self.stats.calls, status, a, b, state, t, settings };
        let at = self.stats.slowest.partition_point(|s| s.elapsed >= elapsed);
        self.stats.slowest.insert(at, slow);
        self.stats.slowest.truncate(keep);
    }

    /// Checks one call's status against the shadow's expectations, counts it, and logs.
    /// `expect_error`: the call must fail.
    pub fn checked(
        &mut self,
        slot: usize,
        f: F,
        status: u32,
        logged_before: usize,
        expect_error: bool,
        elapsed: Duration,
    ) {
        self.timed(slot, status, elapsed);
        if status > ERROR {
            self.fail(format!("{} returned {status}", f.name()));
        }
        self.stats.by_status[status as usize] += 1;
        let Some(s) = self.slots[slot].as_ref() else { return };
        let (state, interface) = (s.shadow.state, s.inst.interface);
        let forbidden = !allowed(interface, f, state);
        if forbidden && status != ERROR {
            self.fail(format!("{} in {state:?} ({interface:?}) returned {status}, the standard forbids it", f.name()));
        }
        if expect_error && status != ERROR {
            self.fail(format!("{} returned {status} where fmi2Error was due", f.name()));
        }
        if status != OK {
            let (count, last) = {
                let d = s.inst.log.0.lock().unwrap();
                (d.count, d.last.2.clone())
            };
            if count == logged_before {
                self.fail(format!("{} returned {status} without a message", f.name()));
            }
            if status == ERROR && !last.starts_with(&f.name()) {
                self.fail(format!("{} failed with a message not naming it: {last:?}", f.name()));
            }
            if forbidden && !refusal_says_why(f, interface, &last) {
                self.fail(format!("{} in {state:?} ({interface:?}): message {last:?}", f.name()));
            }
        }
        let violations = &s.inst.log.0.lock().unwrap().violations;
        if !violations.is_empty() {
            let v = violations.clone();
            self.fail(format!("logger contract broken: {v:?}"));
        }
    }

    /// One random call on a random slot (instantiating where it is empty). Model Exchange
    /// instances get Model Exchange's functions half of the time; co-simulation instances
    /// now and then (to be refused).
    pub fn step(&mut self) {
        let slot = self.rng.below(self.slots.len());
        if self.slots[slot].is_none() || self.rng.chance(0.01) {
            self.instantiate(slot);
            return;
        }
        let exchange = self.slots[slot].as_ref().unwrap().inst.interface == Interface::ModelExchange;
        if self.rng.chance(if exchange { 0.5 } else { 0.03 }) {
            return self.exchange_call(slot);
        }
        self.common_call(slot);
    }

    /// A common or co-simulation function.
    fn common_call(&mut self, slot: usize) {
        match self.rng.below(100) {
            0 => {
                self.record("fmi2FreeInstance", slot, 0.0, 0.0, 0);
                self.free_instance(slot);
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

    /// The interface of the instance in `slot`.
    pub fn interface(&self, slot: usize) -> Interface {
        self.slots[slot].as_ref().unwrap().inst.interface
    }

    /// The last message of the instance in `slot`.
    pub fn last_message(&self, slot: usize) -> String {
        self.slots[slot].as_ref().unwrap().inst.last_message()
    }

    pub fn c(&self, slot: usize) -> sys::fmi2Component {
        self.slots[slot].as_ref().unwrap().inst.c
    }

    pub fn logged(&self, slot: usize) -> usize {
        self.slots[slot].as_ref().map_or(0, |s| s.inst.log_count())
    }

    pub fn shadow(&mut self, slot: usize) -> &mut Shadow {
        &mut self.slots[slot].as_mut().unwrap().shadow
    }

    /// Runs `f` on the instance in `slot`, timed, and checks the status.
    pub fn run(&mut self, slot: usize, f: F, expect_error: bool, call: impl FnOnce(sys::fmi2Component) -> u32) -> u32 {
        let c = self.c(slot);
        let logged = self.logged(slot);
        let started = Instant::now();
        let status = call(c);
        let elapsed = started.elapsed();
        self.checked(slot, f, status, logged, expect_error, elapsed);
        status
    }
}

/// A forbidden call's message says why: a call out of sequence ("illegal call in state
/// ..."), or a function of the other interface, naming both.
fn refusal_says_why(f: F, interface: Interface, message: &str) -> bool {
    match f.interface() {
        Some(own) if own != interface => message.contains(own.name()) && message.contains(interface.name()),
        _ => message.contains("illegal call"),
    }
}
