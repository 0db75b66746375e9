//! How fast would the valve's benchmark problems be with a fixed-step explicit integrator
//! (forward Euler, classical RK4), at the largest step that is stable and as accurate as
//! the crate's Radau5 at rtol 1e-6?
//!
//! Problems (as in `fmu_bench`): the 40 mA step at t = 0 from the equilibrium at 0 mA over
//! 3 s (15 MPa supply, no load) with communication steps of 1 ms, 0.1 ms and one of 3 s,
//! and the 40 mA ramp over 4.5 s with 1 ms communication steps, the current extrapolated
//! linearly within each communication step. A fixed step h is fitted to the communication
//! step H as H / ceil(H / h).
//!
//! Error of a run: max over the 1 ms points of |p_brake − p_brake_ref| in Pa, the reference
//! being `Simulation` at rtol 1e-10 (for the single 3 s call: the final value only).
//!
//! `explicit_bench [--quick]` prints a Markdown section on stdout, progress on stderr.
//! With `--quick` the step sizes are searched on the first 0.3 s of the 1 ms step and the
//! ramp and only those windows are run (about 5 s instead of about 1 min).
//! `explicit_bench --spectrum` prints, on stderr, the eigenvalues of the Jacobian at the
//! sampled states with their Euler and RK4 step limits and dominant states, and no table.

//!
//! The parts are the modules of `bpsv_bench::explicit`.

use std::time::Instant;

use bpsv_bench::explicit::comparison::{Comparison, Progress, STEP, TOL};
use bpsv_bench::explicit::problem::Problem;
use bpsv_bench::explicit::table::{Procedure, Report};
use brake_pressure_servo_valve::interface::{Inputs, Parameters};
use brake_pressure_servo_valve::model::Valve;

fn main() {
    let progress = Progress { started: Instant::now() };
    let quick = std::env::args().any(|a| a == "--quick");
    let spectrum = std::env::args().any(|a| a == "--spectrum");
    let valve = Valve::new(Parameters::default()).expect("valve");
    let x0 = valve.equilibrium(&Inputs::default()).expect("equilibrium at 0 mA");
    let problems: Vec<Problem> = if quick {
        vec![STEP, Problem::Ramp]
    } else {
        vec![STEP, Problem::Step(30000), Problem::Step(1), Problem::Ramp]
    };
    let comparison = Comparison::new(&valve, &x0, quick, &progress, &problems);
    let mut report = Report::default();
    for p in [STEP, Problem::Ramp] {
        comparison.problem(p, spectrum, &mut report);
    }
    progress.log("done".into());
    if spectrum {
        return;
    }
    let how = Procedure {
        samples: comparison.samples_of(STEP).len(),
        tol: TOL,
        quick,
        run_time: progress.started.elapsed().as_secs_f64(),
    };
    report.print(&how);
}
