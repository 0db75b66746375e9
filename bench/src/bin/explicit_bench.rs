//! How fast would the valve's benchmark problems be with a fixed-step explicit integrator
//! (forward Euler, classical RK4), at the largest step that is stable and as accurate as
//! the crate's Radau5 at rtol 1e-6?
//!
//! Problems (as in `fmu_bench`): the 40 mA step at t = 0 from the equilibrium at 0 mA over
//! 3 s (15 MPa supply, no load) with communication steps of 1 ms, 0.1 ms and one of 3 s,
//! and the 40 mA ramp over 4.5 s with 1 ms communication steps, the current extrapolated
//! linearly within each communication step. A fixed step h is fitted to the communication
//! step H as H / ceil(H / h).
//!
//! Error of a run: max over the 1 ms points of |p_brake − p_brake_ref| [Pa], the reference
//! being `Simulation` at rtol 1e-10 (for the single 3 s call: the final value only).
//!
//! `explicit_bench [--quick]` prints a Markdown section on stdout, progress on stderr.
//! With `--quick` the step sizes are searched on the first 0.3 s of the 1 ms step and the
//! ramp and only those windows are run (about 5 s instead of about 1 min).
//! `explicit_bench --spectrum` prints, on stderr, the eigenvalues of the Jacobian at the
//! sampled states with their Euler and RK4 step limits and dominant states, and no table.

use std::time::Instant;

use brake_pressure_servo_valve::interface::{Inputs, Parameters};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::simulation::Simulation;
use brake_pressure_servo_valve::solver::Statistics;
use nalgebra::{Complex, DMatrix, DVector};

// --- problems ----------------------------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Debug)]
enum Problem {
    /// 0 -> 40 mA at t = 0, to 3 s, in `n` equal communication steps.
    Step(usize),
    /// 0 -> 40 mA over 1.5 s, hold 1.5 s, back over 1.5 s; 1 ms communication steps with
    /// the current's slope set (linear extrapolation within each step).
    Ramp,
}

use bpsv_bench::ramp;

impl Problem {
    fn name(self) -> String {
        match self {
            Problem::Step(1) => "40 mA step, 1 call of 3 s".into(),
            Problem::Step(n) => format!("40 mA step, {n} × {} ms", 3000.0 / n as f64),
            Problem::Ramp => "40 mA ramp, 4500 × 1 ms, slope set".into(),
        }
    }
    fn t_end(self) -> f64 {
        match self {
            Problem::Step(_) => 3.0,
            Problem::Ramp => 4.5,
        }
    }
    fn comm_steps(self) -> usize {
        match self {
            Problem::Step(n) => n,
            Problem::Ramp => 4500,
        }
    }
    fn h_comm(self) -> f64 {
        self.t_end() / self.comm_steps() as f64
    }
    /// Communication steps within a window of `window` seconds from t = 0 (all of them for
    /// a single call).
    fn comm_steps_in(self, window: f64) -> usize {
        ((window / self.h_comm()).round() as usize).clamp(1, self.comm_steps())
    }
    /// Inputs at the start of communication step `k` and the current's slope within it.
    fn inputs(self, k: usize) -> (Inputs, f64) {
        match self {
            Problem::Step(_) => (Inputs { current: 0.04, ..Inputs::default() }, 0.0),
            Problem::Ramp => {
                let (i, s) = ramp(k as f64 * self.h_comm());
                (Inputs { current: i, ..Inputs::default() }, s)
            }
        }
    }
    /// The 1 ms point (index in ms) that the end of communication step `k` falls on, if any.
    fn ms_point(self, k: usize) -> Option<usize> {
        let per_ms = 1e-3 / self.h_comm();
        if per_ms >= 1.0 {
            let per = per_ms.round() as usize;
            (k + 1).is_multiple_of(per).then_some((k + 1) / per)
        } else {
            Some(((k + 1) as f64 * self.h_comm() * 1e3).round() as usize)
        }
    }
}

// --- Radau5 through Simulation -----------------------------------------------------------

struct RadauRun {
    /// (1 ms index, p_brake) at the 1 ms points that are communication points.
    points: Vec<(usize, f64)>,
    /// The state at each of those points.
    states: Vec<Vec<f64>>,
    stats: Statistics,
    wall: f64,
}

fn radau(problem: Problem, rtol: f64, n_comm: usize) -> RadauRun {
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

fn max_error(points: &[(usize, f64)], reference: &[f64]) -> f64 {
    points.iter().map(|&(ms, p)| (p - reference[ms]).abs()).fold(0.0, f64::max)
}

// --- explicit integrators ----------------------------------------------------------------

#[derive(Clone, Copy, PartialEq, Debug)]
enum Method {
    Euler,
    Rk4,
}

impl Method {
    fn name(self) -> &'static str {
        match self {
            Method::Euler => "forward Euler",
            Method::Rk4 => "RK4",
        }
    }
    fn order(self) -> f64 {
        match self {
            Method::Euler => 1.0,
            Method::Rk4 => 4.0,
        }
    }
    fn stages(self) -> u64 {
        match self {
            Method::Euler => 1,
            Method::Rk4 => 4,
        }
    }
    /// |R(z)| of the stability function.
    fn amplification(self, z: Complex<f64>) -> f64 {
        let one = Complex::new(1.0, 0.0);
        match self {
            Method::Euler => (one + z).norm(),
            Method::Rk4 => (one + z * (one + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))).norm(),
        }
    }
}

