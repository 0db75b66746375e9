//! The model-agnostic core of the project's FMUs. It knows ODE models, integrators and the
//! FMI standards, and nothing of valves or brakes: a model crate implements
//! [`simulation::Model`] and [`fmu::Exported`] (tables generated from its model-description
//! source by the workspace's generator) and exports itself with
//! [`export_fmi2!`](crate::export_fmi2) and [`export_fmi3!`](crate::export_fmi3).
//!
//! Layers, from the bottom up:
//! - [`solver`]: the stiff error-controlled integrator (Radau IIA order 5);
//! - [`simulation`]: a model, its state, its inputs (and delays) and the integrator's memory;
//! - [`fmu`]: what both FMI standards share, written once: the model an instance drives, the
//!   generic FMU of an ODE model, the instance's core, the logger, the registry of FMU
//!   states, the frame of the serialized state;
//! - [`fmi2`] and [`fmi3`]: each standard's types, state machine, instance and C entry points;
//! - [`codec`]: the byte codec of the serialized state, shared by the solver and the FMI layer.

pub mod codec;
pub mod fmi2;
pub mod fmi3;
pub mod fmu;
pub mod simulation;
pub mod solver;
