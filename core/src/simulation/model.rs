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

/// A pure time delay between the importer and the model: the wave delay of a transmission
/// line whose far end is another model (Hopsan's TLM coupling). The model sees the
/// `inputs` as they were `time` ago, interpolated linearly in the samples the importer set
/// at the communication points; the importer sees the `outputs` `time` after the model
/// computed them. Over a communication step of at most `time` everything the model needs
/// was set before the step, so the exchange is exact whatever the importer holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delay {
    /// The delay [s], positive.
    pub time: f64,
    /// Positions of the delayed inputs in the model's inputs.
    pub inputs: &'static [usize],
    /// Positions of the delayed outputs in the model's outputs.
    pub outputs: &'static [usize],
    /// What delays them, for messages.
    pub what: &'static str,
    /// What the importer can do about a communication step longer than the delay.
    pub remedy: &'static str,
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
    /// Whether the model reads input `i` (position in its inputs) at all: a change of one it
    /// ignores is no change for the integrator.
    fn reads_input(&self, _i: usize) -> bool {
        true
    }
    /// The model's delay, if it has one (see [`Delay`]).
    fn delay(&self) -> Option<Delay> {
        None
    }
    /// The delayed inputs' values before the first sample, in the steady state `x` at the
    /// inputs `u` (what a transmission line carried in that steady state).
    fn steady_delayed_inputs(&self, _x: &[f64], u: &Self::Inputs) -> Self::Inputs {
        *u
    }
    /// Inputs beyond what the model is rated for, in words (the simulation goes on).
    fn input_warning(&self, _u: &Self::Inputs) -> Option<String> {
        None
    }
}
