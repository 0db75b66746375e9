//! Work-precision comparison of the crate's [`Radau5`] with the `diffsol`
//! crate's stiff integrators, on any [`OdeSystem`].
//!
//! A [`Case`] is a system, an initial state, an end time, a reference
//! solution and per-state nominal magnitudes. [`run`] integrates it with one
//! [`Method`] at one `rtol` (with `atol_i = rtol * nominal_i`, the FMI
//! convention), through `points` equally spaced communication points, and
//! reports wall time, work counters and the achieved error
//! `max_i |x_i - ref_i| / max(|ref_i|, nominal_i)` (the Test Set's "mixed"
//! error) at `t_end`, or the largest one over all communication points when
//! the case has a reference trajectory. Both integrators get the system's analytic Jacobian when it has one
//! and finite differences otherwise (diffsol through Jacobian-vector products
//! formed from the same dense Jacobian).
//!
//! The modules [`fmu`] and [`explicit`] hold the parts of the `fmu_bench` (the packaged
//! FMU through its C ABI) and `explicit_bench` (fixed-step explicit integrators against
//! Radau5) binaries.

pub mod explicit;
pub mod fmu;

use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

use brake_pressure_servo_valve::solver::{OdeSystem, Options, Radau5};
use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod, OdeSolverStopReason, Vector};

/// One benchmark problem.
pub struct Case {
    /// Short name for the table.
    pub name: String,
    /// The equations.
    pub system: Box<dyn OdeSystem>,
    /// State at `t = 0`.
    pub x0: Vec<f64>,
    /// End time.
    pub t_end: f64,
    /// Solution at `t_end`.
    pub reference: Vec<f64>,
    /// Where the reference comes from.
    pub reference_source: String,
    /// Reference at every communication point (`output_times`), if known.
    pub reference_trajectory: Option<Vec<Vec<f64>>>,
    /// Typical magnitude of each state (absolute tolerance and error scale).
    pub nominal: Vec<f64>,
    /// Number of equally spaced communication points (1: one call to `t_end`).
    pub points: usize,
}

impl Case {
    /// A case whose reference is computed here with [`Radau5`] at `rtol_ref`
    /// (for models without a published reference, such as the valve).
    pub fn with_radau5_reference(
        name: &str,
        system: Box<dyn OdeSystem>,
        x0: Vec<f64>,
        t_end: f64,
        nominal: Vec<f64>,
        points: usize,
        rtol_ref: f64,
    ) -> Result<Self, String> {
        let mut case = Case {
            name: name.to_string(),
            system,
            x0,
            t_end,
            reference: Vec::new(),
            reference_source: format!("Radau5 at rtol = {rtol_ref:e}, not independent; error over all points"),
            reference_trajectory: None,
            nominal,
            points,
        };
        let (xs, _) = run_radau5_once(&case, rtol_ref)?;
        case.reference = xs.last().cloned().unwrap_or_default();
        case.reference_trajectory = Some(xs);
        Ok(case)
    }

    /// Communication points `t_end * k / points`, `k = 1..=points`.
    pub fn output_times(&self) -> impl Iterator<Item = f64> + '_ {
        let p = self.points.max(1);
        (1..=p).map(move |k| if k == p { self.t_end } else { self.t_end * k as f64 / p as f64 })
    }

    /// Mixed error of `x` against the reference `r`.
    fn mixed_error(&self, x: &[f64], r: &[f64]) -> f64 {
        x.iter().zip(r).zip(&self.nominal).map(|((a, r), n)| (a - r).abs() / r.abs().max(n.abs())).fold(0.0, f64::max)
    }

    /// Error of the states at the communication points: over all of them with
    /// a reference trajectory, else at `t_end`.
    pub fn error(&self, states: &[Vec<f64>]) -> f64 {
        match &self.reference_trajectory {
            Some(refs) => states.iter().zip(refs).map(|(x, r)| self.mixed_error(x, r)).fold(0.0, f64::max),
            None => states.last().map_or(f64::INFINITY, |x| self.mixed_error(x, &self.reference)),
        }
    }

    fn atol(&self, rtol: f64) -> Vec<f64> {
        self.nominal.iter().map(|n| rtol * n.abs()).collect()
    }
}