#[derive(Clone, Debug)]
struct ExplicitRun {
    /// The step used (the request fitted to the communication step).
    h: f64,
    /// Max |p_brake − ref| over the 1 ms points reached.
    err: f64,
    rhs: u64,
    wall: f64,
    /// Reached the end with finite states and every error below the abort threshold.
    ok: bool,
    /// Time reached (the end, or where the run was stopped).
    t_reached: f64,
}

struct Explicit<'a> {
    valve: &'a Valve,
    x0: Vec<f64>,
    reference: &'a [f64],
}

/// Scratch of the classical fourth-order Runge-Kutta step.
struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Rk4 {
    fn new(n: usize) -> Rk4 {
        Rk4 { k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]], tmp: vec![0.0; n] }
    }

    /// One step of size `h` from `(t, x)`, the inputs at time `t` given by `u`.
    fn step(&mut self, valve: &Valve, x: &mut [f64], u: impl Fn(f64) -> Inputs, t: f64, h: f64) {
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
    fn run(&self, method: Method, h_request: f64, problem: Problem, n_comm: usize, abort: f64) -> ExplicitRun {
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
                    return ExplicitRun {
                        h,
                        err: f64::INFINITY,
                        rhs,
                        wall: t0.elapsed().as_secs_f64(),
                        ok: false,
                        t_reached: t + h,
                    };
                }
            }
            let t_end = (k + 1) as f64 * hc;
            if !finite(&x) {
                return ExplicitRun {
                    h,
                    err: f64::INFINITY,
                    rhs,
                    wall: t0.elapsed().as_secs_f64(),
                    ok: false,
                    t_reached: t_end,
                };
            }
            if let Some(ms) = problem.ms_point(k) {
                let p = self.valve.outputs(&x, &u(t_end)).p_brake;
                err = err.max((p - self.reference[ms]).abs());
                #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN error aborts too
                if !(err <= abort) {
                    return ExplicitRun { h, err, rhs, wall: t0.elapsed().as_secs_f64(), ok: false, t_reached: t_end };
                }
            }
        }
        ExplicitRun { h, err, rhs, wall: t0.elapsed().as_secs_f64(), ok: true, t_reached: n_comm as f64 * hc }
    }
}

/// Largest h (to a ratio of `1 + tol`) for which `test(h)` passes, by bisection in log(h),
/// bracketed from `h0` by factors of `grow`. Returns the passing run at that h, the
/// smallest failing h tried and the number of runs.
fn largest_passing(
    h0: f64,
    grow: f64,
    tol: f64,
    mut test: impl FnMut(f64) -> ExplicitRun,
) -> (ExplicitRun, f64, usize) {
    let mut runs = 0;
    let mut try_h = |h: f64, runs: &mut usize| {
        *runs += 1;
        test(h)
    };
    let first = try_h(h0, &mut runs);
    let (mut lo, mut hi) = if first.ok {
        let mut lo = first;
        loop {
            let h = lo.h * grow;
            let r = try_h(h, &mut runs);
            if !r.ok {
                break (lo, r.h);
            }
            lo = r;
        }
    } else {
        let mut hi = first.h;
        loop {
            let h = hi / grow;
            let r = try_h(h, &mut runs);
            if r.ok {
                break (r, hi);
            }
            hi = r.h;
            assert!(hi > 1e-12, "no passing step found");
        }
    };
    while hi / lo.h > 1.0 + tol {
        let h = (lo.h * hi).sqrt();
        let r = try_h(h, &mut runs);
        if r.h >= hi || r.h <= lo.h {
            break; // the fitted step cannot be refined further
        }
        if r.ok {
            lo = r;
        } else {
            hi = r.h;
        }
    }
    (lo, hi, runs)
}

// --- spectrum ----------------------------------------------------------------------------

/// Central-difference Jacobian of the RHS at `x` (column-major).
fn jacobian(valve: &Valve, x: &[f64], u: &Inputs) -> DMatrix<f64> {
    let n = x.len();
    let nominal = valve.nominal();
    let mut jac = DMatrix::zeros(n, n);
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut xp = x.to_vec();
    for j in 0..n {
        let d = f64::EPSILON.cbrt() * x[j].abs().max(nominal[j]);
        xp[j] = x[j] + d;
        valve.derivatives(&xp, u, &mut fp);
        xp[j] = x[j] - d;
        valve.derivatives(&xp, u, &mut fm);
        xp[j] = x[j];
        for i in 0..n {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * d);
        }
    }
    jac
}

