//! What a [`Model`] declares to be exported by [`OdeFmu`](super::OdeFmu): the tables of its
//! interface, which `build.rs` generates from the model description. This is the seam
//! between an FMI-agnostic model and the FMI layer (rust-fmi's split of a generated model
//! trait and a user model, Reference-FMUs' `model.h`).

use super::variable::{BaseType, VariableInfo};
use crate::simulation::Model;

/// Parameters by value reference (the generated `Parameters` has these as methods).
pub trait ParameterTable {
    /// Real parameter.
    fn real(&self, vr: u32) -> Option<f64>;
    /// Sets a Real parameter; `Err` for an unknown value reference.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String>;
    /// Integer or Enumeration parameter.
    fn integer(&self, vr: u32) -> Option<i32>;
    /// Sets an Integer or Enumeration parameter; `Err` for an unknown value reference or
    /// a value that is no item of the enumeration.
    fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String>;
    /// Boolean parameter.
    fn boolean(&self, vr: u32) -> Option<bool>;
    /// Sets a Boolean parameter; `Err` for an unknown value reference.
    fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String>;
}

/// The tables of a model's interface, all generated from its model-description source
/// (the generator's `variables.rs` implements this for its `Tables`).
pub trait Tables: 'static {
    /// The model description's `modelIdentifier`.
    const MODEL_IDENTIFIER: &'static str;
    /// The model description's `guid`.
    const GUID: &'static str;
    /// DefaultExperiment's start time [s].
    const DEFAULT_START_TIME: f64;
    /// Value references of the inputs, in the order of [`Model::Inputs`].
    const INPUTS: &'static [u32];
    /// Value references of the outputs, in the order of [`Model::Outputs`].
    const OUTPUTS: &'static [u32];
    /// The Real parameter that fmi2SetupExperiment's tolerance sets; `None`: not used.
    const TOLERANCE: Option<u32>;
    /// The Integer parameter that limits the integrator's steps within one call.
    const MAX_STEPS: Option<u32>;
    /// Number of continuous states the interface declares (the largest configuration;
    /// a model may use fewer, see [`Exported::state_position`]).
    const STATES: usize;
    /// The FMI 3.0 value reference of the independent variable `time`.
    const TIME_VR: u32;
    /// The FMI 3.0 arrays: (FMI 2.0 value reference of the first element, number of
    /// elements), as [`Fmi3Model::ARRAYS`](crate::fmi3::Fmi3Model::ARRAYS).
    const FMI3_ARRAYS: &'static [(u32, usize)];

    /// Every variable, in `ModelVariables` order.
    fn variables() -> &'static [VariableInfo];
    /// The variable with this base type and value reference.
    fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo>;
    /// Nominal value of continuous state `k < STATES` of the interface.
    fn state_nominal(k: usize) -> f64;
    /// `k` of the state with value reference `vr`.
    fn state_index(vr: u32) -> Option<usize>;
    /// `k` of the state whose derivative has value reference `vr`.
    fn derivative_index(vr: u32) -> Option<usize>;
}

/// A model with the interface an FMU exports: its generated [`Tables`], and where each
/// interface state lives in its state vector. The constants and functions forward to the
/// tables.
pub trait Exported: Model<Params: ParameterTable> {
    /// The generated tables of its interface.
    type Tables: Tables;

    /// [`Tables::MODEL_IDENTIFIER`].
    const MODEL_IDENTIFIER: &'static str = <Self::Tables as Tables>::MODEL_IDENTIFIER;
    /// [`Tables::GUID`].
    const GUID: &'static str = <Self::Tables as Tables>::GUID;
    /// [`Tables::DEFAULT_START_TIME`].
    const DEFAULT_START_TIME: f64 = <Self::Tables as Tables>::DEFAULT_START_TIME;
    /// [`Tables::INPUTS`].
    const INPUTS: &'static [u32] = <Self::Tables as Tables>::INPUTS;
    /// [`Tables::OUTPUTS`].
    const OUTPUTS: &'static [u32] = <Self::Tables as Tables>::OUTPUTS;
    /// [`Tables::TOLERANCE`].
    const TOLERANCE: Option<u32> = <Self::Tables as Tables>::TOLERANCE;
    /// [`Tables::MAX_STEPS`].
    const MAX_STEPS: Option<u32> = <Self::Tables as Tables>::MAX_STEPS;
    /// [`Tables::STATES`].
    const STATES: usize = <Self::Tables as Tables>::STATES;
    /// [`Tables::TIME_VR`].
    const TIME_VR: u32 = <Self::Tables as Tables>::TIME_VR;
    /// [`Tables::FMI3_ARRAYS`].
    const FMI3_ARRAYS: &'static [(u32, usize)] = <Self::Tables as Tables>::FMI3_ARRAYS;

    /// [`Tables::variables`].
    fn variables() -> &'static [VariableInfo] {
        Self::Tables::variables()
    }
    /// [`Tables::variable`].
    fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo> {
        Self::Tables::variable(base, vr)
    }
    /// [`Tables::state_nominal`].
    fn state_nominal(k: usize) -> f64 {
        Self::Tables::state_nominal(k)
    }
    /// [`Tables::state_index`].
    fn state_index(vr: u32) -> Option<usize> {
        Self::Tables::state_index(vr)
    }
    /// [`Tables::derivative_index`].
    fn derivative_index(vr: u32) -> Option<usize> {
        Self::Tables::derivative_index(vr)
    }
    /// Position of interface state `k` in this model's state vector; `None` for a state
    /// this configuration does not use (value 0, derivative 0, decoupled).
    fn state_position(&self, k: usize) -> Option<usize>;
}
