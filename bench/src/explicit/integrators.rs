//! The fixed-step explicit integrators (forward Euler, classical RK4) on the valve's
//! right-hand side, with the problems' communication steps and error metric.

use std::time::Instant;

use brake_pressure_servo_valve::interface::Inputs;
use brake_pressure_servo_valve::model::Valve;
use nalgebra::Complex;

use super::problem::Problem;

/// A fixed-step explicit integrator.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Method {
    Euler,
    Rk4,
}

impl Method {
    pub fn name(self) -> &'static str {
        match self {
            Method::Euler => "forward Euler",
            Method::Rk4 => "RK4",
        }
    }
    pub fn order(self) -> f64 {
        match self {
            Method::Euler => 1.0,
            Method::Rk4 => 4.0,
        }
    }
    pub fn stages(self) -> u64 {
        match self {
            Method::Euler => 1,
            Method::Rk4 => 4,
        }
    }
    /// |R(z)| of the stability function.
    pub fn amplification(self, z: Complex<f64>) -> f64 {
        let one = Complex::new(1.0, 0.0);
        match self {
            Method::Euler => (one + z).norm(),
            Method::Rk4 => (one + z * (one + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))).norm(),
        }
    }
}

/// One run of an explicit integrator.
#[derive(Clone, Debug)]
pub struct ExplicitRun {
    /// The step used (the request fitted to the communication step).
    pub h: f64,
    /// Max |p_brake − ref| over the 1 ms points reached.
    pub err: f64,
    /// Right-hand-side evaluations.
    pub rhs: u64,
    /// Wall time in s.
    pub wall: f64,
    /// Reached the end with finite states and every error below the abort threshold.
    pub ok: bool,
    /// Time reached (the end, or where the run was stopped).
    pub t_reached: f64,
}

/// The explicit integrators on the valve from `x0`, against the reference p_brake at the
/// 1 ms points (index in ms).
pub struct Explicit<'a> {
    pub valve: &'a Valve,
    pub x0: Vec<f64>,
    pub reference: &'a [f64],
}

/// Scratch of the classical fourth-order Runge-Kutta step.
pub struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Rk4 {
    pub fn new(n: usize) -> Rk4 {
        Rk4 { k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]], tmp: vec![0.0; n] }
    }

    /// One step of size `h` from `(t, x)`, the inputs at time `t` given by `u`.
    pub fn step(&mut self, valve: &Valve, x: &mut [f64], u: impl Fn(f64) -> Inputs, t: f64, h: f64) {
        let [k1, k2, k3, k4] = &mut self.k;
        let tmp = &mut self.tmp;
        valve.derivatives(x, &u(t), k1);
        for i in 0..x.len() {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        valve.derivatives(tmp, &u(t + 0.5 * h), k2);
        for i in 0..x.len() {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        valve.derivatives(tmp, &u(t + 0.5 * h), k3);
        for i in 0..x.len() {
            tmp[i] = x[i] + h * k3[i];
        }
        valve.derivatives(tmp, &u(t + h), k4);
        for i in 0..x.len() {
            x[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }
}

impl Explicit<'_> {
    /// Integrate `problem` over its first `n_comm` communication steps with `method` at the
    /// step `h_request` fitted to the communication step; stop at the first non-finite state
    /// or at the first 1 ms point with an error above `abort` [Pa].
    pub fn run(&self, method: Method, h_request: f64, problem: Problem, n_comm: usize, abort: f64) -> ExplicitRun {
        let n = self.x0.len();
        let hc = problem.h_comm();
        let nsub = ((hc / h_request) * (1.0 - 1e-12)).ceil().max(1.0) as u64;
        let h = hc / nsub as f64;
        let mut x = self.x0.clone();
        let (mut k1, mut rk4) = (vec![0.0; n], Rk4::new(n));
        let mut rhs = 0u64;
        let mut err: f64 = 0.0;
        let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
        let t0 = Instant::now();
        let stopped =
            |err, rhs, t_reached| ExplicitRun { h, err, rhs, wall: t0.elapsed().as_secs_f64(), ok: false, t_reached };
        for k in 0..n_comm {
            let tk = k as f64 * hc;
            let (base, slope) = problem.inputs(k);
            let u = |t: f64| Inputs { current: base.current + slope * (t - tk), ..base };
            for j in 0..nsub {
                let t = tk + j as f64 * h;
                match method {
                    Method::Euler => {
                        self.valve.derivatives(&x, &u(t), &mut k1);
                        for i in 0..n {
                            x[i] += h * k1[i];
                        }
                    }
                    Method::Rk4 => rk4.step(self.valve, &mut x, u, t, h),
                }
                rhs += method.stages();
                if j % 4096 == 4095 && !finite(&x) {
                    return stopped(f64::INFINITY, rhs, t + h);
                }
            }
            let t_end = (k + 1) as f64 * hc;
            if !finite(&x) {
                return stopped(f64::INFINITY, rhs, t_end);
            }
            if let Some(ms) = problem.ms_point(k) {
                let p = self.valve.outputs(&x, &u(t_end)).p_brake;
                err = err.max((p - self.reference[ms]).abs());
                #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN error aborts too
                if !(err <= abort) {
                    return stopped(err, rhs, t_end);
                }
            }
        }
        ExplicitRun { h, err, rhs, wall: t0.elapsed().as_secs_f64(), ok: true, t_reached: n_comm as f64 * hc }
    }
}