/// The Jacobian in nominal-scaled states, D⁻¹ J D with D = diag(nominal): the same
/// eigenvalues, entries of comparable size (the unscaled matrix spans some 30 orders of
/// magnitude, on which the Schur iteration loses the eigenvalues), eigenvectors in
/// nominal units.
fn scaled_jacobian(valve: &Valve, x: &[f64], u: &Inputs) -> DMatrix<f64> {
    let nominal = valve.nominal();
    let mut jac = jacobian(valve, x, u);
    let n = x.len();
    for j in 0..n {
        for i in 0..n {
            jac[(i, j)] *= nominal[j] / nominal[i];
        }
    }
    jac
}

/// Largest h with |R(hλ)| <= 1 on (0, h] along the ray of λ (None: no limit or Re λ >= 0).
fn ray_limit(method: Method, lambda: Complex<f64>) -> Option<f64> {
    let r = lambda.norm();
    if r < 1e-9 || lambda.re >= 0.0 {
        return None;
    }
    let dir = lambda / r;
    let bad = |s: f64| method.amplification(dir * s) > 1.0 + 1e-12;
    // |z| up to 3 covers both stability regions (Euler: 2, RK4: < 2.9).
    let mut s = 0.0;
    let ds = 1e-4;
    while s < 3.0 && !bad(s + ds) {
        s += ds;
    }
    if s >= 3.0 {
        return None;
    }
    let (mut a, mut b) = (s, s + ds);
    for _ in 0..50 {
        let m = 0.5 * (a + b);
        if bad(m) {
            b = m;
        } else {
            a = m;
        }
    }
    Some(a / r)
}

struct Limit {
    h: f64,
    lambda: Complex<f64>,
    t: f64,
    /// State with the largest nominal-scaled share of the eigenvector, and that share.
    state: String,
    share: f64,
}

/// Eigenvector of `jac` for `lambda` by inverse iteration; the state with the largest
/// |v_i| / nominal_i and its share of the sum of those.
fn dominant_state(valve: &Valve, jac: &DMatrix<f64>, lambda: Complex<f64>) -> (String, f64) {
    let n = jac.nrows();
    let mu = lambda * (1.0 + 1e-9) + Complex::new(0.0, 1e-9 * lambda.norm());
    let a = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(jac[(i, j)], 0.0) - if i == j { mu } else { Complex::new(0.0, 0.0) }
    });
    let lu = a.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..3 {
        if let Some(w) = lu.solve(&v) {
            let norm = w.norm();
            v = w / Complex::new(norm, 0.0);
        }
    }
    let w: Vec<f64> = (0..n).map(|i| v[i].norm()).collect();
    let sum: f64 = w.iter().sum();
    let (imax, wmax) = w.iter().enumerate().fold((0, 0.0), |a, (i, &x)| if x > a.1 { (i, x) } else { a });
    (valve.layout.name(imax), wmax / sum)
}

/// Smallest stable step over the states sampled along a reference trajectory.
fn predicted_limit(valve: &Valve, method: Method, samples: &[(f64, Vec<f64>, Inputs)]) -> Limit {
    let mut best = Limit { h: f64::INFINITY, lambda: Complex::new(0.0, 0.0), t: 0.0, state: String::new(), share: 0.0 };
    let mut best_jac = None;
    for (t, x, u) in samples {
        let jac = scaled_jacobian(valve, x, u);
        let eig = jac.complex_eigenvalues();
        for &l in eig.iter() {
            if let Some(h) = ray_limit(method, l) {
                if h < best.h {
                    best = Limit { h, lambda: l, t: *t, state: String::new(), share: 0.0 };
                    best_jac = Some(jac.clone());
                }
            }
        }
    }
    if let Some(jac) = best_jac {
        let (s, w) = dominant_state(valve, &jac, best.lambda);
        best.state = s;
        best.share = w;
    }
    best
}

/// For `--spectrum`: at each sample, the eigenvalues that limit the steps most (stderr).
fn dump_spectrum(valve: &Valve, samples: &[(f64, Vec<f64>, Inputs)]) {
    for (t, x, u) in samples {
        let jac = scaled_jacobian(valve, x, u);
        let mut eig: Vec<Complex<f64>> = jac.complex_eigenvalues().iter().copied().filter(|l| l.im >= 0.0).collect();
        eig.sort_by(|a, b| a.norm().partial_cmp(&b.norm()).unwrap().reverse());
        eprintln!("t = {t} s:");
        for l in eig {
            let (st, w) = dominant_state(valve, &jac, l);
            let fmt = |h: Option<f64>| h.map_or("-".to_string(), |h| format!("{h:.2e}"));
            eprintln!(
                "  {:10.3e} {:+10.3e}i  |λ| {:9.2e}  zeta {:8.1e}  Euler {:>9}  RK4 {:>9}  {st} ({:.0} %)",
                l.re,
                l.im,
                l.norm(),
                -l.re / l.norm(),
                fmt(ray_limit(Method::Euler, l)),
                fmt(ray_limit(Method::Rk4, l)),
                w * 100.0
            );
        }
    }
}

