//! Radau5's Jacobian, iteration matrices, simplified Newton iteration and error estimate.
//!
//! The Newton iteration is a function of the collocation system it solves
//! (`solve_collocation`, after scipy's `solve_collocation_system` and RADAU5's
//! inner loop), and says how it ended ([`NewtonOutcome`]).

use super::memory::Contraction;
use super::*;

/// How the simplified Newton iteration ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum NewtonOutcome {
    /// Converged after `iterations` iterations: the stage increments are in `Workspace::z`.
    Converged { iterations: u32 },
    /// Contraction factor >= 0.99, or no convergence within the iteration limit.
    Diverged,
    /// Converging, but predicted to miss the tolerance within the limit: retry with
    /// the step scaled by `step_factor`.
    TooSlow { step_factor: f64 },
    /// A stage right-hand side (or the increment) was not finite.
    NonFinite,
}

/// The collocation system of one step, as the Newton iteration sees it.
struct Collocation<'a> {
    /// Start of the step.
    t: f64,
    /// Step size.
    h: f64,
    /// State at the start of the step.
    x0: &'a [f64],
    /// Stopping tolerance, relative to the weights `Workspace::scale`.
    tol: f64,
    /// The contraction factor assumed before the second iteration measures one.
    theta_jac: f64,
    /// Iteration limit.
    max_iterations: u32,
    /// No step-size control to fall back on: slow convergence is no reason to stop.
    fixed: bool,
}

impl Radau5 {
    /// Evaluate the Jacobian at the cached point: analytic if the system
    /// provides it, else forward differences (increment: see the type docs).
    pub(super) fn compute_jacobian<S: OdeSystem + ?Sized>(&mut self, sys: &S) -> Result<(), SolverError> {
        let t = self.mem.t;
        self.mem.stats.jacobian_evaluations += 1;
        self.jac.iter_mut().for_each(|v| *v = 0.0);
        if sys.jacobian(t, &self.mem.x, &mut self.jac) {
            if !self.pattern_mask.is_empty() {
                // The declared structure is authoritative (sparse factors ignore the rest).
                for (v, &k) in self.jac.iter_mut().zip(&self.pattern_mask) {
                    if !k {
                        *v = 0.0;
                    }
                }
            }
            if !all_finite(&self.jac) {
                return Err(SolverError::NonFinite { t });
            }
        } else if self.groups.is_some() {
            self.grouped_differences(sys)?;
        } else {
            self.column_differences(sys)?;
        }
        self.ctl.linearization = Linearization::Fresh(None);
        Ok(())
    }

    /// Grouped forward differences (a declared structure): one right-hand side per
    /// group of columns that share no row; a group whose forward difference is not
    /// finite is retried backwards.
    fn grouped_differences<S: OdeSystem + ?Sized>(&mut self, sys: &S) -> Result<(), SolverError> {
        let (n, t) = (self.n, self.mem.t);
        let Some(groups) = &self.groups else {
            return Ok(());
        };
        let sqrt_eps = EPS.sqrt();
        for g in 0..groups.len() {
            let mut ok = false;
            for sign in [1.0, -1.0] {
                self.ws.tmp.copy_from_slice(&self.mem.x);
                for j in groups.group(g) {
                    self.ws.tmp[j] = self.mem.x[j] + sign * sqrt_eps * self.typical(j);
                }
                if groups.group(g).any(|j| self.ws.tmp[j] == self.mem.x[j] || !self.ws.tmp[j].is_finite()) {
                    continue;
                }
                sys.rhs(t, &self.ws.tmp, &mut self.ws.f_new);
                self.mem.stats.rhs_evaluations += 1;
                if all_finite(&self.ws.f_new) {
                    for j in groups.group(g) {
                        let delta = self.ws.tmp[j] - self.mem.x[j];
                        for i in groups.rows(j) {
                            self.jac[i + j * n] = (self.ws.f_new[i] - self.mem.f[i]) / delta;
                        }
                    }
                    ok = true;
                    break;
                }
            }
            if !ok {
                return Err(SolverError::NonFinite { t });
            }
        }
        if !all_finite(&self.jac) {
            return Err(SolverError::NonFinite { t });
        }
        Ok(())
    }

