//! Tunable parameters: set between steps, they take effect from that communication point
//! on, with the state continuous and every derived constant computed again; what would
//! change the state layout or the equations stays fixed. Through the packaged FMU's C ABI
//! (a change made on a live instance continues exactly like a fresh instance restored from
//! the state bytes there and given the new value; refused changes change nothing) and
//! through `Simulation` (a change continues like a fresh simulation started from the state
//! there with the new value).

mod common;
#[macro_use]
mod harness;

use brake_pressure_servo_valve::interface::{Inputs, Outputs, Parameters};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use harness::*;

/// The tunable parameters with a changed value each.
const CHANGES: [(&str, f64); 5] = [
    ("actuator.Kg", 3e6),
    ("actuator.Bg", 5e3),
    ("actuator.B_seal", 1e3),
    ("relief_valve.p_set", 1e6),
    ("solver.rtol", 1e-9),
];

/// The states (the local variables `torque_motor.theta`, ... `brake_line.p[k]`).
fn states() -> Vec<&'static Var> {
    variables().iter().filter(|v| v.causality == Causality::Other && !v.name.starts_with("der(")).collect()
}

/// The states, as bits.
fn state_bits(inst: &Inst) -> Vec<u64> {
    let vrs: Vec<u32> = states().iter().map(|v| v.vr).collect();
    assert!(vrs.len() > 20);
    let mut x = vec![0.0; vrs.len()];
    assert_eq!(call!(fmi2GetReal(inst.c, vrs.as_ptr(), vrs.len(), x.as_mut_ptr())), OK, "{:?}", inst.last());
    x.iter().map(|v| v.to_bits()).collect()
}

/// Whether two states agree within the integrator's tolerance: the state a change goes on
/// from is integrated to the communication point, where the one before it may have come
/// from the dense output of a step past it.
/// `nominal` holds the states' nominal values and `rtol` is the integrator's tolerance.
fn continuous(a: &[f64], b: &[f64], nominal: &[f64], rtol: f64) -> bool {
    a.iter().zip(b).zip(nominal).all(|((x, y), n)| (x - y).abs() <= 100.0 * rtol * (x.abs().max(y.abs()) + n))
}

fn floats(bits: &[u64]) -> Vec<f64> {
    bits.iter().map(|&b| f64::from_bits(b)).collect()
}

/// `n` steps of 1 ms from `t`, the outputs after each as bits.
fn run(inst: &Inst, t: f64, n: usize) -> Vec<Vec<u64>> {
    (0..n)
        .map(|k| {
            assert_eq!(inst.step(t + k as f64 * 1e-3, 1e-3), OK, "{:?}", inst.last());
            inst.output_bits()
        })
        .collect()
}

/// Initialized, 40 mA from 50 ms, at t = 70 ms: the brake pressure rising.
fn at_70_ms() -> Inst {
    let inst = Inst::initialized();
    run(&inst, 0.0, 50);
    assert_eq!(inst.set("current", 0.04), OK);
    run(&inst, 0.05, 20);
    inst
}

/// The change made on a live instance (one that has stepped to 70 ms and was never
/// restored) against a fresh instance restored from the live one's state bytes there and
/// given the same value before its first step: two different paths to the same run.
#[test]
fn a_change_on_a_live_instance_continues_like_a_fresh_one_restored_there_and_given_the_value() {
    let bytes = at_70_ms().serialized();
    let nominal: Vec<f64> = states().iter().map(|v| v.nominal.unwrap_or(0.0)).collect();
    for (name, value) in CHANGES {
        let live = at_70_ms();
        assert_eq!(live.serialized(), bytes, "{name}: the run to 70 ms is deterministic");
        let before = state_bits(&live);
        assert_eq!(live.set(name, value), OK, "{name}: {:?}", live.last());
        assert!(
            continuous(&floats(&state_bits(&live)), &floats(&before), &nominal, 1e-6),
            "{name}: the state is continuous"
        );
        let with_it = live.serialized();
        let trajectory = run(&live, 0.07, 300);

        let fresh = Inst::new();
        fresh.restore(&bytes);
        assert_eq!(fresh.set(name, value), OK);
        assert_eq!(run(&fresh, 0.07, 300), trajectory, "{name}: the same trajectory, bit for bit");

        let untouched = Inst::new();
        untouched.restore(&bytes);
        let without = run(&untouched, 0.07, 300);
        assert_ne!(without, trajectory, "{name}: the change takes effect");

        // The serialized state holds the tuned value.
        let again = Inst::new();
        again.restore(&with_it);
        assert_eq!(again.get(name), value);
        assert_eq!(run(&again, 0.07, 300), trajectory, "{name}: restored after the change");
    }
}