/// Eigenvalues with Re λ >= 0 (beyond round-off) at the samples: (count, largest Re).
fn unstable_modes(valve: &Valve, samples: &[(f64, Vec<f64>, Inputs)]) -> (usize, f64) {
    let mut count = 0;
    let mut max_re = f64::NEG_INFINITY;
    for (_, x, u) in samples {
        for l in scaled_jacobian(valve, x, u).complex_eigenvalues().iter() {
            max_re = max_re.max(l.re);
            if l.re > 1e-6 * l.norm().max(1.0) {
                count += 1;
            }
        }
    }
    (count, max_re)
}

// --- main --------------------------------------------------------------------------------

fn fmt_h(h: f64) -> String {
    format!("{h:.3e}")
}

struct Row {
    problem: String,
    method: String,
    h: String,
    predicted: String,
    measured: String,
    err: String,
    rhs: String,
    wall: f64,
    sim_time: f64,
    ratio: f64,
    extrapolated: bool,
}

fn print_row(r: &Row) {
    let mark = if r.extrapolated { "*" } else { "" };
    let rtf = r.sim_time / r.wall;
    let rtf = if rtf >= 10.0 {
        format!("{rtf:.0}")
    } else if rtf >= 1.0 {
        format!("{rtf:.2}")
    } else {
        format!("{rtf:.3}")
    };
    let ratio = if r.ratio >= 100.0 { format!("{:.0}", r.ratio) } else { format!("{:.1}", r.ratio) };
    println!(
        "| {} | {} | {} | {} | {} | {} | {}{mark} | {:.1}{mark} | {rtf}{mark} | {ratio}{mark} |",
        r.problem,
        r.method,
        r.h,
        r.predicted,
        r.measured,
        r.err,
        r.rhs,
        r.wall * 1e3,
    );
}