    /// Forward differences column by column (no declared structure); a column whose
    /// forward difference is not finite is retried backwards.
    fn column_differences<S: OdeSystem + ?Sized>(&mut self, sys: &S) -> Result<(), SolverError> {
        let (n, t) = (self.n, self.mem.t);
        let sqrt_eps = EPS.sqrt();
        self.ws.tmp.copy_from_slice(&self.mem.x);
        for j in 0..n {
            let xj = self.mem.x[j];
            let typ = self.typical(j);
            let mut ok = false;
            for sign in [1.0, -1.0] {
                let xp = xj + sign * sqrt_eps * typ;
                let delta = xp - xj;
                if delta == 0.0 || !xp.is_finite() {
                    continue;
                }
                self.ws.tmp[j] = xp;
                sys.rhs(t, &self.ws.tmp, &mut self.ws.f_new);
                self.mem.stats.rhs_evaluations += 1;
                if all_finite(&self.ws.f_new) {
                    let col = &mut self.jac[j * n..(j + 1) * n];
                    for ((c, fp), f0) in col.iter_mut().zip(&self.ws.f_new).zip(&self.mem.f) {
                        *c = (fp - f0) / delta;
                    }
                    ok = true;
                    break;
                }
            }
            self.ws.tmp[j] = xj;
            if !ok || !all_finite(&self.jac[j * n..(j + 1) * n]) {
                return Err(SolverError::NonFinite { t });
            }
        }
        Ok(())
    }

    /// Magnitude of state `j` for its finite-difference increment (see the
    /// type docs): `max(|x_j|, atol_j / rtol)`, or 1 if that is 0 or not finite.
    pub(super) fn typical(&self, j: usize) -> f64 {
        let typ = self.mem.x[j].abs().max(self.options.atol[j] / self.options.rtol);
        if typ > 0.0 && typ.is_finite() {
            typ
        } else {
            1.0
        }
    }

    /// Do the current LU factors belong to (practically) this step size?
    pub(super) fn lu_fits(&self, h: f64) -> bool {
        self.ctl.linearization.factored_for().is_some_and(|lu_h| (h - lu_h).abs() <= LU_H_RTOL * lu_h)
    }

    /// Form and factor GAMMA/h I - J and (ALPHA - i BETA)/h I - J.
    pub(super) fn factorize(&mut self, h: f64) -> bool {
        self.mem.stats.lu_factorizations += 1;
        let fr = GAMMA / h;
        let fc = Complex::new(ALPHA / h, -BETA / h);
        // Typical magnitudes of the unknowns (Newton increments), for the
        // sparse factorisation's growth test.
        for j in 0..self.n {
            self.ws.tmp[j] = self.options.atol[j] / self.options.rtol + self.mem.x[j].abs();
        }
        let result = self.mats.factor(&self.jac, fr, fc, &self.ws.tmp);
        if let Ok(f) = result {
            self.mem.stats.dense_fallbacks += u64::from(f.dense_fallbacks);
        }
        let ok = result.is_ok();
        self.ctl.linearization = self.ctl.linearization.with_factors(ok.then_some(h));
        ok
    }

    /// Solve the collocation equations of the step of size `h` for the stage increments
    /// `ws.z` by the simplified Newton iteration, from the last step's dense output. With
    /// `fixed` (no step-size control to fall back on) the iteration is not cut short for
    /// slow convergence and may take up to `FIXED_NIT` iterations.
    pub(super) fn newton<S: OdeSystem + ?Sized>(&mut self, sys: &S, h: f64, fixed: bool) -> NewtonOutcome {
        self.start_newton(h);
        let step = Collocation {
            t: self.mem.t,
            h,
            x0: &self.mem.x,
            tol: self.newton_tol,
            theta_jac: self.options.theta_jac,
            max_iterations: if fixed { FIXED_NIT } else { NIT },
            fixed,
        };
        solve_collocation(sys, &step, &self.mats, &mut self.ws, &mut self.ctl.newton, &mut self.mem.stats)
    }

