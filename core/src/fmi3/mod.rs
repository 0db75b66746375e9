//! The generic FMI 3.0 layer, Co-Simulation and Model Exchange, beside the FMI 2.0 one
//! ([`crate::fmi`]) and over the same model ([`FmuModel`]): the C ABI ([`ffi`]), the state
//! machine ([`state_machine`]), the instance ([`instance`]) and the variables as FMI 3.0
//! addresses them ([`variables`]: FMI 3.0 types, state arrays). Logging, the serialized
//! state's frame and the model are shared with the FMI 2.0 layer.
//! [`export_fmi3!`](crate::export_fmi3) turns a model into the shared library's fmi3
//! symbols, which one library may export beside the fmi2 ones.

mod export;
pub mod ffi;
pub mod instance;
pub mod state_machine;
pub mod variables;

pub use instance::Instance;

use crate::fmi::{Exported, FmuModel, OdeFmu};

/// What FMI 3.0 needs to know of a model beyond what FMI 2.0 does: how its variables are
/// numbered in the FMI 3.0 model description.
pub trait Fmi3Model: FmuModel {
    /// The value reference of the independent variable `time`.
    const TIME_VR: u32;
    /// The arrays: (FMI 2.0 value reference of the first element, number of elements); the
    /// FMI 3.0 array has the value reference of its first element, and its values are those
    /// of the FMI 2.0 variables from it on.
    const ARRAYS: &'static [(u32, usize)];
}

/// The FMU of an ODE model numbers its FMI 3.0 variables as its interface declares.
impl<M: Exported> Fmi3Model for OdeFmu<M> {
    const TIME_VR: u32 = M::TIME_VR;
    const ARRAYS: &'static [(u32, usize)] = M::FMI3_ARRAYS;
}
