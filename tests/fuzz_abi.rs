//! Fuzzing of the packaged FMU's C ABI: seeded random sequences of fmi2 calls with random
//! arguments (NULL pointers, unknown value references, NaN, ±inf, huge and tiny values,
//! zero, negative and NaN step sizes, wrong communication points, random, damaged and
//! re-sealed serialized states, foreign pointers) over a few instances and FMU states at a
//! time.
//!
//! Instances of both interfaces, co-simulation and Model Exchange; for Model Exchange
//! also the importer's side of integration: continuous states with right and wrong counts,
//! NULL, non-finite and wild values, times, derivatives, and explicit Euler steps.
//!
//! A shadow of each instance's state machine (from the standard's tables in `harness`)
//! checks every answer: forbidden calls return fmi2Error with a message naming the
//! function; every fmi2Warning, fmi2Discard or fmi2Error comes with a message; no call
//! returns anything else; outputs, states, nominals and derivatives returned with fmi2OK
//! are finite; the logger's contract holds (format "%s", category matching the status, no
//! panic inside the FMU); no call takes longer than a watchdog allows. The fuzzer's parts
//! are in `tests/fuzz/`.
//!
//! The suite runs a short seeded campaign. A long one:
//!
//! ```sh
//! BPSV_FUZZ_CALLS=10000000 BPSV_FUZZ_SEED=1 cargo test --release --test fuzz_abi -- --nocapture
//! ```
//!
//! (`BPSV_FUZZ_CALLS`: calls to make at least; `BPSV_FUZZ_SEED`: first sequence seed, each
//! sequence `i` uses seed + i, so a failure names the seed that reproduces it;
//! `BPSV_FUZZ_SLOWEST`: how many of the slowest calls to report, 8 by default.) Every call
//! is timed: the summary gives the wall time per function and the slowest calls, each with
//! its seed, its call number and the instance's parameters and inputs that differ from
//! their start values (asked of the instance after the call; where it refuses, those the
//! fuzzer set), as `name=value` ready to be taken into a test.

mod common;
#[macro_use]
mod harness;
mod fuzz;

use std::sync::atomic::AtomicU64;
use std::sync::Arc;
use std::time::{Duration, Instant};

use fuzz::{campaign, slowest_report, watchdog, Progress};

fn env(name: &str) -> Option<u64> {
    std::env::var(name).ok().and_then(|v| v.replace('_', "").parse().ok())
}

#[test]
fn random_call_sequences() {
    let calls = env("BPSV_FUZZ_CALLS").unwrap_or(60_000);
    let seed = env("BPSV_FUZZ_SEED").unwrap_or(1);
    let progress = Arc::new(Progress { calls: AtomicU64::new(0), seed: AtomicU64::new(seed) });
    let _watchdog = watchdog(progress.clone(), Duration::from_secs(60));
    let started = Instant::now();
    let keep_slowest = env("BPSV_FUZZ_SLOWEST").unwrap_or(8) as usize;
    let stats = campaign(seed, calls, keep_slowest, &progress);
    let elapsed = started.elapsed();
    println!(
        "fuzz: {} calls in {} sequences (seeds {seed}..{}) in {:.1} s: {} OK, {} warning, {} discard, {} error; \
         {} steps done, {} discarded; serialized states: {} accepted, {} refused",
        stats.calls,
        stats.sequences,
        seed + stats.sequences,
        elapsed.as_secs_f64(),
        stats.by_status[0],
        stats.by_status[1],
        stats.by_status[2],
        stats.by_status[3],
        stats.steps_ok,
        stats.steps_discarded,
        stats.blobs_accepted,
        stats.blobs_refused,
    );
    println!(
        "fuzz: Model Exchange: {} derivatives given, {} discarded",
        stats.derivatives_ok, stats.derivatives_discarded
    );
    println!("{}", slowest_report(&stats));
    assert!(stats.steps_ok > 0 && stats.blobs_accepted > 0 && stats.steps_discarded + stats.by_status[3] > 0);
    assert!(stats.derivatives_ok > 0 && stats.derivatives_discarded > 0);
}
