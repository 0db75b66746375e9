//! Radau IIA of order 5 with step-size control (after Hairer & Wanner's RADAU5).
//!
//! See the [module documentation](super) for the method; this file holds the
//! integrator ([`Radau5`]: its configuration, its memory, its public calls) and the loop
//! over steps. Its parts: `memory.rs` (the evolving memory, each field declared once, and
//! its bytes), `newton.rs` (Jacobian, factorization, the simplified Newton iteration as a
//! function returning a [`NewtonOutcome`](newton::NewtonOutcome), error estimate),
//! `step.rs` (first step size, one step attempt, accept and reject).

// NaN-aware tests such as `!(h > 0.0)` are intended (NaN must fail them), and
// the coefficients are written with all the digits of their source.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::excessive_precision, clippy::needless_range_loop)]

use nalgebra::Complex;

use super::error::SolverError;
use super::iteration::IterationMatrices;
use super::options::Options;
use super::sparse::ColumnGroups;
use super::statistics::Statistics;
use super::OdeSystem;
use crate::codec::{Codec, Put, Reader};
use memory::{AcceptedStep, Cached, Control, Linearization, Memory};
use newton::NewtonOutcome;

mod jump;
mod memory;
mod newton;
mod state;
mod step;

// ---------------------------------------------------------------------------
// Method coefficients (3-stage Radau IIA).
//
// Nodes c = ((4 - sqrt 6)/10, (4 + sqrt 6)/10, 1). The inverse Butcher matrix
// A^{-1} is transformed as TI A^{-1} T = [[GAMMA, 0, 0], [0, ALPHA, BETA],
// [0, -BETA, ALPHA]] (checked in the tests), so the 3n x 3n Newton system
// splits into one real system with (GAMMA/h I - J) and one complex system with
// ((ALPHA - i BETA)/h I - J).
// ---------------------------------------------------------------------------

const C1: f64 = 0.155_051_025_721_682_19;
const C2: f64 = 0.644_948_974_278_317_8;
const C1M1: f64 = C1 - 1.0;
const C2M1: f64 = C2 - 1.0;
const C1MC2: f64 = C1 - C2;

/// Real eigenvalue of A^{-1}: 3 + 3^(2/3) - 3^(1/3).
const GAMMA: f64 = 3.637_834_252_744_495_7;
/// Complex eigenvalue pair of A^{-1}: ALPHA -+ i BETA.
const ALPHA: f64 = 2.681_082_873_627_752;
const BETA: f64 = 3.050_430_199_247_410_6;

/// Error-estimate weights: err = (GAMMA/h I - J)^{-1} (f(x0) + sum_j E_j z_j / h).
const E1: f64 = -10.048_809_399_827_415;
const E2: f64 = 1.382_142_733_160_748_9;
const E3: f64 = -1.0 / 3.0;

/// Eigenvector basis of A^{-1} (columns) and its inverse.
const T: [[f64; 3]; 3] = [
    [0.094_438_762_488_975_24, -0.141_255_295_020_954_21, 0.030_029_194_105_147_42],
    [0.250_213_122_965_333_32, 0.204_129_352_293_799_94, -0.382_942_112_757_261_92],
    [1.0, 1.0, 0.0],
];
const TI: [[f64; 3]; 3] = [
    [4.178_718_591_551_904_3, 0.327_682_820_761_062_37, 0.523_376_445_499_449_5],
    [-4.178_718_591_551_904_3, -0.327_682_820_761_062_37, 0.476_623_554_500_550_44],
    [0.502_872_634_945_786_8, -2.571_926_949_855_605, 0.596_039_204_828_224_9],
];

// ---------------------------------------------------------------------------
// Control parameters (RADAU5 defaults).
// ---------------------------------------------------------------------------

