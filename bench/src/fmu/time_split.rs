//! `## Time split`: measured per-call costs of the right-hand side, the sparse factorizations
//! and solves on ~30 states of each problem (the 40 mA step with 3000 doSteps of 1 ms, the
//! 40 mA ramp held over 4500 doSteps of 1 ms), times the run's call counts; the FMI layer as
//! the C ABI run's wall time minus the in-process run's; the integrator step's cost as a
//! multiple of the right-hand side's.

use std::hint::black_box;
use std::time::Instant;

use brake_pressure_servo_valve::interface::{Inputs, Parameters};
use brake_pressure_servo_valve::model::Valve;
use brake_pressure_servo_valve::solver::sparse::{Scalar, Symbolic};
use brake_pressure_servo_valve::solver::Statistics;
use nalgebra::Complex;

use super::abi::{Api, Inst};
use super::problem::Problem;

// Radau IIA (order 5): the real eigenvalue GAMMA and the complex pair ALPHA ± i BETA of the
// inverse of its coefficient matrix, which scale 1/h in the two iteration matrices.
const GAMMA: f64 = 3.637834252744496;
const ALPHA: f64 = 2.681082873627752;
const BETA: f64 = 3.050430199247411;
/// The communication step, the step size of the iteration matrices.
const H: f64 = 1e-3;

/// How long each per-call cost is timed: the best of `batches`, each of `rhs_reps` (or
/// `la_reps`) passes over the sampled states.
struct Loops {
    batches: usize,
    rhs_reps: usize,
    la_reps: usize,
}

/// Per-call costs [s] of each part.
struct PerCall {
    rhs: f64,
    factor_pair: f64,
    solve_real: f64,
    solve_complex: f64,
}

/// The iteration matrices of the sampled states whose factorizations pass (unfactored, in
/// the slots of the symbolic factorization), their weights and f(x) (the solves' right-hand
/// sides), and how many states failed.
struct IterationMatrices {
    real: Vec<Vec<f64>>,
    complex: Vec<Vec<Complex<f64>>>,
    weights: Vec<Vec<f64>>,
    rhs: Vec<Vec<f64>>,
    fails: usize,
}

/// The problems of the section.
const PROBLEMS: [Problem; 2] = [Problem::Step(3000), Problem::Ramp(false, 4500)];

/// Prints the section (`quick`: shorter loops and fewer repetitions).
pub fn time_split(api: Api, quick: bool) {
    println!("## Time split (measured per-call costs × calls)\n");
    for problem in PROBLEMS {
        problem_split(api, problem, quick);
    }
}

/// One problem's table.
fn problem_split(api: Api, problem: Problem, quick: bool) {
    let recorded = problem.in_process(4, 1e-6, true);
    let states = sampled_states(&recorded.states);
    let valve = Valve::new(Parameters::default()).expect("valve");
    let u = Inputs { current: 0.04, ..Inputs::default() };
    let pattern = valve.jacobian_pattern();
    let sym = Symbolic::new(valve.dim(), &pattern).expect("symbolic");
    let loops = if quick {
        Loops { batches: 3, rhs_reps: 300, la_reps: 300 }
    } else {
        Loops { batches: 7, rhs_reps: 2000, la_reps: 2000 }
    };
    // (a) the right-hand side.
    let rhs = rhs_cost(&valve, &states, &u, &loops);
    // (b) the iteration matrices of those states, their factorizations and solves.
    let mats = iteration_matrices(&valve, &sym, &pattern, &states, &u);
    let m = mats.real.len().max(1) as f64;
    let factor_pair = factor_cost(&sym, &mats, &loops) / m;
    let real_lu = factored(&sym, &mats.real, &mats.weights);
    let complex_lu = factored(&sym, &mats.complex, &mats.weights);
    let solve_real = solve_cost(&sym, &real_lu, &mats.rhs, |b, f| b.copy_from_slice(f), &loops) / m;
    let complex_rhs = |b: &mut [Complex<f64>], f: &[f64]| {
        for (b, &v) in b.iter_mut().zip(f) {
            *b = Complex::new(v, 0.5 * v);
        }
    };
    let solve_complex = solve_cost(&sym, &complex_lu, &mats.rhs, complex_rhs, &loops) / m;
    let costs = PerCall { rhs, factor_pair, solve_real, solve_complex };
    // (c) the FMI layer.
    let fmi = fmi_layer(api, problem, if quick { 5 } else { 15 });
    let rows = split_rows(problem, &recorded.stats, &costs, fmi.abi - fmi.sim);
    print_split(problem, &rows, &recorded.stats, &loops, &mats, states.len(), &fmi);
    let attempts = (recorded.stats.accepted_steps + recorded.stats.rejected_steps).max(1) as f64;
    let per_step = fmi.sim / attempts;
    let rhs_per_step = recorded.stats.rhs_evaluations as f64 / attempts;
    println!(
        "Per integrator step attempt (the in-process run over its {attempts:.0} attempts): {:.2} µs, {:.2} right-hand sides of {:.3} µs each; the step costs {:.2} × its right-hand sides.\n",
        per_step * 1e6,
        rhs_per_step,
        costs.rhs * 1e6,
        per_step / (rhs_per_step * costs.rhs)
    );
}

