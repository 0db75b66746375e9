//! An aircraft main-gear brake and its wheel as a model on the valve's core (FMU
//! `MainGearBrake`): the brake housing with its pistons, return springs, wear adjusters and
//! running clearance, the heat-sink stack, the housing and hose oil volume with the valve's
//! oil law, the wheel and its Burckhardt tyre, and the aircraft's share of mass and drag.
//! Coupled to the valve through its rig piston (`coupling = rig`) or its hydraulic brake
//! port (`coupling = port`, `p = c − Zc·q`). Equations: validation/COSIMULATION.md, "The
//! compiled brake and wheel".
//!
//! - [`model`]: the brake, one component per module, `impl Model for Brake`;
//! - [`interface`]: the tables generated from `modelDescription/MainGearBrake.xml`;
//! - [`fmu`]: what the core's generic FMI 2.0 and 3.0 layers need to know of the brake, and
//!   the shared library's symbols (co-simulation and Model Exchange).

pub mod fmu;
pub mod interface;
pub mod model;
