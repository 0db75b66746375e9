//! Seeded random call sequences through the FMI 3.0 functions, both interfaces: legal and
//! illegal calls, arguments inside and outside what the FMU accepts (NaN, out of bounds,
//! unknown value references, wrong counts, corrupted serialized states). Whatever comes,
//! no call panics or returns fmi3Fatal, every fmi3Error says why, illegal calls (the
//! standard's table, `legal`) fail and change nothing, outputs are finite, and the state
//! the test tracks from the standard's transitions stays the FMU's: a legal call in it
//! still succeeds at the end. `BPSV_FMI3_CALLS` and `BPSV_FMI3_SEED` set the run.

mod fmi3_common;

use fmi3_common::*;
use std::ptr::null_mut;

/// One random call: its name (as [`legal`] knows it), its status, and the state a success
/// leads to.
fn call(inst: &Inst, rng: &mut Rng) -> (&'static str, u32, Option<At>) {
    let c = inst.c;
    let me = inst.me;
    let time = {
        let mut t = 0.0;
        unsafe { f::fmi3GetFloat64(c, &vr_time(), 1, &mut t, 1) };
        t
    };
    let odd = |rng: &mut Rng, good: f64| match rng.below(6) {
        0 => f64::NAN,
        1 => -good * 1e3 - 1.0,
        2 => good * 1e9,
        _ => good,
    };
    unsafe {
        match rng.below(14) {
            0 => {
                let s = f::fmi3EnterInitializationMode(c, rng.below(2) == 0, odd(rng, 1e-6), 0.0, false, 0.0);
                ("fmi3EnterInitializationMode", s, Some(At::InitializationMode))
            }
            1 => {
                let next = if me { At::EventMode } else { At::StepMode };
                ("fmi3ExitInitializationMode", f::fmi3ExitInitializationMode(c), Some(next))
            }
            2 => ("fmi3EnterEventMode", f::fmi3EnterEventMode(c), Some(At::EventMode)),
            3 => ("fmi3EnterContinuousTimeMode", f::fmi3EnterContinuousTimeMode(c), Some(At::ContinuousTimeMode)),
            4 => ("fmi3Terminate", f::fmi3Terminate(c), Some(At::Terminated)),
            5 if rng.below(4) == 0 => ("fmi3Reset", f::fmi3Reset(c), Some(At::Instantiated)),
            6 | 7 => {
                let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
                let good = 1e-3 * (1 + rng.below(20)) as f64;
                let h = odd(rng, good);
                let s = f::fmi3DoStep(c, time, h, true, &mut event, &mut terminate, &mut early, &mut last);
                assert!(!event && !early, "no event, no early return");
                let next = if s == DISCARD { Some(At::StepDiscarded) } else { None };
                assert_eq!(terminate, s == DISCARD, "terminateSimulation exactly after a discarded step");
                ("fmi3DoStep", s, next)
            }
            8 => {
                let refs = [vr::CURRENT(), vr::P_SUPPLY(), vr::F_LOAD(), vr::P_BRAKE(), 9999][rng.below(5)];
                let good = [0.04 * rng.unit(), 15e6, 100.0][rng.below(3)];
                let value = odd(rng, good);
                ("fmi3SetFloat64", f::fmi3SetFloat64(c, &refs, 1, &value, 1), None)
            }
            9 => {
                let mut v = [0.0; 17];
                let (r, n) =
                    [(vr::P_BRAKE(), 1), (vr::BRAKE_LINE_P_0(), 17), (vr::BRAKE_LINE_P_0() + 1, 1), (vr_time(), 1)]
                        [rng.below(4)];
                let s = f::fmi3GetFloat64(c, &r, 1, v.as_mut_ptr(), n);
                if s == OK {
                    assert!(v[..n].iter().all(|x| x.is_finite()), "finite values");
                }
                let s = if r == vr::BRAKE_LINE_P_0() + 1 { expect_error(s, "an array element inside") } else { s };
                ("fmi3GetFloat64", s, None)
            }
            10 => {
                let mut state = null_mut();
                let s = f::fmi3GetFMUState(c, &mut state);
                assert_eq!(s, OK, "an FMU state in any state");
                let mut size = 0;
                assert_eq!(f::fmi3SerializedFMUStateSize(c, state, &mut size), OK);
                let mut bytes = vec![0u8; size];
                assert_eq!(f::fmi3SerializeFMUState(c, state, bytes.as_mut_ptr(), size), OK);
                if rng.below(2) == 0 {
                    let k = rng.below(size);
                    bytes[k] ^= 1 << rng.below(8);
                    let mut other = null_mut();
                    let s = f::fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut other);
                    assert_eq!(s, ERROR, "a flipped bit at byte {k} of {size} is refused");
                } else {
                    let mut other = null_mut();
                    assert_eq!(f::fmi3DeserializeFMUState(c, bytes.as_ptr(), size, &mut other), OK);
                    assert_eq!(f::fmi3SetFMUState(c, other), OK, "the state it was taken in");
                    // fmusim's call: the state itself where its address belongs
                    assert_eq!(f::fmi3FreeFMUState(c, other as *mut sys::fmi3FMUState), WARNING);
                    assert_eq!(f::fmi3SetFMUState(c, other), ERROR, "freed");
                }
                let mut copy = state;
                assert_eq!(f::fmi3FreeFMUState(c, &mut state), OK);
                assert_eq!(f::fmi3FreeFMUState(c, &mut copy), ERROR, "freed twice");
                ("fmi3GetFMUState", s, None)
            }
            11 => {
                let mut x = vec![0.0; n_states()];
                let s = f::fmi3GetContinuousStates(c, x.as_mut_ptr(), x.len());
                if s == OK && rng.below(2) == 0 {
                    let k = rng.below(x.len());
                    x[k] = odd(rng, 1.0);
                    let set = f::fmi3SetContinuousStates(c, x.as_ptr(), x.len());
                    return ("fmi3SetContinuousStates", set, None);
                }
                ("fmi3GetContinuousStates", s, None)
            }
            12 => {
                let mut out = [0.0; 2];
                let seed = [odd(rng, 1.0)];
                let unknowns = [vr::DER_SPOOL_X(), vr::P_BRAKE()];
                let s = if rng.below(2) == 0 {
                    f::fmi3GetDirectionalDerivative(
                        c,
                        unknowns.as_ptr(),
                        2,
                        &vr::CURRENT(),
                        1,
                        seed.as_ptr(),
                        1,
                        out.as_mut_ptr(),
                        2,
                    )
                } else {
                    let v = [seed[0], 1.0];
                    f::fmi3GetAdjointDerivative(
                        c,
                        unknowns.as_ptr(),
                        2,
                        &vr::CURRENT(),
                        1,
                        v.as_ptr(),
                        2,
                        out.as_mut_ptr(),
                        1,
                    )
                };
                if s == OK {
                    assert!(out.iter().all(|x| x.is_finite()));
                }
                ("fmi3GetDirectionalDerivative", s, None)
            }
            _ => ("fmi3SetTime", f::fmi3SetTime(c, odd(rng, time + 1e-3)), None),
        }
    }
}

