//! The serialized FMI 3.0 FMU state: a round trip continues bit for bit, in the same and in
//! another instance; every truncation, a flipped bit in every byte, trailing bytes and a
//! payload not marked as FMI 3.0's are refused with a message, leaving the instance as it was.

mod fmi3_common;

use fmi3_common::*;
use std::ptr::null_mut;

fn serialized(inst: &Inst) -> Vec<u8> {
    unsafe {
        let mut state = null_mut();
        assert_eq!(f::fmi3GetFMUState(inst.c, &mut state), OK);
        let mut size = 0;
        assert_eq!(f::fmi3SerializedFMUStateSize(inst.c, state, &mut size), OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(f::fmi3SerializeFMUState(inst.c, state, bytes.as_mut_ptr(), size), OK);
        assert_eq!(f::fmi3FreeFMUState(inst.c, &mut state), OK);
        assert!(state.is_null(), "freed and cleared");
        bytes
    }
}

fn restore(inst: &Inst, bytes: &[u8]) -> u32 {
    unsafe {
        let mut state = null_mut();
        let status = f::fmi3DeserializeFMUState(inst.c, bytes.as_ptr(), bytes.len(), &mut state);
        if status == OK {
            assert_eq!(f::fmi3SetFMUState(inst.c, state), OK);
            f::fmi3FreeFMUState(inst.c, &mut state);
        }
        status
    }
}

/// `n` steps of 1 ms at 40 mA from the instance's time; p_brake after each.
fn steps(inst: &Inst, n: usize) -> Vec<f64> {
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    unsafe { assert_eq!(f::fmi3SetFloat64(inst.c, &vr::CURRENT(), 1, &0.04, 1), OK) };
    (0..n)
        .map(|_| unsafe {
            let t = inst.time();
            assert_eq!(f::fmi3DoStep(inst.c, t, 1e-3, true, &mut event, &mut terminate, &mut early, &mut last), OK);
            let mut p = 0.0;
            assert_eq!(f::fmi3GetFloat64(inst.c, &vr::P_BRAKE(), 1, &mut p, 1), OK);
            p
        })
        .collect()
}

#[test]
fn a_serialized_state_continues_bit_for_bit() {
    let a = Inst::at(At::StepMode, false);
    steps(&a, 30);
    let bytes = serialized(&a);
    let reference: Vec<u64> = steps(&a, 40).iter().map(|p| p.to_bits()).collect();
    assert_eq!(restore(&a, &bytes), OK);
    assert_eq!(steps(&a, 40).iter().map(|p| p.to_bits()).collect::<Vec<_>>(), reference, "same instance");
    let b = Inst::at(At::StepMode, false);
    assert_eq!(restore(&b, &bytes), OK);
    assert_eq!(steps(&b, 40).iter().map(|p| p.to_bits()).collect::<Vec<_>>(), reference, "another instance");
}

#[test]
fn damaged_and_foreign_states_are_refused_and_change_nothing() {
    let inst = Inst::at(At::StepMode, false);
    steps(&inst, 20);
    let bytes = serialized(&inst);
    let time = inst.time();
    let mut rng = Rng(16);
    let mut refused = 0;
    for cut in 0..bytes.len() {
        assert_eq!(restore(&inst, &bytes[..cut]), ERROR, "truncated to {cut} of {} bytes", bytes.len());
        refused += 1;
    }
    for k in 0..bytes.len() {
        let mut damaged = bytes.clone();
        damaged[k] ^= 1 << rng.below(8);
        assert_eq!(restore(&inst, &damaged), ERROR, "a flipped bit in byte {k}");
        refused += 1;
    }
    let mut longer = bytes.clone();
    longer.push(0);
    assert_eq!(restore(&inst, &longer), ERROR, "a trailing byte");
    assert_eq!(inst.messages(ERROR).len(), refused + 1, "each refusal says why");
    assert_eq!(inst.time().to_bits(), time.to_bits(), "nothing restored");
    assert_eq!(restore(&inst, &bytes), OK, "the intact state still restores");
}

#[test]
fn a_valid_frame_around_a_payload_not_marked_fmi3_is_refused() {
    // What an FMI 2.0 state of the same FMU is (tests/python/test_fmi3.py passes a real one):
    // the same frame and GUID, a payload of the other state machine.
    let inst = Inst::at(At::StepMode, false);
    let mut bytes = serialized(&inst);
    // The payload starts after magic (8), version (4), GUID length (4), GUID, payload length (8).
    let mark = 8 + 4 + 4 + guid().len() + 8;
    assert_eq!(&bytes[mark..mark + 4], b"FMI3");
    bytes[mark..mark + 4].copy_from_slice(b"FMI2");
    let body = bytes.len() - 4;
    let sum = fmu_core::fmu::serialize::checksum(&bytes[..body]);
    bytes[body..].copy_from_slice(&sum.to_le_bytes());
    assert_eq!(restore(&inst, &bytes), ERROR);
    let said = inst.messages(ERROR).pop().unwrap_or_default();
    assert!(said.contains("not an FMI 3.0 state"), "{said}");
}