/// Integrators under comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// This crate's Radau IIA, order 5.
    Radau5,
    /// diffsol's variable-order BDF (NDF, ode15s-like), dense nalgebra LU.
    DiffsolBdf,
    /// diffsol's ESDIRK34 (order 3), dense nalgebra LU.
    DiffsolEsdirk34,
    /// diffsol's TR-BDF2 (order 2), dense nalgebra LU.
    DiffsolTrBdf2,
}

impl Method {
    /// Name for the table.
    pub fn name(self) -> &'static str {
        match self {
            Method::Radau5 => "Radau5 (this crate)",
            Method::DiffsolBdf => "diffsol BDF",
            Method::DiffsolEsdirk34 => "diffsol ESDIRK34",
            Method::DiffsolTrBdf2 => "diffsol TR-BDF2",
        }
    }
}

/// Measured figures of one integration.
#[derive(Clone, Debug)]
pub struct Run {
    /// Integrator.
    pub method: Method,
    /// Requested relative tolerance.
    pub rtol: f64,
    /// Wall time of one integration (mean over repetitions), seconds.
    pub seconds: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error test and convergence failures).
    pub rejected: u64,
    /// Right-hand-side evaluations (including finite-difference Jacobians).
    pub rhs: u64,
    /// Jacobian evaluations.
    pub jacobians: u64,
    /// LU factorizations (Radau5: a real plus a complex one count as one).
    pub lu: u64,
    /// Newton iterations.
    pub newton: u64,
    /// Mixed error at `t_end` against the reference.
    pub error: f64,
}

/// Counters shared by one integration's closures.
#[derive(Default)]
struct Work {
    steps: u64,
    rejected: u64,
    rhs: u64,
    jacobians: u64,
    lu: u64,
    newton: u64,
}

/// States at the communication points and the work counters.
type Outcome = (Vec<Vec<f64>>, Work);

fn run_radau5_once(case: &Case, rtol: f64) -> Result<Outcome, String> {
    let n = case.x0.len();
    let mut solver = Radau5::new(n, Options::with_atol(rtol, case.atol(rtol))).map_err(|e| e.to_string())?;
    let (mut t, mut x) = (0.0, case.x0.clone());
    let mut states = Vec::with_capacity(case.points.max(1));
    for t_out in case.output_times() {
        solver.advance(&*case.system, &mut t, &mut x, t_out).map_err(|e| e.to_string())?;
        states.push(x.clone());
    }
    let s = solver.statistics();
    let work = Work {
        steps: s.accepted_steps,
        rejected: s.rejected_steps,
        rhs: s.rhs_evaluations,
        jacobians: s.jacobian_evaluations,
        lu: s.lu_factorizations,
        newton: s.newton_iterations,
    };
    Ok((states, work))
}

/// The dense Jacobian at the last point diffsol asked about; diffsol builds
/// its matrix column by column from Jacobian-vector products at one point.
struct JacobianCache {
    /// Increment scale per state (the case's nominal magnitudes).
    typical: Vec<f64>,
    t: f64,
    x: Vec<f64>,
    jac: Vec<f64>,
    f0: Vec<f64>,
    f1: Vec<f64>,
    xp: Vec<f64>,
    valid: bool,
}

impl JacobianCache {
    fn new(typical: &[f64]) -> Self {
        let n = typical.len();
        JacobianCache {
            typical: typical.iter().map(|v| if *v > 0.0 { *v } else { 1.0 }).collect(),
            t: 0.0,
            x: vec![0.0; n],
            jac: vec![0.0; n * n],
            f0: vec![0.0; n],
            f1: vec![0.0; n],
            xp: vec![0.0; n],
            valid: false,
        }
    }

