//! Convergence of the lumped brake and return lines with the number of segments
//! (validation/MODEL.md, "Lines"): the 40 mA step and the 40 mA ramp at
//! rtol 1e-8, each against 16 segments, and the cost of each. (With 32 segments the
//! ramp's falling side turns into a limit cycle of lightly damped high line modes,
//! see validation/MODEL.md.)
//!
//! `cargo run --release --example line_convergence`

use brake_pressure_servo_valve::interface::{Inputs, Parameters};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use std::time::Instant;

fn run(segments: i32, ramp: bool) -> (Vec<f64>, f64, u64) {
    let mut p = Parameters::default();
    p.brake_line.segments = segments;
    p.return_line.segments = segments;
    p.solver.rtol = 1e-8;
    let current = |t: f64| {
        if ramp {
            0.04 * if t < 1.5 {
                t / 1.5
            } else if t < 3.0 {
                1.0
            } else if t < 4.5 {
                (4.5 - t) / 1.5
            } else {
                0.0
            }
        } else if t < 0.2 {
            0.0
        } else {
            0.04
        }
    };
    let (t_end, dt): (f64, f64) = if ramp { (4.6, 1e-3) } else { (1.0, 1e-4) };
    let mut sim = Simulation::<Valve>::new(p).expect("parameters");
    sim.initialize(0.0, Inputs { current: current(0.0), ..Inputs::default() }).expect("equilibrium");
    let start = Instant::now();
    let mut pb = vec![sim.outputs().p_brake];
    let n = (t_end / dt).round() as usize;
    for k in 1..=n {
        let (t0, t1) = ((k - 1) as f64 * dt, k as f64 * dt);
        sim.set_inputs(
            Inputs { current: current(t0), ..Inputs::default() },
            Inputs { current: (current(t1) - current(t0)) / dt, ..Inputs::ZERO },
        );
        sim.advance(t1).expect("integration");
        pb.push(sim.outputs().p_brake);
    }
    (pb, start.elapsed().as_secs_f64(), sim.stats().accepted_steps)
}

fn main() {
    for ramp in [false, true] {
        let (reference, _, _) = run(16, ramp);
        let range =
            reference.iter().cloned().fold(f64::MIN, f64::max) - reference.iter().cloned().fold(f64::MAX, f64::min);
        let peak = reference.iter().cloned().fold(f64::MIN, f64::max);
        println!(
            "\n{} (against 16 segments; range {:.3} MPa)\n",
            if ramp { "40 mA ramp" } else { "40 mA step" },
            range / 1e6
        );
        println!("| segments | states | max |pb - pb_16| / range | peak pb - peak pb_16 | steps | wall time |");
        println!("|---:|---:|---:|---:|---:|---:|");
        for segments in [1, 2, 4, 8, 16] {
            let (pb, wall, steps) = run(segments, ramp);
            let dev = pb.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / range;
            let dpeak = pb.iter().cloned().fold(f64::MIN, f64::max) - peak;
            println!(
                "| {segments} | {} | {:.2} % | {:+.1} kPa | {steps} | {:.0} ms |",
                10 + 4 * segments + 2,
                dev * 100.0,
                dpeak / 1e3,
                wall * 1e3
            );
        }
    }
}