/// States along the trajectory: ~30 of the first 3000 1 ms points, spaced logarithmically in time.
fn sampled_states(states: &[Vec<f64>]) -> Vec<&Vec<f64>> {
    let mut picks: Vec<usize> = (0..30).map(|k| (3000f64.powf(k as f64 / 29.0)).round() as usize - 1).collect();
    picks.dedup();
    picks.iter().map(|&k| &states[k]).collect()
}

/// Smallest time per call of `f` over `batches` batches of `calls` calls each.
fn per_call(batches: usize, calls: usize, mut f: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..batches {
        let t0 = Instant::now();
        for _ in 0..calls {
            f();
        }
        best = best.min(t0.elapsed().as_secs_f64() / calls as f64);
    }
    best
}

/// Time per call of `Valve::derivatives` on the states.
fn rhs_cost(valve: &Valve, states: &[&Vec<f64>], u: &Inputs, loops: &Loops) -> f64 {
    let mut dx = vec![0.0; valve.dim()];
    per_call(loops.batches, loops.rhs_reps, || {
        for x in states {
            valve.derivatives(black_box(x), black_box(u), &mut dx);
            black_box(&mut dx);
        }
    }) / states.len() as f64
}

/// J at `x` by central differences on the pattern, column-major.
fn jacobian(valve: &Valve, pattern: &[(usize, usize)], x: &[f64], w: &[f64], u: &Inputs) -> Vec<f64> {
    let n = x.len();
    let mut jac = vec![0.0; n * n];
    let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
    let mut xp = x.to_vec();
    for j in 0..n {
        let d = 6e-6 * w[j];
        xp[j] = x[j] + d;
        valve.derivatives(&xp, u, &mut fp);
        xp[j] = x[j] - d;
        valve.derivatives(&xp, u, &mut fm);
        xp[j] = x[j];
        for &(i, jj) in pattern {
            if jj == j {
                jac[i + j * n] = (fp[i] - fm[i]) / (2.0 * d);
            }
        }
    }
    jac
}

/// GAMMA/h I − J and (ALPHA − i BETA)/h I − J of each state, weights nominal + |x|; the
/// states whose matrices fail the factorization are counted and left out.
fn iteration_matrices(
    valve: &Valve,
    sym: &Symbolic,
    pattern: &[(usize, usize)],
    states: &[&Vec<f64>],
    u: &Inputs,
) -> IterationMatrices {
    let n = valve.dim();
    let nominal = valve.nominal();
    let mut mats =
        IterationMatrices { real: Vec::new(), complex: Vec::new(), weights: Vec::new(), rhs: Vec::new(), fails: 0 };
    let fr = GAMMA / H;
    let fc = Complex::new(ALPHA / H, -BETA / H);
    for x in states {
        let w: Vec<f64> = (0..n).map(|i| nominal[i] + x[i].abs()).collect();
        let jac = jacobian(valve, pattern, x, &w, u);
        let mut vr = vec![0.0; sym.slots()];
        let mut vc = vec![Complex::new(0.0, 0.0); sym.slots()];
        for (i, j, slot) in sym.entries() {
            vr[slot] = -jac[i + j * n];
            vc[slot] = Complex::new(-jac[i + j * n], 0.0);
        }
        for i in 0..n {
            vr[sym.diag_slot(i)] += fr;
            vc[sym.diag_slot(i)] += fc;
        }
        let mut work = vec![0.0; 2 * n];
        let (mut tr, mut tc) = (vr.clone(), vc.clone());
        if sym.factor(&mut tr, &w, &mut work).is_err() || sym.factor(&mut tc, &w, &mut work).is_err() {
            mats.fails += 1;
            continue;
        }
        let mut f = vec![0.0; n];
        valve.derivatives(x, u, &mut f);
        mats.real.push(vr);
        mats.complex.push(vc);
        mats.weights.push(w);
        mats.rhs.push(f);
    }
    mats
}

