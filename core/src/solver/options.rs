//! Integrator settings.

// `!(x > 0.0)` is meant: NaN must fail the checks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::error::SolverError;

/// Settings of [`Radau5`](super::Radau5), fixed at construction.
///
/// The local error of component `i` is kept below `atol[i] + rtol * |x_i|`
/// (in the root-mean-square norm over all components). The FMU passes
/// `atol[i] = rtol * nominal_i`, which makes the test relative to the variable's
/// nominal magnitude where the variable is small.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance, `> 0` (values below `1e-14` are raised to `1e-14`).
    pub rtol: f64,
    /// Absolute tolerance per state, `>= 0`, one entry per state.
    pub atol: Vec<f64>,
    /// First step size; `0` lets the integrator choose (Hairer–Wanner's
    /// starting-step algorithm, at the cost of one right-hand-side evaluation).
    pub h_init: f64,
    /// Largest step size, `> 0` (`f64::INFINITY` for no limit).
    pub h_max: f64,
    /// Smallest step size, `>= 0`; a step that would have to be smaller fails
    /// with [`SolverError::StepSizeUnderflow`] (or the error that caused the
    /// reductions). Independently of it, a step may not fall below about ten
    /// units in the last place of `t`.
    pub h_min: f64,
    /// Largest number of step attempts (accepted plus rejected) within one call
    /// of [`Radau5::advance`](super::Radau5::advance).
    pub max_steps: u64,
    /// Jacobian reuse threshold (RADAU5's `THET`): after an accepted step the
    /// Jacobian is kept if the Newton contraction factor was at most this; a
    /// negative value re-evaluates it after every accepted step. Default 0.03:
    /// RADAU5 uses 0.001 for small systems and recommends 0.1 for expensive
    /// Jacobians; on the 30-state Brusselator with finite-difference
    /// Jacobians 0.03 needs 25-65 % fewer right-hand sides than 0.001, while on
    /// the small Robertson and van der Pol problems the work stays within
    /// about 10 % of either.
    pub theta_jac: f64,
    /// Structure of the Jacobian: the `(row, col)` positions where `df_row/dx_col`
    /// may be nonzero (any order, repeats allowed), or `None` for a dense
    /// Jacobian. With a structure, finite-difference Jacobians perturb groups of
    /// columns that share no row (one right-hand side per group instead of per
    /// state) and the iteration matrices are factored sparse; entries outside
    /// it are taken to be zero, also those of an analytic Jacobian.
    pub jacobian_pattern: Option<Vec<(usize, usize)>>,
}

impl Options {
    /// Options with one scalar `atol` for all `dim` states, automatic first
    /// step, no step-size limits and at most 100 000 step attempts per call.
    pub fn new(dim: usize, rtol: f64, atol: f64) -> Self {
        Self::with_atol(rtol, vec![atol; dim])
    }

    /// Options with a per-state absolute tolerance vector.
    pub fn with_atol(rtol: f64, atol: Vec<f64>) -> Self {
        Options {
            rtol,
            atol,
            h_init: 0.0,
            h_max: f64::INFINITY,
            h_min: 0.0,
            max_steps: 100_000,
            theta_jac: 0.03,
            jacobian_pattern: None,
        }
    }

    /// Options with `atol[i] = rtol * nominal[i]` (the FMI convention).
    pub fn from_nominals(rtol: f64, nominal: &[f64]) -> Self {
        Self::with_atol(rtol, nominal.iter().map(|v| rtol * v.abs()).collect())
    }

