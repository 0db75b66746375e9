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

use brake_pressure_servo_valve::interface::{Inputs, Outputs, Parameters, ValveType, VARIABLES};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;

const USAGE: &str = "usage: trace tsb|proto AMPLITUDE step|ramp T_END DT [name=value ...]";

/// What the command line asks for.
struct Run {
    params: Parameters,
    amplitude: f64,
    ramp: bool,
    t_end: f64,
    dt: f64,
}

fn parse_args(args: &[String]) -> Result<Run, String> {
    let [_, valve, amplitude, signal, t_end, dt, overrides @ ..] = args else { return Err(USAGE.into()) };
    let number = |s: &str| s.parse::<f64>().map_err(|e| format!("{s}: {e}"));
    let valve = match valve.as_str() {
        "tsb" => ValveType::Tsbpsv,
        "proto" => ValveType::Prototype,
        other => return Err(format!("valve {other}: tsb or proto")),
    };
    let mut params = Parameters { valve, ..Parameters::default() };
    for assignment in overrides {
        let (name, value) = assignment.split_once('=').ok_or_else(|| format!("{assignment}: name=value"))?;
        let v = VARIABLES.iter().find(|v| v.name == name).ok_or_else(|| format!("no variable {name}"))?;
        if name.ends_with("segments") {
            params.set_integer(v.vr, value.parse().map_err(|e| format!("{value}: {e}"))?)?;
        } else {
            params.set_real(v.vr, number(value)?)?;
        }
    }
    let ramp = match signal.as_str() {
        "step" => false,
        "ramp" => true,
        other => return Err(format!("signal {other}: step or ramp")),
    };
    Ok(Run { params, amplitude: number(amplitude)?, ramp, t_end: number(t_end)?, dt: number(dt)? })
}

impl Run {
    /// The current at time `t`: a step at 0.2 s, or the paper's ramp (1.5 s up, 1.5 s
    /// hold, 1.5 s down).
    fn current(&self, t: f64) -> f64 {
        let shape = match (self.ramp, t) {
            (false, t) if t < 0.2 => 0.0,
            (false, _) => 1.0,
            (true, t) if t < 1.5 => t / 1.5,
            (true, t) if t < 3.0 => 1.0,
            (true, t) if t < 4.5 => (4.5 - t) / 1.5,
            (true, _) => 0.0,
        };
        self.amplitude * shape
    }
}

fn print_row(t: f64, o: &Outputs) {
    println!(
        "{:.4} {:.5} {:.4} {:.4} {:.3} {:.5} {:.4} {:.4}",
        t,
        o.p_brake / 1e6,
        o.p_pilot / 1e6,
        o.p_return / 1e6,
        o.x_spool * 1e6,
        o.p_port_B / 1e6,
        o.Q_brake * 6e4,
        o.y_piston * 1e3
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let run = parse_args(&args).unwrap_or_else(|e| {
        eprintln!("{e}\n{USAGE}");
        std::process::exit(2)
    });
    let mut sim = Simulation::<Valve>::new(run.params.clone()).unwrap_or_else(|e| panic!("parameters: {e}"));
    sim.initialize(0.0, Inputs { current: run.current(0.0), ..Inputs::default() }).expect("an initial state");
    let steps = (run.t_end / run.dt).round() as usize;
    let (mut peak, mut t_peak) = (0.0f64, 0.0);
    let started = std::time::Instant::now();
    for k in 1..=steps {
        let (t_start, t_end) = ((k - 1) as f64 * run.dt, k as f64 * run.dt);
        // The current follows the signal linearly over each communication step.
        let slope = (run.current(t_end) - run.current(t_start)) / run.dt;
        sim.set_inputs(
            Inputs { current: run.current(t_start), ..Inputs::default() },
            Inputs { current: slope, ..Inputs::ZERO },
        );
        sim.advance(t_end).unwrap_or_else(|e| panic!("at {t_start} s: {e}"));
        let o = sim.outputs();
        if o.p_brake > peak {
            (peak, t_peak) = (o.p_brake, t_end);
        }
        print_row(t_end, &o);
    }
    let final_pressure = sim.outputs().p_brake;
    println!(
        "# final {:.5} peak {:.5} at {:.4} overshoot {:.2}% stats {:?} wall {:?}",
        final_pressure / 1e6,
        peak / 1e6,
        t_peak,
        (peak / final_pressure - 1.0) * 100.0,
        sim.stats(),
        started.elapsed()
    );
}
