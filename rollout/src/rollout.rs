//! One closed-loop landing, exactly as `cosim/master.py`'s `run(brake="fmu")` makes it: the
//! same calls to the two FMUs in the same order with the same values, the same anti-skid
//! law. Then the campaign's row (`cosim/campaign_run.py`'s `metrics`) from the recorded
//! signals.
//!
//! Rig coupling (`master.Rollout`), per step k (t = k·h), Gauss-Seidel with the brake first:
//! the law's current from the brake's slip, wheel deceleration and aircraft speed at t; the
//! valve's `p_brake`, `y_piston`, `v_piston` into the brake, its step to t + h; its
//! `F_reaction` into the valve's `F_load` with `F_reaction_dot` as that input's first
//! derivative, and the current; the valve's step. Port coupling (`brake_port.PortRollout`
//! with `CompiledBrake`, the module [`crate::port`]), Jacobi: the valve's wave
//! `brake_port.c` into the brake, its step; the brake's `brake_port.p`, `brake_port.q` at t
//! and the current into the valve, its step. The loop ends after t_end or at the first
//! sample at which the aircraft speed is at or below `v_stop`.

use std::collections::BTreeMap;
use std::time::Instant;

use serde::Deserialize;

use crate::antiskid::{AntiSkidLaw, Gains};
use crate::fmu::{Fmu, Instance, Messages};
use crate::metrics::{metrics, Efficiency, Metrics};

/// The valve's outputs and the brake's, in the master's order (`VALVE_OUTPUTS`,
/// `WHEEL_OUTPUTS`); a recorded sample is time, current, then these.
pub const VALVE_OUTPUTS: [&str; 4] = ["p_brake", "y_piston", "v_piston", "Q_brake"];
pub const BRAKE_OUTPUTS: [&str; 15] = [
    "v",
    "omega",
    "x",
    "slip",
    "wheel_speed",
    "a_wheel",
    "F_reaction",
    "F_reaction_dot",
    "F_clamp",
    "T_brake",
    "F_tyre",
    "E_brake",
    "E_tyre",
    "E_drag",
    "E_kin",
];
pub const COLUMNS: usize = 2 + VALVE_OUTPUTS.len() + BRAKE_OUTPUTS.len();

/// The column of a named signal in a recorded sample.
pub fn column(name: &str) -> usize {
    let names = ["time", "current"].into_iter().chain(VALVE_OUTPUTS).chain(BRAKE_OUTPUTS);
    names.enumerate().find(|(_, n)| *n == name).map(|(k, _)| k).expect("a recorded signal")
}

/// How the valve and the brake are coupled (the brake's `coupling`, set by the caller).
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum Coupling {
    /// The valve's rig piston is the brake's: `F_load` from the brake.
    #[default]
    Rig,
    /// The valve's hydraulic brake port: the wave `brake_port.c` against `p`, `q`.
    Port,
}

fn yes() -> bool {
    true
}
fn one() -> usize {
    1
}

/// One run: `master.run`'s arguments, the brake's parameters by the compiled FMU's names.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// Echoed in the row.
    #[serde(default)]
    pub key: Option<serde_json::Value>,
    pub h: f64,
    pub t_end: f64,
    /// m/s, the brake's `aircraft.v0`.
    pub v0: f64,
    /// The brake's `runway` (1 dry, 2 wet, 3 snow, 4 icy).
    pub surface: i32,
    /// The valve's `valve` (its `ValveType` item).
    pub valve: i32,
    #[serde(default)]
    pub coupling: Coupling,
    #[serde(default = "yes")]
    pub antiskid: bool,
    #[serde(default)]
    pub fixed_current: Option<f64>,
    /// Pa; the valve's start value if absent.
    #[serde(default)]
    pub p_supply: Option<f64>,
    /// N, the valve's `F_load` at initialization; the brake's `pistons.F_return0` (given or its
    /// start) if absent, as the master's wheel preload.
    #[serde(default)]
    pub preload: Option<f64>,
    #[serde(default = "one")]
    pub record_every: usize,
    /// Set in the valve's initialization mode after valve, supply, current and load.
    #[serde(default)]
    pub valve_parameters: BTreeMap<String, f64>,
    /// Set on the brake right after instantiation (`CompiledWheel`: `coupling`, `pistons.n`
    /// and Wheel.py's values under the compiled names; `CompiledBrake`: `coupling`, the
    /// wheel's values).
    #[serde(default)]
    pub brake_parameters: BTreeMap<String, f64>,
    /// Set in the brake's initialization mode after `aircraft.v0` and `runway` (port: with
    /// them, after `brake_port.Zc`, in one call).
    #[serde(default)]
    pub wheel_parameters: BTreeMap<String, f64>,
    #[serde(default)]
    pub antiskid_gains: Gains,
    #[serde(default)]
    pub v_stop: f64,
    /// The campaign's metrics for this run (and a run that does not stop is a failure).
    #[serde(default)]
    pub metrics: Option<Efficiency>,
    /// Return every recorded signal.
    #[serde(default)]
    pub signals: bool,
}

