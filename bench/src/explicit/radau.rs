//! Radau5 through `Simulation`: the references (rtol 1e-10) and the runs compared against.

use std::time::Instant;

use brake_pressure_servo_valve::interface::{Inputs, Parameters};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use brake_pressure_servo_valve::solver::Statistics;

use super::problem::Problem;

/// One run of Radau5 through `Simulation`.
pub struct RadauRun {
    /// (1 ms index, p_brake) at the 1 ms points that are communication points.
    pub points: Vec<(usize, f64)>,
    /// The state at each of those points.
    pub states: Vec<Vec<f64>>,
    pub stats: Statistics,
    /// Wall time in s, recording the points excluded.
    pub wall: f64,
}

/// Radau5 at `rtol` over the first `n_comm` communication steps of `problem`.
pub fn radau(problem: Problem, rtol: f64, n_comm: usize) -> RadauRun {
    let mut params = Parameters::default();
    params.solver.rtol = rtol;
    let mut sim = Simulation::<Valve>::new(params).expect("simulation");
    sim.initialize(0.0, Inputs::default()).expect("initialize");
    let h = problem.h_comm();
    let mut points = Vec::new();
    let mut states = Vec::new();
    let t0 = Instant::now();
    let mut wall_excluded = 0.0;
    for k in 0..n_comm {
        let (u, s) = problem.inputs(k);
        sim.set_inputs(u, Inputs { current: s, ..Inputs::ZERO });
        sim.advance((k + 1) as f64 * h).expect("advance");
        if let Some(ms) = problem.ms_point(k) {
            let r = Instant::now();
            points.push((ms, sim.outputs().p_brake));
            states.push(sim.state().to_vec());
            wall_excluded += r.elapsed().as_secs_f64();
        }
    }
    let wall = t0.elapsed().as_secs_f64() - wall_excluded;
    RadauRun { points, states, stats: sim.stats(), wall }
}

/// Max |p_brake − ref| over the points.
pub fn max_error(points: &[(usize, f64)], reference: &[f64]) -> f64 {
    points.iter().map(|&(ms, p)| (p - reference[ms]).abs()).fold(0.0, f64::max)
}

/// A problem's reference, Radau5 at rtol 1e-10 from the equilibrium `x0`.
pub struct Reference {
    pub problem: Problem,
    /// p_brake at the 1 ms points (index in ms; 0: t = 0) that are communication points.
    pub p_brake: Vec<f64>,
    /// The state at 1 ms, 2 ms, ... (those points).
    pub states: Vec<Vec<f64>>,
}

impl Reference {
    /// Over the first `n_comm` communication steps of `problem`.
    pub fn new(valve: &Valve, x0: &[f64], problem: Problem, n_comm: usize) -> Reference {
        let r = radau(problem, 1e-10, n_comm);
        let mut p_brake = vec![0.0; r.points.len() + 1];
        p_brake[0] = valve.outputs(x0, &problem.inputs(0).0).p_brake;
        for &(ms, pb) in &r.points {
            p_brake[ms] = pb;
        }
        Reference { problem, p_brake, states: r.states }
    }
}

/// Radau5 at rtol 1e-6 on a problem, what the explicit integrators are compared against.
#[derive(Clone, Copy)]
pub struct Baseline {
    pub problem: Problem,
    /// Max |p_brake − ref| in Pa over the 1 ms points.
    pub err: f64,
    pub stats: Statistics,
    /// Best wall time in s of `reps` runs.
    pub wall: f64,
    pub reps: usize,
}

impl Baseline {
    /// Over the first `n_comm` communication steps of `problem`, against `reference`; the
    /// best of up to 20 runs within 1.5 s (`quick`: 0.3 s).
    pub fn new(problem: Problem, n_comm: usize, reference: &[f64], quick: bool) -> Baseline {
        let first = radau(problem, 1e-6, n_comm);
        let err = max_error(&first.points, reference);
        let mut wall = first.wall;
        let t0 = Instant::now();
        let mut reps = 1;
        while reps < 20 && t0.elapsed().as_secs_f64() < if quick { 0.3 } else { 1.5 } {
            wall = wall.min(radau(problem, 1e-6, n_comm).wall);
            reps += 1;
        }
        Baseline { problem, err, stats: first.stats, wall, reps }
    }
}
