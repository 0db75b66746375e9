//! Reference model of a two-stage jet-pipe brake pressure servo valve (TSBPSV)
//! and its test rig, after Zhang et al., *Design and Verification of Two-Stage
//! Brake Pressure Servo Valve for Aircraft Brake System*, Processes 2021, 9, 979,
//! exported as an FMI 2.0 and an FMI 3.0 FMU (co-simulation and Model Exchange) from one
//! shared library.
//!
//! Layers, from the bottom up:
//! - [`solver`]: the stiff error-controlled integrator (no physics in it);
//! - [`model`]: the valve, rig and return line, one component per module (no FMI in it);
//! - [`simulation`]: a model, its state, its inputs and the integrator's memory;
//! - [`fmi`]: the generic FMI 2.0 layer (C ABI, state machine, logging, serialization);
//! - [`fmi3`]: the generic FMI 3.0 layer beside it, over the same model;
//! - [`fmu`]: the glue that presents a [`simulation::Simulation`] to the FMI layer;
//! - [`codec`]: the byte codec of the serialized state, shared by the solver and the FMI layer.

pub mod codec;
pub mod fmi;
pub mod fmi3;
pub mod fmu;
pub mod interface;
pub mod model;
pub mod simulation;
pub mod solver;
