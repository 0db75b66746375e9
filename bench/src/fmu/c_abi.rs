//! `## Through the C ABI`: wall times of the problems through the shared library, the
//! integrator's counters and the accuracy from in-process runs of the same problems.

use std::time::Duration;

use super::abi::Api;
use super::problem::{best_time, Problem};

/// The problems of the section, in the table's order.
pub const PROBLEMS: [Problem; 6] = [
    Problem::Step(1),
    Problem::Step(3000),
    Problem::Step(30000),
    Problem::Ramp(true, 4500),
    Problem::Ramp(false, 4500),
    Problem::Ramp(false, 45000),
];

/// What the section's table leaves for its closing sentence and the times file.
struct Findings {
    /// "key seconds" and "err_key Pa" lines for `bench/scipy_bench.py`.
    times: String,
    /// Best wall time of the 40 mA step with 3000 doSteps of 1 ms.
    step_1ms: Duration,
    /// Largest |p_brake(in-process) − p_brake(C ABI)| at the end, and its problem.
    abi_vs_sim: (f64, String),
    /// Largest difference of the 1 ms step's reference from the same problem at rtol 1e-11.
    ref_vs_ref: Option<f64>,
}

/// Prints the section, writes the times file to `times_path` if given, and returns the best
/// wall time of the 40 mA step with 3000 doSteps of 1 ms.
pub fn c_abi_section(api: Api, budget: Duration, times_path: Option<String>) -> Duration {
    println!("## Through the C ABI (rtol 1e-6, 4 + 4 line segments, TSBPSV)\n");
    println!("Wall time: best of the repetitions that fit in {:.1} s (at most 20), each on a fresh instance; instantiation and initialization not timed. Counters: an in-process `Simulation` of the same problem.", budget.as_secs_f64());
    println!("\np_brake error: the largest |p_brake − p_brake_ref| over the 1 ms communication points (1 doStep of 3 s: the final value only; 0.1 ms steps: every 10th point), of an in-process `Simulation` at rtol 1e-6 with the C ABI run's input handling, the reference being the same problem at rtol 1e-10 (the metric of the scipy comparison).\n");
    println!("| problem | wall [ms] | reps | real-time factor | per doStep [µs] | steps (rejected) | RHS | Jacobians | LU | final p_brake [MPa] | p_brake error [Pa] |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut found =
        Findings { times: String::new(), step_1ms: Duration::ZERO, abi_vs_sim: (0.0, String::new()), ref_vs_ref: None };
    for p in PROBLEMS {
        problem_row(api, p, budget, &mut found);
        eprintln!("fmu_bench: {} done", p.name());
    }
    println!();
    println!(
        "The in-process runs at rtol 1e-6 end on the C ABI runs' final p_brake to {} Pa (the largest difference, {}){}.\n",
        sig(found.abi_vs_sim.0, 2),
        found.abi_vs_sim.1,
        found.ref_vs_ref.map(|d| format!("; the reference of the 1 ms step differs from the same problem at rtol 1e-11 by {} Pa at most", sig(d, 2))).unwrap_or_default()
    );
    if let Some(path) = times_path {
        std::fs::write(&path, &found.times).expect("write the times file");
    }
    found.step_1ms
}

/// One problem: timed through the C ABI, counted and measured in-process; prints its row.
fn problem_row(api: Api, p: Problem, budget: Duration, found: &mut Findings) {
    let (wall, reps, p_end) = best_time(api, p, 4, budget, 20);
    found.times += &format!("{} {}\n", p.key(), wall.as_secs_f64());
    if let Problem::Step(3000) = p {
        found.step_1ms = wall;
    }
    let run = p.in_process(4, 1e-6, true);
    let reference = p.in_process(4, 1e-10, true);
    let err = max_diff(&run.p_brake, &reference.p_brake);
    found.times += &format!("err_{} {:e}\n", p.key(), err);
    if (run.p_end - p_end).abs() >= found.abi_vs_sim.0 {
        found.abi_vs_sim = ((run.p_end - p_end).abs(), p.name());
    }
    if let Problem::Step(3000) = p {
        // Is the reference converged? The same problem a decade tighter.
        let tighter = p.in_process(4, 1e-11, true);
        found.ref_vs_ref = Some(max_diff(&tighter.p_brake, &reference.p_brake));
    }
    let s = run.stats;
    println!(
        "| {} | {:.3} | {} | {:.0} | {:.2} | {} ({}) | {} | {} | {} | {:.6} | {} |",
        p.name(),
        wall.as_secs_f64() * 1e3,
        reps,
        p.t_end() / wall.as_secs_f64(),
        wall.as_secs_f64() * 1e6 / p.steps() as f64,
        s.accepted_steps,
        s.rejected_steps,
        s.rhs_evaluations,
        s.jacobian_evaluations,
        s.lu_factorizations,
        p_end / 1e6,
        sig(err, 3)
    );
}

/// `x` to `digits` significant digits, in plain notation from 1e-3 to 1e6.
fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        format!("{:.*}", (digits as i32 - 1 - e).max(0) as usize, x)
    } else {
        format!("{:.*e}", digits - 1, x)
    }
}

/// Largest |a − b| over the points.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// The section's problems in-process only (no timing): the integrator's counters, integrator
/// steps per doStep and the p_brake error against the reference at rtol 1e-10, as
/// deterministic figures for a machine too loaded to time on (`fmu_bench --counters`).
pub fn counters_only() {
    println!("| problem | steps (rejected) | steps per doStep | RHS | Jacobians | LU | Newton iterations | p_brake error [Pa] |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for p in PROBLEMS {
        let run = p.in_process(4, 1e-6, true);
        let reference = p.in_process(4, 1e-10, true);
        let s = run.stats;
        println!(
            "| {} | {} ({}) | {:.3} | {} | {} | {} | {} | {} |",
            p.name(),
            s.accepted_steps,
            s.rejected_steps,
            s.accepted_steps as f64 / p.steps() as f64,
            s.rhs_evaluations,
            s.jacobian_evaluations,
            s.lu_factorizations,
            s.newton_iterations,
            sig(max_diff(&run.p_brake, &reference.p_brake), 3)
        );
    }
}
