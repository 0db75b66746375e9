//! The valve's response to one of the paper's current signals, through the Rust API,
//! printed as columns (t [s], p_brake, p_pilot, p_return [MPa], x_spool [um], p_port_B
//! [MPa], Q_brake [L/min], y_piston [mm]) and a closing line with the overshoot and the
//! integrator's work counters.
//!
//! `cargo run --release --example trace -- VALVE AMPLITUDE SIGNAL T_END DT [name=value ...]`
//!
//! - VALVE: `tsb` or `proto`; AMPLITUDE in A; SIGNAL: `step` (at 0.2 s) or `ramp` (the
//!   paper's 1.5 s up, 1.5 s hold, 1.5 s down); DT: communication step [s];
//! - `name=value`: any parameter of the model description, e.g. `spool.W=5e-3`.
//!
//! Example: `cargo run --release --example trace -- tsb 0.04 step 2 0.001 | tail -1`.

use brake_pressure_servo_valve::interface::*;
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut p = Parameters::default();
    if args[1] == "proto" {
        p.valve = ValveType::Prototype;
    }
    let amp: f64 = args[2].parse().unwrap();
    let ramp = args[3] == "ramp";
    let tend: f64 = args[4].parse().unwrap();
    let dt: f64 = args[5].parse().unwrap();
    for kv in &args[6..] {
        let (k, v) = kv.split_once('=').unwrap();
        let vi = VARIABLES.iter().find(|x| x.name == k).expect(k);
        if k.ends_with("segments") {
            p.set_integer(vi.vr, v.parse().unwrap()).unwrap();
        } else {
            p.set_real(vi.vr, v.parse().unwrap()).unwrap();
        }
    }
    let cur = |t: f64| {
        if ramp {
            amp * if t < 1.5 {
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
            amp
        }
    };
    let mut sim = Simulation::<Valve>::new(p).unwrap();
    sim.initialize(0.0, Inputs { current: cur(0.0), ..Inputs::default() }).unwrap();
    let n = (tend / dt).round() as usize;
    let (mut pmax, mut tmax) = (0.0f64, 0.0);
    let t0 = std::time::Instant::now();
    for k in 1..=n {
        let t1 = k as f64 * dt;
        let ta = t1 - dt;
        sim.set_inputs(
            Inputs { current: cur(ta), ..Inputs::default() },
            Inputs { current: (cur(t1) - cur(ta)) / dt, ..Inputs::ZERO },
        );
        sim.advance(t1).unwrap();
        let o = sim.outputs();
        if o.p_brake > pmax {
            pmax = o.p_brake;
            tmax = t1;
        }
        println!(
            "{:.4} {:.5} {:.4} {:.4} {:.3} {:.5} {:.4} {:.4}",
            t1,
            o.p_brake / 1e6,
            o.p_pilot / 1e6,
            o.p_return / 1e6,
            o.x_spool * 1e6,
            o.p_port_B / 1e6,
            o.Q_brake * 6e4,
            o.y_piston * 1e3
        );
    }
    let o = sim.outputs();
    println!(
        "# final {:.5} peak {:.5} at {:.4} overshoot {:.2}% stats {:?} wall {:?}",
        o.p_brake / 1e6,
        pmax / 1e6,
        tmax,
        (pmax / o.p_brake - 1.0) * 100.0,
        sim.stats(),
        t0.elapsed()
    );
}
