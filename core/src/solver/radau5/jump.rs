//! Radau5 at an input jump: how large the jump is decides whether the integration goes on
//! at its step size or restarts from a small step.
//!
//! A jump of the right-hand side at the current point (an input set to a new value, the
//! state unchanged) starts a new initial value problem from the same state. Hairer's RADAU5
//! leaves that to its caller, who calls it again with the step size it returned: the step
//! size is kept, the first step of the new call refines its error estimate (Hairer &
//! Wanner IV.8, (8.22)) and a first step that fails is cut tenfold. CVODE and IDA restart
//! cold (`CVodeReInit`: order 1 and a new first step), which a multistep method needs
//! since its history spans the jump; a one-step method does not: nothing of the old
//! right-hand side enters the next step but the Newton iteration's starting guess and the
//! Jacobian, and the simplified Newton iteration needs neither to be exact.
//!
//! What a jump does to the next step is what its error estimate sees. The jump changes
//! `f(x0)` by `df = f(x0, u+) - f(x0, u-)`, and the error estimate filters `f(x0)` through
//! `(GAMMA/h I - J)^{-1}` (IV.8, (8.20)). `d = |(GAMMA/h I - J)^{-1} df|`, in the error
//! test's weights, bounds the jump's contribution: about `h df / GAMMA` for the slow
//! components (which the collocation polynomial follows exactly) and the shift of the
//! quasi-steady state `df / |lambda|` for the stiff ones (which the refined estimate
//! damps). Since the estimate of a step of order 3 scales as `h^4`, a contribution `d`
//! is removed by one rejection whenever `d <= (FACL SAFE)^4`, the most the controller
//! cuts a step by in one rejection: such a jump is carried at the current step size, the
//! Jacobian and the factors kept, and the error test rejects if it must. A larger jump
//! (a step of the input from a settled state, where the steps are long) would cost a
//! series of rejections: it restarts from a small step, as
//! [`discontinuity`](Radau5::discontinuity) does. The estimate costs the new point's
//! right-hand side, which the next step needs anyway, and one real solve with the
//! factors at hand.
//!
//! A carried jump ends the step-size history of Gustafsson's predictive controller, as a
//! new call of RADAU5 would: the first step's error is the jump's transient, and from the
//! ratio of that error to the smooth one before it the predictor would cut the step after
//! it about fourfold. An input sampled at every communication point jumps alike each
//! time, so the first step after a jump starts at the size the error control proposed
//! after the previous jump's first step (never above the current proposal): a size that
//! the controller corrects each time, up as well as down, where keeping the size of the
//! last accepted first step would repeat one cut step forever.

use super::*;

/// A jump whose filtered effect `d` (in the error test's weights) is at most this is
/// carried at the current step size: one rejection cuts the step by up to `FACL`, the
/// error estimate (order 3) by up to `FACL^4`, and the safety factor takes `SAFE^4` of that.
const JUMP_CARRIED: f64 = FACL * FACL * FACL * FACL * SAFE * SAFE * SAFE * SAFE;

impl Radau5 {
    /// The right-hand side jumped at the current point: `sys` is the system after the
    /// jump, the state is the integrator's. Returns `true` if the jump is carried (step
    /// size, step-size history, Jacobian and factors kept; the next error estimate is
    /// refined as at a first step), `false` if it restarts as
    /// [`discontinuity`](Self::discontinuity) does (also when the right-hand side before
    /// the jump or the factors are not at hand). The new right-hand side is evaluated
    /// and kept for the next step either way.
    pub fn jump<S: OdeSystem + ?Sized>(&mut self, sys: &S) -> bool {
        let can_estimate = self.n > 0
            && sys.dim() == self.n
            && self.ctl.point == Cached::StateAndRhs
            && self.ctl.h > 0.0
            && self.ctl.linearization.factored_for().is_some();
        if !can_estimate {
            self.discontinuity();
            return false;
        }
        let effect = self.jump_effect(sys);
        if effect <= JUMP_CARRIED {
            // The predictive controller's history ends here: the first step's error is
            // the jump's transient, which it would read as the solution turning rough.
            // Sampled inputs jump alike at every communication point: start where the
            // error control asked to after the previous jump's first step.
            self.ctl.predictor = None;
            if self.ctl.h_after_jump > 0.0 {
                self.ctl.h = self.ctl.h.min(self.ctl.h_after_jump);
            }
            self.ctl.after_jump = true;
            self.ctl.after_discontinuity = true;
            true
        } else {
            // Beyond what the error control carries (or not finite: the next step
            // evaluates the right-hand side again and reports it).
            if !effect.is_finite() {
                self.invalidate_rhs();
            }
            self.restart_step_size();
            false
        }
    }

    /// `|(GAMMA/h I - J)^{-1} (f(x0, u+) - f(x0, u-))|` in the error test's weights, with
    /// the factors at hand; `f(x0, u+)` becomes the cached right-hand side. Not finite
    /// if the new right-hand side is not.
    fn jump_effect<S: OdeSystem + ?Sized>(&mut self, sys: &S) -> f64 {
        let n = self.n;
        sys.rhs(self.mem.t, &self.mem.x, &mut self.ws.f_new);
        self.mem.stats.rhs_evaluations += 1;
        if !all_finite(&self.ws.f_new) {
            return f64::INFINITY;
        }
        let (atol, x0, rtol) = (&self.atol_int[..n], &self.mem.x[..n], self.rtol_int);
        for ((s, a), x) in self.ws.scale[..n].iter_mut().zip(atol).zip(x0) {
            *s = (a + rtol * x.abs()).max(f64::MIN_POSITIVE);
        }
        for ((d, new), old) in self.ws.err[..n].iter_mut().zip(&self.ws.f_new[..n]).zip(&self.mem.f[..n]) {
            *d = new - old;
        }
        std::mem::swap(&mut self.mem.f, &mut self.ws.f_new);
        self.mats.solve_real(&mut self.ws.err);
        let effect = rms(&self.ws.err, &self.ws.scale);
        if effect.is_nan() {
            f64::INFINITY
        } else {
            effect
        }
    }
}