/// Maximum Newton iterations per step attempt.
const NIT: u32 = 7;
/// Maximum Newton iterations of a fixed step (`Radau5::step_fixed`).
const FIXED_NIT: u32 = 50;
/// Safety factor of the step-size controller.
const SAFE: f64 = 0.9;
/// Bounds of h / h_new (so 0.2 <= h_new / h <= 8).
const FACL: f64 = 5.0;
const FACR: f64 = 0.125;
/// Keep the step size (and so the LU factors) if the controller asks for a
/// change by a factor within [QUOT1, QUOT2].
const QUOT1: f64 = 1.0;
const QUOT2: f64 = 1.2;
/// LU factors computed for step `h_lu` are reused for a step `h` with
/// |h / h_lu - 1| below this: such steps only differ by the rounding of
/// `t_end - t` at communication points, far below anything that would slow
/// the simplified Newton iteration.
const LU_H_RTOL: f64 = 1e-6;
/// Abandon a point after this many consecutive rejected attempts.
const MAX_CONSECUTIVE_REJECTIONS: u32 = 60;
const EPS: f64 = f64::EPSILON;
/// Largest dimension accepted by `Radau5::new` (dense storage: 32 dim^2 bytes,
/// 134 MB at the limit; far beyond where dense factorization is sensible).
pub const MAX_DIM: usize = 2048;

/// Why a step attempt was rejected (decides the error returned if the
/// rejections persist).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cause {
    ErrorTest,
    Newton,
    NonFinite,
}

impl Cause {
    fn to_error(self, t: f64, h: f64) -> SolverError {
        match self {
            Cause::ErrorTest => SolverError::StepSizeUnderflow { t, h },
            Cause::Newton => SolverError::NewtonDivergence { t },
            Cause::NonFinite => SolverError::NonFinite { t },
        }
    }
}

/// Result of one step attempt.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Attempt {
    Accepted,
    Rejected(Cause),
}

/// Scratch vectors of one step. Their content never carries over from one
/// step attempt to the next (every buffer is written before it is read), so
/// they are neither serialized nor compared.
#[derive(Clone, Debug)]
struct Workspace {
    /// Stage increments z_i = X_i - x0.
    z: [Vec<f64>; 3],
    /// Transformed increments w = (TI (x) I) z.
    w: [Vec<f64>; 3],
    /// Stage right-hand sides.
    f: [Vec<f64>; 3],
    dw_real: Vec<f64>,
    dw_cplx: Vec<Complex<f64>>,
    /// Stage argument / perturbed state / new state.
    tmp: Vec<f64>,
    /// Right-hand side at the new point.
    f_new: Vec<f64>,
    /// Newton and error-test weights atol_i + rtol |x0_i|.
    scale: Vec<f64>,
    /// sum_j E_j z_j / h.
    ez: Vec<f64>,
    /// Error estimate.
    err: Vec<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Workspace {
            z: [v(), v(), v()],
            w: [v(), v(), v()],
            f: [v(), v(), v()],
            dw_real: v(),
            dw_cplx: vec![Complex::new(0.0, 0.0); n],
            tmp: v(),
            f_new: v(),
            scale: v(),
            ez: v(),
            err: v(),
        }
    }
}

impl PartialEq for Workspace {
    /// Scratch space: always equal (its content does not influence results).
    fn eq(&self, _other: &Self) -> bool {
        true
    }
}

