//! The fuzzer of `fuzz_abi.rs`, one concern per file: the shadow of each instance
//! (`shadow`), the world of one sequence and the check of every answer (`world`), random
//! arguments (`arguments`), instances and transitions (`lifecycle`), variables (`values`),
//! co-simulation (`co_simulation`) and Model Exchange (`exchange`) functions, FMU states
//! (`fmu_state`), and what a campaign measures (`report`).

mod arguments;
mod co_simulation;
mod exchange;
mod fmu_state;
mod lifecycle;
mod report;
mod shadow;
mod values;
mod world;

pub use report::{slowest_report, watchdog, Progress, Stats};

use std::sync::atomic::Ordering;

use crate::harness::Rng;
use world::World;

/// Runs sequences from `first_seed` until `calls` calls are made; returns the statistics.
pub fn campaign(first_seed: u64, calls: u64, keep_slowest: usize, progress: &Progress) -> Stats {
    let mut stats = Stats { keep_slowest, ..Stats::default() };
    let mut seed = first_seed;
    while stats.calls < calls {
        progress.seed.store(seed, Ordering::Relaxed);
        let mut rng = Rng::new(seed);
        let n_slots = 1 + rng.below(3);
        let length = 50 + rng.below(1500);
        let mut world = World {
            rng,
            seed,
            slots: (0..n_slots).map(|_| None).collect(),
            snaps: Vec::new(),
            stale: Vec::new(),
            blobs: Vec::new(),
            trace: Vec::new(),
            stats: &mut stats,
            progress,
            foreign: vec![0u64; 8192],
        };
        for _ in 0..length {
            world.step();
        }
        world.teardown();
        stats.sequences += 1;
        seed += 1;
    }
    stats
}
