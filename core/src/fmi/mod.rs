//! The generic FMI 2.0 layer, co-simulation and Model Exchange: the C ABI ([`ffi`]), the
//! state machines ([`state_machine`]), logging ([`logger`]), the serialized FMU state
//! ([`serialize`]), the instance ([`instance`]) and the generic FMU of an ODE model
//! ([`OdeFmu`]). It knows variables and states, not hydraulics: a model declares its
//! interface through [`Exported`] (tables generated from the model description), and
//! [`export_fmi2!`](crate::export_fmi2) turns it into the shared library's symbols.

mod export;
pub mod exported;
pub mod ffi;
pub mod handle;
pub mod instance;
pub mod logger;
pub mod model;
mod ode_fmu;
pub mod serialize;
pub mod state_machine;
pub mod variable;

pub use exported::Exported;
pub use instance::Instance;
pub use model::{Failure, FmuModel};
pub use ode_fmu::OdeFmu;
