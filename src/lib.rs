//! Reference model of a two-stage jet-pipe brake pressure servo valve (TSBPSV)
//! and its test rig, after Zhang et al., *Design and Verification of Two-Stage
//! Brake Pressure Servo Valve for Aircraft Brake System*, Processes 2021, 9, 979,
//! exported as an FMI 2.0 and an FMI 3.0 FMU (co-simulation and Model Exchange) from one
//! shared library.
//!
//! The valve crate holds the physics and the valve's interface; everything generic comes
//! from the core crate (`core/`, [`fmu_core`]), re-exported here under the same names:
//! - [`model`]: the valve, rig and return line, one component per module (no FMI in it);
//! - [`interface`]: the tables generated from `modelDescription/BrakePressureServoValve.xml`;
//! - [`fmu`]: what the generic FMI layers need to know of the valve, and its symbols;
//! - from the core: [`solver`] (the stiff error-controlled integrator), [`simulation`] (a
//!   model, its state, its inputs and the integrator's memory), [`fmi`] and [`fmi3`] (the
//!   generic FMI 2.0 and 3.0 layers), [`codec`] (the serialized state's byte codec).
//!
//! ```
//! use brake_pressure_servo_valve::interface::{Inputs, Parameters};
//! use brake_pressure_servo_valve::model::Valve;
//! use brake_pressure_servo_valve::simulation::Simulation;
//!
//! let mut sim = Simulation::<Valve>::new(Parameters::default()).unwrap();
//! sim.initialize(0.0, Inputs::default()).unwrap();          // at rest, 0 mA
//! sim.set_inputs(Inputs { current: 0.04, ..Inputs::default() }, Inputs::ZERO);
//! sim.advance(0.5).unwrap();                                 // 40 mA step
//! let p = sim.outputs().p_brake;
//! assert!(p > 8e6 && p < 11e6, "brake pressure {p} Pa");
//! ```

pub mod fmu;
pub mod interface;
pub mod model;

// The generic layers (`core/`), under the names the valve's users and tests know.
pub use fmu_core::{codec, export_fmi2, export_fmi3, fmi, fmi3, simulation, solver};