/// The Radau IIA (order 5) integrator and its complete memory.
///
/// Plain data: clone it, compare it, [`encode`](Self::encode) it; a clone (or a
/// decoded copy) continues bit-identically to the original. All storage is
/// allocated in [`new`](Self::new); [`advance`](Self::advance) does not allocate.
///
/// The integrator caches the last point it reached (`t`, `x`, `f(t, x)`). If
/// the caller hands in a different `t` or `x` (bitwise), the cache is refreshed
/// and the dense-output prediction dropped; the Jacobian and the step size are
/// kept. Call [`jump`](Self::jump) (or [`discontinuity`](Self::discontinuity), which
/// always restarts the step size) after the right-hand side jumps (an input set to a new
/// value), [`invalidate_rhs`](Self::invalidate_rhs)
/// when it changed smoothly at the same state (new input slopes), and
/// [`reset`](Self::reset) to start cold (step size, Jacobian and factors forgotten).
///
/// # Jacobian
///
/// [`OdeSystem::jacobian`] is used when it returns `true`. Otherwise the
/// Jacobian is formed by forward differences, one column per state, reusing the
/// stored `f(t, x)`. The increment of column `j` is
/// `delta_j = sqrt(eps) * max(|x_j|, atol_j / rtol)` (user tolerances): with the
/// FMI convention `atol_j = rtol * nominal_j`, `atol_j / rtol` is the state's
/// nominal magnitude, so a state passing through zero is still perturbed on its
/// natural scale (RADAU5's fixed floor of 1e-5 is unit-dependent). If both are
/// zero the scale is 1. The increment is rounded so that `x_j + delta_j` is
/// exact; a column whose forward difference is not finite is retried with a
/// backward difference. Each finite-difference Jacobian costs `dim` right-hand
/// sides.
#[derive(Clone, Debug, PartialEq)]
pub struct Radau5 {
    n: usize,
    options: Options,
    /// Internal tolerances (see `internal_tolerances`), derived from `options`.
    rtol_int: f64,
    atol_int: Vec<f64>,
    /// Newton stopping tolerance (relative to the weights).
    newton_tol: f64,

    /// Columns of a finite-difference Jacobian evaluated together (with a
    /// declared structure; derived from the options).
    groups: Option<ColumnGroups>,
    /// `true` at the column-major positions of the declared structure (empty without one).
    pattern_mask: Vec<bool>,

    /// Step-size control, point and linearization status (what `reset` restarts).
    ctl: Control,
    /// Cached point, dense output and counters (what `reset` keeps).
    mem: Memory,
    /// Jacobian df/dx, column-major (its status: `ctl.linearization`).
    jac: Vec<f64>,
    /// Factored iteration matrices.
    mats: IterationMatrices,
    ws: Workspace,
}

/// RADAU5's tolerance transformation: its error estimate is of order 3 while
/// the solution is of order 5, so the user's `rtol` is replaced by
/// `0.1 * rtol^(2/3)` (and `atol` scaled by the same factor), which makes the
/// achieved global error roughly proportional to the requested `rtol`.
fn internal_tolerances(options: &Options) -> (f64, Vec<f64>, f64) {
    let rtol = options.rtol.max(1e-14);
    let rtol_int = 0.1 * rtol.powf(2.0 / 3.0);
    let quot = rtol_int / rtol;
    let atol_int = options.atol.iter().map(|a| a * quot).collect();
    let newton_tol = (10.0 * EPS / rtol_int).max(0.03f64.min(rtol_int.sqrt()));
    (rtol_int, atol_int, newton_tol)
}

/// The step toward a communication point `remaining` away, for the proposal `h_prop`,
/// and whether it lands there.
fn landing_step(h_prop: f64, remaining: f64) -> (f64, bool) {
    if h_prop >= remaining {
        (remaining, true)
    } else if 2.0 * h_prop > remaining {
        // Two equal steps instead of a long one and a sliver; the
        // second one reuses the LU factors of the first.
        (0.5 * remaining, false)
    } else {
        (h_prop, false)
    }
}

/// `Err` unless `t_end` is a finite time not before `t`.
fn check_end(t: f64, t_end: f64) -> Result<(), SolverError> {
    if !t_end.is_finite() {
        return Err(SolverError::InvalidInput { what: "end time is not finite" });
    }
    if t_end < t {
        return Err(SolverError::InvalidInput { what: "end time before current time" });
    }
    Ok(())
}