fn main() {
    let started = Instant::now();
    let quick = std::env::args().any(|a| a == "--quick");
    let window = if quick { 0.3 } else { f64::INFINITY };
    let log = |m: String| eprintln!("explicit_bench [{:6.1} s]: {m}", started.elapsed().as_secs_f64());

    let valve = Valve::new(Parameters::default()).expect("valve");
    let x0 = valve.equilibrium(&Inputs::default()).expect("equilibrium at 0 mA");

    let step = Problem::Step(3000);
    let problems: Vec<Problem> = if quick {
        vec![step, Problem::Ramp]
    } else {
        vec![step, Problem::Step(30000), Problem::Step(1), Problem::Ramp]
    };
    let n_of = |p: Problem| p.comm_steps_in(window.min(p.t_end()));

    // References (rtol 1e-10, 1 ms communication points) for the step and the ramp.
    log("references (Radau5, rtol 1e-10)".into());
    let mut refs = Vec::new();
    for p in [step, Problem::Ramp] {
        let r = radau(p, 1e-10, n_of(p));
        let mut v = vec![0.0; r.points.len() + 1];
        v[0] = valve.outputs(&x0, &p.inputs(0).0).p_brake;
        for &(ms, pb) in &r.points {
            v[ms] = pb;
        }
        refs.push((p, v, r.states));
    }
    let reference = |p: Problem| -> &Vec<f64> {
        &refs
            .iter()
            .find(|r| matches!((r.0, p), (Problem::Ramp, Problem::Ramp) | (Problem::Step(_), Problem::Step(_))))
            .unwrap()
            .1
    };

    // Radau5 at rtol 1e-6: error, counters, best wall time.
    let mut radau_rows = Vec::new();
    for &p in &problems {
        let n = n_of(p);
        let first = radau(p, 1e-6, n);
        let err = max_error(&first.points, reference(p));
        let mut wall = first.wall;
        let t0 = Instant::now();
        let mut reps = 1;
        while reps < 20 && t0.elapsed().as_secs_f64() < if quick { 0.3 } else { 1.5 } {
            wall = wall.min(radau(p, 1e-6, n).wall);
            reps += 1;
        }
        log(format!("Radau5 {}: error {err:.3e} Pa, {:.2} ms (best of {reps})", p.name(), wall * 1e3));
        radau_rows.push((p, err, first.stats, wall));
    }
    let radau_of = |p: Problem| radau_rows.iter().find(|r| r.0 == p).unwrap();

    // States along the references for the spectra: the first 20 ms densely (the transient),
    // then coarser.
    let sample_ms: Vec<usize> = vec![
        1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 75, 100, 150, 200, 300, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500,
    ];
    let samples_of = |p: Problem| -> Vec<(f64, Vec<f64>, Inputs)> {
        let states = &refs.iter().find(|r| r.0 == p).unwrap().2;
        let mut s = vec![(0.0, x0.clone(), p.inputs(0).0)];
        for &ms in &sample_ms {
            if ms <= states.len() {
                let t = ms as f64 * 1e-3;
                let u = match p {
                    Problem::Step(_) => p.inputs(0).0,
                    Problem::Ramp => Inputs { current: ramp(t).0, ..Inputs::default() },
                };
                s.push((t, states[ms - 1].clone(), u));
            }
        }
        s
    };

    let ex = |p: Problem| Explicit { valve: &valve, x0: x0.clone(), reference: reference(p) };
    let stable_abort = 1e5; // 1 % of the 10 MPa range
    let tol = 0.03;
    let mut rows: Vec<Row> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    let mut order_check = String::new();

    for p in [step, Problem::Ramp] {
        let (_, r_err, r_stats, r_wall) = *radau_of(p);
        let n = n_of(p);
        let sim_time = n as f64 * p.h_comm();
        rows.push(Row {
            problem: p.name(),
            method: "Radau5, rtol 1e-6".into(),
            h: "adaptive".into(),
            predicted: "—".into(),
            measured: "—".into(),
            err: format!("{r_err:.3e}"),
            rhs: r_stats.rhs_evaluations.to_string(),
            wall: r_wall,
            sim_time,
            ratio: 1.0,
            extrapolated: false,
        });
        let samples = samples_of(p);
        if std::env::args().any(|a| a == "--spectrum") {
            dump_spectrum(&valve, &samples);
            continue;
        }
        let (n_unstable, max_re) = unstable_modes(&valve, &samples);
        if n_unstable > 0 {
            notes.push(format!("{}: {n_unstable} eigenvalue(s) with Re λ > 0 at the sampled states (largest Re λ = {max_re:.3e} 1/s), ignored for the predicted limit.", p.name()));
        }
        for method in [Method::Euler, Method::Rk4] {
            let lim = predicted_limit(&valve, method, &samples);
            log(format!(
                "{} {}: predicted stability limit {:.3e} s (λ = {:.3e}{:+.3e}i at t = {} s, mostly {} ({:.0} %))",
                p.name(),
                method.name(),
                lim.h,
                lim.lambda.re,
                lim.lambda.im,
                lim.t,
                lim.state,
                lim.share * 100.0
            ));
            if method == Method::Euler || p == step {
                notes.push(format!(
                    "{}, {}: the predicted limit comes from λ = {:.3e} {:+.3e}i 1/s at t = {} s, whose eigenvector is mostly `{}` ({:.0} % of the nominal-scaled magnitude).",
                    p.name(),
                    method.name(),
                    lim.lambda.re,
                    lim.lambda.im,
                    lim.t,
                    lim.state,
                    lim.share * 100.0
                ));
            }
            let e = ex(p);
            // Stability: largest step with finite states and errors below 1 % of 10 MPa.
            let (stable, stable_fail, runs) = largest_passing(lim.h, 1.5, tol, |h| {
                let r = e.run(method, h, p, n, stable_abort);
                log(format!(
                    "  {} stability h = {:.4e}: {} (error {:.3e} Pa, t = {:.3} s, {:.2} s)",
                    method.name(),
                    r.h,
                    if r.ok { "stable" } else { "unstable" },
                    r.err,
                    r.t_reached,
                    r.wall
                ));
                r
            });
            log(format!(
                "{} {}: measured stability limit {:.4e} s (unstable at {:.4e}), {runs} runs",
                p.name(),
                method.name(),
                stable.h,
                stable_fail
            ));
            if stable.h > 1.1 * lim.h {
                let rate = method.amplification(lim.lambda * stable.h).ln() / stable.h;
                let t_run = n as f64 * p.h_comm();
                notes.push(format!(
                    "{}, {}: the measured limit is {:.2}× the predicted one: the limiting mode is lightly damped (damping ratio {:.1e}), and just beyond the predicted limit it grows only slowly; at the measured limit |R(hλ)| = 1 + {:.1e}, a growth rate of {:.0} 1/s, a factor e^{:.0} ≈ {:.0e} over the {t_run} s run, which lifts it from round-off to about the 1e5 Pa threshold (the run at the measured limit ends with an error of {:.2e} Pa). The measured limit therefore depends on the run's length and on the threshold; steps between the two limits are not usable.",
                    p.name(),
                    method.name(),
                    stable.h / lim.h,
                    -lim.lambda.re / lim.lambda.norm(),
                    method.amplification(lim.lambda * stable.h) - 1.0,
                    rate,
                    rate * t_run,
                    (rate * t_run).exp(),
                    stable.err
                ));
            }
            // Accuracy: error <= Radau5's, at or below the stability limit.
            let target = r_err;
            let (chosen, how, extrapolated) = if stable.err <= target {
                (stable.clone(), "stability limit, already as accurate".to_string(), false)
            } else {
                let h_est = stable.h * (target / stable.err).powf(1.0 / method.order());
                let est_wall = stable.wall * stable.h / h_est;
                let budget = if quick { 4.0 } else { 40.0 };
                if est_wall <= budget {
                    let mut trials = Vec::new();
                    let (acc, _, runs) = largest_passing(h_est, 1.3, tol, |h| {
                        let r = e.run(method, h, p, n, target);
                        log(format!(
                            "  {} accuracy h = {:.4e}: error {:.3e} Pa{} ({:.2} s)",
                            method.name(),
                            r.h,
                            r.err,
                            if r.ok { "" } else { " (stopped)" },
                            r.wall
                        ));
                        trials.push(if r.ok {
                            format!("{:.3e} s: {:.2e} Pa", r.h, r.err)
                        } else {
                            format!("{:.3e} s: > {:.2e} Pa at {:.3} s", r.h, target, r.t_reached)
                        });
                        r
                    });
                    notes.push(format!(
                        "{}, {}: accuracy trials in order (target {:.3e} Pa): {}.",
                        p.name(),
                        method.name(),
                        target,
                        trials.join("; ")
                    ));
                    log(format!("{} {}: equal-accuracy step {:.4e} s, {runs} runs", p.name(), method.name(), acc.h));
                    (acc, "bisection for accuracy".to_string(), false)
                } else {
                    // Too long to run: errors at h_s / 2, h_s / 4 and h_s / 8 (h_s itself
                    // may carry a slowly growing mode), the observed order of the last two,
                    // and the step that order predicts.
                    let mut pts = Vec::new();
                    for div in [2.0, 4.0, 8.0] {
                        if div == 8.0 && stable.wall * 8.0 > budget {
                            break;
                        }
                        let r = e.run(method, stable.h / div, p, n, f64::INFINITY);
                        log(format!(
                            "  {} error at h = {:.4e}: {:.3e} Pa ({:.2} s)",
                            method.name(),
                            r.h,
                            r.err,
                            r.wall
                        ));
                        pts.push((r.h, r.err, r.wall, r.rhs));
                    }
                    let (h1, e1, _, _) = pts[pts.len() - 2];
                    let (h2, e2, w2, rhs2) = *pts.last().unwrap();
                    let q = (e1 / e2).ln() / (h1 / h2).ln();
                    let h_acc = h2 * (target / e2).powf(1.0 / q);
                    let wall = w2 * h2 / h_acc;
                    let rhs = (rhs2 as f64 * h2 / h_acc) as u64;
                    let list: Vec<String> =
                        pts.iter().map(|(h, e, _, _)| format!("{e:.3e} Pa at h = {h:.3e} s")).collect();
                    notes.push(format!(
                        "{}, {}: equal accuracy extrapolated, not measured: errors {}; observed order {q:.2}; h for {target:.3e} Pa ≈ {h_acc:.3e} s, wall time and RHS count scaled from the run at {h2:.3e} s.",
                        p.name(),
                        method.name(),
                        list.join(", ")
                    ));
                    let run = ExplicitRun { h: h_acc, err: target, rhs, wall, ok: true, t_reached: stable.t_reached };
                    (run, format!("extrapolated, observed order {q:.2}"), true)
                }
            };
            // Wall time: repeat short runs.
            let mut chosen = chosen;
            if !extrapolated && chosen.wall < 1.0 {
                let mut reps = 1;
                let t0 = Instant::now();
                while reps < 5 && t0.elapsed().as_secs_f64() < 1.0 {
                    chosen.wall = chosen.wall.min(e.run(method, chosen.h, p, n, f64::INFINITY).wall);
                    reps += 1;
                }
            }
            rows.push(Row {
                problem: p.name(),
                method: method.name().into(),
                h: format!("{} ({how})", fmt_h(chosen.h)),
                predicted: fmt_h(lim.h),
                measured: fmt_h(stable.h),
                err: if extrapolated { format!("{:.3e} (target)", chosen.err) } else { format!("{:.3e}", chosen.err) },
                rhs: chosen.rhs.to_string(),
                wall: chosen.wall,
                sim_time,
                ratio: chosen.wall / r_wall,
                extrapolated,
            });
            // The other communication steps of the step problem, at the same h.
            if p == step && !quick {
                for q in [Problem::Step(30000), Problem::Step(1)] {
                    let (_, q_err, q_stats, q_wall) = *radau_of(q);
                    if method == Method::Euler {
                        rows.push(Row {
                            problem: q.name(),
                            method: "Radau5, rtol 1e-6".into(),
                            h: "adaptive".into(),
                            predicted: "—".into(),
                            measured: "—".into(),
                            err: format!("{q_err:.3e}"),
                            rhs: q_stats.rhs_evaluations.to_string(),
                            wall: q_wall,
                            sim_time: 3.0,
                            ratio: 1.0,
                            extrapolated: false,
                        });
                    }
                    if extrapolated {
                        let nsub = (q.h_comm() / chosen.h).ceil();
                        let h = q.h_comm() / nsub;
                        let scale = chosen.h / h;
                        rows.push(Row {
                            problem: q.name(),
                            method: method.name().into(),
                            h: format!("{} (as for 1 ms, extrapolated)", fmt_h(h)),
                            predicted: "as 1 ms".into(),
                            measured: "as 1 ms".into(),
                            err: "not run".into(),
                            rhs: ((chosen.rhs as f64) * scale).round().to_string(),
                            wall: chosen.wall * scale,
                            sim_time: 3.0,
                            ratio: chosen.wall * scale / q_wall,
                            extrapolated: true,
                        });
                        continue;
                    }
                    let r = e.run(method, chosen.h, q, q.comm_steps(), f64::INFINITY);
                    log(format!(
                        "{} {}: h = {:.4e}, error {:.3e} Pa, {:.2} s",
                        q.name(),
                        method.name(),
                        r.h,
                        r.err,
                        r.wall
                    ));
                    let mut wall = r.wall;
                    if wall < 1.0 {
                        for _ in 0..2 {
                            wall = wall.min(e.run(method, chosen.h, q, q.comm_steps(), f64::INFINITY).wall);
                        }
                    }
                    rows.push(Row {
                        problem: q.name(),
                        method: method.name().into(),
                        h: format!("{} (as for 1 ms)", fmt_h(r.h)),
                        predicted: "as 1 ms".into(),
                        measured: "as 1 ms".into(),
                        err: format!("{:.3e}{}", r.err, if r.ok && r.err <= q_err { "" } else { " (> Radau5)" }),
                        rhs: r.rhs.to_string(),
                        wall,
                        sim_time: 3.0,
                        ratio: wall / q_wall,
                        extrapolated: false,
                    });
                }
            }
            // Order check of the RK4 implementation, well below the stability limit.
            if p == step && method == Method::Rk4 {
                order_check = order_of(&valve, &x0, stable.h / 8.0);
                log(order_check.clone());
                let crossings = switch_crossings(&valve, &x0, stable.h / 8.0, 0.01);
                let list: Vec<String> =
                    crossings.iter().map(|(name, t)| format!("{name} at {:.3} ms", t * 1e3)).collect();
                order_check += &format!(
                    " Switching points of the model's regularised non-smooth terms crossed in the first 10 ms of the step: {}. These terms are only C¹ over widths of 1 to 10 nm (`pos` in src/model/smooth.rs; the stops' damping terms C⁰), which a fixed step crosses within one step; this is the likely reason why the order is lost once the window contains a crossing and why the errors at the 1 ms points do not fall monotonically with h (see the RK4 accuracy trials), so that the bisection for equal accuracy finds a passing step below a failing one rather than a sharp threshold.",
                    if list.is_empty() { "none".to_string() } else { list.join(", ") }
                );
            }
        }
    }
    log("done".into());
    if std::env::args().any(|a| a == "--spectrum") {
        return;
    }

    println!("## Fixed-step explicit integrators (forward Euler, RK4)\n");
    println!(
        "The same problems as the FMU benchmark (the 40 mA step at t = 0 from the equilibrium at 0 mA, 15 MPa supply, no load; the 40 mA ramp with the current extrapolated linearly within each 1 ms communication step), integrated with forward Euler and classical RK4 at a fixed step h, fitted to the communication step H as H / ceil(H / h), directly on the model's right-hand side (`Valve::derivatives`), in the same release build as Radau5 (through `Simulation`, rtol 1e-6). \
Error of a run: max over the 1 ms communication points of |p_brake − p_brake_ref| [Pa], the reference being `Simulation` at rtol 1e-10 (for the single 3 s call: the final value only). \
Predicted stability limit: the largest h with |R(hλ)| ≤ 1 for every eigenvalue λ of the central-difference Jacobian (eigenvalues by nalgebra's Schur decomposition of the nominal-scaled D⁻¹JD, D = diag(nominal); on the unscaled matrix it returns spurious eigenvalues with Re λ > 0) at {} states along the reference trajectory (R = 1 + z for Euler, 1 + z + z²/2 + z³/6 + z⁴/24 for RK4). \
Measured stability limit: bisection in log h (to {:.0} %) over {}, stable meaning all states finite and the error below 1e5 Pa (1 % of the 10 MPa range), a run stopped at its first non-finite state or larger error. \
Step h: the largest step that is stable and at most as far from the reference as Radau5 at rtol 1e-6 on the same problem, by bisection again below the stability limit (the 0.1 ms and 3 s rows use the step found for 1 ms). \
Wall time: one run, or the best of up to 5 when a run is shorter than 1 s; Radau5: best of the repetitions in 1.5 s. RHS evaluations of Radau5 include its finite-difference Jacobians. Real-time factor: simulated time / wall time.{}\n",
        samples_of(step).len(),
        tol * 100.0,
        if quick { "the first 0.3 s of each problem (`--quick`: every run in this table is over that window)" } else { "full runs" },
        if rows.iter().any(|r| r.extrapolated) { " Figures marked * are extrapolated, not measured (see the notes)." } else { "" }
    );
    println!("| problem | method | step h [s] (how found) | predicted stability limit [s] | measured stability limit [s] | p_brake error [Pa] | RHS evaluations | wall [ms] | real-time factor | wall / Radau5 |");
    println!("|---|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for r in &rows {
        print_row(r);
    }
    println!();
    for n in &notes {
        println!("- {n}");
    }
    if !order_check.is_empty() {
        println!("- {order_check}");
    }
    println!(
        "- Run time of this benchmark: {:.0} s{}.",
        started.elapsed().as_secs_f64(),
        if quick { " (`--quick`)" } else { "" }
    );
    println!();
}