    /// The Newton weights `ws.scale` and the starting values `ws.z` (and `ws.w`, their
    /// transform): the last step's collocation polynomial extrapolated to the new nodes.
    fn start_newton(&mut self, h: f64) {
        let n = self.n;
        // Every vector is re-sliced to exactly `n` before the loops below, so
        // that the compiler can drop the bounds checks and vectorize.
        let (atol, x0, rtol) = (&self.atol_int[..n], &self.mem.x[..n], self.rtol_int);
        for ((s, a), x) in self.ws.scale[..n].iter_mut().zip(atol).zip(x0) {
            *s = (a + rtol * x.abs()).max(f64::MIN_POSITIVE);
        }
        let [z1, z2, z3] = &mut self.ws.z;
        let (z1, z2, z3) = (&mut z1[..n], &mut z2[..n], &mut z3[..n]);
        if let Some(h_old) = self.ctl.dense_output.filter(|&h_old| h_old > 0.0) {
            let c3q = h / h_old;
            let c1q = C1 * c3q;
            let c2q = C2 * c3q;
            let (c1, rest) = self.mem.cont.split_at(n);
            let (c2, c3) = rest.split_at(n);
            let c3 = &c3[..n];
            for i in 0..n {
                let (a1, a2, a3) = (c1[i], c2[i], c3[i]);
                z1[i] = c1q * (a1 + (c1q - C2M1) * (a2 + (c1q - C1M1) * a3));
                z2[i] = c2q * (a1 + (c2q - C2M1) * (a2 + (c2q - C1M1) * a3));
                z3[i] = c3q * (a1 + (c3q - C2M1) * (a2 + (c3q - C1M1) * a3));
            }
        } else {
            z1.iter_mut().for_each(|v| *v = 0.0);
            z2.iter_mut().for_each(|v| *v = 0.0);
            z3.iter_mut().for_each(|v| *v = 0.0);
        }
        let [w1, w2, w3] = &mut self.ws.w;
        let (w1, w2, w3) = (&mut w1[..n], &mut w2[..n], &mut w3[..n]);
        for i in 0..n {
            let (a, b, c) = (z1[i], z2[i], z3[i]);
            w1[i] = TI[0][0] * a + TI[0][1] * b + TI[0][2] * c;
            w2[i] = TI[1][0] * a + TI[1][1] * b + TI[1][2] * c;
            w3[i] = TI[2][0] * a + TI[2][1] * b + TI[2][2] * c;
        }
    }

    /// Embedded error estimate, filtered by (GAMMA/h I - J)^{-1} (Hairer &
    /// Wanner IV.8, eq. (8.20)); after a rejection, at the first step, or at the first
    /// after a carried input jump, a large estimate is refined with one more filtering
    /// step (8.22), which damps the stiff components a jump excites.
    pub(super) fn error_estimate<S: OdeSystem + ?Sized>(&mut self, sys: &S, h: f64) -> f64 {
        let n = self.n;
        {
            let [z1, z2, z3] = &self.ws.z;
            let (z1, z2, z3, f0) = (&z1[..n], &z2[..n], &z3[..n], &self.mem.f[..n]);
            let (ez, err) = (&mut self.ws.ez[..n], &mut self.ws.err[..n]);
            for i in 0..n {
                ez[i] = (E1 * z1[i] + E2 * z2[i] + E3 * z3[i]) / h;
                err[i] = ez[i] + f0[i];
            }
        }
        self.mats.solve_real(&mut self.ws.err);
        let mut err = rms(&self.ws.err, &self.ws.scale);
        if err >= 1.0
            && err.is_finite()
            && (self.ctl.before_first_step || self.ctl.after_rejection || self.ctl.after_jump)
        {
            for i in 0..n {
                self.ws.tmp[i] = self.mem.x[i] + self.ws.err[i];
            }
            sys.rhs(self.mem.t, &self.ws.tmp, &mut self.ws.f_new);
            self.mem.stats.rhs_evaluations += 1;
            if !all_finite(&self.ws.f_new) {
                return f64::NAN;
            }
            for i in 0..n {
                self.ws.err[i] = self.ws.f_new[i] + self.ws.ez[i];
            }
            self.mats.solve_real(&mut self.ws.err);
            err = rms(&self.ws.err, &self.ws.scale);
        }
        if err.is_nan() {
            err
        } else {
            err.max(1e-10)
        }
    }
}

/// The simplified Newton iteration on the transformed collocation system, from the
/// starting values in `ws.z` and `ws.w` (Hairer & Wanner IV.8; scipy's
/// `solve_collocation_system`): each iteration evaluates the three stage right-hand
/// sides, solves with the real and the complex iteration matrix, and stops when the
/// predicted remaining error `faccon * |dw|` is below the tolerance.
fn solve_collocation<S: OdeSystem + ?Sized>(
    sys: &S,
    step: &Collocation<'_>,
    mats: &IterationMatrices,
    ws: &mut Workspace,
    newton: &mut Contraction,
    stats: &mut Statistics,
) -> NewtonOutcome {
    let nit = step.max_iterations;
    newton.faccon = newton.faccon.max(EPS).powf(0.8);
    newton.theta = step.theta_jac.abs();
    let mut dynold = 0.0;
    let mut thqold = 0.0;
    let mut newt: u32 = 0;
    loop {
        if newt >= nit {
            return NewtonOutcome::Diverged;
        }
        if !stage_residuals(sys, step, ws, stats) {
            return NewtonOutcome::NonFinite;
        }
        mats.solve_both(&mut ws.dw_real, &mut ws.dw_cplx);
        stats.newton_iterations += 1;
        newt += 1;
        let dyno = increment_norm(ws, step.x0.len());
        if !dyno.is_finite() {
            return NewtonOutcome::NonFinite;
        }
        if newt > 1 && newt < nit {
            let thq = dyno / dynold;
            newton.theta = if newt == 2 { thq } else { (thq * thqold).sqrt() };
            thqold = thq;
            if newton.theta < 0.99 {
                newton.faccon = newton.theta / (1.0 - newton.theta);
                // Iterations left after this one (>= 0 since newt < nit).
                let left = nit.saturating_sub(1 + newt);
                let dyth = newton.faccon * dyno * newton.theta.powi(left as i32) / step.tol;
                if dyth >= 1.0 && !step.fixed {
                    let qnewt = dyth.clamp(1e-4, 20.0);
                    let step_factor = 0.8 * qnewt.powf(-1.0 / (4.0 + left as f64));
                    return NewtonOutcome::TooSlow { step_factor };
                }
            } else {
                return NewtonOutcome::Diverged;
            }
        }
        dynold = dyno.max(EPS);
        apply_increment(ws, step.x0.len());
        if newton.faccon * dyno <= step.tol {
            return NewtonOutcome::Converged { iterations: newt };
        }
    }
}