/// What a run gives: the recorded samples, the seconds in the valve's and the brake's calls
/// (set, step, get), or the failure.
pub struct Outcome {
    pub samples: Vec<[f64; COLUMNS]>,
    pub time_valve: f64,
    pub time_brake: f64,
}

/// The valve, then the brake, instantiated, initialised and run (`master.run`).
pub fn run(valve_fmu: &Fmu, brake_fmu: &Fmu, run: &Run) -> Result<Outcome, String> {
    if run.coupling == Coupling::Port {
        return crate::port::run(valve_fmu, brake_fmu, run);
    }
    let mut valve = valve_fmu.instantiate("valve")?;
    let mut brake = brake_fmu.instantiate("wheel")?;
    brake.set_values(run.brake_parameters.iter().map(|(n, v)| (n.as_str(), *v)))?;
    initialise_valve(&mut valve, run, preload(brake_fmu, run)?)?;
    initialise_brake(&mut brake, run)?;
    let mut law = AntiSkidLaw::new(run.antiskid_gains);
    rollout(&mut valve, &mut brake, &mut law, run)
}

fn preload(brake: &Fmu, run: &Run) -> Result<f64, String> {
    let name = "pistons.F_return0";
    match (run.preload, run.brake_parameters.get(name)) {
        (Some(p), _) | (None, Some(&p)) => Ok(p),
        (None, None) => brake.variable(name)?.start.ok_or_else(|| format!("{name} has no start value")),
    }
}

/// `initialise_valve`: no internal load spring, the preload as its load, then the parameters.
fn initialise_valve(valve: &mut Instance, run: &Run, preload: f64) -> Result<(), String> {
    let fmu = valve.fmu;
    valve.setup_experiment(0.0)?;
    valve.enter_initialization_mode()?;
    valve.set_integer(&[fmu.variable("valve")?.vr], &[run.valve])?;
    let supply = match run.p_supply {
        Some(p) => p,
        None => fmu.variable("p_supply")?.start.ok_or("p_supply has no start value")?,
    };
    let names = ["actuator.Kg", "p_supply", "current", "F_load"];
    let vr = names.iter().map(|n| fmu.variable(n).map(|v| v.vr)).collect::<Result<Vec<_>, _>>()?;
    valve.set_real(&vr, &[0.0, supply, 0.0, preload])?;
    valve.set_values(run.valve_parameters.iter().map(|(n, v)| (n.as_str(), *v)))?;
    valve.exit_initialization_mode()
}

/// `initialise_wheel`: the aircraft speed, the runway, then the parameters.
fn initialise_brake(brake: &mut Instance, run: &Run) -> Result<(), String> {
    let fmu = brake.fmu;
    brake.setup_experiment(0.0)?;
    brake.enter_initialization_mode()?;
    brake.set_real(&[fmu.variable("aircraft.v0")?.vr], &[run.v0])?;
    brake.set_integer(&[fmu.variable("runway")?.vr], &[run.surface])?;
    brake.set_values(run.wheel_parameters.iter().map(|(n, v)| (n.as_str(), *v)))?;
    brake.exit_initialization_mode()
}

/// Value references of the coupled variables.
struct Refs {
    valve_out: Vec<u32>,
    brake_out: Vec<u32>,
    brake_in: [u32; 3],
    valve_in: [u32; 2],
}

impl Refs {
    fn new(valve: &Fmu, brake: &Fmu) -> Result<Refs, String> {
        let vrs = |fmu: &Fmu, names: &[&str]| {
            names.iter().map(|n| fmu.variable(n).map(|v| v.vr)).collect::<Result<Vec<u32>, String>>()
        };
        let brake_in = vrs(brake, &["p_brake", "y_piston", "v_piston"])?;
        let valve_in = vrs(valve, &["current", "F_load"])?;
        Ok(Refs {
            valve_out: vrs(valve, &VALVE_OUTPUTS)?,
            brake_out: vrs(brake, &BRAKE_OUTPUTS)?,
            brake_in: [brake_in[0], brake_in[1], brake_in[2]],
            valve_in: [valve_in[0], valve_in[1]],
        })
    }
}

/// A sample: time, current, the first four (valve or brake) outputs, the brake's 15.
pub fn sample(t: f64, i_cmd: f64, first: [f64; 4], brake: &[f64; BRAKE_OUTPUTS.len()]) -> [f64; COLUMNS] {
    let mut sample = [0.0; COLUMNS];
    sample[0] = t;
    sample[1] = i_cmd;
    sample[2..6].copy_from_slice(&first);
    sample[6..].copy_from_slice(brake);
    sample
}

