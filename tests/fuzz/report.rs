//! What a campaign measures (statuses, steps, wall time per function, the slowest calls
//! with what reproduces them) and the watchdog that aborts a hanging one.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::harness::*;

#[derive(Default)]
pub struct Stats {
    pub calls: u64,
    pub sequences: u64,
    pub by_status: [u64; 6],
    pub steps_ok: u64,
    pub steps_discarded: u64,
    pub blobs_accepted: u64,
    pub blobs_refused: u64,
    /// Model Exchange: fmi2GetDerivatives answered with finite values, or fmi2Discard.
    pub derivatives_ok: u64,
    pub derivatives_discarded: u64,
    /// The slowest calls, slowest first, at most `keep_slowest`.
    pub slowest: Vec<Slow>,
    pub keep_slowest: usize,
    /// Per function: calls, total and longest wall time.
    pub by_function: HashMap<&'static str, (u64, Duration, Duration)>,
}

/// One of the slowest calls, with what reproduces it.
pub struct Slow {
    pub elapsed: Duration,
    pub what: &'static str,
    pub seed: u64,
    /// Call number within the campaign.
    pub call: u64,
    pub status: u32,
    pub a: f64,
    pub b: f64,
    /// The instance's state before the call and its time, when known.
    pub state: St,
    pub t: Option<f64>,
    /// Parameters and inputs set on the instance before the call.
    pub settings: String,
}

/// Progress seen by the watchdog.
pub struct Progress {
    pub calls: AtomicU64,
    pub seed: AtomicU64,
}

/// Aborts the process with the current seed if no call finishes for `limit`; stops when
/// the returned guard is dropped.
pub fn watchdog(progress: Arc<Progress>, limit: Duration) -> Watchdog {
    let stop = Arc::new(AtomicU64::new(0));
    let flag = stop.clone();
    let thread = std::thread::spawn(move || {
        let (mut last, mut since) = (u64::MAX, Instant::now());
        while flag.load(Ordering::Relaxed) == 0 {
            std::thread::park_timeout(Duration::from_millis(500));
            let now = progress.calls.load(Ordering::Relaxed);
            if now != last {
                (last, since) = (now, Instant::now());
            } else if since.elapsed() > limit {
                eprintln!(
                    "fuzz: no progress for {limit:?} in the sequence of seed {} (call {now}): hang",
                    progress.seed.load(Ordering::Relaxed)
                );
                std::process::abort();
            }
        }
    });
    Watchdog { stop, thread: Some(thread) }
}

pub struct Watchdog {
    pub stop: Arc<AtomicU64>,
    pub thread: Option<std::thread::JoinHandle<()>>,
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.stop.store(1, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

/// The parameters and inputs that differ from their start values, as `name=value`, asked of
/// the instance itself (fmi2GetReal and fmi2GetInteger of parameters and inputs change
/// nothing); `None` where it refuses (the shadow's record is used then).
pub fn asked_settings(c: sys::fmi2Component) -> Option<String> {
    let value = |x: f64| if x.fract() == 0.0 && x.abs() < 1e6 { format!("{x}") } else { format!("{x:e}") };
    let mut out = Vec::new();
    for v in variables().iter().filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input)) {
        let x = match v.base {
            Base::Real => {
                let mut x = f64::NAN;
                (call!(fmi2GetReal(c, &v.vr, 1, &mut x)) == OK).then_some(x)?
            }
            Base::Integer => {
                let mut i = 0;
                (call!(fmi2GetInteger(c, &v.vr, 1, &mut i)) == OK).then_some(i as f64)?
            }
            _ => continue,
        };
        if v.start.is_none_or(|s| s.to_bits() != x.to_bits()) {
            out.push(format!("{}={}", v.name, value(x)));
        }
    }
    Some(out.join(" "))
}

/// Wall time per function (calls, mean, longest) and the slowest calls with the seed, the
/// call number, and the parameters and inputs set on the instance before each.
pub fn slowest_report(stats: &Stats) -> String {
    let mut out = String::from("fuzz: wall time per function (calls, mean, longest):\n");
    let mut by: Vec<_> = stats.by_function.iter().collect();
    by.sort_by_key(|entry| std::cmp::Reverse(entry.1 .2));
    for (what, (n, total, max)) in by {
        out += &format!("  {what:<32} {n:>9} {:>10.1?} {max:>10.1?}\n", *total / (*n).max(1) as u32);
    }
    out += &format!("fuzz: the {} slowest calls:\n", stats.slowest.len());
    for s in &stats.slowest {
        let t = s.t.map_or("?".to_string(), |t| t.to_string());
        out += &format!(
            "  {:>10.1?} {} (a {:e}, b {:e}) -> status {}, seed {} call {}, in {:?} at t = {t}\n      with: {}\n",
            s.elapsed, s.what, s.a, s.b, s.status, s.seed, s.call, s.state, s.settings
        );
    }
    out
}
