//! `## Initialization`: the wall time of the slowest initializations the fuzzer found
//! (`tests/initialization_bound.rs` holds them, with their seeds, to the equilibrium
//! search's work budget, which is counted in Newton iterations and integrator steps and so
//! the same on every machine); here the time that budget costs, the best of three runs of
//! `Simulation::initialize` (the path of fmi2ExitInitializationMode), against the 0.5 s an
//! importer is meant to wait at most.

use std::time::{Duration, Instant};

use brake_pressure_servo_valve::interface::{Inputs, Parameters, VARIABLES};
use brake_pressure_servo_valve::model::{Valve, EQUILIBRIUM_BUDGET};
use brake_pressure_servo_valve::simulation::Simulation;

/// The slowest cases of `tests/initialization_bound.rs` (equilibrium found or not).
const CASES: &[&str] = &[
    "F_load=1e30",
    "F_load=1e30 brake_line.segments=16 return_line.segments=16",
    "F_load=-1e30 valve=2 brake_line.segments=16 return_line.segments=16",
    "current=-5.9840630886270264e-2 p_supply=2.7670116110564327e26 F_load=1.15e-321 valve=2 oil.polytropic_index=1.25",
    "current=-1.377247194618618e-3 valve=2 jet_pipe.kq=9.694164138681465e0 brake_line.segments=16 return_line.segments=16",
    "current=-7.206066828072934e-3 p_supply=0 valve=2 return_line.segments=3 brake_line.segments=3",
];

/// Parameters and inputs from `name=value` pairs as the fuzzer reports them.
fn setup(settings: &str) -> (Parameters, Inputs) {
    let (mut p, mut u) = (Parameters::default(), Inputs::default());
    for kv in settings.split_whitespace() {
        let (name, value) = kv.split_once('=').expect("name=value");
        let x: f64 = value.parse().expect("a number");
        let v = VARIABLES.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"));
        match u.get_mut(v.vr).filter(|_| matches!(name, "current" | "p_supply" | "F_load")) {
            Some(slot) => *slot = x,
            None => {
                if p.set_real(v.vr, x).is_err() {
                    p.set_integer(v.vr, x as i32).unwrap_or_else(|e| panic!("{name}: {e}"));
                }
            }
        }
    }
    (p, u)
}

pub fn initialization_section() {
    let b = EQUILIBRIUM_BUDGET;
    println!("## Initialization: the slowest cases the fuzzer found\n");
    println!(
        "Best of three `Simulation::initialize` (fmi2ExitInitializationMode's path) within the work budget of {} \
         Newton iterations and {} settling steps (`tests/initialization_bound.rs`); an importer should not wait more \
         than about 0.5 s.\n",
        b.newton_iterations, b.settle_steps
    );
    println!("| case | outcome | Newton iterations | settling steps | wall time |\n|---|---|---:|---:|---:|");
    let mut slowest = Duration::ZERO;
    for settings in CASES {
        let (p, u) = setup(settings);
        let (result, work) = Valve::new(p.clone()).expect("valid parameters").equilibrium_with_work(&u, &b);
        let mut best = Duration::MAX;
        for _ in 0..3 {
            let mut sim = Simulation::<Valve>::new(p.clone()).expect("valid parameters");
            let started = Instant::now();
            let _ = sim.initialize(0.0, u);
            best = best.min(started.elapsed());
        }
        slowest = slowest.max(best);
        let outcome = if result.is_ok() { "equilibrium" } else { "error" };
        println!(
            "| `{settings}` | {outcome} | {} | {} | {:.1} ms |",
            work.newton_iterations,
            work.settle_steps,
            best.as_secs_f64() * 1e3
        );
    }
    println!("\nThe slowest: {:.1} ms (0.5 s is the bound).\n", slowest.as_secs_f64() * 1e3);
}