/// `Rollout.run`: the coupled steps, every `record_every`-th sample recorded.
fn rollout(valve: &mut Instance, brake: &mut Instance, law: &mut AntiSkidLaw, run: &Run) -> Result<Outcome, String> {
    let refs = Refs::new(valve.fmu, brake.fmu)?;
    let (slip, a_wheel, v, f, f_dot) = (3, 5, 0, 6, 7); // in BRAKE_OUTPUTS
    let n = (run.t_end / run.h).round() as usize;
    let (mut vo, mut bo) = ([0.0; VALVE_OUTPUTS.len()], [0.0; BRAKE_OUTPUTS.len()]);
    valve.get_real(&refs.valve_out, &mut vo)?;
    brake.get_real(&refs.brake_out, &mut bo)?;
    let mut out = Outcome { samples: Vec::with_capacity(n / run.record_every + 1), time_valve: 0.0, time_brake: 0.0 };
    for k in 0..=n {
        let t = k as f64 * run.h;
        let mut i_cmd = if run.antiskid { law.command(t, run.h, bo[slip], bo[a_wheel], bo[v]) } else { law.pedal(t) };
        if let Some(i) = run.fixed_current {
            i_cmd = i;
        }
        if k % run.record_every == 0 {
            out.samples.push(sample(t, i_cmd, vo, &bo));
        }
        if k == n || bo[v] <= run.v_stop {
            break;
        }
        let t0 = Instant::now();
        brake.set_real(&refs.brake_in, &vo[..3])?;
        brake.do_step(t, run.h)?;
        brake.get_real(&refs.brake_out, &mut bo)?;
        let t1 = Instant::now();
        valve.set_real(&refs.valve_in, &[i_cmd, bo[f]])?;
        valve.set_real_input_derivative(refs.valve_in[1], bo[f_dot])?;
        valve.do_step(t, run.h)?;
        valve.get_real(&refs.valve_out, &mut vo)?;
        out.time_brake += (t1 - t0).as_secs_f64();
        out.time_valve += t1.elapsed().as_secs_f64();
    }
    Ok(out)
}

/// The row of one run as JSON: the key, the status ("ok" or "failed: <kind>: <message>
/// (<the FMUs' messages>)"), the metrics if asked for (null where NaN or failed), the
/// seconds in the valve, the brake and the rest (`time_master`: instantiation,
/// initialisation, the loop, the law, freeing, the metrics), the samples, and every signal
/// if asked for.
pub fn row(valve: &Fmu, brake: &Fmu, line: &str) -> serde_json::Value {
    let t0 = Instant::now();
    Messages::take();
    let parsed: Result<Run, String> = serde_json::from_str(line).map_err(|e| format!("InputError: {e}"));
    let key = parsed.as_ref().ok().and_then(|r| r.key.clone()).unwrap_or(serde_json::Value::Null);
    let mut out = serde_json::json!({ "key": key });
    let result = parsed.and_then(|r| {
        let outcome = run(valve, brake, &r).map_err(|e| format!("FmiError: {e}"))?;
        let m = match &r.metrics {
            Some(e) => Some(metrics(&outcome.samples, r.v_stop, r.t_end, e, &r.antiskid_gains)?),
            None => None,
        };
        Ok((r, outcome, m))
    });
    let (valve_s, brake_s) = match result {
        Ok((r, outcome, m)) => {
            out["status"] = "ok".into();
            out["samples"] = outcome.samples.len().into();
            if let Some(m) = m {
                put_metrics(&mut out, &m);
            }
            if r.signals {
                out["signals"] = signals(&outcome.samples);
            }
            (outcome.time_valve, outcome.time_brake)
        }
        Err(e) => {
            let said = Messages::take();
            let notes = if said.is_empty() { String::new() } else { format!(" ({})", said.join(" | ")) };
            out["status"] = format!("failed: {e}{notes}").into();
            (0.0, 0.0)
        }
    };
    let wall = t0.elapsed().as_secs_f64();
    out["time_valve"] = valve_s.into();
    out["time_wheel"] = brake_s.into();
    out["time_master"] = (wall - valve_s - brake_s).into();
    out
}

fn put_metrics(out: &mut serde_json::Value, m: &Metrics) {
    for (name, value) in [
        ("stop_distance", m.stop_distance),
        ("stop_time", m.stop_time),
        ("antiskid_efficiency", m.antiskid_efficiency),
        ("p_brake_max", m.p_brake_max),
        ("locked_fraction", m.locked_fraction),
    ] {
        out[name] = if value.is_finite() { value.into() } else { serde_json::Value::Null };
    }
}

fn signals(samples: &[[f64; COLUMNS]]) -> serde_json::Value {
    let names = ["time", "current"].into_iter().chain(VALVE_OUTPUTS).chain(BRAKE_OUTPUTS);
    let map = names.enumerate().map(|(k, n)| (n.to_string(), samples.iter().map(|s| s[k]).collect::<Vec<_>>().into()));
    serde_json::Value::Object(map.collect())
}