/// In the 40 mA step (RK4 at `h` over `t_max`): the first time each switching point of the
/// model's regularised non-smooth terms (metering edges, end stops, relief seat) is crossed.
fn switch_crossings(valve: &Valve, x0: &[f64], h: f64, t_max: f64) -> Vec<(String, f64)> {
    use brake_pressure_servo_valve::model::Layout as L;
    let n = x0.len();
    let u = Inputs { current: 0.04, ..Inputs::default() };
    let p = &valve.params;
    let switches: Vec<(&str, usize, f64)> = vec![
        ("x_spool = +underlap (B→H metering edge opens/closes)", L::X_SPOOL, p.spool.underlap),
        ("x_spool = −underlap (P→B metering edge opens/closes)", L::X_SPOOL, -p.spool.underlap),
        ("x_spool = x_max (upper end stop)", L::X_SPOOL, p.spool.x_max),
        ("x_spool = −x_max (lower end stop)", L::X_SPOOL, -p.spool.x_max),
        ("theta = theta_max (armature stop)", L::THETA, p.torque_motor.theta_max),
        ("theta = −theta_max (armature stop)", L::THETA, -p.torque_motor.theta_max),
        ("y_piston = 0 (piston rest stop)", L::Y_PISTON, 0.0),
        ("y_piston = y_max (full stroke)", L::Y_PISTON, p.actuator.y_max),
        ("x_relief = 0 (relief seat)", L::X_RELIEF, 0.0),
        ("x_relief = x_max (relief full lift)", L::X_RELIEF, p.relief_valve.x_max),
    ];
    let side = |x: &[f64]| -> Vec<bool> { switches.iter().map(|&(_, i, v)| x[i] >= v).collect() };
    let mut x = x0.to_vec();
    let start = side(&x);
    let mut found: Vec<Option<f64>> = vec![None; switches.len()];
    let mut rk4 = Rk4::new(n);
    let steps = (t_max / h).ceil() as u64;
    for s in 0..steps {
        rk4.step(valve, &mut x, |_| u, s as f64 * h, h);
        for (k, now) in side(&x).into_iter().enumerate() {
            if found[k].is_none() && now != start[k] {
                found[k] = Some((s + 1) as f64 * h);
            }
        }
    }
    switches.iter().zip(found).filter_map(|(sw, t)| t.map(|t| (sw.0.to_string(), t))).collect()
}

