//! Steady state at constant inputs: the analytic estimate and its Newton polish.

use super::{jet_pipe, relief_valve, torque_motor, Layout, ModelError, Valve};
use crate::interface::{Inputs, ValveType};
use crate::solver::sparse::ColumnGroups;
use crate::solver::{Options, Radau5, SolverError};
use nalgebra::{DMatrix, DVector};

/// Work limits of [`Valve::equilibrium`]: deterministic, so that whether an
/// initialization succeeds does not depend on the machine or its load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumBudget {
    /// Newton iterations over all attempts (each a finite-difference Jacobian, from one
    /// residual per group of columns that share no row, one LU and a line search).
    pub newton_iterations: u32,
    /// Integrator step attempts (accepted and rejected) while settling, over all
    /// settling times.
    pub settle_steps: u64,
}

/// The budget of [`Valve::equilibrium`]: about 0.1 s at 16 line segments on the 2-core
/// development machine where it is used up (tests/initialization_bound.rs).
pub const EQUILIBRIUM_BUDGET: EquilibriumBudget = EquilibriumBudget { newton_iterations: 200, settle_steps: 5000 };

/// Newton iterations of one attempt.
const NEWTON_ITERATIONS: u32 = 100;
/// Times up to which the system settles before each further Newton attempt [s].
const SETTLE_TIMES: [f64; 4] = [2.0, 22.0, 222.0, 2222.0];
/// Relative tolerance of the settling.
const SETTLE_RTOL: f64 = 1e-6;

/// Work done by [`Valve::equilibrium_with_work`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EquilibriumWork {
    /// Newton iterations, over all attempts.
    pub newton_iterations: u32,
    /// Evaluations of the steady residual (the Jacobians' columns included).
    pub residual_evaluations: u64,
    /// Integrator step attempts while settling.
    pub settle_steps: u64,
    /// Time the system settled for [s].
    pub settled_for: f64,
}

impl std::fmt::Display for EquilibriumWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "work: {} Newton iterations, {} residuals, {} integrator steps settling for {:.3e} s",
            self.newton_iterations, self.residual_evaluations, self.settle_steps, self.settled_for
        )
    }
}

/// Why a Newton attempt failed: what happened, the scaled residual and the state
/// whose scaled rate is largest.
#[derive(Clone, Debug)]
struct NewtonFailure {
    message: String,
    residual: f64,
    worst: usize,
}

/// The analytic steady state of Section 3 at constant inputs, before leakage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadyState {
    /// Armature angle: `θ = Kt·i/(Ka − Km)` (plus `Kfg·r_f²` for the prototype).
    pub theta: f64,
    /// Blocked pilot pressure `pL = kq·r·θ/kc` (saturating at `recovery·ps`).
    pub p_pilot: f64,
    /// Return pressure, the relief valve's set pressure, or the supply pressure where that
    /// is lower: then the jet nozzle cannot feed the relief valve, which stays shut.
    pub p_return: f64,
    /// Brake pressure from Eq 18 (TSBPSV) or Eq 19 (prototype) with the spool at null,
    /// limited to `[p_return, p_supply]`.
    pub p_brake: f64,
}

impl Valve {
    /// The analytic steady state (Eq 1-5, 17-19 with all rates zero and the spool at null).
    pub fn analytic_steady_state(&self, u: &Inputs) -> SteadyState {
        let p = &self.params;
        let feedback_stiffness = match p.valve {
            ValveType::Tsbpsv => 0.0,
            ValveType::Prototype => p.prototype.Kfg * p.prototype.r_f * p.prototype.r_f,
        };
        let theta = torque_motor::static_angle(&p.torque_motor, u.current, feedback_stiffness);
        let p_pilot = jet_pipe::blocked_pressure(&p.jet_pipe, u.p_supply, theta);
        let p_return = p.relief_valve.p_set.min(u.p_supply.max(0.0));
        let p_brake = match p.valve {
            // Eq 18 with xv = 0 and no motion.
            ValveType::Tsbpsv => p_return + (p.spool.A1 * p_pilot - p.spool.K * p.spool.x_v0) / p.spool.A2,
            // Eq 19 with xc = 0, plus the return-pressure area.
            ValveType::Prototype => {
                let q = &p.prototype;
                p_return + (p.spool.A1 * p_pilot + q.A_h * p_return - q.Kfg * q.r_f * theta) / q.Ac
            }
        };
        SteadyState { theta, p_pilot, p_return, p_brake: p_brake.min(u.p_supply).max(p_return) }
    }

