//! The model-agnostic core of the project's FMUs. It knows ODE models, integrators and the
//! FMI standards, and nothing of valves or brakes: a model crate implements
//! [`simulation::Model`] and [`fmi::Exported`] (tables generated from its model-description
//! source by the workspace's generator) and exports itself with
//! [`export_fmi2!`](crate::export_fmi2) and [`export_fmi3!`](crate::export_fmi3).
//!
//! Layers, from the bottom up:
//! - [`solver`]: the stiff error-controlled integrator (Radau IIA order 5);
//! - [`simulation`]: a model, its state, its inputs (and delays) and the integrator's memory;
//! - [`fmi`]: the generic FMI 2.0 layer (C ABI, state machine, logging, serialization), and
//!   what both standards share (the FMU of an ODE model, handles, the logger, the frame of
//!   the serialized state);
//! - [`fmi3`]: the generic FMI 3.0 layer beside it, over the same model;
//! - [`codec`]: the byte codec of the serialized state, shared by the solver and the FMI layer.

pub mod codec;
pub mod fmi;
pub mod fmi3;
pub mod simulation;
pub mod solver;
