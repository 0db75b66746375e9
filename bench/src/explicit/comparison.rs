//! The comparison itself: for each problem and integrator, the predicted and the measured
//! stability limit, the step of equal accuracy with Radau5 and its cost.

use std::time::Instant;

use brake_pressure_servo_valve::interface::Inputs;
use brake_pressure_servo_valve::model::Valve;

use super::accuracy::Chosen;
use super::bisection::largest_passing;
use super::integrators::{Explicit, ExplicitRun, Method};
use super::problem::Problem;
use super::radau::{Baseline, Reference};
use super::rk4_check::{order_of, switch_crossings};
use super::spectrum::{dump_spectrum, predicted_limit, unstable_modes, Limit, Sample};
use super::table::{fmt_h, Report, Row};
use crate::ramp;

/// A run counts as stable below this error [Pa]: 1 % of the 10 MPa range.
const STABLE_ABORT: f64 = 1e5;
/// Relative resolution of the bisections in h.
pub const TOL: f64 = 0.03;
/// The 1 ms points whose states are sampled for the spectra: the first 20 ms densely (the
/// transient), then coarser.
const SAMPLE_MS: [usize; 24] =
    [1, 2, 3, 5, 7, 10, 15, 20, 30, 50, 75, 100, 150, 200, 300, 500, 1000, 1500, 2000, 2500, 3000, 3500, 4000, 4500];
/// The 40 mA step with 1 ms communication steps, the problem the others are measured on.
pub const STEP: Problem = Problem::Step(3000);

/// Progress lines on stderr, with the time since the start.
pub struct Progress {
    pub started: Instant,
}

impl Progress {
    /// One line `m` on stderr.
    pub fn log(&self, m: String) {
        eprintln!("explicit_bench [{:6.1} s]: {m}", self.started.elapsed().as_secs_f64());
    }
}

/// The valve from its equilibrium at 0 mA, the references and Radau5's runs.
pub struct Comparison<'a> {
    pub valve: &'a Valve,
    pub x0: &'a [f64],
    /// `--quick`: every run over the first 0.3 s only.
    pub quick: bool,
    pub progress: &'a Progress,
    window: f64,
    references: Vec<Reference>,
    baselines: Vec<Baseline>,
}

impl<'a> Comparison<'a> {
    /// The references (rtol 1e-10) of the step and the ramp, and Radau5 at rtol 1e-6 on
    /// `problems`.
    pub fn new(valve: &'a Valve, x0: &'a [f64], quick: bool, progress: &'a Progress, problems: &[Problem]) -> Self {
        let window = if quick { 0.3 } else { f64::INFINITY };
        let mut c = Comparison { valve, x0, quick, progress, window, references: Vec::new(), baselines: Vec::new() };
        progress.log("references (Radau5, rtol 1e-10)".into());
        for p in [STEP, Problem::Ramp] {
            c.references.push(Reference::new(valve, x0, p, c.n_of(p)));
        }
        for &p in problems {
            let b = Baseline::new(p, c.n_of(p), c.reference(p), quick);
            progress.log(format!(
                "Radau5 {}: error {:.3e} Pa, {:.2} ms (best of {})",
                p.name(),
                b.err,
                b.wall * 1e3,
                b.reps
            ));
            c.baselines.push(b);
        }
        c
    }

    /// Communication steps run of `p` (all, or those within the `--quick` window).
    pub fn n_of(&self, p: Problem) -> usize {
        p.comm_steps_in(self.window.min(p.t_end()))
    }

    /// The reference p_brake of `p` at the 1 ms points (the step's for every step problem).
    fn reference(&self, p: Problem) -> &[f64] {
        &self
            .references
            .iter()
            .find(|r| matches!((r.problem, p), (Problem::Ramp, Problem::Ramp) | (Problem::Step(_), Problem::Step(_))))
            .unwrap()
            .p_brake
    }

    /// Radau5 at rtol 1e-6 on `p`.
    pub fn baseline(&self, p: Problem) -> Baseline {
        *self.baselines.iter().find(|b| b.problem == p).unwrap()
    }

    /// The equilibrium and the states of the reference of `p` at the `SAMPLE_MS` points.
    pub fn samples_of(&self, p: Problem) -> Vec<Sample> {
        let states = &self.references.iter().find(|r| r.problem == p).unwrap().states;
        let mut s = vec![Sample { t: 0.0, x: self.x0.to_vec(), u: p.inputs(0).0 }];
        for &ms in &SAMPLE_MS {
            if ms <= states.len() {
                let t = ms as f64 * 1e-3;
                let u = match p {
                    Problem::Step(_) => p.inputs(0).0,
                    Problem::Ramp => Inputs { current: ramp(t).0, ..Inputs::default() },
                };
                s.push(Sample { t, x: states[ms - 1].clone(), u });
            }
        }
        s
    }