    /// A state near the steady state, from [`Valve::analytic_steady_state`].
    fn steady_state_guess(&self, u: &Inputs) -> Vec<f64> {
        let p = &self.params;
        let l = &self.layout;
        let s = self.analytic_steady_state(u);
        let mut x = vec![0.0; l.dim];
        x[Layout::THETA] = s.theta;
        x[Layout::P_PILOT] = s.p_pilot;
        // Below the threshold the brake port is open to return (pb = ph) and the springs
        // balance the pilot force; above it the spool regulates near null.
        let spring = match p.valve {
            ValveType::Tsbpsv => (p.spool.A1 * s.p_pilot - p.spool.K * p.spool.x_v0) / p.spool.K,
            ValveType::Prototype => {
                let q = &p.prototype;
                (p.spool.A1 * s.p_pilot + q.A_h * s.p_return - q.Kfg * q.r_f * s.theta) / (q.Kfg + 2.0 * q.Kc)
            }
        };
        // Beyond the supply the spool rests open on its stop.
        x[Layout::X_SPOOL] = if s.p_brake >= u.p_supply { p.spool.x_max } else { spring.min(0.0).max(-p.spool.x_max) };
        x[Layout::Y_PISTON] = super::actuator::static_position(&p.actuator, s.p_brake, u.F_load);
        let q_return = jet_pipe::nozzle_flow(&p.jet_pipe, p.oil.rho, u.p_supply, s.p_return);
        x[Layout::X_RELIEF] = relief_valve::preload_for(&p.relief_valve, p.oil.rho, q_return, self.smoothing)
            .map(|(_, x)| x)
            .unwrap_or(0.0);
        x[Layout::P_CONTROL] = s.p_return;
        for k in 0..=l.nb {
            x[l.brake_p + k] = s.p_brake;
        }
        for k in 0..l.nb {
            x[l.brake_q + k] = p.actuator.Cb * s.p_brake;
        }
        for k in 0..=l.nr {
            x[l.return_p + k] = s.p_return;
        }
        for k in 0..l.nr {
            x[l.return_q + k] = q_return;
        }
        x
    }

    /// The equilibrium `f(x, u) = 0` at constant inputs: damped Newton from the
    /// analytic estimate, with finite-difference Jacobian, to a residual far
    /// below any tolerance the integrator uses; where Newton fails, the system
    /// settles for ever longer times, polished after each. The work is bounded
    /// ([`EQUILIBRIUM_BUDGET`]); the error names the inputs, the scaled residual
    /// and the state whose rate is farthest from zero.
    pub fn equilibrium(&self, u: &Inputs) -> Result<Vec<f64>, ModelError> {
        self.equilibrium_with_work(u, &EQUILIBRIUM_BUDGET).0
    }

    /// As [`Valve::equilibrium`] within `budget`, with the work it took.
    pub fn equilibrium_with_work(
        &self,
        u: &Inputs,
        budget: &EquilibriumBudget,
    ) -> (Result<Vec<f64>, ModelError>, EquilibriumWork) {
        let mut work = EquilibriumWork::default();
        let guess = self.steady_state_guess(u);
        let newton = match self.newton(guess.clone(), u, budget, &mut work) {
            Ok(x) => return (Ok(x), work),
            Err(e) => e,
        };
        // Near a switching point (the brake port's closing edge at the threshold
        // current) Newton can stall on a corner of the smoothing, and the slowest mode
        // (the brake chamber leaking through an edge that is almost shut) takes minutes
        // to settle: let the system settle from the guess for ever longer times, polishing
        // after each, until Newton converges, the settling time is used up or the
        // integrator's step budget is.
        let mut x = guess;
        let mut last = newton.clone();
        let mut settling = String::new();
        let ramp = crate::simulation::InputRamp { model: self, inputs: *u, slopes: Inputs::ZERO, t0: 0.0, delay: None };
        let (mut t, mut h) = (0.0, 0.0);
        for t_end in SETTLE_TIMES {
            // One integrator per settling time, with what is left of the step budget,
            // going on at the step size the last one reached.
            let left = budget.settle_steps.saturating_sub(work.settle_steps);
            let mut solver = match self.settler(left, h) {
                Ok(s) => s,
                Err(e) => {
                    settling = format!("; settling: {e}");
                    break;
                }
            };
            let result = solver.advance(&ramp, &mut t, &mut x, t_end);
            let stats = solver.statistics();
            work.settle_steps += stats.accepted_steps + stats.rejected_steps;
            work.settled_for = t;
            h = solver.step_size();
            if let Err(e) = result {
                // The state it reached may still be near enough for Newton.
                settling = match e {
                    SolverError::TooManySteps { t } => format!("; settling stopped at t = {t:.3e} s of {t_end} s: the budget of {} integrator steps is used up", budget.settle_steps),
                    e => format!("; settling stopped: {e}"),
                };
            }
            match self.newton(x.clone(), u, budget, &mut work) {
                Ok(eq) => return (Ok(eq), work),
                Err(e) => last = e,
            }
            if settling.is_empty() && work.settle_steps >= budget.settle_steps {
                settling = format!(
                    "; settling reached t = {t:.3e} s, where the budget of {} integrator steps is used up",
                    budget.settle_steps
                );
            }
            if !settling.is_empty() || work.newton_iterations >= budget.newton_iterations {
                break;
            }
        }
        (Err(self.not_found(u, &newton, &last, &settling, &work)), work)
    }

