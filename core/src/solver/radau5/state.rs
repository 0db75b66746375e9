//! The state owned by the integrator.
//!
//! A caller that keeps no copy of its own (`Simulation`) lets the integrator hold the
//! state: it sets it once (`set_state`), integrates it (`integrate_to`,
//! `integrate_past`) and reads it (`time`, `state`); the state then lives in one place.
//! `advance` and `advance_past` are the same integration for callers that keep `t` and
//! `x` themselves: they are compared with the integrator's point and copied back.

use super::{check_end, Cached, Radau5};
use crate::solver::{OdeSystem, SolverError};

impl Radau5 {
    /// Time of the integrator's state.
    pub fn time(&self) -> f64 {
        self.mem.t
    }

    /// The integrator's state, at [`time`](Self::time).
    pub fn state(&self) -> &[f64] {
        &self.mem.x
    }

    /// Set the state: `x` (finite, of the solver's dimension) at `t` (finite). The
    /// right-hand side there, and what the Jacobian and the dense output knew, are stale;
    /// the step-size memory stays (see [`reset`](Self::reset) for a cold restart).
    pub fn set_state(&mut self, t: f64, x: &[f64]) -> Result<(), SolverError> {
        self.check_state(t, x)?;
        self.mem.x.copy_from_slice(x);
        self.moved_to(t);
        Ok(())
    }

    /// Set the state back to the start of the last accepted step, from its dense output
    /// (as [`interpolate`](Self::interpolate) gives it there); `false`, and nothing
    /// changes, if there is no such step.
    pub fn rewind_to_last_step_start(&mut self) -> bool {
        let Some(t0) = self.last_step_start() else { return false };
        let mut start = std::mem::take(&mut self.ws.tmp);
        let ok = self.interpolate(t0, &mut start);
        if ok {
            std::mem::swap(&mut self.mem.x, &mut start);
            self.moved_to(t0);
        }
        self.ws.tmp = start;
        ok
    }

    /// Integrate the integrator's state to exactly `t_end`, as [`advance`](Self::advance)
    /// does a caller's. On error the state is the last accepted step.
    pub fn integrate_to<S: OdeSystem + ?Sized>(&mut self, sys: &S, t_end: f64) -> Result<(), SolverError> {
        self.integrate_owned(sys, t_end, true, f64::INFINITY)
    }

    /// Integrate the integrator's state until its time is at or past `t_end`, as
    /// [`advance_past`](Self::advance_past) does a caller's; `t_end` at or before the
    /// state's time is a no-op.
    pub fn integrate_past<S: OdeSystem + ?Sized>(&mut self, sys: &S, t_end: f64) -> Result<(), SolverError> {
        if t_end.is_finite() && t_end <= self.mem.t {
            return Ok(());
        }
        self.integrate_owned(sys, t_end, false, f64::INFINITY)
    }

    /// As [`integrate_past`](Self::integrate_past), but no step ends beyond `t_limit`
    /// (`>= t_end`): the last one is shortened to end on it where it would pass it. For a
    /// system known only up to `t_limit` (a delay's horizon).
    pub fn integrate_past_within<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_end: f64,
        t_limit: f64,
    ) -> Result<(), SolverError> {
        if t_end.is_finite() && t_end <= self.mem.t {
            return Ok(());
        }
        if !(t_limit >= t_end) {
            return Err(SolverError::InvalidInput { what: "the limit is before the end" });
        }
        self.integrate_owned(sys, t_end, false, t_limit)
    }

    fn integrate_owned<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_end: f64,
        land: bool,
        limit: f64,
    ) -> Result<(), SolverError> {
        if sys.dim() != self.n {
            return Err(SolverError::InvalidInput { what: "system dimension differs from the solver's" });
        }
        check_end(self.mem.t, t_end)?;
        if t_end == self.mem.t {
            return Ok(());
        }
        if self.n == 0 {
            self.mem.t = t_end;
            return Ok(());
        }
        if self.ctl.point == Cached::Nothing {
            // After `reset` the state is kept, what was known about it is not.
            self.moved_to(self.mem.t);
        }
        self.ensure_rhs(sys, self.mem.t)?;
        self.steps_to(sys, t_end, land, limit)
    }
}
