//! Stiff, error-controlled ODE integration.
//!
//! [`OdeSystem`] describes the equations; the integrator's plain-data memory (state,
//! step size, dense output, Jacobian, LU factors, statistics) can be copied and
//! serialized (fmi2GetFMUstate, fmi2SerializeFMUstate). The state lives in one place:
//! either the integrator holds it ([`Radau5::set_state`], [`Radau5::integrate_to`],
//! [`Radau5::state`], as `Simulation` uses it), or a caller that keeps `t` and `x` itself
//! hands them to [`Radau5::advance`], which integrates from them and writes them back.
//!
//! # The method
//!
//! [`Radau5`] is the three-stage Radau IIA collocation method (order 5, stage
//! order 3, L-stable, stiffly accurate), implemented after Hairer & Wanner's
//! RADAU5 (*Solving Ordinary Differential Equations II*, Section IV.8):
//!
//! - **Stages.** One step of size `h` from `x0` solves for the stage increments
//!   `z_i = X_i - x0` the `3n` collocation equations
//!   `z = h (A ⊗ I) F(z)`, `F_i = f(t0 + c_i h, x0 + z_i)`, and sets
//!   `x1 = x0 + z_3` (stiffly accurate: the last node is `c_3 = 1`).
//! - **Simplified Newton.** The iteration matrix uses one Jacobian `J` for all
//!   stages. Transforming with the eigenvectors of `A^{-1}` (one real eigenvalue
//!   `γ`, one complex pair `α ± iβ`) splits the `3n x 3n` system into one real
//!   `n x n` system with `γ/h I - J` and one complex `n x n` system with
//!   `(α - iβ)/h I - J`: one real and one complex LU factorization per step
//!   size, each iteration costing three right-hand sides and two back
//!   substitutions. The iteration stops when the predicted remaining error is
//!   below a fraction of the tolerance, and is abandoned (step reduced) when its
//!   contraction factor shows it would not converge within 7 iterations.
//! - **Jacobian and LU reuse.** The Jacobian is kept from step to step as long
//!   as Newton contracts fast (factor `<= theta_jac`, 0.03 by default), and
//!   the LU factors as long as the step size does not change: the controller
//!   leaves `h` alone when it would only grow it by less than 20 %. A Newton
//!   failure with an old Jacobian first re-evaluates the Jacobian.
//! - **Starting values.** The collocation polynomial of the previous step
//!   (dense output, degree 3) is extrapolated to the new nodes.
//! - **Error estimate.** An embedded third-order formula, filtered by
//!   `(I - h γ0 J)^{-1}` (`γ0 = 1/γ`) so that it stays bounded for stiff
//!   components: `err = (γ/h I - J)^{-1} (f(x0) + Σ e_i z_i / h)`, re-filtered
//!   once more after a rejection. As in RADAU5, the user tolerance `rtol` is
//!   mapped to `0.1 rtol^(2/3)` internally, which makes the achieved global
//!   error roughly proportional to `rtol`.
//! - **Step size.** `h_new = h · fac · err^(-1/4)` with a safety factor that
//!   drops with the number of Newton iterations, combined with Gustafsson's
//!   predictive controller (the smaller of both), limited to `[h/5, 8h]`.
//! - **Communication points.** [`Radau5::advance`] ends exactly on `t_end`:
//!   the step that would pass it is shortened to land on it (and a step that
//!   would leave a sliver is split into two equal ones). The next call goes
//!   on with the same step-size proposal, Jacobian and LU factors.
//!   [`Radau5::advance_past`] instead steps on at its own size past `t_end`,
//!   and [`Radau5::interpolate`] gives the solution there from the last
//!   step's collocation polynomial (for points at which nothing happens).
//! - **Discontinuities.** [`Radau5::discontinuity`] after the right-hand side
//!   jumps (an input set to a new value) drops only what the jump invalidates;
//!   [`Radau5::reset`] is the cold restart.
//! - **Robustness.** Non-finite right-hand sides, singular iteration matrices
//!   and Newton failures reject the step and retry with a smaller one; only
//!   persistent failure is reported, as a [`SolverError`], with `t` and `x`
//!   left at the last accepted step.
//!
//! - **Structure.** A system that declares the structure of its Jacobian
//!   ([`Options::jacobian_pattern`]) gets grouped finite differences (one
//!   right-hand side per group of columns that share no row, instead of one
//!   per state) and sparse iteration matrices ([`sparse`]): fill-reducing
//!   order, static diagonal pivots, the whole elimination precomputed as slot
//!   triples. A factorisation whose factors grow (a pivot that partial
//!   pivoting would swap away) falls back to dense LU ([`lu`]) and is counted
//!   in [`Statistics::dense_fallbacks`].
//!
//! The Jacobian comes from [`OdeSystem::jacobian`] when the system provides
//! one, else from forward differences (see [`Radau5`] for the increment).
//! Nothing is allocated after [`Radau5::new`].
//!
//! # Example
//!
//! Exponential decay `x' = -k x`:
//!
//! ```
//! use fmu_core::solver::{OdeSystem, Options, Radau5};
//!
//! struct Decay { k: f64 }
//! impl OdeSystem for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) { dx[0] = -self.k * x[0]; }
//! }
//!
//! let sys = Decay { k: 1e3 };                        // stiff for long steps
//! let mut solver = Radau5::new(1, Options::new(1, 1e-8, 1e-12)).unwrap();
//! let (mut t, mut x) = (0.0, [1.0]);
//! for k in 1..=10 {
//!     let t_end = 1e-3 * k as f64;                   // communication points
//!     solver.advance(&sys, &mut t, &mut x, t_end).unwrap();
//!     assert_eq!(t, t_end);                          // lands exactly
//! }
//! let exact = (-1e3f64 * 1e-2).exp();
//! assert!((x[0] - exact).abs() < 1e-8 * exact + 1e-12);
//! println!("{:?}", solver.statistics());
//! ```

mod error;
mod iteration;
pub mod lu;
mod options;
mod radau5;
mod scalar;
pub mod sparse;
mod statistics;
// The classic stiff test problems, for the solver's tests, tests/solver_alloc.rs and the
// benchmark; not part of the FMU (the `test-problems` feature, which the tests enable).
#[cfg(any(test, feature = "test-problems"))]
pub mod test_problems;

#[cfg(test)]
mod tests;

pub use error::SolverError;
pub use options::Options;
pub use radau5::{Radau5, MAX_DIM};
pub use statistics::Statistics;

/// A first-order system `x' = f(t, x)`.
pub trait OdeSystem {
    /// Number of states.
    fn dim(&self) -> usize;
    /// Right-hand side `dx = f(t, x)`.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]);
    /// Analytic Jacobian `df/dx` written column-major into `jac` (`dim * dim`).
    /// Return `false` (the default) to let the integrator use finite differences.
    fn jacobian(&self, _t: f64, _x: &[f64], _jac: &mut [f64]) -> bool {
        false
    }
}
