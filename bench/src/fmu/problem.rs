//! The benchmark problems (the 40 mA step, the 40 mA ramp), through the C ABI and in-process.

use std::time::{Duration, Instant};

use crate::ramp;
use brake_pressure_servo_valve::interface::{Inputs, Parameters};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use brake_pressure_servo_valve::solver::Statistics;

use super::abi::{Api, Inst};

/// A benchmark problem from the equilibrium at 0 mA (15 MPa supply, no load).
#[derive(Clone, Copy)]
pub enum Problem {
    /// 0 -> 40 mA at t = 0, to 3 s, in `n` equal doSteps.
    Step(usize),
    /// 0 -> 40 mA over 1.5 s, hold 1.5 s, back over 1.5 s, in `n` equal doSteps. `true`:
    /// the current's slope is passed with fmi2SetRealInputDerivatives (the exact ramp);
    /// `false`: the value at the start of each step is held (as fmpy does).
    Ramp(bool, usize),
}

impl Problem {
    pub fn name(self) -> String {
        match self {
            Problem::Step(1) => "40 mA step, 1 doStep of 3 s".into(),
            Problem::Step(n) => format!("40 mA step, {n} doSteps of {} ms", 3000.0 / n as f64),
            Problem::Ramp(slope, n) => format!(
                "40 mA ramp, {n} doSteps of {} ms, input {}",
                4500.0 / n as f64,
                if slope { "slope set" } else { "held per step" }
            ),
        }
    }
    pub fn key(self) -> String {
        match self {
            Problem::Step(n) => format!("step_{n}"),
            Problem::Ramp(true, 4500) => "ramp_slope".into(),
            Problem::Ramp(false, 4500) => "ramp_held".into(),
            Problem::Ramp(slope, n) => format!("ramp_{}_{n}", if slope { "slope" } else { "held" }),
        }
    }
    pub fn t_end(self) -> f64 {
        match self {
            Problem::Step(_) => 3.0,
            Problem::Ramp(..) => 4.5,
        }
    }
    pub fn steps(self) -> usize {
        match self {
            Problem::Step(n) => n,
            Problem::Ramp(_, n) => n,
        }
    }

    /// Run on an initialized instance at t = 0; returns the final p_brake.
    pub fn run(self, inst: &Inst) -> f64 {
        let n = self.steps();
        let h = self.t_end() / n as f64;
        if let Problem::Step(_) = self {
            inst.set_current(0.04, None);
        }
        for k in 0..n {
            let t = k as f64 * h;
            match self {
                Problem::Step(_) => {}
                Problem::Ramp(slope, _) => {
                    let (i, s) = ramp(t);
                    inst.set_current(i, slope.then_some(s));
                }
            }
            inst.step(t, h);
        }
        inst.p_brake()
    }

    /// The same problem in-process, for the integrator's counters.
    pub fn counters(self, segments: i32) -> Statistics {
        self.in_process(segments, 1e-6, false).stats
    }

    /// Communication steps per 1 ms point of the accuracy metric (1 when a step is 1 ms or
    /// longer: then every communication point, for the single call of 3 s its end).
    fn metric_every(self) -> usize {
        let h = self.t_end() / self.steps() as f64;
        ((1e-3 / h).round() as usize).max(1)
    }

    /// The problem through an in-process `Simulation` with `rtol`, with exactly the input
    /// handling of [`Problem::run`]. With `record`: p_brake and the state at the metric's
    /// points (outside the timed part; without it the wall time is that of the bare run).
    pub fn in_process(self, segments: i32, rtol: f64, record: bool) -> InProcess {
        let mut params = Parameters::default();
        params.brake_line.segments = segments;
        params.return_line.segments = segments;
        params.solver.rtol = rtol;
        if rtol < 1e-6 {
            // The references: no step limit within a doStep (the one of 3 s).
            params.solver.max_steps = params.solver.max_steps.max(10_000_000);
        }
        let mut sim = Simulation::<Valve>::new(params).expect("simulation");
        sim.initialize(0.0, Inputs::default()).expect("initialize");
        let n = self.steps();
        let h = self.t_end() / n as f64;
        let every = self.metric_every();
        let (mut p_brake, mut states) = (Vec::new(), Vec::new());
        let mut excluded = Duration::ZERO;
        let t0 = Instant::now();
        if let Problem::Step(_) = self {
            sim.set_inputs(Inputs { current: 0.04, ..Inputs::default() }, Inputs::ZERO);
        }
        for k in 0..n {
            let t = k as f64 * h;
            if let Problem::Ramp(slope, _) = self {
                let (i, s) = ramp(t);
                let s = if slope { s } else { 0.0 };
                sim.set_inputs(Inputs { current: i, ..Inputs::default() }, Inputs { current: s, ..Inputs::ZERO });
            }
            // fmi2DoStep(t, h) ends on t + h (not always (k + 1)·h in floating point).
            sim.advance(t + h).expect("advance");
            if record && (k + 1) % every == 0 {
                let r = Instant::now();
                p_brake.push(sim.outputs().p_brake);
                states.push(sim.state().to_vec());
                excluded += r.elapsed();
            }
        }
        let wall = t0.elapsed() - excluded;
        InProcess { stats: sim.stats(), p_brake, states, wall, p_end: sim.outputs().p_brake }
    }
}

/// An in-process run (see [`Problem::in_process`]).
pub struct InProcess {
    pub stats: Statistics,
    /// p_brake [Pa] and the state at the metric's points (empty unless recorded).
    pub p_brake: Vec<f64>,
    pub states: Vec<Vec<f64>>,
    pub wall: Duration,
    pub p_end: f64,
}

/// Best wall time of `reps` runs (at least one, at most as many as fit in `budget`), each
/// on a fresh instance (instantiation and initialization not timed).
pub fn best_time(
    api: Api,
    problem: Problem,
    segments: i32,
    budget: Duration,
    max_reps: usize,
) -> (Duration, usize, f64) {
    let started = Instant::now();
    let mut best = Duration::MAX;
    let mut reps = 0;
    let mut p_end = f64::NAN;
    while reps < max_reps && (reps == 0 || started.elapsed() < budget) {
        let inst = Inst::new(api, segments);
        let t0 = Instant::now();
        let p = problem.run(&inst);
        best = best.min(t0.elapsed());
        assert!(p.is_finite());
        p_end = p;
        reps += 1;
    }
    (best, reps, p_end)
}
