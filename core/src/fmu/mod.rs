//! What both FMI standards share, written once: the model an instance drives ([`FmuModel`],
//! [`Failure`]), the generic FMU of an ODE model ([`OdeFmu`]) and the tables it needs of a
//! model ([`Exported`], [`variable`]), the interface ([`Interface`]), the importer's logger
//! ([`logger`]), the registry of FMU states handed out ([`handle`]) and the frame of the
//! serialized state ([`serialize`]). The folders `fmi2/` and `fmi3/` hold only each
//! standard's types, state machine, instance and C entry points.

pub mod exported;
pub mod ffi;
pub mod handle;
pub mod instance;
pub mod interface;
pub mod logger;
pub mod model;
mod ode_fmu;
pub mod serialize;
pub mod variable;

pub use exported::{Exported, ParameterTable, Tables};
pub use interface::Interface;
pub use model::{Failure, FmuModel};
pub use ode_fmu::OdeFmu;