/// Convergence of RK4 on the valve over the first `win` seconds of the 40 mA step at h, h/2
/// and h/4: errors (max over the states of |x_i − ref_i| / nominal_i at `win`) against RK4
/// at h/32, and the two observed orders.
fn rk4_orders(valve: &Valve, x0: &[f64], h: f64, win: f64) -> (Vec<(f64, f64)>, f64, f64) {
    let n = x0.len();
    let u = Inputs { current: 0.04, ..Inputs::default() };
    let run = |h_request: f64| -> (f64, Vec<f64>) {
        let nsub = (win / h_request).ceil() as u64;
        let h = win / nsub as f64;
        let mut x = x0.to_vec();
        let mut rk4 = Rk4::new(n);
        for j in 0..nsub {
            rk4.step(valve, &mut x, |_| u, j as f64 * h, h);
        }
        (h, x)
    };
    let nominal = valve.nominal();
    let (_, fine) = run(h / 32.0);
    let err = |x: &[f64]| (0..n).map(|i| (x[i] - fine[i]).abs() / nominal[i]).fold(0.0, f64::max);
    let runs: Vec<(f64, f64)> = [1.0, 2.0, 4.0]
        .iter()
        .map(|d| {
            let (h, x) = run(h / d);
            (h, err(&x))
        })
        .collect();
    let q1 = (runs[0].1 / runs[1].1).ln() / (runs[0].0 / runs[1].0).ln();
    let q2 = (runs[1].1 / runs[2].1).ln() / (runs[1].0 / runs[2].0).ln();
    (runs, q1, q2)
}

