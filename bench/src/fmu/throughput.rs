//! `## Throughput and line segments`: independent instances on 1 and 2 threads, and the cost
//! of the 40 mA step against the number of line segments.

use std::time::{Duration, Instant};

use super::abi::{Api, Inst};
use super::problem::{best_time, Problem};

/// Prints the section; `step_1ms` is the C ABI section's best time of the 40 mA step with
/// 3000 doSteps of 1 ms (the segments table's unit), `budget` the time per timing.
pub fn throughput_section(api: Api, quick: bool, budget: Duration, step_1ms: Duration) {
    println!("## Throughput and line segments\n");
    threads_table(api, quick);
    segments_table(api, budget, step_1ms);
}

/// Runs per second of independent instances on 1 and 2 threads.
fn threads_table(api: Api, quick: bool) {
    // Rounds alternate 1 and 2 threads after a warm-up; the best round of each counts
    // (a round is short, so a slower clock or another process in one round shows up).
    let (per_thread, rounds) = if quick { (10, 2) } else { (40, 9) };
    let mut rate = [0.0f64; 2];
    let round = |threads: usize| {
        let t0 = Instant::now();
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| {
                    for _ in 0..per_thread {
                        let inst = Inst::new(api, 4);
                        Problem::Step(3000).run(&inst);
                    }
                });
            }
        });
        (threads * per_thread) as f64 / t0.elapsed().as_secs_f64()
    };
    round(2);
    for _ in 0..rounds {
        for threads in [1usize, 2] {
            rate[threads - 1] = rate[threads - 1].max(round(threads));
        }
    }
    println!("Independent instances, each the 40 mA step with 3000 doSteps of 1 ms (including instantiation), {per_thread} per thread; best of {rounds} alternating rounds after a warm-up:\n");
    println!("| threads | runs/s | simulated s per wall s | speed-up |");
    println!("|---:|---:|---:|---:|");
    for (k, r) in rate.iter().enumerate() {
        println!("| {} | {:.1} | {:.0} | {:.2} |", k + 1, r, r * 3.0, r / rate[0]);
    }
    println!();
}

/// The 40 mA step with 1 to 16 segments per line: wall time and the integrator's counters.
fn segments_table(api: Api, budget: Duration, step_1ms: Duration) {
    println!("40 mA step, 3000 doSteps of 1 ms, segments per line (brake and return alike):\n");
    println!("| segments | states | wall [ms] | real-time factor | steps | RHS | Jacobians | LU | wall / wall(4) |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for seg in [1, 2, 4, 8, 16] {
        let (wall, _, _) = best_time(api, Problem::Step(3000), seg, budget, 10);
        let s = Problem::Step(3000).counters(seg);
        let states = 10 + 2 * (2 * seg as usize + 1);
        println!(
            "| {seg} | {states} | {:.3} | {:.0} | {} | {} | {} | {} | {:.2} |",
            wall.as_secs_f64() * 1e3,
            3.0 / wall.as_secs_f64(),
            s.accepted_steps,
            s.rhs_evaluations,
            s.jacobian_evaluations,
            s.lu_factorizations,
            wall.as_secs_f64() / step_1ms.as_secs_f64()
        );
    }
    println!();
}
