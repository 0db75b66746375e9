//! Instances and their life: fmi2Instantiate (also with bad arguments), the transitions
//! of the state machine, fmi2SetupExperiment, the usual initialization, logging
//! categories, foreign instance pointers, and the teardown of a sequence.

use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::atomic::Ordering;

use super::shadow::{Built, Shadow, Slot, Snap};
use super::world::World;
use crate::harness::*;

/// Logging categories: the FMU's, and names it does not know.
pub const CATEGORY_NAMES: [&CStr; 9] = [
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
    /// A new instance in `slot` (freeing the one there): of either interface, now and then
    /// with a name that looks like a format, or asked for with bad arguments.
    pub fn instantiate(&mut self, slot: usize) {
        self.free_instance(slot);
        let interface = *self.rng.pick(&Interface::BOTH);
        let (inst, valid) = match self.rng.below(20) {
            0 => {
                self.bad_instantiation();
                (None, false)
            }
            1 => (Some(Inst::try_new_for(interface, c"x%s%n", true)), true),
            _ => (Some(Inst::try_new_for(interface, c"fuzz", self.rng.chance(0.1))), true),
        };
        self.record("fmi2Instantiate", slot, interface.fmu_type() as f64, 0.0, valid as usize);
        self.stats.calls += 1;
        self.progress.calls.fetch_add(1, Ordering::Relaxed);
        if let Some(inst) = inst {
            if inst.c.is_null() {
                self.fail(format!("fmi2Instantiate for {interface:?} failed"));
            }
            self.slots[slot] = Some(Slot { inst, shadow: Shadow::fresh() });
        }
    }

    /// fmi2Instantiate with bad arguments: refused with NULL (and a message where a logger
    /// exists).
    fn bad_instantiation(&mut self) {
        let bad_guid = CString::new("{bad}").unwrap();
        let name = c"fuzz";
        let cb = sys::fmi2CallbackFunctions {
            logger: logger(),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: null_mut(),
        };
        let fmu_type = self.rng.pick(&Interface::BOTH).fmu_type();
        let kind = self.rng.below(5);
        let c = match kind {
            0 => call!(fmi2Instantiate(null(), fmu_type, guid().as_ptr(), null(), &cb, 0, 0)),
            1 => call!(fmi2Instantiate(name.as_ptr(), fmu_type, bad_guid.as_ptr(), null(), &cb, 0, 0)),
            // Neither fmi2ModelExchange (0) nor fmi2CoSimulation (1).
            2 => {
                let unknown = *self.rng.pick(&[2, u32::MAX, 7]);
                call!(fmi2Instantiate(name.as_ptr(), unknown, guid().as_ptr(), null(), &cb, 0, 0))
            }
            3 => call!(fmi2Instantiate(name.as_ptr(), 7, null(), null(), &cb, 1, 1)),
            _ => call!(fmi2Instantiate(name.as_ptr(), fmu_type, guid().as_ptr(), null(), null(), 0, 0)),
        };
        if !c.is_null() {
            self.fail(format!("fmi2Instantiate with bad arguments ({kind}) gave an instance"));
        }
    }

    pub fn transition(&mut self, slot: usize, f: F) {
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
        let interface = self.interface(slot);
        let sh = self.shadow(slot);
        match f {
            F::EnterInitializationMode => sh.state = St::InitializationMode,
            F::ExitInitializationMode => {
                sh.state = interface.initialized();
                sh.built = Built::For(interface);
            }
            F::Terminate => sh.state = St::Terminated,
            F::Reset => *sh = Shadow::fresh(),
            _ => {}
        }
    }

    pub fn setup_experiment(&mut self, slot: usize) {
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

    /// The usual importer's path to stepComplete (co-simulation) or event mode (Model
    /// Exchange), with a small max_steps so that the random steps that follow stay cheap.
    pub fn initialize_quickly(&mut self, slot: usize) {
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

    pub fn debug_logging(&mut self, slot: usize) {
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
    pub fn foreign_pointers(&mut self, slot: usize) {
        let foreign = self.foreign.as_mut_ptr() as sys::fmi2Component;
        let c = if self.rng.chance(0.5) { null_mut() } else { foreign };
        self.record("foreign instance", slot, 0.0, 0.0, 0);
        let mut x = [0.0; 2];
        let vr = 0u32;
        let statuses = [
            call!(fmi2GetDerivatives(c, x.as_mut_ptr(), 1)),
            call!(fmi2SetContinuousStates(c, x.as_ptr(), 1)),
            call!(fmi2EnterContinuousTimeMode(c)),
            call!(fmi2DoStep(c, 0.0, 1e-3, 1)),
            call!(fmi2GetReal(c, &vr, 1, x.as_mut_ptr())),
            call!(fmi2SetReal(c, &vr, 1, x.as_ptr())),
            call!(fmi2EnterInitializationMode(c)),
            call!(fmi2Reset(c)),
            call!(fmi2GetRealStatus(c, 2, x.as_mut_ptr())),
        ];
        call!(fmi2FreeInstance(c));
        self.stats.calls += statuses.len() as u64 + 1;
        if statuses.iter().any(|&s| s != ERROR) {
            self.fail(format!("a foreign instance pointer was used: {statuses:?}"));
        }
    }

    /// fmi2FreeInstance of the instance in `slot` (if any), which frees the FMU states it
    /// made: their pointers become stale.
    pub fn free_instance(&mut self, slot: usize) {
        let Some(old) = self.slots[slot].take() else { return };
        let c = old.inst.c;
        drop(old);
        let (freed, kept) = self.snaps.drain(..).partition(|s| s.owner == c);
        self.snaps = kept;
        self.stale.extend(freed.iter().map(|s: &Snap| s.ptr));
    }

    /// Frees every FMU state and instance.
    pub fn teardown(&mut self) {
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