    /// Make `jac` the Jacobian at `(t, x)`; returns the number of right-hand
    /// sides spent (0 if cached or analytic), or `None` if it was cached.
    fn update(&mut self, sys: &dyn OdeSystem, t: f64, x: &[f64]) -> Option<u64> {
        if self.valid
            && self.t.to_bits() == t.to_bits()
            && self.x.iter().zip(x).all(|(a, b)| a.to_bits() == b.to_bits())
        {
            return None;
        }
        let n = x.len();
        self.t = t;
        self.x.copy_from_slice(x);
        self.valid = true;
        self.jac.iter_mut().for_each(|v| *v = 0.0);
        if sys.jacobian(t, x, &mut self.jac) {
            return Some(0);
        }
        // Forward differences with Radau5's increment sqrt(eps) max(|x_j|, nominal_j).
        sys.rhs(t, x, &mut self.f0);
        self.xp.copy_from_slice(x);
        for (j, &xj) in x.iter().enumerate() {
            let d = f64::EPSILON.sqrt() * xj.abs().max(self.typical[j]);
            self.xp[j] = xj + d;
            let d = self.xp[j] - xj;
            sys.rhs(t, &self.xp, &mut self.f1);
            for ((c, f1), f0) in self.jac[j * n..(j + 1) * n].iter_mut().zip(&self.f1).zip(&self.f0) {
                *c = (f1 - f0) / d;
            }
            self.xp[j] = xj;
        }
        Some(n as u64 + 1)
    }
}

fn drive<'a, Eqn, S>(solver: &mut S, case: &Case) -> Result<Vec<Vec<f64>>, String>
where
    Eqn: OdeEquations<T = f64> + 'a,
    S: OdeSolverMethod<'a, Eqn>,
{
    let mut states = Vec::with_capacity(case.points.max(1));
    for t_out in case.output_times() {
        solver.set_stop_time(t_out).map_err(|e| e.to_string())?;
        loop {
            match solver.step().map_err(|e| e.to_string())? {
                OdeSolverStopReason::TstopReached => break,
                OdeSolverStopReason::InternalTimestep => {}
                OdeSolverStopReason::RootFound(..) => return Err("unexpected root".into()),
            }
        }
        states.push(solver.state().y.clone_as_vec());
    }
    Ok(states)
}

fn run_diffsol_once(case: &Case, rtol: f64, method: Method) -> Result<Outcome, String> {
    let n = case.x0.len();
    let sys: &dyn OdeSystem = &*case.system;
    let rhs_calls = Cell::new(0u64);
    let jac_evals = Cell::new(0u64);
    let cache = RefCell::new(JacobianCache::new(&case.nominal));
    let x0 = case.x0.clone();
    let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol(case.atol(rtol))
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| {
                rhs_calls.set(rhs_calls.get() + 1);
                sys.rhs(t, x, y);
            },
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                let mut c = cache.borrow_mut();
                if let Some(spent) = c.update(sys, t, x) {
                    jac_evals.set(jac_evals.get() + 1);
                    rhs_calls.set(rhs_calls.get() + spent);
                }
                for (i, yi) in y.iter_mut().enumerate() {
                    *yi = (0..n).map(|j| c.jac[i + j * n] * v[j]).sum();
                }
            },
        )
        .init(move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&x0), n)
        .build()
        .map_err(|e| e.to_string())?;
    // The default budget is 5000 steps in all; Radau5 gets 100 000 per call.
    problem.ode_options.max_number_timesteps = 10_000_000;
    let (x, stats) = match method {
        Method::DiffsolBdf => {
            let mut s = problem.bdf::<NalgebraLU<f64>>().map_err(|e| e.to_string())?;
            (drive(&mut s, case)?, s.get_statistics().clone())
        }
        Method::DiffsolEsdirk34 => {
            let mut s = problem.esdirk34::<NalgebraLU<f64>>().map_err(|e| e.to_string())?;
            (drive(&mut s, case)?, s.get_statistics().clone())
        }
        Method::DiffsolTrBdf2 => {
            let mut s = problem.tr_bdf2::<NalgebraLU<f64>>().map_err(|e| e.to_string())?;
            (drive(&mut s, case)?, s.get_statistics().clone())
        }
        Method::Radau5 => return Err("not a diffsol method".into()),
    };
    let work = Work {
        steps: stats.number_of_steps as u64,
        rejected: (stats.number_of_error_test_failures + stats.number_of_nonlinear_solver_fails) as u64,
        rhs: rhs_calls.get(),
        jacobians: jac_evals.get(),
        lu: stats.number_of_linear_solver_setups as u64,
        newton: stats.number_of_nonlinear_solver_iterations as u64,
    };
    Ok((x, work))
}