    /// Check the options against the system dimension.
    pub fn validate(&self, dim: usize) -> Result<(), SolverError> {
        let bad = |what| Err(SolverError::InvalidInput { what });
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return bad("rtol must be finite and > 0");
        }
        if self.atol.len() != dim {
            return bad("atol must have one entry per state");
        }
        if self.atol.iter().any(|a| !(a.is_finite() && *a >= 0.0)) {
            return bad("atol entries must be finite and >= 0");
        }
        if !(self.h_init.is_finite() && self.h_init >= 0.0) {
            return bad("h_init must be finite and >= 0");
        }
        if !(self.h_max > 0.0) {
            return bad("h_max must be > 0");
        }
        if !(self.h_min.is_finite() && self.h_min >= 0.0 && self.h_min <= self.h_max) {
            return bad("h_min must be finite, >= 0 and <= h_max");
        }
        if !(self.theta_jac.is_finite() && self.theta_jac < 1.0) {
            return bad("theta_jac must be finite and < 1");
        }
        if self.max_steps == 0 {
            return bad("max_steps must be > 0");
        }
        if let Some(p) = &self.jacobian_pattern {
            if p.iter().any(|&(i, j)| i >= dim || j >= dim) {
                return bad("jacobian_pattern entries must be below the dimension");
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation() {
        assert!(Options::new(3, 1e-6, 1e-9).validate(3).is_ok());
        assert!(Options::new(3, 1e-6, 1e-9).validate(2).is_err());
        assert!(Options::new(1, 0.0, 1e-9).validate(1).is_err());
        assert!(Options::new(1, f64::NAN, 1e-9).validate(1).is_err());
        assert!(Options::new(1, 1e-6, -1.0).validate(1).is_err());
        let mut o = Options::new(1, 1e-6, 1e-9);
        o.h_max = 0.0;
        assert!(o.validate(1).is_err());
        let mut o = Options::new(1, 1e-6, 1e-9);
        o.h_min = 2.0;
        o.h_max = 1.0;
        assert!(o.validate(1).is_err());
        let mut o = Options::new(2, 1e-6, 1e-9);
        o.jacobian_pattern = Some(vec![(0, 1), (2, 0)]);
        assert!(o.validate(2).is_err());
        o.jacobian_pattern = Some(vec![(0, 1), (1, 0)]);
        assert!(o.validate(2).is_ok());
        let o = Options::from_nominals(1e-4, &[1e5, -2.0]);
        assert_eq!(o.atol, vec![10.0, 2e-4]);
    }

    /// Each condition of `validate` on both sides of its boundary.
    #[test]
    fn each_bound_is_checked_where_it_lies() {
        let ok = || Options::new(2, 1e-6, 1e-9);
        let check = |change: &dyn Fn(&mut Options)| {
            let mut o = ok();
            change(&mut o);
            o.validate(2).is_ok()
        };
        assert!(check(&|_| ()));
        // atol: finite and >= 0, each entry.
        assert!(check(&|o| o.atol[1] = 0.0));
        assert!(!check(&|o| o.atol[1] = -1e-12));
        assert!(!check(&|o| o.atol[1] = f64::INFINITY));
        assert!(!check(&|o| o.atol[0] = f64::NAN));
        // h_init: 0 (automatic) or a finite positive size.
        assert!(check(&|o| o.h_init = 0.0));
        assert!(!check(&|o| o.h_init = -1e-3));
        assert!(!check(&|o| o.h_init = f64::INFINITY));
        // h_max > 0 (infinite allowed: no limit).
        assert!(check(&|o| o.h_max = f64::INFINITY));
        assert!(!check(&|o| o.h_max = f64::NAN));
        // h_min: finite, >= 0, at most h_max (equal allowed).
        assert!(check(&|o| (o.h_min, o.h_max) = (1e-3, 1e-3)));
        assert!(!check(&|o| (o.h_min, o.h_max) = (1e-3, 0.9e-3)));
        assert!(!check(&|o| o.h_min = -1e-12));
        assert!(!check(&|o| o.h_min = f64::NAN));
        // theta_jac < 1 (negative: refresh the Jacobian every step).
        assert!(check(&|o| o.theta_jac = 0.999));
        assert!(check(&|o| o.theta_jac = -1.0));
        assert!(!check(&|o| o.theta_jac = 1.0));
        assert!(!check(&|o| o.theta_jac = f64::NAN));
        // At least one step.
        assert!(check(&|o| o.max_steps = 1));
        assert!(!check(&|o| o.max_steps = 0));
        // rtol.
        assert!(!check(&|o| o.rtol = f64::INFINITY));
        assert!(!check(&|o| o.rtol = -1e-6));
    }
}