/// Check of the RK4 implementation: order ≈ 4 over the first 0.3 ms of the 40 mA step (the
/// fastest part of the transient, before the spool crosses a switching point of the
/// model's regularised non-smooth terms); panics unless both observed orders are within
/// 3..5.5. For contrast, the same over the first 1 ms (not asserted).
fn order_of(valve: &Valve, x0: &[f64], h: f64) -> String {
    let (runs, q1, q2) = rk4_orders(valve, x0, h, 3e-4);
    assert!(
        q1 > 3.0 && q1 < 5.5 && q2 > 3.0 && q2 < 5.5,
        "RK4 does not converge with order 4 on the valve: (h, error) {runs:?}"
    );
    let (long, l1, l2) = rk4_orders(valve, x0, h, 1e-3);
    format!(
        "Check of the RK4 implementation (asserted): over the first 0.3 ms of the step at h = {:.3e} s (an eighth of the measured stability limit), h/2 and h/4, the largest nominal-scaled state error at 0.3 ms against RK4 at h/32 is {:.3e}, {:.3e}, {:.3e}: observed orders {q1:.2} and {q2:.2}. The same over the first 1 ms: {:.3e}, {:.3e}, {:.3e}, orders {l1:.2} and {l2:.2}.",
        runs[0].0, runs[0].1, runs[1].1, runs[2].1, long[0].1, long[1].1, long[2].1
    )
}