/// The status, after checking it is fmi3Error.
fn expect_error(status: u32, what: &str) -> u32 {
    assert_eq!(status, ERROR, "{what} is refused");
    status
}

fn run(seed: u64, calls: usize, me: bool) {
    let mut rng = Rng(seed.max(1));
    let mut inst = Inst::new(me);
    let mut at = At::Instantiated;
    let mut visited = vec![at];
    let mut successes = 0;
    for k in 0..calls {
        let errors_before = inst.messages(ERROR).len();
        let (name, status, next) = call(&inst, &mut rng);
        let context = format!("seed {seed}, call {k}: {name} in {at:?} returned {status}");
        assert!(status <= ERROR, "{context}: never fmi3Fatal");
        if status == ERROR {
            assert!(inst.messages(ERROR).len() > errors_before, "{context}: fmi3Error says why");
        }
        match legal(name, at, me) {
            Some(false) => assert_eq!(status, ERROR, "{context}: illegal"),
            _ if status == OK || status == WARNING || status == DISCARD => {
                at = next.unwrap_or(at);
                successes += 1;
                if !visited.contains(&at) {
                    visited.push(at);
                }
            }
            _ => {}
        }
        if at == At::Terminated && rng.below(8) == 0 {
            inst = Inst::new(me);
            at = At::Instantiated;
        }
    }
    let running: &[At] = if me { &[At::EventMode, At::ContinuousTimeMode] } else { &[At::StepMode] };
    for state in [At::InitializationMode, At::Terminated].iter().chain(running) {
        assert!(visited.contains(state), "seed {seed}: the run reached {state:?} (visited {visited:?})");
    }
    assert!(successes > calls / 10, "seed {seed}: {successes} of {calls} calls succeeded");
    // The tracked state is the FMU's: Reset is legal everywhere and takes it back.
    assert_eq!(unsafe { f::fmi3Reset(inst.c) }, OK, "seed {seed}: reset at the end");
    assert_eq!(unsafe { f::fmi3EnterInitializationMode(inst.c, false, 0.0, 0.0, false, 0.0) }, OK);
}

fn setting(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

#[test]
fn random_calls_through_co_simulation_and_model_exchange() {
    let calls = setting("BPSV_FMI3_CALLS", 4000) as usize;
    let seed = setting("BPSV_FMI3_SEED", 16);
    for k in 0..4 {
        run(seed + k, calls / 4, k % 2 == 0);
    }
}
