//! The packaged FMU through an independent importer, the `fmi` crate, on the paper's
//! 40 mA step (current 0 -> 40 mA at t = 0.2 s, to 3 s), compared with the same
//! simulation run in-process through the library.

mod common;

use brake_pressure_servo_valve::interface::{Inputs, Parameters};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::{FmiImport, FmiInstance};

const H: f64 = 1e-3;
const T_STEP: f64 = 0.2;
const T_END: f64 = 3.0;
const CURRENT: f64 = 0.04;

/// Communication points 0, H, 2H, ... < T_END, each as the importer computes it.
fn points() -> Vec<f64> {
    (0..).map(|i| i as f64 * H).take_while(|&t| t < T_END - 0.5 * H).collect()
}

/// p_brake after each step, through the FMU.
fn through_fmu() -> Vec<f64> {
    let import: Fmi2Import = fmi::import::from_path(common::fmu_path()).expect("import the FMU");
    let md = import.model_description();
    assert_eq!(md.guid, common::guid());
    let vr = |name: &str| md.model_variable_by_name(name).expect(name).value_reference;
    let (current, p_brake) = (vr("current"), vr("p_brake"));
    let mut inst = import.instantiate_cs("importer", false, false).expect("instantiate");
    FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, Some(T_END)).expect("enter initialization");
    FmiInstance::exit_initialization_mode(&mut inst).expect("exit initialization");
    let mut p = Vec::new();
    for t in points() {
        if t == T_STEP {
            Common::set_real(&mut inst, &[current], &[CURRENT]).expect("set current");
        }
        inst.do_step(t, H, true).expect("step");
        let mut v = [0.0];
        Common::get_real(&mut inst, &[p_brake], &mut v).expect("get p_brake");
        p.push(v[0]);
    }
    FmiInstance::terminate(&mut inst).expect("terminate");
    p
}

/// p_brake after each step, in-process.
fn in_process() -> Vec<f64> {
    let mut sim = Simulation::<Valve>::new(Parameters::default()).expect("default parameters");
    sim.initialize(0.0, Inputs::default()).expect("equilibrium");
    let mut p = Vec::new();
    for t in points() {
        if t == T_STEP {
            sim.set_inputs(Inputs { current: CURRENT, ..Inputs::default() }, Inputs::ZERO);
        }
        sim.advance(t + H).expect("advance");
        p.push(sim.outputs().p_brake);
    }
    p
}

#[test]
fn step_of_40_ma_through_the_fmi_crate_matches_the_library() {
    let (fmu, lib) = (through_fmu(), in_process());
    assert_eq!(fmu.len(), lib.len());
    let worst = fmu.iter().zip(&lib).map(|(a, b)| (a - b).abs() / b.abs().max(1.0)).fold(0.0, f64::max);
    assert!(worst <= 1e-6, "FMU and library differ by {worst:e} (relative)");

    // Model-independent shape: at rest before the step, a rise, then a settled value.
    let at = |t: f64| fmu[((t / H).round() as usize).saturating_sub(1)];
    let (before, end) = (at(T_STEP), at(T_END));
    assert!((at(0.1) - before).abs() <= 1e-9 * before.abs().max(1.0), "at rest before the step");
    assert!(end > before + 1e6, "the brake pressure rises: {before} Pa -> {end} Pa");
    assert!((at(2.5) - end).abs() <= 1e-3 * end, "settled: {} Pa at 2.5 s, {end} Pa at 3 s", at(2.5));
}