/// Every entry finite. `x * 0` is 0 for a finite `x` and NaN for an infinite or NaN one,
/// so the sum is 0 exactly when all are finite: a branch-free pass in four lanes, which
/// the compiler vectorizes, instead of a test and a branch per entry.
fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 4];
    let chunks = v.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for (a, x) in acc.iter_mut().zip(c) {
            *a += x * 0.0;
        }
    }
    let tail: f64 = rest.iter().map(|x| x * 0.0).sum();
    acc.iter().sum::<f64>() + tail == 0.0
}

/// Root-mean-square of v_i / s_i.
fn rms(v: &[f64], s: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let sum: f64 = v.iter().zip(s).map(|(a, b)| (a / b) * (a / b)).sum();
    (sum / v.len() as f64).sqrt()
}

impl Radau5 {
    /// Create an integrator for `dim` states, allocating all its storage.
    ///
    /// Fails with [`SolverError::InvalidInput`] if the options do not fit or
    /// `dim` exceeds [`MAX_DIM`].
    pub fn new(dim: usize, options: Options) -> Result<Self, SolverError> {
        options.validate(dim)?;
        if dim > MAX_DIM {
            return Err(SolverError::InvalidInput { what: "dimension above MAX_DIM" });
        }
        let n = dim;
        let nn = n * n;
        let (rtol_int, atol_int, newton_tol) = internal_tolerances(&options);
        let h = options.h_init;
        let pattern = options.jacobian_pattern.as_deref();
        let groups = pattern.map(|p| ColumnGroups::new(n, p));
        let mut pattern_mask = Vec::new();
        if let Some(p) = pattern {
            pattern_mask = vec![false; nn];
            for &(i, j) in p {
                pattern_mask[i + j * n] = true;
            }
        }
        let mats = IterationMatrices::new(n, pattern).map_err(|what| SolverError::InvalidInput { what })?;
        Ok(Radau5 {
            n,
            options,
            rtol_int,
            atol_int,
            newton_tol,
            groups,
            pattern_mask,
            ctl: Control::start(h),
            mem: Memory::new(n),
            jac: vec![0.0; nn],
            mats,
            ws: Workspace::new(n),
        })
    }

    /// Number of states.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The options the integrator was built with (or [`retune`](Self::retune)d to).
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// New tolerances and limits between steps (a tuned `rtol`): the next step's error
    /// test uses them; step-size memory, Jacobian and factors stay. The dimension and the
    /// Jacobian's declared structure must be those the integrator was built with.
    pub fn retune(&mut self, options: Options) -> Result<(), SolverError> {
        options.validate(self.n)?;
        if options.jacobian_pattern != self.options.jacobian_pattern {
            return Err(SolverError::InvalidInput { what: "the Jacobian's structure cannot change" });
        }
        let (rtol_int, atol_int, newton_tol) = internal_tolerances(&options);
        self.rtol_int = rtol_int;
        self.atol_int = atol_int;
        self.newton_tol = newton_tol;
        self.options = options;
        Ok(())
    }

    /// Cumulative work counters.
    pub fn statistics(&self) -> Statistics {
        self.mem.stats
    }

    /// Step size the next step will try (0 before the first step after a reset,
    /// when it is still to be chosen).
    pub fn step_size(&self) -> f64 {
        self.ctl.h
    }

    /// Cold restart: forget the step-size history, the Jacobian, the LU factors,
    /// the cached right-hand side and the dense-output prediction. The next
    /// [`advance`](Self::advance) evaluates a fresh Jacobian and chooses a
    /// first step as at the start: for an integration that starts again (from
    /// an initial state); after an input jump [`discontinuity`](Self::discontinuity)
    /// is enough. Statistics are kept.
    pub fn reset(&mut self) {
        self.ctl = Control::start(self.options.h_init);
    }