    /// The explicit integrators on `p`, against its reference.
    pub fn explicit(&self, p: Problem) -> Explicit<'_> {
        Explicit { valve: self.valve, x0: self.x0.to_vec(), reference: self.reference(p) }
    }

    /// Radau5's row of `p`, then (unless `spectrum`: then its spectrum on stderr) the rows of
    /// both explicit integrators.
    pub fn problem(&self, p: Problem, spectrum: bool, out: &mut Report) {
        let radau = self.baseline(p);
        let sim_time = self.n_of(p) as f64 * p.h_comm();
        out.rows.push(Row::radau(p.name(), radau.err, radau.stats.rhs_evaluations, radau.wall, sim_time));
        let samples = self.samples_of(p);
        if spectrum {
            dump_spectrum(self.valve, &samples);
            return;
        }
        let (n_unstable, max_re) = unstable_modes(self.valve, &samples);
        if n_unstable > 0 {
            out.notes.push(format!("{}: {n_unstable} eigenvalue(s) with Re λ > 0 at the sampled states (largest Re λ = {max_re:.3e} 1/s), ignored for the predicted limit.", p.name()));
        }
        for method in [Method::Euler, Method::Rk4] {
            self.method(p, method, &samples, out);
        }
    }

    /// One integrator on `p`: its limits, its step of equal accuracy and its row; on the
    /// step, the other communication steps at that h and the RK4 check.
    fn method(&self, p: Problem, method: Method, samples: &[Sample], out: &mut Report) {
        let radau = self.baseline(p);
        let lim = self.predicted(p, method, samples, out);
        let stable = self.stability(p, method, &lim, out);
        let Chosen { run: mut chosen, how, extrapolated } = self.equal_accuracy(p, method, &stable, radau.err, out);
        if !extrapolated && chosen.wall < 1.0 {
            chosen.wall = self.best_wall(p, method, &chosen);
        }
        out.rows.push(Row {
            problem: p.name(),
            method: method.name().into(),
            h: format!("{} ({how})", fmt_h(chosen.h)),
            predicted: fmt_h(lim.h),
            measured: fmt_h(stable.h),
            err: if extrapolated { format!("{:.3e} (target)", chosen.err) } else { format!("{:.3e}", chosen.err) },
            rhs: chosen.rhs.to_string(),
            wall: chosen.wall,
            sim_time: self.n_of(p) as f64 * p.h_comm(),
            ratio: chosen.wall / radau.wall,
            extrapolated,
        });
        if p == STEP && !self.quick {
            self.other_comm_steps(method, &chosen, extrapolated, out);
        }
        if p == STEP && method == Method::Rk4 {
            self.rk4_check(stable.h, out);
        }
    }

    /// Wall time: the best of up to 5 runs within 1 s, the first being `chosen`.
    fn best_wall(&self, p: Problem, method: Method, chosen: &ExplicitRun) -> f64 {
        let e = self.explicit(p);
        let mut wall = chosen.wall;
        let mut reps = 1;
        let t0 = Instant::now();
        while reps < 5 && t0.elapsed().as_secs_f64() < 1.0 {
            wall = wall.min(e.run(method, chosen.h, p, self.n_of(p), f64::INFINITY).wall);
            reps += 1;
        }
        wall
    }

    /// The predicted stability limit over the samples, and where it comes from.
    fn predicted(&self, p: Problem, method: Method, samples: &[Sample], out: &mut Report) -> Limit {
        let lim = predicted_limit(self.valve, method, samples);
        self.progress.log(format!(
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
        if method == Method::Euler || p == STEP {
            out.notes.push(format!(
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
        lim
    }

    /// The measured stability limit: the largest step with finite states and errors below
    /// [`STABLE_ABORT`], bracketed from the predicted one.
    fn stability(&self, p: Problem, method: Method, lim: &Limit, out: &mut Report) -> ExplicitRun {
        let e = self.explicit(p);
        let n = self.n_of(p);
        let (stable, stable_fail, runs) = largest_passing(lim.h, 1.5, TOL, |h| {
            let r = e.run(method, h, p, n, STABLE_ABORT);
            self.progress.log(format!(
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
        self.progress.log(format!(
            "{} {}: measured stability limit {:.4e} s (unstable at {:.4e}), {runs} runs",
            p.name(),
            method.name(),
            stable.h,
            stable_fail
        ));
        if stable.h > 1.1 * lim.h {
            out.notes.push(slow_growth_note(p, method, lim, &stable, n as f64 * p.h_comm()));
        }
        stable
    }

    /// The rows of the 0.1 ms and the 3 s communication steps at the step found for 1 ms
    /// (Radau5's before the first integrator's).
    fn other_comm_steps(&self, method: Method, chosen: &ExplicitRun, extrapolated: bool, out: &mut Report) {
        for q in [Problem::Step(30000), Problem::Step(1)] {
            let radau = self.baseline(q);
            if method == Method::Euler {
                out.rows.push(Row::radau(q.name(), radau.err, radau.stats.rhs_evaluations, radau.wall, 3.0));
            }
            let row = if extrapolated {
                extrapolated_row(q, method, chosen, radau.wall)
            } else {
                self.measured_row(q, method, chosen.h, &radau)
            };
            out.rows.push(row);
        }
    }

    /// `method` on `q` at `h` (the best of 3 runs when one is shorter than 1 s).
    fn measured_row(&self, q: Problem, method: Method, h: f64, radau: &Baseline) -> Row {
        let e = self.explicit(q);
        let r = e.run(method, h, q, q.comm_steps(), f64::INFINITY);
        self.progress.log(format!(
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
                wall = wall.min(e.run(method, h, q, q.comm_steps(), f64::INFINITY).wall);
            }
        }
        Row {
            problem: q.name(),
            method: method.name().into(),
            h: format!("{} (as for 1 ms)", fmt_h(r.h)),
            predicted: "as 1 ms".into(),
            measured: "as 1 ms".into(),
            err: format!("{:.3e}{}", r.err, if r.ok && r.err <= radau.err { "" } else { " (> Radau5)" }),
            rhs: r.rhs.to_string(),
            wall,
            sim_time: 3.0,
            ratio: wall / radau.wall,
            extrapolated: false,
        }
    }

    /// The RK4 implementation's order, well below the stability limit `stable_h`, and the
    /// switching points crossed at that step.
    fn rk4_check(&self, stable_h: f64, out: &mut Report) {
        let mut check = order_of(self.valve, self.x0, stable_h / 8.0);
        self.progress.log(check.clone());
        let crossings = switch_crossings(self.valve, self.x0, stable_h / 8.0, 0.01);
        let list: Vec<String> = crossings.iter().map(|(name, t)| format!("{name} at {:.3} ms", t * 1e3)).collect();
        check += &format!(
            " Switching points of the model's regularised non-smooth terms crossed in the first 10 ms of the step: {}. These terms are only C¹ over widths of 1 to 10 nm (`pos` in hydraulics/src/smooth.rs; the stops' damping terms C⁰), which a fixed step crosses within one step; this is the likely reason why the order is lost once the window contains a crossing and why the errors at the 1 ms points do not fall monotonically with h (see the RK4 accuracy trials), so that the bisection for equal accuracy finds a passing step below a failing one rather than a sharp threshold.",
            if list.is_empty() { "none".to_string() } else { list.join(", ") }
        );
        out.order_check = check;
    }
}

/// Why the measured limit lies above the predicted one: the limiting mode grows slowly.
fn slow_growth_note(p: Problem, method: Method, lim: &Limit, stable: &ExplicitRun, t_run: f64) -> String {
    let rate = method.amplification(lim.lambda * stable.h).ln() / stable.h;
    format!(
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
    )
}

/// `method` on `q` at the step extrapolated for 1 ms, fitted to `q`'s communication step:
/// its RHS count and wall time scaled from `chosen`, not run.
fn extrapolated_row(q: Problem, method: Method, chosen: &ExplicitRun, radau_wall: f64) -> Row {
    let nsub = (q.h_comm() / chosen.h).ceil();
    let h = q.h_comm() / nsub;
    let scale = chosen.h / h;
    Row {
        problem: q.name(),
        method: method.name().into(),
        h: format!("{} (as for 1 ms, extrapolated)", fmt_h(h)),
        predicted: "as 1 ms".into(),
        measured: "as 1 ms".into(),
        err: "not run".into(),
        rhs: ((chosen.rhs as f64) * scale).round().to_string(),
        wall: chosen.wall * scale,
        sim_time: 3.0,
        ratio: chosen.wall * scale / radau_wall,
        extrapolated: true,
    }
}
