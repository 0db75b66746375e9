//! Concurrency: 64 instances of the packaged FMU driven from 8 threads at once, all alive
//! together and stepped in an interleaved order, give results bit-identical to the same
//! runs made one after another on one thread: instances share no mutable state.

mod common;
#[macro_use]
mod harness;

use std::sync::{Arc, Barrier};

use harness::*;

const INSTANCES: usize = 64;
const THREADS: usize = 8;
const STEPS: usize = 60;

/// The run of instance `k`: its own parameters, inputs and step sizes.
struct Run {
    k: usize,
    inst: Inst,
    t: f64,
    step: usize,
    trace: Vec<u64>,
}

impl Run {
    fn new(k: usize) -> Run {
        let inst = Inst::new();
        assert_eq!(inst.set_int("valve", 1 + (k % 2) as i32), OK);
        assert_eq!(inst.set("solver.rtol", [1e-6, 1e-5, 1e-7][k % 3]), OK);
        assert_eq!(inst.set_int("brake_line.segments", 1 + (k % 4) as i32), OK);
        assert_eq!(inst.set("F_load", 100.0 * k as f64), OK);
        if k.is_multiple_of(5) {
            assert_eq!(call!(fmi2SetDebugLogging(inst.c, 1, 0, std::ptr::null())), OK);
        }
        inst.init();
        Run { k, inst, t: 0.0, step: 0, trace: Vec::new() }
    }

    /// One step; false when the run is over.
    fn advance(&mut self) -> bool {
        if self.step == STEPS {
            // The final state, serialized, is part of the result.
            let bytes = self.inst.serialized();
            self.trace.extend(bytes.chunks(8).map(|c| c.iter().fold(0u64, |h, &b| h << 8 | b as u64)));
            return false;
        }
        let k = self.k as f64;
        let current = if self.step >= 5 { 0.01 + 0.0005 * k } else { 0.0 };
        assert_eq!(self.inst.set("current", current), OK);
        if self.step % 7 == 3 {
            let vr = var("p_supply").vr;
            assert_eq!(call!(fmi2SetRealInputDerivatives(self.inst.c, &vr, 1, &1, &(1e7 * (k - 32.0)))), OK);
        }
        let h = [1e-4, 1e-3, 2.5e-3][(self.step + self.k) % 3];
        assert_eq!(self.inst.step(self.t, h), OK, "instance {}: {:?}", self.k, self.inst.last());
        self.t += h;
        self.step += 1;
        self.trace.extend(self.inst.output_bits());
        let mut d = vec![0.0; 2];
        let vrs = [var("p_brake").vr, var("x_spool").vr];
        assert_eq!(
            call!(fmi2GetRealOutputDerivatives(self.inst.c, vrs.as_ptr(), 2, [1, 1].as_ptr(), d.as_mut_ptr())),
            OK
        );
        self.trace.extend(d.iter().map(|x| x.to_bits()));
        true
    }
}

fn sequential() -> Vec<Vec<u64>> {
    (0..INSTANCES)
        .map(|k| {
            let mut run = Run::new(k);
            while run.advance() {}
            run.trace
        })
        .collect()
}

#[test]
fn instances_on_threads_agree_bit_for_bit_with_one_after_another() {
    let reference = sequential();
    let barrier = Arc::new(Barrier::new(THREADS));
    let handles: Vec<_> = (0..THREADS)
        .map(|thread| {
            let barrier = barrier.clone();
            std::thread::spawn(move || {
                // Each thread owns instances thread, thread + 8, ...: all 64 exist at once
                // and are stepped round robin, so calls of different instances interleave
                // within a thread and across threads.
                let mut runs: Vec<Run> = (thread..INSTANCES).step_by(THREADS).map(Run::new).collect();
                barrier.wait();
                let mut active = true;
                while active {
                    active = false;
                    for run in runs.iter_mut() {
                        active |= run.advance();
                    }
                }
                runs.into_iter().map(|r| (r.k, r.trace, r.inst.violations())).collect::<Vec<_>>()
            })
        })
        .collect();
    let mut parallel = vec![Vec::new(); INSTANCES];
    for h in handles {
        for (k, trace, violations) in h.join().expect("a thread failed") {
            assert!(violations.is_empty(), "instance {k}: {violations:?}");
            parallel[k] = trace;
        }
    }
    for k in 0..INSTANCES {
        assert_eq!(parallel[k].len(), reference[k].len(), "instance {k}");
        assert!(parallel[k] == reference[k], "instance {k} differs between the threaded and the sequential run");
    }
    // The runs do differ from each other: the comparison is not vacuous.
    assert_ne!(reference[1], reference[2]);
}

/// Instantiation and freeing on many threads at once, interleaved with steps.
#[test]
fn instantiate_and_free_concurrently() {
    let handles: Vec<_> = (0..THREADS)
        .map(|thread| {
            std::thread::spawn(move || {
                for i in 0..20 {
                    let inst = Inst::initialized();
                    assert_eq!(inst.set("current", 0.001 * (thread + i) as f64), OK);
                    assert_eq!(inst.step(0.0, 1e-4), OK);
                    let bytes = inst.serialized();
                    let other = Inst::new();
                    other.restore(&bytes);
                    assert_eq!(other.output_bits(), inst.output_bits());
                }
            })
        })
        .collect();
    for h in handles {
        h.join().expect("a thread failed");
    }
}
