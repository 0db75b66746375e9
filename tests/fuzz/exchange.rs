//! Model Exchange's functions: mode changes, time, continuous states (right and wrong
//! counts, NULL, non-finite and wild values), derivatives, nominals, event indicators, and
//! the importer's own integrator step.

use super::world::World;
use crate::harness::*;

/// The event information of a model without discrete states or events: nothing pending;
/// the continuous states' values changed (inputs set to new values in Event Mode) only if
/// something was set since fmi2EnterEventMode.
fn no_event_pending(info: &sys::fmi2EventInfo, set_in_event: bool) -> bool {
    info.newDiscreteStatesNeeded == 0
        && info.terminateSimulation == 0
        && info.nominalsOfContinuousStatesChanged == 0
        && (info.valuesOfContinuousStatesChanged == 0 || (info.valuesOfContinuousStatesChanged == 1 && set_in_event))
        && info.nextEventTimeDefined == 0
}

impl World<'_> {
    /// One of Model Exchange's functions (refused by co-simulation instances).
    pub fn exchange_call(&mut self, slot: usize) {
        match self.rng.below(100) {
            0..=9 => self.mode_change(slot, F::EnterEventMode),
            10..=19 => self.mode_change(slot, F::EnterContinuousTimeMode),
            20..=24 => self.new_discrete_states(slot),
            25..=29 => self.completed_integrator_step(slot),
            30..=39 => self.set_time(slot),
            40..=54 => self.set_continuous_states(slot),
            55..=69 => self.get_derivatives(slot),
            70..=84 => self.get_vector(slot),
            _ => self.integrate(slot),
        }
    }

    /// `n` mostly; now and then 0, one too few or too many, or anything.
    fn count(&mut self, n: usize) -> usize {
        match self.rng.below(20) {
            0 => 0,
            1 => n - 1,
            2 => n + 1,
            3 => self.rng.below(4 * n),
            _ => n,
        }
    }

    /// Whether `f` is allowed in the state the shadow of `slot` is in.
    fn legal(&mut self, slot: usize, f: F) -> bool {
        allowed(self.interface(slot), f, self.shadow(slot).state)
    }

    /// fmi2EnterEventMode or fmi2EnterContinuousTimeMode: legal ones succeed.
    fn mode_change(&mut self, slot: usize, f: F) {
        self.record(
            if f == F::EnterEventMode { "fmi2EnterEventMode" } else { "fmi2EnterContinuousTimeMode" },
            slot,
            0.0,
            0.0,
            0,
        );
        let legal = self.legal(slot, f);
        let status = self.run(slot, f, false, |c| match f {
            F::EnterEventMode => call!(fmi2EnterEventMode(c)),
            _ => call!(fmi2EnterContinuousTimeMode(c)),
        });
        match status {
            ERROR if legal => self.fail(format!("a legal {} refused: {}", f.name(), self.last_message(slot))),
            ERROR => {}
            _ if f == F::EnterEventMode => {
                let sh = self.shadow(slot);
                (sh.state, sh.set_in_event) = (St::EventMode, false);
            }
            _ => self.shadow(slot).state = St::ContinuousTimeMode,
        }
    }

    /// fmi2NewDiscreteStates: nothing is ever pending; new state values only after a set.
    fn new_discrete_states(&mut self, slot: usize) {
        let null_info = self.null(0.05);
        self.record("fmi2NewDiscreteStates", slot, 0.0, 0.0, null_info as usize);
        let mut info = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 7,
            terminateSimulation: 7,
            nominalsOfContinuousStatesChanged: 7,
            valuesOfContinuousStatesChanged: 7,
            nextEventTimeDefined: 7,
            nextEventTime: f64::NAN,
        };
        let legal = self.legal(slot, F::NewDiscreteStates);
        let status = self.run(slot, F::NewDiscreteStates, null_info, |c| {
            call!(fmi2NewDiscreteStates(c, maybe_null_mut(null_info, &mut info)))
        });
        if status == OK && !no_event_pending(&info, self.shadow(slot).set_in_event) {
            self.fail(format!("fmi2NewDiscreteStates of a model without events: {info:?}"));
        }
        if status == ERROR && legal && !null_info {
            self.fail(format!("a legal fmi2NewDiscreteStates refused: {}", self.last_message(slot)));
        }
    }

    /// fmi2CompletedIntegratorStep: no event and no termination ever asked for.
    fn completed_integrator_step(&mut self, slot: usize) {
        let (null_event, null_terminate) = (self.null(0.03), self.null(0.03));
        self.record("fmi2CompletedIntegratorStep", slot, null_event as u8 as f64, null_terminate as u8 as f64, 0);
        let (mut enter_event_mode, mut terminate) = (7, 7);
        let legal = self.legal(slot, F::CompletedIntegratorStep);
        let status = self.run(slot, F::CompletedIntegratorStep, null_event || null_terminate, |c| {
            call!(fmi2CompletedIntegratorStep(
                c,
                1,
                maybe_null_mut(null_event, &mut enter_event_mode),
                maybe_null_mut(null_terminate, &mut terminate)
            ))
        });
        if status == OK && (enter_event_mode, terminate) != (0, 0) {
            self.fail(format!("fmi2CompletedIntegratorStep asks for event {enter_event_mode}, end {terminate}"));
        }
        if status == ERROR && legal && !null_event && !null_terminate {
            self.fail(format!("a legal fmi2CompletedIntegratorStep refused: {}", self.last_message(slot)));
        }
    }

    /// fmi2SetTime: mostly a little later, sometimes the same, far off or not finite.
    fn set_time(&mut self, slot: usize) {
        let now = self.shadow(slot).t.unwrap_or(0.0);
        let r = &mut self.rng;
        let t = match r.below(10) {
            0 => *r.pick(&NASTY),
            1 => now,
            2 => r.range(-1e6, 1e6),
            _ => now + r.log_range(1e-10, 1e-3),
        };
        self.record("fmi2SetTime", slot, t, now, 0);
        let legal = self.legal(slot, F::SetTime);
        let status = self.run(slot, F::SetTime, !t.is_finite(), |c| call!(fmi2SetTime(c, t)));
        if status == ERROR && legal && t.is_finite() {
            self.fail(format!("fmi2SetTime({t}) refused: {}", self.last_message(slot)));
        }
        if status != ERROR {
            self.shadow(slot).t = Some(t);
        }
    }

    /// The instance's continuous states through fmi2GetContinuousStates (a checked call),
    /// where it answers.
    fn read_states(&mut self, slot: usize) -> Option<Vec<f64>> {
        let mut x = vec![f64::NAN; number_of_states()];
        self.record("fmi2GetContinuousStates", slot, 0.0, 0.0, x.len());
        let status = self
            .run(slot, F::GetContinuousStates, false, |c| call!(fmi2GetContinuousStates(c, x.as_mut_ptr(), x.len())));
        if status == OK && x.iter().any(|v| !v.is_finite()) {
            self.fail(format!("fmi2GetContinuousStates gave {x:?}"));
        }
        (status == OK).then_some(x)
    }

    /// `n` states to set: the instance's own slightly moved (`true`: plausible), or wild
    /// ones: huge, tiny, random bits, one not finite, zeros.
    fn state_vector(&mut self, slot: usize, n: usize) -> (Vec<f64>, bool) {
        let own = if self.rng.chance(0.6) { self.read_states(slot) } else { None };
        let r = &mut self.rng;
        if let Some(x) = own.filter(|x| x.len() == n) {
            let scale = r.log_range(1e-9, 1e-2);
            return (x.iter().map(|&v| v * (1.0 + scale * r.range(-1.0, 1.0))).collect(), true);
        }
        let mut x: Vec<f64> = match r.below(4) {
            0 => vec![0.0; n],
            1 => (0..n)
                .map(|_| f64::from_bits(r.next()))
                .filter(|v| v.is_finite())
                .chain(std::iter::repeat(1.0))
                .take(n)
                .collect(),
            _ => (0..n).map(|_| *r.pick(&[1e300, -1e300, 1e-300, 5e-324, -1.0, 1e9, f64::MAX])).collect(),
        };
        if n > 0 && r.chance(0.3) {
            let k = r.below(n);
            x[k] = *r.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
        }
        (x, false)
    }

    /// fmi2SetContinuousStates: all set, or (wrong count, NULL, a value not finite) none.
    fn set_continuous_states(&mut self, slot: usize) {
        let nx = number_of_states();
        let n = self.count(nx);
        let (x, plausible) = self.state_vector(slot, n);
        let null_x = n > 0 && self.null(0.03);
        let valid = n == nx && !null_x && x.iter().all(|v| v.is_finite());
        self.record("fmi2SetContinuousStates", slot, x.first().copied().unwrap_or(0.0), plausible as u8 as f64, n);
        let legal = self.legal(slot, F::SetContinuousStates);
        // A value not finite among the rest: nothing may be set.
        let before = if legal && n == nx && !null_x && !valid { self.read_states(slot) } else { None };
        let status = self.run(slot, F::SetContinuousStates, !valid, |c| {
            call!(fmi2SetContinuousStates(c, maybe_null(null_x, x.as_ptr()), n))
        });
        if status == ERROR && legal && valid {
            self.fail(format!("valid continuous states refused: {}", self.last_message(slot)));
        }
        if let Some(before) = before {
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            if self.read_states(slot).is_some_and(|after| bits(&after) != bits(&before)) {
                self.fail("refused continuous states changed the instance's states".into());
            }
        }
        if status != ERROR {
            self.shadow(slot).states_set |= !plausible;
        }
    }

    /// fmi2GetDerivatives: finite values with fmi2OK; fmi2Discard only at states the
    /// importer set.
    fn get_derivatives(&mut self, slot: usize) {
        let nx = number_of_states();
        let n = self.count(nx);
        let null_dx = n > 0 && self.null(0.03);
        let mut dx = vec![f64::NAN; n];
        self.record("fmi2GetDerivatives", slot, 0.0, 0.0, n);
        let legal = self.legal(slot, F::GetDerivatives);
        let status = self.run(slot, F::GetDerivatives, n != nx || null_dx, |c| {
            call!(fmi2GetDerivatives(c, maybe_null_mut(null_dx, dx.as_mut_ptr()), n))
        });
        match status {
            OK if dx.iter().any(|v| !v.is_finite()) => self.fail(format!("fmi2GetDerivatives gave {dx:?}")),
            OK => self.stats.derivatives_ok += 1,
            DISCARD if !self.shadow(slot).states_set => {
                self.fail(format!("derivatives not finite at the model's own states: {}", self.last_message(slot)))
            }
            DISCARD => self.stats.derivatives_discarded += 1,
            ERROR if legal && n == nx && !null_dx && self.shadow(slot).state != St::Error => {
                self.fail(format!("a valid fmi2GetDerivatives refused: {}", self.last_message(slot)))
            }
            _ => {}
        }
    }

    /// fmi2GetContinuousStates, fmi2GetNominalsOfContinuousStates or
    /// fmi2GetEventIndicators (the model has none), with right and wrong counts.
    fn get_vector(&mut self, slot: usize) {
        let (f, expected) = *self.rng.pick(&[
            (F::GetContinuousStates, number_of_states()),
            (F::GetNominalsOfContinuousStates, number_of_states()),
            (F::GetEventIndicators, number_of_event_indicators()),
        ]);
        let n = match expected {
            0 if self.rng.chance(0.2) => 1 + self.rng.below(5),
            0 => 0,
            _ => self.count(expected),
        };
        let null_out = n > 0 && self.null(0.03);
        let mut v = vec![f64::NAN; n];
        self.record("fmi2GetXXX(vector)", slot, 0.0, 0.0, n);
        let legal = self.legal(slot, f);
        let p = maybe_null_mut(null_out, v.as_mut_ptr());
        let status = self.run(slot, f, n != expected || null_out, |c| match f {
            F::GetContinuousStates => call!(fmi2GetContinuousStates(c, p, n)),
            F::GetNominalsOfContinuousStates => call!(fmi2GetNominalsOfContinuousStates(c, p, n)),
            _ => call!(fmi2GetEventIndicators(c, p, n)),
        });
        let sensible = |x: &f64| x.is_finite() && (f != F::GetNominalsOfContinuousStates || *x > 0.0);
        if status == OK && !v.iter().all(sensible) {
            self.fail(format!("{} gave {v:?}", f.name()));
        }
        // Nominals and the (empty) event indicators are always known; the states once the
        // model is built.
        let knowable =
            f != F::GetContinuousStates || matches!(self.shadow(slot).state, St::EventMode | St::ContinuousTimeMode);
        if status == ERROR && legal && knowable && n == expected && !null_out {
            self.fail(format!("a valid {} refused: {}", f.name(), self.last_message(slot)));
        }
    }

    /// The importer's explicit Euler step in continuous-time mode: states and derivatives
    /// read, time and states set, the step completed. Each call is checked; the states it
    /// reaches may be far outside the physics (explicit Euler on a stiff model).
    fn integrate(&mut self, slot: usize) {
        if self.shadow(slot).state != St::ContinuousTimeMode {
            return self.mode_change(slot, F::EnterContinuousTimeMode);
        }
        let Some(x) = self.read_states(slot) else { return };
        let nx = x.len();
        let mut dx = vec![f64::NAN; nx];
        self.record("fmi2GetDerivatives(step)", slot, 0.0, 0.0, nx);
        if self.run(slot, F::GetDerivatives, false, |c| call!(fmi2GetDerivatives(c, dx.as_mut_ptr(), nx))) != OK {
            return;
        }
        let h = if self.rng.chance(0.9) { self.rng.log_range(1e-12, 1e-8) } else { self.rng.log_range(1e-8, 1e-4) };
        let t = self.shadow(slot).t.unwrap_or(0.0) + h;
        let next: Vec<f64> = x.iter().zip(&dx).map(|(x, dx)| x + h * dx).collect();
        let finite = next.iter().all(|v| v.is_finite());
        self.record("fmi2SetTime(step)", slot, t, h, 0);
        if self.run(slot, F::SetTime, false, |c| call!(fmi2SetTime(c, t))) != OK {
            self.fail(format!("fmi2SetTime({t}) in an integrator step: {}", self.last_message(slot)));
        }
        self.shadow(slot).t = Some(t);
        self.record("fmi2SetContinuousStates(step)", slot, t, h, nx);
        let status =
            self.run(slot, F::SetContinuousStates, !finite, |c| call!(fmi2SetContinuousStates(c, next.as_ptr(), nx)));
        if status == ERROR && finite {
            self.fail(format!("the states of an integrator step refused: {}", self.last_message(slot)));
        }
        self.shadow(slot).states_set = true;
        let (mut enter_event_mode, mut terminate) = (0, 0);
        self.record("fmi2CompletedIntegratorStep(step)", slot, t, h, 0);
        self.run(slot, F::CompletedIntegratorStep, false, |c| {
            call!(fmi2CompletedIntegratorStep(c, 1, &mut enter_event_mode, &mut terminate))
        });
    }
}
