//! The port coupling with the compiled brake: `cosim/brake_port.py`'s `run(brake_type="fmu")`
//! and `PortRollout` with `CompiledBrake` (the brake and wheel in one FMU, no wheel FMU),
//! call for call. The valve in port mode (`load` = 2) at rest gives its port's `Zc` and its
//! first wave `c`; the brake starts at rest under that wave. Per step (Jacobi): the law on
//! the brake's wheel at t; the wave into the brake, its step; the current and the brake's
//! `brake_port.p`, `brake_port.q` at t into the valve, its step. A sample's `p_brake`,
//! `y_piston`, `v_piston` are the brake's (`brake_port.p`, `stroke`, `stroke_rate`),
//! `Q_brake` the valve's, as in the Python rollout's columns.

use std::time::Instant;

use crate::antiskid::AntiSkidLaw;
use crate::fmu::{Fmu, Instance};
use crate::rollout::{sample, Outcome, Run, BRAKE_OUTPUTS};

/// The valve FMU's `load` item of the port.
const PORT: i32 = 2;
const VALVE_OUT: [&str; 3] = ["p_brake", "Q_brake", "brake_port.c"];
const BRAKE_OUT: [&str; 4] = ["brake_port.p", "brake_port.q", "stroke", "stroke_rate"];

/// `brake_port.run` with the compiled brake.
pub fn run(valve_fmu: &Fmu, brake_fmu: &Fmu, run: &Run) -> Result<Outcome, String> {
    let mut valve = valve_fmu.instantiate("valve")?;
    let mut brake = brake_fmu.instantiate("brake")?;
    brake.set_values(run.brake_parameters.iter().map(|(n, v)| (n.as_str(), *v)))?;
    let (zc, c) = initialise_valve(&mut valve, run)?;
    initialise_brake(&mut brake, run, zc, c)?;
    let mut law = AntiSkidLaw::new(run.antiskid_gains);
    rollout(&mut valve, &mut brake, &mut law, run)
}

/// `initialise_port_valve`: port mode at rest; returns the port's Zc and its wave c.
fn initialise_valve(valve: &mut Instance, run: &Run) -> Result<(f64, f64), String> {
    let fmu = valve.fmu;
    valve.setup_experiment(0.0)?;
    valve.enter_initialization_mode()?;
    valve.set_integer(&[fmu.variable("valve")?.vr, fmu.variable("load")?.vr], &[run.valve, PORT])?;
    let supply = match run.p_supply {
        Some(p) => p,
        None => fmu.variable("p_supply")?.start.ok_or("p_supply has no start value")?,
    };
    valve.set_real(&[fmu.variable("p_supply")?.vr, fmu.variable("current")?.vr], &[supply, 0.0])?;
    valve.set_values(run.valve_parameters.iter().map(|(n, v)| (n.as_str(), *v)))?;
    valve.exit_initialization_mode()?;
    let mut port = [0.0; 2];
    valve.get_real(&[fmu.variable("brake_port.Zc")?.vr, fmu.variable("brake_port.c")?.vr], &mut port)?;
    Ok((port[0], port[1]))
}

/// `initialise_brake` of the compiled brake: Zc, the speed, the runway and the parameters in
/// one call, then the wave.
fn initialise_brake(brake: &mut Instance, run: &Run, zc: f64, c: f64) -> Result<(), String> {
    let fmu = brake.fmu;
    brake.setup_experiment(0.0)?;
    brake.enter_initialization_mode()?;
    let first = [("brake_port.Zc", zc), ("aircraft.v0", run.v0), ("runway", f64::from(run.surface))];
    brake.set_values(first.into_iter().chain(run.wheel_parameters.iter().map(|(n, v)| (n.as_str(), *v))))?;
    brake.set_real(&[fmu.variable("brake_port.c")?.vr], &[c])?;
    brake.exit_initialization_mode()
}

fn refs(fmu: &Fmu, names: &[&str]) -> Result<Vec<u32>, String> {
    names.iter().map(|n| fmu.variable(n).map(|v| v.vr)).collect()
}

/// `PortRollout.run` with the brake carrying the wheel.
fn rollout(valve: &mut Instance, brake: &mut Instance, law: &mut AntiSkidLaw, run: &Run) -> Result<Outcome, String> {
    let (valve_out, brake_out) = (refs(valve.fmu, &VALVE_OUT)?, refs(brake.fmu, &BRAKE_OUT)?);
    let wheel_out = refs(brake.fmu, &BRAKE_OUTPUTS)?;
    let c_in = brake.fmu.variable("brake_port.c")?.vr;
    let valve_in = refs(valve.fmu, &["current", "brake_port.p", "brake_port.q"])?;
    let (slip, a_wheel, v) = (3, 5, 0); // in BRAKE_OUTPUTS
    let n = (run.t_end / run.h).round() as usize;
    let (mut vo, mut bo, mut wo) = ([0.0; 3], [0.0; 4], [0.0; BRAKE_OUTPUTS.len()]);
    valve.get_real(&valve_out, &mut vo)?;
    brake.get_real(&brake_out, &mut bo)?;
    brake.get_real(&wheel_out, &mut wo)?;
    let mut out = Outcome { samples: Vec::with_capacity(n / run.record_every + 1), time_valve: 0.0, time_brake: 0.0 };
    for k in 0..=n {
        let t = k as f64 * run.h;
        let mut i_cmd = if run.antiskid { law.command(t, run.h, wo[slip], wo[a_wheel], wo[v]) } else { law.pedal(t) };
        if let Some(i) = run.fixed_current {
            i_cmd = i;
        }
        if k % run.record_every == 0 {
            out.samples.push(sample(t, i_cmd, [bo[0], bo[2], bo[3], vo[1]], &wo));
        }
        if k == n || wo[v] <= run.v_stop {
            break;
        }
        let t1 = Instant::now();
        brake.set_real(&[c_in], &[vo[2]])?;
        brake.do_step(t, run.h)?;
        brake.get_real(&wheel_out, &mut wo)?;
        let t2 = Instant::now();
        valve.set_real(&valve_in, &[i_cmd, bo[0], bo[1]])?;
        valve.do_step(t, run.h)?;
        valve.get_real(&valve_out, &mut vo)?;
        brake.get_real(&brake_out, &mut bo)?;
        out.time_brake += (t2 - t1).as_secs_f64();
        out.time_valve += t2.elapsed().as_secs_f64();
    }
    Ok(out)
}
