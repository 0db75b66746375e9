//! `## The brake port`: the 40 mA step with the rig's actuator (`PortActuator`) on the far
//! side of the hydraulic port (`load = port`) against the rig (`load = 1`), 3000 doSteps of 1 ms: the
//! FMU's time per doStep (the brake's own integration timed apart and left out), the
//! integrator's work, and the allocations per doStep.

use std::time::{Duration, Instant};

use brake_pressure_servo_valve::interface::{vr, Inputs, LoadType, Parameters};
use brake_pressure_servo_valve::model::actuator::PortActuator;
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use brake_pressure_servo_valve::solver::Statistics;

use super::abi::{Api, Inst};
use super::allocator::counters;

/// One run of 3000 doSteps of 1 ms: the FMU's wall time (the brake's left out), the
/// final brake pressure and the allocations of the doStep loop (counted for the linked API).
fn run(api: Api, load: i32) -> (Duration, f64, u64) {
    let inst = Inst::with_load(api, 4, load);
    let mut brake = PortActuator::new(&Parameters::default(), inst.get(vr::BRAKE_PORT_ZC), inst.get(vr::BRAKE_PORT_C));
    let mut brake_time = Duration::ZERO;
    let (a0, _) = counters();
    let t0 = Instant::now();
    inst.set_current(0.04, None);
    for k in 0..3000 {
        // As a coupled master does it: the coupling's inputs set and its output read at
        // every step (the rig's F_load of 0 and p_brake; the port's p, q and c).
        if load == 2 {
            inst.set(&[vr::BRAKE_PORT_P, vr::BRAKE_PORT_Q], &[brake.p, brake.q]);
            let c = inst.get(vr::BRAKE_PORT_C);
            let b = Instant::now();
            brake.step(c, 1e-3);
            brake_time += b.elapsed();
        } else {
            inst.set(&[vr::F_LOAD], &[0.0]);
            inst.get(vr::P_BRAKE);
        }
        inst.step(k as f64 * 1e-3, 1e-3);
    }
    let wall = t0.elapsed() - brake_time;
    let (a1, _) = counters();
    let p = if load == 2 { brake.p } else { inst.p_brake() };
    (wall, p, a1 - a0)
}

/// The same run in-process, for the integrator's counters.
fn work(load: LoadType) -> Statistics {
    let params = Parameters { load, ..Parameters::default() };
    let mut sim = Simulation::<Valve>::new(params).expect("simulation");
    sim.initialize(0.0, Inputs::default()).expect("initialize");
    let out = sim.outputs();
    let mut brake = PortActuator::new(&Parameters::default(), out.brake_port_Zc, out.brake_port_c);
    for k in 0..3000 {
        let u = Inputs { current: 0.04, brake_port_p: brake.p, brake_port_q: brake.q, ..Inputs::default() };
        sim.set_inputs(u, Inputs::ZERO);
        brake.step(sim.outputs().brake_port_c, 1e-3);
        // fmi2DoStep(t, h) ends on t + h (not always (k + 1)·h in floating point).
        sim.advance(k as f64 * 1e-3 + 1e-3).expect("advance");
    }
    sim.stats()
}

/// Prints the section: median and best of `reps` alternating runs of each load.
pub fn port_section(api: Api, quick: bool) {
    let reps = if quick { 5 } else { 31 };
    let mut times = [Vec::new(), Vec::new()];
    let mut p_end = [0.0; 2];
    for _ in 0..reps {
        for (k, load) in [1, 2].into_iter().enumerate() {
            let (t, p, _) = run(api, load);
            times[k].push(t);
            p_end[k] = p;
        }
    }
    let linked = Api::linked();
    let allocations = [run(linked, 1).2, run(linked, 2).2];
    println!("## The brake port\n");
    println!(
        "The 40 mA step, 3000 doSteps of 1 ms, with the rig's actuator on the far side of the port (`load = port`, \
         the brake integrated by the benchmark and its time left out; per doStep the FMU also takes fmi2SetReal of \
         brake_port.p and brake_port.q and fmi2GetReal of brake_port.c) against the rig (`load = rig`, with \
         fmi2SetReal of F_load and fmi2GetReal of p_brake at every step, as a master coupling a brake does); {reps} \
         alternating runs each:\n"
    );
    println!(
        "| load | median [ms] | best [ms] | per doStep [µs] | final p_brake [MPa] | allocations in the 3000 doSteps |"
    );
    println!("|---|---:|---:|---:|---:|---:|");
    let mut medians = [0.0; 2];
    for (k, name) in ["rig", "port"].into_iter().enumerate() {
        times[k].sort();
        let median = times[k][reps / 2].as_secs_f64();
        medians[k] = median;
        println!(
            "| {name} | {:.2} | {:.2} | {:.2} | {:.4} | {} |",
            median * 1e3,
            times[k][0].as_secs_f64() * 1e3,
            median / 3000.0 * 1e6,
            p_end[k] / 1e6,
            allocations[k]
        );
    }
    println!("\nport / rig, median per doStep: {:.2}\n", medians[1] / medians[0]);
    println!("The integrator's work (in-process, the same runs):\n");
    println!("| load | steps (rejected) | RHS | Jacobians | LU |");
    println!("|---|---:|---:|---:|---:|");
    for (name, load) in [("rig", LoadType::Rig), ("port", LoadType::Port)] {
        let s = work(load);
        println!(
            "| {name} | {} ({}) | {} | {} | {} |",
            s.accepted_steps, s.rejected_steps, s.rhs_evaluations, s.jacobian_evaluations, s.lu_factorizations
        );
    }
    println!();
}
