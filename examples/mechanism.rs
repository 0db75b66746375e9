//! What sets the step response: for each step size, the overshoot σp (the paper's
//! definition, `(C(tp) − C(∞))/C(∞)`) of the 0 → i step at 0.2 s and the pressure loop's
//! dominant mode in the equilibrium at i (frequency and damping ratio of the lowest-frequency
//! complex eigenvalue pair of the linearised model). The evidence table of
//! `validation/MODEL.md` ("What sets the step response") is printed by this example.
//!
//! `cargo run --release --example mechanism -- VALVE [name=value ...]`
//!
//! - VALVE: `tsb` or `proto`;
//! - `name=value`: any real or integer parameter of the model description, e.g. `spool.K=8e4`.

use brake_pressure_servo_valve::interface::{Inputs, Parameters, ValveType, VARIABLES};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use nalgebra::DMatrix;

const CURRENTS: [f64; 4] = [0.01, 0.02, 0.03, 0.04];
const T_STEP: f64 = 0.2;
const T_END: f64 = 1.5;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let params = match parameters(&args) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("mechanism: {e}");
            std::process::exit(2);
        }
    };
    println!("| step | steady pb [MPa] | overshoot | largest opening [um] | largest flow force [N] | dominant mode [Hz] | damping ratio |");
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for current in CURRENTS {
        let s = step_response(&params, current);
        let (hz, zeta) = dominant_mode(&params, current);
        println!(
            "| {:.0} mA | {:.3} | {:.1} % | {:.0} | {:.1} | {hz:.1} | {zeta:.2} |",
            current * 1e3,
            s.steady / 1e6,
            s.overshoot * 100.0,
            s.opening * 1e6,
            s.flow_force
        );
    }
}

/// The default parameters, the valve type of `args[1]` and the `name=value` overrides.
fn parameters(args: &[String]) -> Result<Parameters, String> {
    let mut p = Parameters::default();
    match args.get(1).map(String::as_str) {
        Some("tsb") => {}
        Some("proto") => p.valve = ValveType::Prototype,
        _ => return Err("usage: mechanism tsb|proto [name=value ...]".into()),
    }
    for kv in &args[2..] {
        let (name, value) = kv.split_once('=').ok_or_else(|| format!("{kv}: expected name=value"))?;
        let var = VARIABLES.iter().find(|v| v.name == name).ok_or_else(|| format!("{name}: no such variable"))?;
        let bad = |e: &dyn std::fmt::Display| format!("{name} = {value}: {e}");
        if name.ends_with("segments") {
            p.set_integer(var.vr, value.parse().map_err(|e| bad(&e))?).map_err(|e| bad(&e))?;
        } else {
            p.set_real(var.vr, value.parse().map_err(|e| bad(&e))?).map_err(|e| bad(&e))?;
        }
    }
    Ok(p)
}

/// Figures of one step response.
struct Step {
    /// C(∞) [Pa]: the mean over the last 10 % of the run.
    steady: f64,
    /// σp [1].
    overshoot: f64,
    /// Largest spool opening xv [m] and largest closing flow force [N] over the samples.
    opening: f64,
    flow_force: f64,
}

/// The step 0 → `current` at `T_STEP`, sampled every 1 ms.
fn step_response(params: &Parameters, current: f64) -> Step {
    let mut sim = Simulation::<Valve>::new(params.clone()).expect("parameters");
    sim.initialize(0.0, Inputs::default()).expect("equilibrium at 0 mA");
    let n = (T_END / 1e-3).round() as usize;
    let mut samples = Vec::with_capacity(n);
    let (mut opening, mut flow_force) = (0.0f64, 0.0f64);
    for k in 1..=n {
        let t = k as f64 * 1e-3;
        if (t - T_STEP - 1e-3).abs() < 1e-9 {
            sim.set_inputs(Inputs { current, ..Inputs::default() }, Inputs::ZERO);
        }
        sim.advance(t).expect("step response");
        samples.push(sim.outputs().p_brake);
        opening = opening.max(sim.outputs().x_spool);
        flow_force = flow_force.max(-sim.model().flows(sim.state(), &sim.inputs()).spool_flow_force);
    }
    let tail = &samples[n - n / 10..];
    let steady = tail.iter().sum::<f64>() / tail.len() as f64;
    let peak = samples.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    Step { steady, overshoot: (peak - steady) / steady, opening, flow_force }
}

/// Frequency [Hz] and damping ratio of the lowest-frequency complex eigenvalue pair
/// of the model linearised at its equilibrium for `current` (central differences,
/// scaled by the states' nominal values).
fn dominant_mode(params: &Parameters, current: f64) -> (f64, f64) {
    let valve = Valve::new(params.clone()).expect("parameters");
    let u = Inputs { current, ..Inputs::default() };
    let x0 = valve.equilibrium(&u).expect("equilibrium");
    let nominal = valve.nominal();
    let n = valve.dim();
    let mut jac = DMatrix::zeros(n, n);
    let (mut up, mut down) = (vec![0.0; n], vec![0.0; n]);
    for j in 0..n {
        let h = 1e-6 * nominal[j];
        let mut x = x0.clone();
        x[j] = x0[j] + h;
        valve.derivatives(&x, &u, &mut up);
        x[j] = x0[j] - h;
        valve.derivatives(&x, &u, &mut down);
        for i in 0..n {
            jac[(i, j)] = (up[i] - down[i]) / (2.0 * h) * nominal[j] / nominal[i];
        }
    }
    jac.complex_eigenvalues()
        .iter()
        .filter(|z| z.im > 0.0)
        .map(|z| (z.norm() / (2.0 * std::f64::consts::PI), -z.re / z.norm()))
        .fold((f64::INFINITY, f64::NAN), |best, m| if m.0 < best.0 { m } else { best })
}
