//! Benchmarks of the packaged FMU through its C ABI (`cargo xtask bench` runs this and
//! writes `validation/BENCHMARKS.md`).
//!
//! `fmu_bench SO_PATH` prints Markdown sections on stdout:
//! - wall time (best of several repetitions) and real-time factor of the 40 mA step over
//!   3 s (current 0 -> 40 mA at t = 0, from the equilibrium at 0 mA) with one doStep of
//!   3 s, 3000 doSteps of 1 ms and 30000 of 0.1 ms, and of the 40 mA ramp with 1 ms steps,
//!   through the shared library loaded with libloading; the integrator's work counters come
//!   from an in-process `Simulation` of the same problem (the FMU does not export them), and
//!   so does the accuracy: the largest |p_brake − p_brake_ref| over the 1 ms communication
//!   points, the reference being the same problem at rtol 1e-10;
//! - heap allocations per doStep, bytes per instance and per serialized state, counted by a
//!   global allocator around the same C ABI linked into this binary (the library as an rlib);
//! - throughput of independent instances on 1 and 2 threads;
//! - cost against the number of line segments;
//! - a time split of the 40 mA step with 3000 doSteps of 1 ms: per-call costs of the
//!   right-hand side and of the sparse factorizations and solves, timed in loops on states
//!   of the trajectory, times the run's counts, and the FMI layer as the C ABI run's wall
//!   time minus the in-process run's;
//! - the wall time of the slowest initializations the fuzzer found (in process), which
//!   `tests/initialization_bound.rs` bounds in work, not in time.
//!
//! The sections' headings are unnumbered; `cargo xtask bench` orders and numbers them.
//! `--times PATH` writes section 1's best wall times ("key seconds") and errors ("err_key
//! Pa") for `bench/scipy_bench.py`.
//!
//! `fmu_bench SO_PATH --profile [held | held-fine]` runs only the 40 mA step with 3000
//! doSteps of 1 ms (or the ramp held over 1 ms or 0.1 ms doSteps), for
//! `valgrind --tool=callgrind`; `fmu_bench SO_PATH --port` prints only the brake port's section;
//! `fmu_bench SO_PATH --counters` only section 1's counters and errors (in-process, untimed);
//! `fmu_bench SO_PATH --split [--quick]` only the time split; `--initialization` only the
//! initialization's section.
//!
//! The sections and their parts are the modules of `bpsv_bench::fmu`.

use std::time::Duration;

use bpsv_bench::fmu::abi::{Api, Inst};
use bpsv_bench::fmu::allocator::Counting;
use bpsv_bench::fmu::problem::Problem;
use bpsv_bench::fmu::{allocations, c_abi, initialization, port, throughput, time_split};

#[global_allocator]
static GLOBAL: Counting = Counting;

fn main() {
    let so = std::env::args().nth(1).expect("usage: fmu_bench PATH/TO/BrakePressureServoValve.so [--quick]");
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    // --times PATH: the best wall times of section 1 as "key seconds" lines (for scipy_bench.py).
    let times_path = args.iter().position(|a| a == "--times").and_then(|k| args.get(k + 1)).cloned();
    let budget = Duration::from_secs_f64(if quick { 0.3 } else { 2.0 });
    let lib: &'static libloading::Library =
        Box::leak(Box::new(unsafe { libloading::Library::new(&so) }.expect("load the FMU's shared library")));
    let api = Api::load(lib);
    if args.iter().any(|a| a == "--profile") {
        // One 40 mA step with 3000 doSteps of 1 ms (or, after `--profile`, `held`: the ramp
        // held over 4500 doSteps of 1 ms, `held-fine`: over 45000 of 0.1 ms), for
        // `valgrind --tool=callgrind`.
        let which = args.iter().position(|a| a == "--profile").and_then(|k| args.get(k + 1));
        let problem = match which.map(String::as_str) {
            Some("held") => Problem::Ramp(false, 4500),
            Some("held-fine") => Problem::Ramp(false, 45000),
            _ => Problem::Step(3000),
        };
        let inst = Inst::new(api, 4);
        println!("p_brake {}", problem.run(&inst));
        return;
    }
    if args.iter().any(|a| a == "--counters") {
        // Section 1's problems in-process: counters and errors, no timing.
        c_abi::counters_only();
        return;
    }
    if args.iter().any(|a| a == "--split") {
        // The time split alone.
        time_split::time_split(api, quick);
        return;
    }
    if args.iter().any(|a| a == "--initialization") {
        initialization::initialization_section();
        return;
    }
    if args.iter().any(|a| a == "--port") {
        // The brake port's section alone.
        port::port_section(api, quick);
        return;
    }
    let step_1ms = c_abi::c_abi_section(api, budget, times_path);
    allocations::allocations_section();
    throughput::throughput_section(api, quick, budget, step_1ms);
    port::port_section(api, quick);
    time_split::time_split(api, quick);
    initialization::initialization_section();
    eprintln!("fmu_bench: done");
}