/// Time of one pass of paired factorizations (real and complex, `Symbolic::factor_pair`, as
/// the integrator factors) over `mats` (each including a copy of the unfactored values).
fn factor_cost(sym: &Symbolic, mats: &IterationMatrices, loops: &Loops) -> f64 {
    let mut work = vec![0.0; 4 * sym.dim()];
    let mut vr = vec![0.0; sym.slots()];
    let mut vc = vec![Complex::new(0.0, 0.0); sym.slots()];
    per_call(loops.batches, loops.la_reps, || {
        for ((r, c), w) in mats.real.iter().zip(&mats.complex).zip(&mats.weights) {
            vr.copy_from_slice(r);
            vc.copy_from_slice(c);
            let _ = black_box(sym.factor_pair(&mut vr, &mut vc, w, &mut work));
        }
    })
}

/// The matrices factored once, for the solves.
fn factored<T: Scalar>(sym: &Symbolic, mats: &[Vec<T>], weights: &[Vec<f64>]) -> Vec<Vec<T>> {
    let mut work = vec![0.0; 2 * sym.dim()];
    mats.iter()
        .zip(weights)
        .map(|(a, w)| {
            let mut v = a.clone();
            sym.factor(&mut v, w, &mut work).unwrap();
            v
        })
        .collect()
}

/// Time of one pass of solves over the factors, the right-hand sides made from f(x) by
/// `load` (each including that).
fn solve_cost<T: Scalar>(
    sym: &Symbolic,
    factors: &[Vec<T>],
    rhs: &[Vec<f64>],
    load: impl Fn(&mut [T], &[f64]),
    loops: &Loops,
) -> f64 {
    let mut b = vec![T::ZERO; sym.dim()];
    per_call(loops.batches, loops.la_reps, || {
        for (lu, f) in factors.iter().zip(rhs) {
            load(&mut b, f);
            sym.solve(black_box(lu), &mut b);
            black_box(&mut b);
        }
    })
}

/// Best wall times [s] of the C ABI run and of the in-process run, `reps` of each.
struct FmiLayer {
    abi: f64,
    sim: f64,
    reps: usize,
}

/// The C ABI run and the in-process run, `reps` of each, interleaved.
fn fmi_layer(api: Api, problem: Problem, reps: usize) -> FmiLayer {
    let (mut abi, mut sim) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps {
        let inst = Inst::new(api, 4);
        let t0 = Instant::now();
        black_box(problem.run(&inst));
        abi = abi.min(t0.elapsed().as_secs_f64());
        drop(inst);
        sim = sim.min(problem.in_process(4, 1e-6, false).wall.as_secs_f64());
    }
    FmiLayer { abi, sim, reps }
}

/// One row of the table: the part, its cost per call [µs], its calls and its time [s].
struct Part {
    name: &'static str,
    per_call: String,
    calls: String,
    time: f64,
}

impl Part {
    fn counted(name: &'static str, per_call: f64, calls: u64) -> Part {
        Part {
            name,
            per_call: format!("{:.3}", per_call * 1e6),
            calls: calls.to_string(),
            time: per_call * calls as f64,
        }
    }
}