fn run_once(case: &Case, rtol: f64, method: Method) -> Result<Outcome, String> {
    match method {
        Method::Radau5 => run_radau5_once(case, rtol),
        _ => run_diffsol_once(case, rtol, method),
    }
}

/// Integrate `case` with `method` at `rtol`: one untimed run for the counters
/// and the error, then repetitions for at least `min_time` (and at least 3).
pub fn run(case: &Case, rtol: f64, method: Method, min_time: Duration) -> Result<Run, String> {
    let (x, work) = run_once(case, rtol, method)?;
    let start = Instant::now();
    let mut reps = 0u32;
    while reps < 3 || start.elapsed() < min_time {
        std::hint::black_box(run_once(case, rtol, method)?);
        reps += 1;
    }
    let seconds = start.elapsed().as_secs_f64() / f64::from(reps);
    Ok(Run {
        method,
        rtol,
        seconds,
        steps: work.steps,
        rejected: work.rejected,
        rhs: work.rhs,
        jacobians: work.jacobians,
        lu: work.lu,
        newton: work.newton,
        error: case.error(&x),
    })
}

/// Markdown table of runs of one case.
pub fn markdown_table(case: &Case, runs: &[Result<Run, (Method, f64, String)>]) -> String {
    let mut s = format!(
        "### {} (t_end = {:e}, {} communication point{}; reference: {})\n\n",
        case.name,
        case.t_end,
        case.points,
        if case.points == 1 { "" } else { "s" },
        case.reference_source
    );
    s.push_str("| solver | rtol | error | wall [ms] | steps | rejected | rhs evals | Jacobians | LU | Newton its |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in runs {
        match r {
            Ok(r) => s.push_str(&format!(
                "| {} | {:.0e} | {:.1e} | {:.3} | {} | {} | {} | {} | {} | {} |\n",
                r.method.name(),
                r.rtol,
                r.error,
                r.seconds * 1e3,
                r.steps,
                r.rejected,
                r.rhs,
                r.jacobians,
                r.lu,
                r.newton
            )),
            Err((m, rtol, e)) => {
                s.push_str(&format!("| {} | {:.0e} | failed: {} | | | | | | | |\n", m.name(), rtol, e))
            }
        }
    }
    s
}

/// Markdown table of the cheapest run of each method that reaches each
/// target error (equal-accuracy comparison).
pub fn equal_accuracy_table(
    case: &Case,
    runs: &[Result<Run, (Method, f64, String)>],
    methods: &[Method],
    targets: &[f64],
) -> String {
    let mut s = format!(
        "#### {}: cheapest run reaching the target error (wall ms / rhs evals / LU)\n\n| target error |",
        case.name
    );
    for m in methods {
        s.push_str(&format!(" {} |", m.name()));
    }
    s.push_str("\n|---:|");
    for _ in methods {
        s.push_str("---:|");
    }
    s.push('\n');
    for &target in targets {
        s.push_str(&format!("| {target:.0e} |"));
        for &m in methods {
            let best = runs
                .iter()
                .filter_map(|r| r.as_ref().ok())
                .filter(|r| r.method == m && r.error <= target)
                .min_by(|a, b| a.seconds.total_cmp(&b.seconds));
            match best {
                Some(r) => s.push_str(&format!(" {:.3} / {} / {} |", r.seconds * 1e3, r.rhs, r.lu)),
                None => s.push_str(" not reached |"),
            }
        }
        s.push('\n');
    }
    s
}

/// The paper's 40 mA ramp of the FMU benchmarks (up over 1.5 s, held 1.5 s, down over
/// 1.5 s): current [A] and its slope [A/s] at `t` (the slope of the piece `t` starts).
pub fn ramp(t: f64) -> (f64, f64) {
    let r = 0.04 / 1.5;
    if t < 1.5 - 1e-12 {
        (r * t, r)
    } else if t < 3.0 - 1e-12 {
        (0.04, 0.0)
    } else if t < 4.5 - 1e-12 {
        (0.04 - r * (t - 3.0), -r)
    } else {
        (0.0, 0.0)
    }
}