    /// The right-hand side jumped at the current point (an input was set to a
    /// new value), the state did not: drop the cached `f(t, x)` and the
    /// step-size controller's error history, and propose at most the step
    /// that was the first accepted after the previous jump. The Jacobian, the
    /// LU factors and the dense output (a starting guess for Newton) are kept:
    /// a Newton failure re-evaluates the Jacobian, the error test cuts the
    /// step back if the jump needs it. Much cheaper than
    /// [`reset`](Self::reset) for the small jumps of a sampled input.
    pub fn discontinuity(&mut self) {
        self.invalidate_rhs();
        self.restart_step_size();
    }

    /// The step-size control of [`discontinuity`](Self::discontinuity): the error
    /// history dropped, at most the first step accepted after the previous jump.
    fn restart_step_size(&mut self) {
        self.ctl.after_jump = false;
        self.ctl.predictor = None;
        // Sampled inputs jump alike at every communication point: start with
        // the step that was the first accepted after the previous jump.
        if self.ctl.h_after_discontinuity > 0.0 {
            self.ctl.h = self.ctl.h.min(self.ctl.h_after_discontinuity);
        }
        self.ctl.after_discontinuity = true;
    }

    /// Declare the Jacobian stale: it is re-evaluated (and the iteration
    /// matrices refactorized) before the next step. Step-size history is kept.
    pub fn invalidate_jacobian(&mut self) {
        self.ctl.linearization = Linearization::Stale;
    }

    /// Declare the cached right-hand side `f(t, x)` stale (for instance after
    /// an input changed smoothly at a communication point); it is re-evaluated
    /// at the start of the next call. Jacobian and step size are kept.
    pub fn invalidate_rhs(&mut self) {
        if self.ctl.point == Cached::StateAndRhs {
            self.ctl.point = Cached::State;
        }
    }

    fn check_args<S: OdeSystem + ?Sized>(&self, sys: &S, t: f64, x: &[f64]) -> Result<(), SolverError> {
        if sys.dim() != self.n {
            return Err(SolverError::InvalidInput { what: "system dimension differs from the solver's" });
        }
        self.check_state(t, x)
    }

    /// `Err` unless `x` is a finite state of the solver's dimension at a finite `t`.
    fn check_state(&self, t: f64, x: &[f64]) -> Result<(), SolverError> {
        if x.len() != self.n {
            return Err(SolverError::InvalidInput { what: "state length differs from the solver's dimension" });
        }
        if !t.is_finite() {
            return Err(SolverError::InvalidInput { what: "time is not finite" });
        }
        if !all_finite(x) {
            return Err(SolverError::NonFinite { t });
        }
        Ok(())
    }