/// The stage right-hand sides `ws.f` at the current increments and the transformed
/// residual (the right-hand sides of the real and the complex system, `ws.dw_real`,
/// `ws.dw_cplx`); `false` if a right-hand side is not finite.
fn stage_residuals<S: OdeSystem + ?Sized>(
    sys: &S,
    step: &Collocation<'_>,
    ws: &mut Workspace,
    stats: &mut Statistics,
) -> bool {
    let (n, h) = (step.x0.len(), step.h);
    let cs = [C1 * h, C2 * h, h];
    for s in 0..3 {
        for ((a, x), z) in ws.tmp[..n].iter_mut().zip(&step.x0[..n]).zip(&ws.z[s][..n]) {
            *a = x + z;
        }
        sys.rhs(step.t + cs[s], &ws.tmp, &mut ws.f[s]);
        stats.rhs_evaluations += 1;
        if !all_finite(&ws.f[s]) {
            return false;
        }
    }
    let (gh, ah, bh) = (GAMMA / h, ALPHA / h, BETA / h);
    let [f1, f2, f3] = &ws.f;
    let [w1, w2, w3] = &ws.w;
    let (f1, f2, f3, w1, w2, w3) = (&f1[..n], &f2[..n], &f3[..n], &w1[..n], &w2[..n], &w3[..n]);
    let (dw_real, dw_cplx) = (&mut ws.dw_real[..n], &mut ws.dw_cplx[..n]);
    for i in 0..n {
        let (a, b, c) = (f1[i], f2[i], f3[i]);
        dw_real[i] = TI[0][0] * a + TI[0][1] * b + TI[0][2] * c - gh * w1[i];
        let re = TI[1][0] * a + TI[1][1] * b + TI[1][2] * c - (ah * w2[i] + bh * w3[i]);
        let im = TI[2][0] * a + TI[2][1] * b + TI[2][2] * c - (ah * w3[i] - bh * w2[i]);
        dw_cplx[i] = Complex::new(re, im);
    }
    true
}

/// Root-mean-square of the Newton increment over the `3 n` unknowns, in the weights.
fn increment_norm(ws: &Workspace, n: usize) -> f64 {
    let mut sum = 0.0;
    for ((s, r), c) in ws.scale[..n].iter().zip(&ws.dw_real[..n]).zip(&ws.dw_cplx[..n]) {
        let (a, b, c) = (r / s, c.re / s, c.im / s);
        sum += a * a + b * b + c * c;
    }
    (sum / (3 * n) as f64).sqrt()
}

/// Add the increment to the transformed unknowns `ws.w` and transform back to the
/// stage increments `ws.z`.
fn apply_increment(ws: &mut Workspace, n: usize) {
    let [w1, w2, w3] = &mut ws.w;
    let [z1, z2, z3] = &mut ws.z;
    let (w1, w2, w3, z1, z2, z3) = (&mut w1[..n], &mut w2[..n], &mut w3[..n], &mut z1[..n], &mut z2[..n], &mut z3[..n]);
    let (dw_real, dw_cplx) = (&ws.dw_real[..n], &ws.dw_cplx[..n]);
    for i in 0..n {
        w1[i] += dw_real[i];
        w2[i] += dw_cplx[i].re;
        w3[i] += dw_cplx[i].im;
        let (a, b, c) = (w1[i], w2[i], w3[i]);
        z1[i] = T[0][0] * a + T[0][1] * b + T[0][2] * c;
        z2[i] = T[1][0] * a + T[1][1] * b + T[1][2] * c;
        z3[i] = T[2][0] * a + T[2][1] * b + T[2][2] * c;
    }
}