    /// The error of a search that found no equilibrium: the inputs, how Newton from the
    /// analytic estimate ended (`first`), how settling ended (`settling`, empty if it ran its
    /// course), how the last Newton ended, and the work.
    fn not_found(
        &self,
        u: &Inputs,
        first: &NewtonFailure,
        last: &NewtonFailure,
        settling: &str,
        work: &EquilibriumWork,
    ) -> ModelError {
        let settling = if settling.is_empty() {
            format!(
                "; after settling for {:.3e} s, Newton {} (scaled residual {:.3e}, largest in der({}))",
                work.settled_for,
                last.message,
                last.residual,
                self.layout.name(last.worst)
            )
        } else {
            format!(
                "{settling}; then Newton {} (scaled residual {:.3e}, largest in der({}))",
                last.message,
                last.residual,
                self.layout.name(last.worst)
            )
        };
        let m = first;
        // Plain where that is short, else in exponent form.
        let num = |x: f64| if x == 0.0 || (1e-4..1e9).contains(&x.abs()) { format!("{x}") } else { format!("{x:e}") };
        let what = format!(
            "equilibrium not found at current = {} A, p_supply = {} Pa, F_load = {} N: Newton from the analytic estimate {} (scaled residual {:.3e}, largest in der({}))",
            num(u.current), num(u.p_supply), num(u.F_load), m.message, m.residual, self.layout.name(m.worst)
        );
        ModelError(format!("{what}{settling} [{work}]"))
    }

    /// The integrator that lets the system settle: rtol 1e-6 (Newton polishes what it
    /// reaches), the Jacobian's structure, at most `budget.settle_steps` step attempts.
    fn settler(&self, max_steps: u64, h_init: f64) -> Result<Radau5, String> {
        let mut options = Options::from_nominals(SETTLE_RTOL, &self.nominal());
        options.max_steps = max_steps.max(1);
        options.h_init = if h_init.is_finite() { h_init.max(0.0) } else { 0.0 };
        options.jacobian_pattern = Some(self.jacobian_pattern());
        Radau5::new(self.dim(), options).map_err(|e| e.to_string())
    }

    /// As [`Valve::equilibrium`], starting from `x`.
    pub fn equilibrium_from(&self, x: Vec<f64>, u: &Inputs) -> Result<Vec<f64>, ModelError> {
        let mut work = EquilibriumWork::default();
        self.newton(x, u, &EQUILIBRIUM_BUDGET, &mut work).map_err(|e| {
            ModelError(format!(
                "equilibrium: Newton {} (scaled residual {:.3e}, largest in der({}))",
                e.message,
                e.residual,
                self.layout.name(e.worst)
            ))
        })
    }