    /// Make the cached point equal to `(t, x)` and make sure `f(t, x)` is known.
    fn sync_point<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64, x: &[f64]) -> Result<(), SolverError> {
        let same = self.ctl.point != Cached::Nothing
            && t.to_bits() == self.mem.t.to_bits()
            && x.iter().zip(&self.mem.x).all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            self.mem.x.copy_from_slice(x);
            self.moved_to(t);
        }
        self.ensure_rhs(sys, t)
    }

    /// The state at the point is new (set, or rewound), at time `t`: what belonged to the
    /// old one is stale or old.
    fn moved_to(&mut self, t: f64) {
        self.mem.t = t;
        self.ctl.point = Cached::State;
        self.ctl.linearization = self.ctl.linearization.aged();
        self.ctl.dense_output = None;
    }

    /// `f(t, x)` at the point, evaluated unless it is known.
    fn ensure_rhs<S: OdeSystem + ?Sized>(&mut self, sys: &S, t: f64) -> Result<(), SolverError> {
        if self.ctl.point != Cached::StateAndRhs {
            sys.rhs(t, &self.mem.x, &mut self.mem.f);
            self.mem.stats.rhs_evaluations += 1;
            if !all_finite(&self.mem.f) {
                return Err(SolverError::NonFinite { t });
            }
            self.ctl.point = Cached::StateAndRhs;
        }
        Ok(())
    }

    /// Integrate from `*t` to exactly `t_end`, overwriting `*t` and `x`.
    ///
    /// The last step is shortened to land on `t_end` (`*t == t_end` on
    /// success); a following call continues with the step-size proposal, the
    /// Jacobian and the LU factors of this one. On error `*t` and `x` hold the
    /// last accepted step. `t_end == *t` is a no-op; `t_end < *t` is
    /// [`SolverError::InvalidInput`].
    pub fn advance<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
    ) -> Result<(), SolverError> {
        self.integrate(sys, t, x, t_end, true)
    }

    /// Integrate from `*t` until `*t >= t_end` with steps of the size the
    /// error control chooses, the last one usually passing `t_end`; the
    /// solution at `t_end` (or anywhere in the last step) is then available
    /// from [`interpolate`](Self::interpolate). For communication points at
    /// which nothing happens, this saves the shortened steps of
    /// [`advance`](Self::advance). On error `*t` and `x` hold the last
    /// accepted step; `t_end <= *t` is a no-op.
    ///
    /// ```
    /// use fmu_core::solver::{OdeSystem, Options, Radau5};
    /// struct Decay;
    /// impl OdeSystem for Decay {
    ///     fn dim(&self) -> usize { 1 }
    ///     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) { dx[0] = -x[0]; }
    /// }
    /// let mut solver = Radau5::new(1, Options::new(1, 1e-8, 1e-12)).unwrap();
    /// let (mut t, mut x) = (0.0, [1.0]);
    /// solver.advance_past(&Decay, &mut t, &mut x, 0.5).unwrap();
    /// assert!(t >= 0.5);
    /// let mut at = [0.0];
    /// assert!(solver.interpolate(0.5, &mut at));
    /// assert!((at[0] - (-0.5f64).exp()).abs() < 1e-7);
    /// ```
    pub fn advance_past<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
    ) -> Result<(), SolverError> {
        if t_end.is_finite() && t_end <= *t {
            return Ok(());
        }
        self.integrate(sys, t, x, t_end, false)
    }

    /// Start of the last accepted step (the interval `interpolate` covers is
    /// from here to the current point), if there is one.
    pub fn last_step_start(&self) -> Option<f64> {
        self.last_step().map(|h| self.mem.t - h)
    }

    /// Size of the last accepted step, if its dense output belongs to the current point.
    fn last_step(&self) -> Option<f64> {
        self.ctl.dense_output.filter(|&h| h > 0.0)
    }

    fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: &mut f64,
        x: &mut [f64],
        t_end: f64,
        land: bool,
    ) -> Result<(), SolverError> {
        self.check_args(sys, *t, x)?;
        check_end(*t, t_end)?;
        if t_end == *t {
            return Ok(());
        }
        if self.n == 0 {
            *t = t_end;
            return Ok(());
        }
        self.sync_point(sys, *t, x)?;
        let result = self.steps_to(sys, t_end, land, f64::INFINITY);
        // The last accepted step (the point as it was, if none was).
        x.copy_from_slice(&self.mem.x);
        *t = if result.is_ok() && land { t_end } else { self.mem.t };
        result
    }

    /// Steps from the point to `t_end`: landing on it, or past it but not beyond `limit`.
    fn steps_to<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t_end: f64,
        land: bool,
        limit: f64,
    ) -> Result<(), SolverError> {
        let mut attempts: u64 = 0;
        let mut consecutive: u32 = 0;
        while self.mem.t < t_end {
            if attempts >= self.options.max_steps {
                return Err(SolverError::TooManySteps { t: self.mem.t });
            }
            attempts += 1;
            let remaining = t_end - self.mem.t;
            if self.ctl.h <= 0.0 || !self.ctl.h.is_finite() {
                self.ctl.h = self.initial_step(sys, remaining);
            }
            let h_prop = self.ctl.h.min(self.options.h_max).max(self.smallest_step(remaining));
            let (h, landing, target) = if land {
                let (h, landing) = landing_step(h_prop, remaining);
                (h, landing, t_end)
            } else if self.mem.t + h_prop > limit {
                (limit - self.mem.t, true, limit)
            } else {
                (h_prop, false, limit)
            };
            let t_new = if landing { target } else { self.mem.t + h };
            if let Attempt::Rejected(cause) = self.attempt(sys, h, t_new, h_prop, landing)? {
                consecutive += 1;
                let floor = self.smallest_step(remaining);
                if !(self.ctl.h >= floor && self.ctl.h > 0.0) || consecutive > MAX_CONSECUTIVE_REJECTIONS {
                    return Err(cause.to_error(self.mem.t, self.ctl.h));
                }
            } else {
                consecutive = 0;
            }
        }
        Ok(())
    }

    /// Smallest meaningful step with `remaining` to go: a few units in the last place
    /// of t (and h_min, unless the end itself is closer).
    fn smallest_step(&self, remaining: f64) -> f64 {
        (4.0 * EPS * self.mem.t.abs()).max(self.options.h_min.min(0.5 * remaining))
    }

    /// Take one step of exactly `h` without error control (for convergence
    /// studies and fixed-step co-simulation). The simplified Newton iteration
    /// is run to convergence, with a fresh Jacobian if the current one fails;
    /// if it still fails the step is not taken.
    pub fn step_fixed<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &S,
        t: &mut f64,
        x: &mut [f64],
        h: f64,
    ) -> Result<(), SolverError> {
        self.check_args(sys, *t, x)?;
        if !(h.is_finite() && h > 0.0 && (*t + h).is_finite() && *t + h > *t) {
            return Err(SolverError::InvalidInput { what: "fixed step must be finite, positive and representable" });
        }
        if self.n == 0 {
            *t += h;
            return Ok(());
        }
        self.sync_point(sys, *t, x)?;
        let t_new = self.mem.t + h;
        loop {
            if self.ctl.linearization == Linearization::Stale {
                self.compute_jacobian(sys)?;
            }
            if !self.lu_fits(h) && !self.factorize(h) {
                return Err(SolverError::NewtonDivergence { t: self.mem.t });
            }
            match self.newton(sys, h, true) {
                NewtonOutcome::Converged { .. } => {
                    if !self.new_point(sys, t_new) {
                        return Err(SolverError::NonFinite { t: self.mem.t });
                    }
                    self.commit(h, t_new);
                    x.copy_from_slice(&self.mem.x);
                    *t = self.mem.t;
                    return Ok(());
                }
                _ if !matches!(self.ctl.linearization, Linearization::Fresh(_)) => {
                    self.ctl.linearization = Linearization::Stale;
                }
                NewtonOutcome::NonFinite => return Err(SolverError::NonFinite { t: self.mem.t }),
                _ => return Err(SolverError::NewtonDivergence { t: self.mem.t }),
            }
        }
    }

    /// Evaluate the last step's collocation polynomial (dense output) at `t`,
    /// which must lie in `[t_last - h_last, t_last]`. Returns `false` (and leaves
    /// `out` alone) if there is no such step or `t` is outside it.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) -> bool {
        let Some(h_old) = self.last_step() else {
            return false;
        };
        if out.len() != self.n {
            return false;
        }
        let s = (t - self.mem.t) / h_old;
        if !(-1.0 - 1e-12..=1e-12).contains(&s) {
            return false;
        }
        let n = self.n;
        for i in 0..n {
            let (a1, a2, a3) = (self.mem.cont[i], self.mem.cont[n + i], self.mem.cont[2 * n + i]);
            out[i] = self.mem.x[i] + s * (a1 + (s - C2M1) * (a2 + (s - C1M1) * a3));
        }
        true
    }
}

#[cfg(test)]
mod tests;
