//! What a model offers the simulation (after the Reference-FMUs' `model.h`: the equations
//! and what an integrator needs to know about them). Nothing here knows FMI: the FMI layer
//! maps value references onto these types through its own table.

use std::fmt::Debug;

/// A fixed-length vector of named signals (the generated `Inputs` and `Outputs`), accessed
/// by position in declaration order.
pub trait Signals: Copy + PartialEq + Debug + Send + Sync + 'static {
    /// Number of signals.
    const LEN: usize;
    /// All zero (no slope).
    const ZERO: Self;
    /// Signal `i` (`i < LEN`).
    fn at(&self, i: usize) -> f64;
    /// Signal `i`, writable (`i < LEN`).
    fn at_mut(&mut self, i: usize) -> &mut f64;
}

/// A parameter set that is within its declared bounds but not physically consistent, or
/// an operating point without a steady state.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelError(pub String);

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

/// What the integrator is told about the model's accuracy needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverSettings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Step attempts allowed within one call.
    pub max_steps: u64,
    /// Land on every communication point, even where nothing changes there.
    pub land_on_communication_points: bool,
}

/// A system of ordinary differential equations `x' = f(x, u)`, `y = g(x, u)` with its
/// parameters: what [`Simulation`](super::Simulation) integrates and the FMI layer exports.
///
/// The value is the assembled model (parameters and what is derived from them), immutable
/// during a simulation: other parameters make a new one with [`Model::new`].
pub trait Model: Clone + Debug + PartialEq + Send + Sync + 'static {
    /// Its parameters.
    type Params: Clone + Debug + Default + PartialEq + Send + Sync + 'static;
    /// Its inputs `u`.
    type Inputs: Signals + Default;
    /// Its outputs `y`.
    type Outputs: Signals;

    /// Assembles the model, checking the parameters (bounds and physical consistency).
    fn new(params: Self::Params) -> Result<Self, ModelError>;
    /// The parameters it was assembled from.
    fn params(&self) -> &Self::Params;
    /// The model with other (tunable) parameters, for a simulation that goes on from its
    /// state: `Err` where they would change the state vector or the equations' structure,
    /// or are not consistent.
    fn retune(&self, params: Self::Params) -> Result<Self, ModelError>;
    /// Number of states.
    fn dim(&self) -> usize;
    /// `dx = f(x, u)`.
    fn derivatives(&self, x: &[f64], u: &Self::Inputs, dx: &mut [f64]);
    /// `y = g(x, u)`.
    fn outputs(&self, x: &[f64], u: &Self::Inputs) -> Self::Outputs;
    /// Nominal magnitude of each state (absolute tolerances, finite-difference steps).
    fn nominal(&self) -> Vec<f64>;
    /// Positions `(row, column)` where the Jacobian `df/dx` may be nonzero.
    fn jacobian_pattern(&self) -> Vec<(usize, usize)>;
    /// The steady state at constant inputs `u`.
    fn equilibrium(&self, u: &Self::Inputs) -> Result<Vec<f64>, ModelError>;
    /// Tolerance and work limit for the integrator.
    fn solver_settings(&self) -> SolverSettings;
    /// Inputs beyond what the model is rated for, in words (the simulation goes on).
    fn input_warning(&self, _u: &Self::Inputs) -> Option<String> {
        None
    }
}
