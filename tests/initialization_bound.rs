//! Initialization in bounded time: the slowest fmi2ExitInitializationMode calls the fuzzer
//! found (`BPSV_FUZZ_SEED=987654321 BPSV_FUZZ_CALLS=3000000`, its slowest-call report; before
//! the bound they took 0.4-1.4 s, up to 1.74 s on a busier machine) finish within the
//! equilibrium search's work budget, and either start in equilibrium or fail with an error
//! naming the inputs, what did not converge and the residual.
//!
//! The budget is counted in work (Newton iterations, integrator steps), not in time, so the
//! outcome is the same on every machine; the wall times are printed (`-- --nocapture`) and
//! not asserted: what they cost in time is a benchmark (`cargo xtask bench`, the section
//! "Initialization" of validation/BENCHMARKS.md, against 0.5 s).

mod common;
#[macro_use]
mod harness;

use std::time::{Duration, Instant};

use brake_pressure_servo_valve::interface::{Inputs, Parameters, VARIABLES};
use brake_pressure_servo_valve::model::{Valve, EQUILIBRIUM_BUDGET};
use brake_pressure_servo_valve::simulation::Simulation;
use harness::*;

/// Parameters and inputs from `name=value` pairs as the fuzzer reports them.
fn setup(settings: &str) -> (Parameters, Inputs) {
    let mut p = Parameters::default();
    let mut u = Inputs::default();
    for kv in settings.split_whitespace() {
        let (name, value) = kv.split_once('=').unwrap();
        let x: f64 = value.parse().unwrap();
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

/// The slowest initializations of the fuzzer's report (seed and call number), with 16-segment
/// variants (the largest state vector), and whether an equilibrium is found.
const CASES: &[(&str, &str, bool)] = &[
    // F_load = ±1e30 N: the piston would have to sink 1e21 m into its stroke-end stop; the
    // residual (7.6e30) swamps the finite differences of Newton's Jacobian, which is singular.
    ("987655834 #1786383", "F_load=1e30", false),
    ("987655834 #1786719", "current=2.3458722214351677e-2 F_load=1e30 valve=2 return_line.segments=3 brake_line.segments=3", false),
    ("987654385 #65293", "current=-5.9380276347225966e-2 F_load=-1e30 prototype.Bc=3.4499448304467505e3", false),
    ("987656491 #2552575", "current=4.8667458225841814e-2 F_load=-1e30", false),
    ("16 segments", "F_load=1e30 brake_line.segments=16 return_line.segments=16", false),
    ("16 segments", "F_load=-1e30 valve=2 brake_line.segments=16 return_line.segments=16", false),
    // A supply pressure far beyond its bounds, from a damaged serialized state sealed again.
    ("987656319 #2353435", "current=-5.9840630886270264e-2 p_supply=2.7670116110564327e26 F_load=1.15e-321 valve=2 oil.polytropic_index=1.25", false),
    ("987654935 #720792", "current=5.7151974209435935e-2 p_supply=4.22212465065984e21 actuator.Kg=1.0000000000004768e6 relief_valve.dp_tr=2.0000000000000382e4", false),
    // Equilibria that are unstable (eigenvalues with positive real part up to 7e4 1/s): the
    // valve does not settle, Newton polishes a point of the oscillation.
    ("987656060 #2051448", "current=-1.377247194618618e-3 valve=2 jet_pipe.kq=9.694164138681465e0", true),
    ("16 segments", "current=-1.377247194618618e-3 valve=2 jet_pipe.kq=9.694164138681465e0 brake_line.segments=16 return_line.segments=16", true),
    ("987656745 #2855021", "actuator.Cb=7.279088582232928e-10 current=3.16020424037501e-2 spool.A2=1.2349742873061873e-5 valve=2", true),
    ("987655173 #1012080", "current=1.7917780199995167e-3 oil.rho=5.509905016879203e2 return_line.segments=2 brake_line.segments=2", true),
    // (Almost) without supply: the estimate puts the return side at the supply pressure (the
    // relief valve shut), from where Newton converges; before, at the relief valve's set
    // pressure, it did not, and the valve settled for the whole budget.
    ("987655593 #1496326", "current=-7.206066828072934e-3 p_supply=0 valve=2 return_line.segments=3 brake_line.segments=3", true),
    ("987656094 #2088214", "current=1.6187900236678238e-2 p_supply=8.344026969402005e-302 valve=2 relief_valve.D=6.000186264514923e-3", true),
    ("987655048 #857388", "current=4.235096384956588e-3 p_supply=1 valve=2 return_line.segments=1 brake_line.segments=1", true),
];

#[test]
fn the_slowest_initializations_found_by_the_fuzzer_stay_within_the_work_budget() {
    let b = EQUILIBRIUM_BUDGET;
    println!("equilibrium budget: {} Newton iterations, {} settling steps", b.newton_iterations, b.settle_steps);
    for &(source, settings, found) in CASES {
        let (p, u) = setup(settings);
        let valve = Valve::new(p.clone()).unwrap();
        let (result, work) = valve.equilibrium_with_work(&u, &b);
        assert!(
            work.newton_iterations <= b.newton_iterations && work.settle_steps <= b.settle_steps,
            "{settings}: {work}"
        );
        // The path of fmi2ExitInitializationMode, the best of three runs.
        let mut best = Duration::MAX;
        for _ in 0..3 {
            let mut sim = Simulation::<Valve>::new(p.clone()).unwrap();
            let started = Instant::now();
            let again = sim.initialize(0.0, u);
            best = best.min(started.elapsed());
            assert_eq!(again.is_ok(), result.is_ok(), "{settings}: not reproducible");
        }
        println!(
            "{:>9.1?}  {source:<20} {}: {settings}\n           {work}",
            best,
            if result.is_ok() { "equilibrium" } else { "error" }
        );
        match &result {
            Ok(x) => {
                let o = valve.outputs(x, &u);
                assert!(o.p_brake.is_finite() && o.x_spool.is_finite(), "{settings}: {o:?}");
            }
            Err(e) => {
                println!("           {e}");
                for part in [
                    "equilibrium not found at current = ",
                    " A, p_supply = ",
                    " Pa, F_load = ",
                    "Newton",
                    "scaled residual",
                    "largest in der(",
                    "work: ",
                ] {
                    assert!(e.0.contains(part), "{settings}: the error does not say {part:?}: {e}");
                }
            }
        }
        assert_eq!(result.is_ok(), found, "{settings}: {:?}", result.err());
    }
}

#[test]
fn the_error_reaches_the_importer_from_fmi2_exit_initialization_mode() {
    let inst = Inst::new().keep_all();
    assert_eq!(inst.set("F_load", 1e30), OK);
    assert_eq!(call!(fmi2SetupExperiment(inst.c, 0, 0.0, 0.0, 0, 0.0)), OK);
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
    let started = Instant::now();
    let status = call!(fmi2ExitInitializationMode(inst.c));
    println!("fmi2ExitInitializationMode with F_load = 1e30 N: {:?}", started.elapsed());
    assert_eq!(status, ERROR);
    let (_, category, message) = inst.last();
    assert_eq!(category, "logStatusError");
    for part in [
        "fmi2ExitInitializationMode",
        "equilibrium not found at current = 0 A, p_supply = 15000000 Pa, F_load = 1e30 N",
        "der(actuator.v)",
        "integrator steps",
    ] {
        assert!(message.contains(part), "the message does not say {part:?}: {message}");
    }
}

#[test]
fn a_smaller_budget_is_kept_and_named_in_the_error() {
    use brake_pressure_servo_valve::model::EquilibriumBudget;
    // A case without an equilibrium, which uses up the full budget.
    let (p, u) = setup("F_load=1e30");
    let valve = Valve::new(p).unwrap();
    let budget = EquilibriumBudget { newton_iterations: 200, settle_steps: 100 };
    let (result, work) = valve.equilibrium_with_work(&u, &budget);
    assert_eq!(work.settle_steps, 100, "{work}");
    let e = result.unwrap_err();
    assert!(e.0.contains("the budget of 100 integrator steps is used up"), "{e}");
    // And a Newton budget of 3 iterations.
    let budget = EquilibriumBudget { newton_iterations: 3, settle_steps: 5000 };
    let (result, work) = valve.equilibrium_with_work(&u, &budget);
    assert!(work.newton_iterations <= 3, "{work}");
    let e = result.unwrap_err();
    assert!(e.0.contains("the budget of 3 Newton iterations is used up"), "{e}");
}
