//! Radau5's step: the first step size, the new point, accepting and rejecting, one step attempt.

use super::*;

impl Radau5 {
    /// Starting step (Hairer, Norsett & Wanner, ODE I, II.4), for an error
    /// estimator of order 3, capped by `h_max` and the remaining interval.
    pub(super) fn initial_step<S: OdeSystem + ?Sized>(&mut self, sys: &S, remaining: f64) -> f64 {
        let n = self.n;
        for i in 0..n {
            self.ws.scale[i] = (self.atol_int[i] + self.rtol_int * self.mem.x[i].abs()).max(f64::MIN_POSITIVE);
        }
        let d0 = rms(&self.mem.x, &self.ws.scale);
        let d1 = rms(&self.mem.f, &self.ws.scale);
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        h0 = h0.min(self.options.h_max).min(remaining);
        for i in 0..n {
            self.ws.tmp[i] = self.mem.x[i] + h0 * self.mem.f[i];
        }
        sys.rhs(self.mem.t + h0, &self.ws.tmp, &mut self.ws.f_new);
        self.mem.stats.rhs_evaluations += 1;
        if !all_finite(&self.ws.f_new) {
            return h0;
        }
        for i in 0..n {
            self.ws.err[i] = self.ws.f_new[i] - self.mem.f[i];
        }
        let d2 = rms(&self.ws.err, &self.ws.scale) / h0;
        let dmax = d1.max(d2);
        let h1 = if dmax <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / dmax).powf(0.25) };
        let h = (100.0 * h0).min(h1).min(self.options.h_max);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            h0
        }
    }

    /// Put the new state `x0 + z3` into `ws.tmp` and its right-hand side into
    /// `ws.f_new`; `false` if either is not finite.
    pub(super) fn new_point<S: OdeSystem + ?Sized>(&mut self, sys: &S, t_new: f64) -> bool {
        let n = self.n;
        for ((a, x), z) in self.ws.tmp[..n].iter_mut().zip(&self.mem.x[..n]).zip(&self.ws.z[2][..n]) {
            *a = x + z;
        }
        if !all_finite(&self.ws.tmp) {
            return false;
        }
        sys.rhs(t_new, &self.ws.tmp, &mut self.ws.f_new);
        self.mem.stats.rhs_evaluations += 1;
        all_finite(&self.ws.f_new)
    }

    /// Move to the new point prepared by `new_point` and store the dense
    /// output of the step.
    pub(super) fn commit(&mut self, h: f64, t_new: f64) {
        let n = self.n;
        std::mem::swap(&mut self.mem.x, &mut self.ws.tmp);
        std::mem::swap(&mut self.mem.f, &mut self.ws.f_new);
        self.mem.t = t_new;
        self.ctl.point = Cached::StateAndRhs;
        let [z1, z2, z3] = &self.ws.z;
        let (z1, z2, z3) = (&z1[..n], &z2[..n], &z3[..n]);
        let (k1, rest) = self.mem.cont.split_at_mut(n);
        let (k2, k3) = rest.split_at_mut(n);
        let k3 = &mut k3[..n];
        for i in 0..n {
            let c1 = (z2[i] - z3[i]) / C2M1;
            let ak = (z1[i] - z2[i]) / C1MC2;
            let acont3 = (ak - z1[i] / C1) / C2;
            let c2 = (ak - c1) / C1M1;
            k1[i] = c1;
            k2[i] = c2;
            k3[i] = c2 - acont3;
        }
        self.ctl.dense_output = Some(h);
        self.ctl.before_first_step = false;
        self.ctl.after_jump = false;
        if self.ctl.after_discontinuity {
            self.ctl.after_discontinuity = false;
            self.ctl.h_after_discontinuity = h;
        }
        // Jacobian reuse (RADAU5): keep it while Newton contracts fast.
        self.ctl.linearization = if self.ctl.newton.theta > self.options.theta_jac {
            Linearization::Stale
        } else {
            self.ctl.linearization.aged()
        };
        self.mem.stats.accepted_steps += 1;
    }

    /// Book-keeping of a rejected attempt: new proposal `h_new`, Jacobian
    /// refresh if the current one is old.
    pub(super) fn rejected(&mut self, h_new: f64, cause: Cause) -> Attempt {
        self.ctl.after_rejection = true;
        self.ctl.h = h_new;
        // An old Jacobian is re-evaluated, unless the step failed only the
        // error test after a fast-contracting Newton iteration: then the
        // Jacobian was good enough and only the step size was not (RADAU5
        // re-evaluates in that case too, which costs a Jacobian per rejection
        // when sampled inputs jump at every communication point).
        let jacobian_fine = cause == Cause::ErrorTest && self.ctl.newton.theta <= self.options.theta_jac;
        if matches!(self.ctl.linearization, Linearization::Kept(_)) && !jacobian_fine {
            self.ctl.linearization = Linearization::Stale;
        }
        self.mem.stats.rejected_steps += 1;
        Attempt::Rejected(cause)
    }

    /// One step attempt of size `h` from the cached point to `t_new`.
    pub(super) fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        h: f64,
        t_new: f64,
        h_prop: f64,
        landing: bool,
    ) -> Result<Attempt, SolverError> {
        if self.ctl.linearization == Linearization::Stale {
            self.compute_jacobian(sys)?;
        }
        if !self.lu_fits(h) && !self.factorize(h) {
            return Ok(self.rejected(0.5 * h, Cause::Newton));
        }
        let old_jacobian = matches!(self.ctl.linearization, Linearization::Kept(_));
        let newt = match self.newton(sys, h, false) {
            NewtonOutcome::Converged { iterations } => iterations,
            NewtonOutcome::TooSlow { step_factor } => return Ok(self.rejected(step_factor * h, Cause::Newton)),
            // An old Jacobian gets one retry at the same step size.
            NewtonOutcome::Diverged if old_jacobian => return Ok(self.rejected(h, Cause::Newton)),
            NewtonOutcome::Diverged => return Ok(self.rejected(0.5 * h, Cause::Newton)),
            NewtonOutcome::NonFinite => return Ok(self.rejected(0.5 * h, Cause::NonFinite)),
        };
        let err = self.error_estimate(sys, h);
        if err.is_nan() {
            return Ok(self.rejected(0.5 * h, Cause::NonFinite));
        }
        let fac = SAFE.min(SAFE * (1 + 2 * NIT) as f64 / (newt + 2 * NIT) as f64);
        let mut quot = (err.powf(0.25) / fac).clamp(FACR, FACL);
        let mut h_new = h / quot;
        if err >= 1.0 {
            let h_new = if self.ctl.before_first_step { 0.1 * h } else { h_new };
            return Ok(self.rejected(h_new, Cause::ErrorTest));
        }
        if !self.new_point(sys, t_new) {
            return Ok(self.rejected(0.5 * h, Cause::NonFinite));
        }
        if self.ctl.after_jump {
            // The error control's own answer to a carried jump (the predictor was dropped
            // at the jump): where the next jump of a sampled input starts.
            self.ctl.h_after_jump = h_new.min(self.options.h_max);
        }
        // Gustafsson's predictive controller.
        if let Some(last) = self.ctl.predictor {
            let facgus = ((last.h / h) * (err * err / last.err).powf(0.25) / SAFE).clamp(FACR, FACL);
            quot = quot.max(facgus);
            h_new = h / quot;
        }
        self.ctl.predictor = Some(AcceptedStep { h, err: err.max(1e-2) });

        self.commit(h, t_new);
        self.ctl.h = self.next_proposal(h, h_new, h_prop, landing);
        self.ctl.after_rejection = false;
        Ok(Attempt::Accepted)
    }

    /// The step size to propose after an accepted step of size `h` whose error asks for
    /// `h_new`; `h_prop` was the proposal before the step, shortened to land on the
    /// communication point if `landing`.
    fn next_proposal(&self, h: f64, mut h_new: f64, h_prop: f64, landing: bool) -> f64 {
        h_new = h_new.min(self.options.h_max);
        if self.ctl.after_rejection {
            h_new = h_new.min(h);
        }
        let proposal = if landing {
            // A step shortened to hit t_end says little about the natural step:
            // keep the earlier proposal unless this step asks for less.
            if h_new >= h {
                h_prop.max(h_new).min(self.options.h_max)
            } else {
                h_new
            }
        } else {
            let qt = h_new / h;
            if self.ctl.newton.theta <= self.options.theta_jac && (QUOT1..=QUOT2).contains(&qt) {
                h
            } else {
                h_new
            }
        };
        // A proposal that could grow past the largest float (integrating towards
        // t = f64::MAX) stays finite, so the memory always encodes and decodes.
        proposal.min(f64::MAX / 16.0)
    }
}