/// The measured parts: per-call costs times the run's counts, and the FMI layer's difference.
fn split_rows(problem: Problem, stats: &Statistics, costs: &PerCall, fmi_layer: f64) -> Vec<Part> {
    let real_solves = stats.newton_iterations + stats.accepted_steps + stats.rejected_steps;
    let cplx_solves = stats.newton_iterations;
    vec![
        Part::counted(
            "model right-hand side (`Valve::derivatives`; also those of the FD Jacobians)",
            costs.rhs,
            stats.rhs_evaluations,
        ),
        Part::counted(
            "sparse factorizations, GAMMA/h I − J and (ALPHA − i BETA)/h I − J in one pass",
            costs.factor_pair,
            stats.lu_factorizations,
        ),
        Part::counted("real solve (Newton iterations + accepted + rejected steps)", costs.solve_real, real_solves),
        Part::counted("complex solve (Newton iterations)", costs.solve_complex, cplx_solves),
        Part {
            name: "FMI layer (C ABI run − in-process `Simulation` run)",
            per_call: "—".into(),
            calls: format!("{} doSteps", problem.steps()),
            time: fmi_layer,
        },
    ]
}

/// The section: heading, how it was measured, the table and the linear algebra's total.
fn print_split(
    problem: Problem,
    rows: &[Part],
    stats: &Statistics,
    loops: &Loops,
    mats: &IterationMatrices,
    n_states: usize,
    fmi: &FmiLayer,
) {
    let Loops { batches, rhs_reps, la_reps } = loops;
    let FmiLayer { abi, sim, reps } = *fmi;
    let fails = mats.fails;
    let accounted: f64 = rows.iter().map(|r| r.time).sum();
    let rest = abi - accounted;
    let linalg: f64 = rows[1..4].iter().map(|r| r.time).sum();
    println!("### {}\n", problem.name());
    println!(
        "Estimates, not a profile: the callgrind split above counts instructions, which understates the right-hand side (square roots and divisions, few instructions per cycle). \
         Here each part's cost per call is timed in a tight loop (best of {batches} batches) on {} states sampled along the trajectory (1 ms points spaced logarithmically from 1 ms to 3 s), \
         {rhs_reps} × {} calls of `Valve::derivatives` per batch and {la_reps} × {} of the paired sparse factorization (`solver::sparse::Symbolic::factor_pair` on `Valve::jacobian_pattern()`, weights nominal + |x|, \
         including a copy of the unfactored values) and of each solve, on the iteration matrices with h = 1 ms and J by central differences, and multiplied by the run's counts \
         (in-process `Simulation`, rtol 1e-6: {} accepted, {} rejected steps, {} Newton iterations, {} dense fallbacks); one LU of the counters is one real plus one complex factorization, done in one pass. \
         The FMI layer is the C ABI run's wall time minus the in-process run's (best of {reps} each, interleaved); the rest is the C ABI run's wall time minus all the rows above. \
         The per-call costs are those of a warm cache in a loop over few states, so the rest also absorbs the difference to the costs inside the integrator.{}\n",
        n_states,
        n_states,
        mats.real.len(),
        stats.accepted_steps,
        stats.rejected_steps,
        stats.newton_iterations,
        stats.dense_fallbacks,
        if fails > 0 { format!(" {fails} of the sampled states' matrices failed the sparse factorization's growth test and are left out of (b).") } else { String::new() }
    );
    println!("| part | per call [µs] | calls | time [ms] | share |");
    println!("|---|---:|---:|---:|---:|");
    for Part { name, per_call, calls, time } in rows {
        println!("| {name} | {per_call} | {calls} | {:.3} | {:.1} % |", time * 1e3, 100.0 * time / abi);
    }
    println!(
        "| rest of the integrator (vector operations, error control) | — | — | {:.3} | {:.1} % |",
        rest * 1e3,
        100.0 * rest / abi
    );
    println!("| all: the C ABI run (best of {reps}) | — | — | {:.3} | 100 % |", abi * 1e3);
    println!();
    println!(
        "Linear algebra together: {:.3} ms ({:.1} %). The in-process run takes {:.3} ms.{}\n",
        linalg * 1e3,
        100.0 * linalg / abi,
        sim * 1e3,
        if abi - sim <= 0.0 || rest <= 0.0 {
            " A negative row is a difference of measurements below their noise: that part costs less than the timing can resolve here."
        } else {
            ""
        }
    );
}
