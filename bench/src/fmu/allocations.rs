//! `## Heap allocations`: counted around the C ABI linked into this binary.

use crate::ramp;

use super::abi::{Api, Inst};
use super::allocator::counters;

/// Prints the section: the heap of an instance and of a serialized state, and the
/// allocations per doStep of the 40 mA step and of the ramp.
pub fn allocations_section() {
    println!("## Heap allocations (the C ABI linked into the benchmark, counting global allocator)\n");
    let linked_api = Api::linked();
    let (a0, b0) = counters();
    let inst = Inst::new(linked_api, 4);
    let (a1, b1) = counters();
    let state_bytes = inst.serialized_size();
    let (a2, _) = counters();
    inst.set_current(0.04, None);
    let (a3, _) = counters();
    for k in 0..3000 {
        inst.step(k as f64 * 1e-3, 1e-3);
    }
    let (a4, b4) = counters();
    drop(inst);
    let inst = Inst::new(linked_api, 4);
    let (a5, _) = counters();
    for k in 0..4500 {
        let t = k as f64 * 1e-3;
        let (i, s) = ramp(t);
        inst.set_current(i, Some(s));
        inst.step(t, 1e-3);
    }
    let (a6, _) = counters();
    drop(inst);
    println!("| quantity | value |");
    println!("|---|---:|");
    println!("| heap held by one initialized instance (instantiate + initialize) [bytes] | {} |", b1 - b0);
    println!("| allocations to instantiate and initialize | {} |", a1 - a0);
    println!("| serialized FMU state (fmi2SerializedFMUstateSize) [bytes] | {state_bytes} |");
    println!("| allocations of fmi2GetFMUstate + size + free | {} |", a2 - a1);
    println!(
        "| allocations per doStep, 40 mA step, 3000 × 1 ms | {:.3} ({} in all; heap change {} bytes) |",
        (a4 - a3) as f64 / 3000.0,
        a4 - a3,
        b4 as i64 - b1 as i64
    );
    println!(
        "| allocations per doStep + fmi2SetReal + fmi2SetRealInputDerivatives, ramp, 4500 × 1 ms | {:.3} ({} in all) |",
        (a6 - a5) as f64 / 4500.0,
        a6 - a5
    );
    println!();
}
