//! Fixed-step explicit integrators against Radau5 on the valve (`src/bin/explicit_bench.rs`):
//! the problems, Radau5's references and runs, the integrators, the spectra that predict
//! their stability limits, the searches for the measured limits and the steps of equal
//! accuracy, the RK4 check and the table.

pub mod accuracy;
pub mod bisection;
pub mod comparison;
pub mod integrators;
pub mod problem;
pub mod radau;
pub mod rk4_check;
pub mod spectrum;
pub mod table;
