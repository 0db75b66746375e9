//! The step of equal accuracy: the largest step at or below the stability limit whose error
//! is at most Radau5's, by bisection, or extrapolated from the observed order when the runs
//! would take too long.

use super::bisection::largest_passing;
use super::comparison::{Comparison, TOL};
use super::integrators::{ExplicitRun, Method};
use super::problem::Problem;
use super::table::Report;

/// The step chosen for the table, how it was found, and whether it was extrapolated.
pub struct Chosen {
    pub run: ExplicitRun,
    pub how: String,
    pub extrapolated: bool,
}

impl Comparison<'_> {
    /// The step of `method` on `p` with an error of at most `target` in Pa (Radau5's), from the
    /// measured stability limit `stable`; the estimated run time decides whether it is
    /// searched (up to 40 s a run, `--quick` 4 s) or extrapolated.
    pub fn equal_accuracy(
        &self,
        p: Problem,
        method: Method,
        stable: &ExplicitRun,
        target: f64,
        out: &mut Report,
    ) -> Chosen {
        if stable.err <= target {
            return Chosen {
                run: stable.clone(),
                how: "stability limit, already as accurate".to_string(),
                extrapolated: false,
            };
        }
        let h_est = stable.h * (target / stable.err).powf(1.0 / method.order());
        let est_wall = stable.wall * stable.h / h_est;
        let budget = if self.quick { 4.0 } else { 40.0 };
        if est_wall <= budget {
            self.accuracy_bisection(p, method, h_est, target, out)
        } else {
            self.accuracy_extrapolated(p, method, stable, target, budget, out)
        }
    }

    /// Bisection for the largest step with an error of at most `target`, from `h_est`; the
    /// trials go into a note.
    fn accuracy_bisection(&self, p: Problem, method: Method, h_est: f64, target: f64, out: &mut Report) -> Chosen {
        let e = self.explicit(p);
        let n = self.n_of(p);
        let mut trials = Vec::new();
        let (acc, _, runs) = largest_passing(h_est, 1.3, TOL, |h| {
            let r = e.run(method, h, p, n, target);
            self.progress.log(format!(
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
        out.notes.push(format!(
            "{}, {}: accuracy trials in order (target {:.3e} Pa): {}.",
            p.name(),
            method.name(),
            target,
            trials.join("; ")
        ));
        self.progress.log(format!("{} {}: equal-accuracy step {:.4e} s, {runs} runs", p.name(), method.name(), acc.h));
        Chosen { run: acc, how: "bisection for accuracy".to_string(), extrapolated: false }
    }

    /// Too long to run: errors at h_s / 2, h_s / 4 and h_s / 8 (h_s, the stability limit,
    /// may carry a slowly growing mode; h_s / 8 only if it fits in `budget`), the observed
    /// order of the last two, and the step that order predicts.
    fn accuracy_extrapolated(
        &self,
        p: Problem,
        method: Method,
        stable: &ExplicitRun,
        target: f64,
        budget: f64,
        out: &mut Report,
    ) -> Chosen {
        let e = self.explicit(p);
        let mut pts = Vec::new();
        for div in [2.0, 4.0, 8.0] {
            if div == 8.0 && stable.wall * 8.0 > budget {
                break;
            }
            let r = e.run(method, stable.h / div, p, self.n_of(p), f64::INFINITY);
            self.progress.log(format!(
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
        let list: Vec<String> = pts.iter().map(|(h, e, _, _)| format!("{e:.3e} Pa at h = {h:.3e} s")).collect();
        out.notes.push(format!(
            "{}, {}: equal accuracy extrapolated, not measured: errors {}; observed order {q:.2}; h for {target:.3e} Pa ≈ {h_acc:.3e} s, wall time and RHS count scaled from the run at {h2:.3e} s.",
            p.name(),
            method.name(),
            list.join(", ")
        ));
        let run = ExplicitRun { h: h_acc, err: target, rhs, wall, ok: true, t_reached: stable.t_reached };
        Chosen { run, how: format!("extrapolated, observed order {q:.2}"), extrapolated: true }
    }
}
