//! Co-simulation's functions: steps, input and output derivatives, status queries.

use std::ffi::c_char;
use std::ptr::null;

use super::world::World;
use crate::harness::*;

impl World<'_> {
    /// The instance's time, asked for when unknown (where the state allows it).
    pub fn time(&mut self, slot: usize) -> f64 {
        if let Some(t) = self.shadow(slot).t {
            return t;
        }
        let state = self.shadow(slot).state;
        if !allowed(self.interface(slot), F::GetRealStatus, state) {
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

    /// A random step size: mostly small, sometimes large, tiny, zero, negative or not
    /// finite.
    fn step_size(&mut self, now: f64, max_steps: Option<f64>) -> f64 {
        let r = &mut self.rng;
        match r.below(100) {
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
        }
    }

    /// A communication point: mostly the instance's time `now`, sometimes wrong (and then
    /// whether it is wrong by more than rounding: at huge times `now + 1` may round to `now`).
    fn communication_point(&mut self, now: f64) -> (f64, bool) {
        let r = &mut self.rng;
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
        (t, !t.is_finite() || (wrong && (t - now).abs() > 1e-12 * now.abs().max(1.0)))
    }

    /// fmi2DoStep from a random communication point by a random step size.
    pub fn do_step(&mut self, slot: usize) {
        let now = self.time(slot);
        let max_steps = self.shadow(slot).param("solver.max_steps");
        let h = self.step_size(now, max_steps);
        let (t, wrong) = self.communication_point(now);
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
                let m = self.last_message(slot);
                // (Input derivatives may take an input out of its bounds over the step.)
                let plausible = (1e-12..=1e-2).contains(&h) && !m.contains("extrapolated with the derivative");
                if state == St::StepComplete && !expect_error && plausible {
                    self.fail(format!("a valid step was refused: {m}"));
                }
            }
        }
    }

    pub fn input_derivatives(&mut self, slot: usize) {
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

    pub fn output_derivatives(&mut self, slot: usize) {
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

    pub fn status(&mut self, slot: usize) {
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
}
