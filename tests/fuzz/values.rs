//! Variables: fmi2SetXXX and fmi2GetXXX of random variables and values, and directional
//! derivatives.

use std::ffi::c_char;
use std::ptr::null;

use super::world::World;
use crate::harness::*;

impl World<'_> {
    /// fmi2SetReal of random variables and values (NULL arrays now and then).
    pub fn set_real(&mut self, slot: usize) {
        let vrs = self.vrs(Base::Real);
        let values: Vec<f64> = vrs.iter().map(|&vr| self.real_value(var_by_vr(Base::Real, vr))).collect();
        let null_vr = !vrs.is_empty() && self.null(0.03);
        let null_values = !vrs.is_empty() && self.null(0.03);
        self.record(
            "fmi2SetReal",
            slot,
            values.first().copied().unwrap_or(0.0),
            vrs.first().map_or(-1.0, |&v| v as f64),
            vrs.len(),
        );
        let state = self.shadow(slot).state;
        let interface = self.interface(slot);
        // The standard's verdict, variable by variable, and this FMU's promise on values:
        // finite, inputs within their bounds (parameters are checked when initialization
        // ends; tunable ones between steps and in event mode at once, against their bounds).
        let tuning = matches!(state, St::StepComplete | St::EventMode);
        let acceptable = allowed(interface, F::SetReal, state)
            && !null_vr
            && !null_values
            && vrs.iter().zip(&values).all(|(&vr, &x)| settable(state, tuning, vr, x));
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
            let m = self.last_message(slot);
            self.fail(format!("fmi2SetReal of acceptable values refused: {m}"));
        }
        if status != ERROR {
            self.remember_reals(slot, &vrs, &values);
        }
    }

    /// The parameters and inputs a successful fmi2SetReal set, in the shadow.
    fn remember_reals(&mut self, slot: usize, vrs: &[u32], values: &[f64]) {
        let sh = self.shadow(slot);
        sh.set_in_event |= !vrs.is_empty();
        for (&vr, &x) in vrs.iter().zip(values) {
            let known = match var_by_vr(Base::Real, vr).map(|v| v.causality) {
                Some(Causality::Parameter) => sh.params.as_mut(),
                Some(Causality::Input) => sh.inputs.as_mut(),
                _ => None,
            };
            if let Some(known) = known {
                known.insert(vr, x);
            }
        }
    }

    pub fn set_integer(&mut self, slot: usize) {
        let vrs = self.vrs(Base::Integer);
        let values: Vec<i32> = vrs
            .iter()
            .map(|&vr| {
                let v = var_by_vr(Base::Integer, vr);
                self.int_value(v)
            })
            .collect();
        let null_values = !vrs.is_empty() && self.null(0.03);
        self.record("fmi2SetInteger", slot, values.first().copied().unwrap_or(0) as f64, 0.0, vrs.len());
        let state = self.shadow(slot).state;
        let settable =
            !null_values && vrs.iter().all(|&vr| var_by_vr(Base::Integer, vr).is_some_and(|v| may_set(state, v)));
        let status = self.run(slot, F::SetInteger, !settable, |c| {
            call!(fmi2SetInteger(c, vrs.as_ptr(), vrs.len(), maybe_null(null_values, values.as_ptr())))
        });
        if status != ERROR {
            let sh = self.shadow(slot);
            sh.set_in_event |= !vrs.is_empty();
            if let Some(p) = sh.params.as_mut() {
                for (&vr, &x) in vrs.iter().zip(&values) {
                    p.insert(vr, x as f64);
                }
            }
        }
    }

    pub fn set_boolean_or_string(&mut self, slot: usize) {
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

    pub fn get(&mut self, slot: usize) {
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
        // Values not finite at a state the importer set: fmi2Discard, never fmi2Error.
        let importers_state = self.importers_state(slot) && self.shadow(slot).states_set;
        if status == DISCARD && !(base == Base::Real && importers_state) {
            self.fail(format!("fmi2GetXXX discarded in {state:?}: {}", self.last_message(slot)));
        }
        if status == ERROR && importers_state && self.last_message(slot).contains("not finite") {
            self.fail(format!("values not finite at the importer's state were an error: {}", self.last_message(slot)));
        }
        // Valid requests after initialization must be answered (where the importer has not
        // set the continuous states to values that may be far outside the physics).
        let answerable = matches!(
            state,
            St::StepComplete | St::StepFailed | St::Terminated | St::EventMode | St::ContinuousTimeMode
        );
        if !expect_error && status == ERROR && answerable && !self.shadow(slot).states_set {
            let m = self.last_message(slot);
            self.fail(format!("a valid get was refused in {state:?}: {m}"));
        }
    }

    pub fn directional_derivative(&mut self, slot: usize) {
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
        if status == DISCARD && !self.importers_state(slot) {
            self.fail(format!(
                "a directional derivative discarded outside Model Exchange: {}",
                self.last_message(slot)
            ));
        }
    }

    /// Model Exchange in Event or Continuous-Time Mode: the state is the importer's, and a
    /// value that is not finite there is fmi2Discard.
    fn importers_state(&mut self, slot: usize) -> bool {
        self.interface(slot) == Interface::ModelExchange
            && matches!(self.shadow(slot).state, St::EventMode | St::ContinuousTimeMode)
    }
}

/// Whether fmi2SetReal may set `x` to the variable `vr` in `state`: the standard's
/// footnotes, a finite value, and for inputs (and parameters tuned after initialization) a
/// value within the declared bounds.
fn settable(state: St, tuning: bool, vr: u32, x: f64) -> bool {
    match var_by_vr(Base::Real, vr) {
        Some(v) => {
            may_set(state, v) && x.is_finite() && ((v.causality != Causality::Input && !tuning) || v.in_bounds(x))
        }
        None => false,
    }
}
