//! The FMI 2.0 layer, co-simulation and Model Exchange: the C ABI ([`ffi`]), the state
//! machines ([`state_machine`]) and the instance ([`instance`]), over the version-neutral
//! model, logger, handles and serialized frame of [`crate::fmu`]. It knows variables and
//! states, not hydraulics; [`export_fmi2!`](crate::export_fmi2) turns a model into the
//! shared library's symbols.

mod export;
pub mod ffi;
pub mod instance;
pub mod state_machine;

pub use instance::Instance;