#[test]
fn refused_changes_change_nothing() {
    let inst = at_70_ms();
    let bytes = inst.serialized();
    let refuse = |vrs: &[u32], values: &[f64], expected: &str| {
        assert_eq!(call!(fmi2SetReal(inst.c, vrs.as_ptr(), vrs.len(), values.as_ptr())), ERROR);
        let (status, category, message) = inst.last();
        assert_eq!((status, category.as_str()), (ERROR, "logStatusError"));
        assert!(message.starts_with("fmi2SetReal: ") && message.contains(expected), "{message}");
        assert_eq!(inst.serialized(), bytes, "{message}: the instance is unchanged");
    };
    let vr = |name: &str| var(name).vr;
    refuse(&[vr("actuator.Kg")], &[-1.0], "actuator.Kg = -1 N/m is outside [0, 1e9]; nothing was set");
    refuse(&[vr("current"), vr("solver.rtol")], &[0.01, 0.1], "solver.rtol = 0.1 is outside [1e-12, 0.01]");
    refuse(
        &[vr("spool.W"), vr("actuator.Kg")],
        &[3e-3, 2e6],
        "spool.W is a fixed parameter and cannot be changed after initialization",
    );
    // Within its bounds but physically impossible: no spring preload holds it.
    refuse(&[vr("current"), vr("relief_valve.p_set")], &[0.01, 1e4], "relief valve: ");
    assert!(inst.last_message().ends_with("; nothing was set"), "{}", inst.last_message());
    for (name, value) in [("valve", 2), ("brake_line.segments", 8), ("return_line.segments", 2)] {
        assert_eq!(inst.set_int(name, value), ERROR);
        assert!(inst.last_message().contains(&format!("{name} is a fixed parameter")), "{}", inst.last_message());
        assert_eq!(inst.serialized(), bytes);
    }
    let untouched = Inst::new();
    untouched.restore(&bytes);
    assert_eq!(run(&inst, 0.07, 100), run(&untouched, 0.07, 100), "the refusals left the run as it was");
    assert!(inst.violations().is_empty(), "{:?}", inst.violations());
}

#[test]
fn solver_max_steps_can_be_raised_after_a_failed_step() {
    let inst = Inst::initialized();
    run(&inst, 0.0, 10);
    let good = inst.serialized();
    assert_eq!(inst.set_int("solver.max_steps", 1), OK);
    assert_eq!(inst.set("current", 0.04), OK);
    assert_eq!(inst.step(0.01, 1e-3), DISCARD);
    let message = inst.last_message();
    assert!(
        message.contains("more than solver.max_steps = 1 integrator steps") && message.contains("it is tunable"),
        "{message}"
    );
    inst.restore(&good);
    assert_eq!(inst.set_int("solver.max_steps", 100_000), OK);
    assert_eq!(inst.set("current", 0.04), OK);
    assert_eq!(inst.step(0.01, 1e-3), OK, "{:?}", inst.last());
}

/// The library's simulation: `Simulation::set_params` at t = 70 ms against a fresh
/// simulation with the new value started from the state there, both at rtol 1e-10; every
/// output agrees to 1e-7 of its range over the next 0.3 s, while the change itself moves
/// them by far more.
#[test]
fn a_change_continues_like_a_fresh_simulation_from_the_state_there() {
    let steps = |sim: &mut Simulation<Valve>, t0: f64, n: usize| -> Vec<[f64; Outputs::LEN]> {
        (1..=n)
            .map(|k| {
                sim.advance(t0 + k as f64 * 1e-3).unwrap();
                sim.outputs().to_array()
            })
            .collect()
    };
    let mut p0 = Parameters::default();
    p0.solver.rtol = 1e-10;
    let mut sim = Simulation::<Valve>::new(p0.clone()).unwrap();
    sim.initialize(0.0, Inputs::default()).unwrap();
    steps(&mut sim, 0.0, 50);
    sim.set_inputs(Inputs { current: 0.04, ..Inputs::default() }, Inputs::ZERO);
    steps(&mut sim, 0.05, 20);
    let t = sim.time();
    type Change = (&'static str, fn(&mut Parameters));
    let changes: [Change; 4] = [
        ("actuator.Kg", |p| p.actuator.Kg = 3e6),
        ("actuator.Bg", |p| p.actuator.Bg = 5e3),
        ("actuator.B_seal", |p| p.actuator.B_seal = 1e3),
        ("relief_valve.p_set", |p| p.relief_valve.p_set = 1e6),
    ];
    for (name, change) in changes {
        let mut p1 = p0.clone();
        change(&mut p1);
        let mut tuned = sim.clone();
        tuned.set_params(p1.clone()).unwrap();
        assert!(
            continuous(tuned.state(), sim.state(), &sim.model().nominal(), 1e-10),
            "{name}: the state is continuous"
        );
        let mut fresh = Simulation::<Valve>::new(p1).unwrap();
        fresh.start_from(t, sim.state(), sim.inputs()).unwrap();
        let mut untouched = sim.clone();
        let (a, b, c) = (steps(&mut tuned, t, 300), steps(&mut fresh, t, 300), steps(&mut untouched, t, 300));
        for j in 0..13 {
            let range = b.iter().map(|y| y[j].abs()).fold(1e-300, f64::max);
            let differ = a.iter().zip(&b).map(|(x, y)| (x[j] - y[j]).abs()).fold(0.0, f64::max) / range;
            let effect = c.iter().zip(&b).map(|(x, y)| (x[j] - y[j]).abs()).fold(0.0, f64::max) / range;
            assert!(differ <= 1e-7, "{name}, output {j}: tuned and fresh differ by {differ:e} of the range");
            if j == 0 {
                println!(
                    "{name}: p_brake tuned against fresh {differ:.1e} of its range, the change moves it {effect:.1e}"
                );
                assert!(effect > 1e3 * differ.max(1e-9), "{name}: the change moves p_brake by {effect:e}");
            }
        }
    }
}