    /// Damped Newton from `x`, within what is left of `budget.newton_iterations`.
    fn newton(
        &self,
        mut x: Vec<f64>,
        u: &Inputs,
        budget: &EquilibriumBudget,
        work: &mut EquilibriumWork,
    ) -> Result<Vec<f64>, NewtonFailure> {
        let n = self.dim();
        let nominal = self.nominal();
        // The residual's structure: the rates' and, for the pressures, the compliance of
        // the node's own pressure (`steady_residual`).
        let mut pattern = self.jacobian_pattern();
        pattern.extend((0..n).map(|i| (i, i)));
        let groups = ColumnGroups::new(n, &pattern);
        let mut f = vec![0.0; n];
        let mut trial = vec![0.0; n];
        let mut ft = vec![0.0; n];
        // Residuals are rates (the pressures' in liquid units, `steady_residual`); scale each
        // by its state's nominal value.
        let merit = |f: &[f64]| f.iter().zip(&nominal).map(|(r, s)| (r / s).powi(2)).sum::<f64>().sqrt();
        let worst = |f: &[f64]| {
            let scaled =
                |i: usize| if (f[i] / nominal[i]).is_nan() { f64::INFINITY } else { (f[i] / nominal[i]).abs() };
            (0..f.len()).max_by(|&a, &b| scaled(a).total_cmp(&scaled(b))).unwrap_or(0)
        };
        let fail = |message: String, m: f64, f: &[f64]| Err(NewtonFailure { message, residual: m, worst: worst(f) });
        self.steady_residual(&x, u, &mut f);
        work.residual_evaluations += 1;
        let mut m = merit(&f);
        let mut iterations = 0;
        loop {
            if m < 1e-9 {
                return Ok(x);
            }
            if iterations == NEWTON_ITERATIONS || work.newton_iterations >= budget.newton_iterations {
                return if m < 1e-6 {
                    Ok(x)
                } else if iterations == NEWTON_ITERATIONS {
                    fail(format!("did not converge in {iterations} iterations"), m, &f)
                } else {
                    fail(
                        format!(
                            "stopped after {iterations} iterations: the budget of {} Newton iterations is used up",
                            budget.newton_iterations
                        ),
                        m,
                        &f,
                    )
                };
            }
            iterations += 1;
            work.newton_iterations += 1;
            // Finite differences, one residual per group of columns that share no row.
            let mut jac = DMatrix::<f64>::zeros(n, n);
            for g in 0..groups.len() {
                trial.copy_from_slice(&x);
                for j in groups.group(g) {
                    trial[j] += 1e-7 * x[j].abs().max(nominal[j]);
                }
                self.steady_residual(&trial, u, &mut ft);
                for j in groups.group(g) {
                    let h = trial[j] - x[j];
                    for i in groups.rows(j) {
                        jac[(i, j)] = (ft[i] - f[i]) / h;
                    }
                }
            }
            work.residual_evaluations += groups.len() as u64;
            let Some(step) = jac.lu().solve(&DVector::from_iterator(n, f.iter().map(|v| -v))) else {
                return fail(format!("stopped at a singular Jacobian after {iterations} iterations"), m, &f);
            };
            let mut lambda = 1.0;
            loop {
                for i in 0..n {
                    trial[i] = x[i] + lambda * step[i];
                }
                self.steady_residual(&trial, u, &mut ft);
                work.residual_evaluations += 1;
                let mt = merit(&ft);
                if mt.is_finite() && mt < m {
                    x.copy_from_slice(&trial);
                    f.copy_from_slice(&ft);
                    m = mt;
                    break;
                }
                lambda *= 0.5;
                if lambda < 1e-6 {
                    // Stalled at the rounding floor of the residual: accept a small one.
                    return if m < 1e-6 {
                        Ok(x)
                    } else {
                        fail(format!("stalled after {iterations} iterations"), m, &f)
                    };
                }
            }
        }
    }

    /// The rates `f(x, u)`, each pressure's (line nodes, relief control chamber) multiplied
    /// by `β·c(p)`: the rate it would have with the air-free liquid's compliance, i.e. the
    /// node's flow imbalance. Near the vapour pressure the compliance grows without bound and
    /// the rate vanishes with any imbalance; the imbalance does not, so a cavitated node is no
    /// false equilibrium.
    fn steady_residual(&self, x: &[f64], u: &Inputs, f: &mut [f64]) {
        self.derivatives(x, u, f);
        let l = &self.layout;
        let (oil, beta) = (&self.derived.oil, self.params.oil.beta);
        let nodes = (l.brake_p..=l.brake_p + l.nb).chain(l.return_p..=l.return_p + l.nr).chain([Layout::P_CONTROL]);
        for i in nodes {
            f[i] *= beta * oil.compliance(x[i]);
        }
    }
}
