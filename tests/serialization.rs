//! The serialized FMU state through the packaged FMU's C ABI: a round-trip property over
//! random scenarios; every truncation and every single-bit flip of a real serialized
//! state, random blobs, another GUID and another format version refused with fmi2Error
//! (and the instance unchanged and still working); and altered states whose checksum was
//! recomputed either refused or, if accepted, behaving (legal state, finite outputs).
//! Model Exchange: states taken in event mode and continuous-time mode round trip bit for
//! bit, and an instance refuses the states of the other interface.

mod common;
#[macro_use]
mod harness;

use std::ffi::c_char;
use std::ptr::null_mut;

use fmu_core::fmu::serialize::FORMAT_VERSION;
use harness::*;

/// A random but valid scenario, left in one of the reachable states (not error).
struct Scenario {
    rng: Rng,
}

impl Scenario {
    /// Random parameters and inputs within their bounds (cheap ones: few line segments).
    fn configure(&mut self, inst: &Inst) {
        let r = &mut self.rng;
        if r.chance(0.5) {
            assert_eq!(inst.set_int("valve", 1 + r.below(2) as i32), OK);
        }
        if r.chance(0.5) {
            assert_eq!(inst.set("solver.rtol", r.log_range(1e-8, 1e-4)), OK);
        }
        for name in ["brake_line.segments", "return_line.segments"] {
            if r.chance(0.3) {
                assert_eq!(inst.set_int(name, 1 + r.below(6) as i32), OK);
            }
        }
        self.inputs(inst);
    }

    fn inputs(&mut self, inst: &Inst) {
        let r = &mut self.rng;
        if r.chance(0.7) {
            assert_eq!(inst.set("current", r.range(-0.05, 0.05)), OK, "{:?}", inst.last());
        }
        if r.chance(0.3) {
            assert_eq!(inst.set("p_supply", r.range(0.0, 35e6)), OK);
        }
        if r.chance(0.3) {
            assert_eq!(inst.set("F_load", r.range(-1e4, 1e4)), OK);
        }
        if r.chance(0.2) {
            let vr = var("current").vr;
            assert_eq!(call!(fmi2SetRealInputDerivatives(inst.c, &vr, 1, &1, &r.range(-1.0, 1.0))), OK);
        }
    }

    /// `n` random steps from the instance's time; the outputs after each, as bits.
    fn steps(&mut self, inst: &Inst, n: usize) -> Vec<Vec<u64>> {
        let mut out = Vec::new();
        for _ in 0..n {
            self.inputs(inst);
            let t = inst.last_successful_time();
            let h = self.rng.log_range(1e-6, 1e-2);
            assert_eq!(inst.step(t, h), OK, "{:?}", inst.last());
            out.push(inst.output_bits());
        }
        out
    }

    /// A new instance in a random state reached by random valid calls.
    fn instance(&mut self) -> (Inst, St) {
        let inst = Inst::new();
        self.configure(&inst);
        let target = *self.rng.pick(&[
            St::Instantiated,
            St::InitializationMode,
            St::StepComplete,
            St::StepComplete,
            St::Terminated,
        ]);
        if target == St::Instantiated {
            return (inst, target);
        }
        assert_eq!(call!(fmi2SetupExperiment(inst.c, 0, 0.0, self.rng.range(0.0, 10.0), 0, 0.0)), OK);
        assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
        if self.rng.chance(0.5) {
            self.configure(&inst);
        }
        if target == St::InitializationMode {
            return (inst, target);
        }
        assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK, "{:?}", inst.last());
        let n = self.rng.below(6);
        self.steps(&inst, n);
        if target == St::Terminated {
            assert_eq!(call!(fmi2Terminate(inst.c)), OK);
        }
        (inst, target)
    }
}

/// Brings an instance from `s` to stepComplete with the same calls for any instance.
fn to_step_complete(inst: &Inst, s: St) {
    match s {
        St::Instantiated => {
            assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
            assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK, "{:?}", inst.last());
        }
        St::InitializationMode => assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK, "{:?}", inst.last()),
        _ => {}
    }
}

#[test]
fn round_trip_property() {
    let cases = 40;
    for seed in 0..cases {
        let mut scenario = Scenario { rng: Rng::new(seed) };
        let (a, s) = scenario.instance();
        let bytes = a.serialized();
        assert_eq!(recorded_state(&bytes), Some(s), "seed {seed}");
        let b = Inst::new();
        b.restore(&bytes);
        assert_eq!(b.serialized(), bytes, "seed {seed}: serialize(deserialize(x)) == x");
        if s == St::Terminated {
            continue;
        }
        // Both continue identically, bit for bit.
        to_step_complete(&a, s);
        to_step_complete(&b, s);
        assert_eq!(a.output_bits(), b.output_bits(), "seed {seed}");
        let mut ra = Scenario { rng: Rng::new(1000 + seed) };
        let mut rb = Scenario { rng: Rng::new(1000 + seed) };
        assert_eq!(ra.steps(&a, 8), rb.steps(&b, 8), "seed {seed}: continuation after the round trip");
        assert!(a.violations().is_empty() && b.violations().is_empty());
    }
}

/// A real serialized state: an instance in the middle of a 40 mA step response.
fn real_state() -> (Inst, Vec<u8>) {
    let inst = Inst::initialized();
    assert_eq!(inst.set("current", 0.04), OK);
    for k in 0..20 {
        assert_eq!(inst.step(k as f64 * 1e-3, 1e-3), OK);
    }
    let bytes = inst.serialized();
    (inst, bytes)
}

/// Asserts that deserializing `bytes` is refused: fmi2Error, a message, no state made,
/// and the state in `slot` untouched.
fn assert_refused(inst: &Inst, bytes: &[u8], slot: sys::fmi2FMUstate, what: &dyn Fn() -> String) {
    let logged = inst.log_count();
    let mut s = slot;
    let status = call!(fmi2DeSerializeFMUstate(inst.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut s));
    if status != ERROR || s != slot || inst.log_count() == logged {
        panic!("{}: status {status}, state {s:?} (slot {slot:?}), last message {:?}", what(), inst.last());
    }
    let (st, category, message) = inst.last();
    assert!(
        st == ERROR && category == "logStatusError" && message.starts_with("fmi2DeSerializeFMUstate: "),
        "{}: {message}",
        what()
    );
}

/// The instance is unchanged and continues like the reference.
fn assert_still_working(inst: &Inst, before: &[u8], reference: &[Vec<u64>]) {
    assert_eq!(inst.serialized(), before, "the instance changed");
    let t = inst.last_successful_time();
    let mut got = Vec::new();
    for k in 0..reference.len() {
        assert_eq!(inst.step(t + k as f64 * 1e-3, 1e-3), OK, "{:?}", inst.last());
        got.push(inst.output_bits());
    }
    assert_eq!(got, reference, "the instance continues as before");
    inst.restore(before);
}

fn continuation(bytes: &[u8]) -> Vec<Vec<u64>> {
    let inst = Inst::new();
    inst.restore(bytes);
    let t = inst.last_successful_time();
    (0..5)
        .map(|k| {
            assert_eq!(inst.step(t + k as f64 * 1e-3, 1e-3), OK);
            inst.output_bits()
        })
        .collect()
}

#[test]
fn every_truncation_is_refused() {
    let (inst, bytes) = real_state();
    let reference = continuation(&bytes);
    let slot = inst.get_state();
    for n in 0..bytes.len() {
        assert_refused(&inst, &bytes[..n], if n % 2 == 0 { null_mut() } else { slot }, &|| {
            format!("truncated to {n} of {} bytes", bytes.len())
        });
    }
    // Longer is no better.
    let mut longer = bytes.clone();
    longer.push(0);
    assert_refused(&inst, &longer, null_mut(), &|| "one byte appended".into());
    assert_eq!(inst.serialize(slot), bytes, "the state in the slot is intact");
    inst.free_state(slot);
    assert_still_working(&inst, &bytes, &reference);
    println!("{} truncations refused", bytes.len());
}

#[test]
fn every_single_bit_flip_is_refused() {
    let (inst, bytes) = real_state();
    let reference = continuation(&bytes);
    let slot = inst.get_state();
    let mut damaged = bytes.clone();
    for bit in 0..bytes.len() * 8 {
        damaged[bit / 8] ^= 1 << (bit % 8);
        assert_refused(&inst, &damaged, if bit % 2 == 0 { null_mut() } else { slot }, &|| {
            format!("bit {bit} of {} flipped", bytes.len() * 8)
        });
        damaged[bit / 8] ^= 1 << (bit % 8);
    }
    assert_eq!(inst.serialize(slot), bytes, "the state in the slot is intact");
    inst.free_state(slot);
    assert!(inst.violations().is_empty(), "{:?}", inst.violations());
    assert_still_working(&inst, &bytes, &reference);
    println!("{} single-bit flips refused", bytes.len() * 8);
}

#[test]
fn random_blobs_are_refused() {
    let (inst, bytes) = real_state();
    let reference = continuation(&bytes);
    let mut rng = Rng::new(7);
    let f = frame(&bytes);
    for k in 0..20_000 {
        let n = match k % 4 {
            0 => rng.below(64),
            1 => rng.below(bytes.len() * 2),
            _ => bytes.len(),
        };
        let mut blob = rng.bytes(n);
        if k % 2 == 1 && n >= f.payload.start {
            // A valid frame header (magic, version, GUID, the real payload length), random
            // payload and checksum.
            blob[..f.payload.start].copy_from_slice(&bytes[..f.payload.start]);
        }
        assert_refused(&inst, &blob, null_mut(), &|| format!("random blob {k} of {n} bytes"));
    }
    assert_still_working(&inst, &bytes, &reference);
}

#[test]
fn another_guid_or_format_version_is_refused() {
    let (inst, bytes) = real_state();
    let f = frame(&bytes);
    // Another FMU's GUID, same length, checksum recomputed.
    let mut other = bytes.clone();
    let last = f.guid.end - 2;
    other[last] = if other[last] == b'0' { b'1' } else { b'0' };
    assert_refused(&inst, &reseal(other), null_mut(), &|| "other GUID".into());
    assert!(inst.last_message().contains("GUID"), "{}", inst.last_message());
    // A GUID of another length.
    let mut other = bytes[..16].to_vec();
    let guid = b"{00000000-0000-0000-0000-000000000000}-x";
    other[12..16].copy_from_slice(&(guid.len() as u32).to_le_bytes());
    other.extend_from_slice(guid);
    other.extend_from_slice(&bytes[f.guid.end..]);
    assert_refused(&inst, &reseal(other), null_mut(), &|| "GUID of another length".into());
    // Other format versions (the one before this FMU's: the states of older builds),
    // checksum recomputed.
    let current = u32::from_le_bytes(bytes[f.version_at..f.version_at + 4].try_into().unwrap());
    assert_eq!(current, FORMAT_VERSION);
    for version in [0u32, 1, current - 1, current + 1, 255, u32::MAX] {
        let mut other = bytes.clone();
        other[f.version_at..f.version_at + 4].copy_from_slice(&version.to_le_bytes());
        assert_refused(&inst, &reseal(other), null_mut(), &|| format!("format version {version}"));
        assert!(inst.last_message().contains(&format!("version {version}")), "{}", inst.last_message());
    }
    // A state of an instance with other parameters is a state of this FMU: accepted.
    let prototype = Inst::new();
    assert_eq!(prototype.set_int("valve", 2), OK);
    prototype.init();
    inst.restore(&prototype.serialized());
    let mut valve = 0;
    assert_eq!(call!(fmi2GetInteger(inst.c, &var("valve").vr, 1, &mut valve)), OK);
    assert_eq!(valve, 2);
}

/// States altered inside and sealed again with a correct checksum (as a deliberate forgery
/// or a bug elsewhere would make them): each is refused, or accepted as a state that
/// behaves: a legal state of the state machine, finite outputs, steps that succeed or are
/// discarded, never a crash or a panic inside the FMU.
#[test]
fn altered_states_with_a_correct_checksum_are_refused_or_behave() {
    let (inst, bytes) = real_state();
    let f = frame(&bytes);
    let payload = f.payload.clone();
    let mut accepted = 0;
    let mut refused = 0;
    let check = |forged: &[u8], what: &str, accepted: &mut usize, refused: &mut usize| {
        let (status, s) = inst.deserialize(forged);
        if status == ERROR {
            assert!(s.is_null(), "{what}");
            *refused += 1;
            return;
        }
        assert_eq!(status, OK, "{what}: {:?}", inst.last());
        *accepted += 1;
        let target = Inst::new();
        assert_eq!(call!(fmi2SetFMUstate(target.c, s)), OK, "{what}");
        inst.free_state(s);
        behaves(&target, what);
    };
    // Every bit of the instance state field and of the model's flags and parameters (the
    // first 700 payload bytes); sampled bits of the rest.
    let mut rng = Rng::new(11);
    for byte in payload.clone() {
        let dense = byte < payload.start + 700;
        for bit in 0..8 {
            if !dense && !rng.chance(0.05) {
                continue;
            }
            let mut forged = bytes.clone();
            forged[byte] ^= 1 << bit;
            check(
                &reseal(forged),
                &format!("payload byte {} bit {bit}", byte - payload.start),
                &mut accepted,
                &mut refused,
            );
        }
    }
    // Every instance state, of either interface, recorded with a co-simulation model.
    for s in St::ALL {
        check(&with_recorded_state(&bytes, s), &format!("recorded state {s:?}"), &mut accepted, &mut refused);
    }
    println!("altered states: {accepted} accepted and behaving, {refused} refused");
    assert!(inst.violations().is_empty(), "{:?}", inst.violations());
}

/// An instance restored from an altered state is in a state of the standard's machine that
/// a real instance can be in, and every output it gives is finite.
fn behaves(inst: &Inst, what: &str) {
    let state = recorded_state(&inst.serialized()).unwrap_or_else(|| panic!("{what}: no valid state"));
    assert!(reachable(state), "{what}: restored into {state:?}, which no real instance reaches");
    let vrs = output_vrs();
    let mut y = vec![0.0; vrs.len()];
    if allowed(inst.interface, F::GetReal, state) && state != St::InitializationMode {
        let status = call!(fmi2GetReal(inst.c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr()));
        assert!(status == OK || status == ERROR, "{what}: {status}");
        if status == OK {
            assert!(y.iter().all(|v| v.is_finite()), "{what}: outputs {y:?}");
        }
    }
    if allowed(inst.interface, F::GetReal, state) {
        // Every parameter within its bounds, as fmi2ExitInitializationMode requires.
        for v in variables().iter().filter(|v| v.causality == Causality::Parameter) {
            let x = match v.base {
                Base::Real => {
                    let mut x = f64::NAN;
                    assert_eq!(call!(fmi2GetReal(inst.c, &v.vr, 1, &mut x)), OK, "{what}");
                    x
                }
                _ => {
                    let mut i = 0;
                    assert_eq!(call!(fmi2GetInteger(inst.c, &v.vr, 1, &mut i)), OK, "{what}");
                    i as f64
                }
            };
            let initialized = !matches!(state, St::Instantiated | St::InitializationMode);
            assert!(!initialized || (x.is_finite() && v.in_bounds(x)), "{what}: {} = {x} in state {state:?}", v.name);
        }
    }
    if state == St::StepComplete {
        let t = inst.last_successful_time();
        let status = inst.step(t, 1e-5);
        assert!(matches!(status, OK | WARNING | DISCARD | ERROR), "{what}: step {status}");
        if status != ERROR {
            let status = call!(fmi2GetReal(inst.c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr()));
            assert_eq!(status, OK, "{what}: {:?}", inst.last());
            assert!(y.iter().all(|v| v.is_finite()), "{what}: outputs after a step {y:?}");
        }
    }
    assert!(inst.violations().is_empty(), "{what}: {:?}", inst.violations());
}

#[test]
fn failed_and_error_states_round_trip() {
    // stepFailed: an integrator failure.
    let failed = Inst::new();
    assert_eq!(call!(fmi2EnterInitializationMode(failed.c)), OK);
    assert_eq!(failed.set_int("solver.max_steps", 3), OK);
    assert_eq!(call!(fmi2ExitInitializationMode(failed.c)), OK);
    assert_eq!(failed.set("current", 0.04), OK);
    assert_eq!(failed.step(0.0, 1.0), DISCARD);
    let bytes = failed.serialized();
    assert_eq!(recorded_state(&bytes), Some(St::StepFailed));
    let other = Inst::new();
    other.restore(&bytes);
    assert_eq!(other.serialized(), bytes);
    assert_eq!(other.last_successful_time(), failed.last_successful_time());
    assert_eq!(other.output_bits(), failed.output_bits());
    // error: recorded in state error (fmi2GetFMUstate is allowed there).
    let error = with_recorded_state(&bytes, St::Error);
    other.restore(&error);
    assert_eq!(other.serialized(), error);
}

/// Bits, for exact comparison.
fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// `n` explicit Euler steps of `h` by the importer of a Model Exchange instance in
/// continuous-time mode, from time `t`; the states after each, as bits.
fn euler(inst: &Inst, t: f64, h: f64, n: usize) -> Vec<Vec<u64>> {
    (1..=n)
        .map(|k| {
            let (status, dx) = inst.derivatives();
            assert_eq!(status, OK, "{:?}", inst.last());
            let x: Vec<f64> = inst.continuous_states().iter().zip(&dx).map(|(x, dx)| x + h * dx).collect();
            assert_eq!(inst.set_time(t + k as f64 * h), OK);
            assert_eq!(inst.set_continuous_states(&x), OK, "{:?}", inst.last());
            assert_eq!(call!(fmi2CompletedIntegratorStep(inst.c, 1, &mut 0, &mut 0)), OK);
            bits(&inst.continuous_states())
        })
        .collect()
}

/// A Model Exchange instance after a 40 mA input step and a few integrator steps, left in
/// continuous-time mode or back in event mode.
fn exchange_state(event_mode: bool) -> Inst {
    let inst = Inst::model_exchange();
    inst.init();
    assert_eq!(inst.set("current", 0.04), OK);
    inst.enter_continuous_time_mode();
    euler(&inst, 0.0, 1e-8, 10);
    if event_mode {
        assert_eq!(call!(fmi2EnterEventMode(inst.c)), OK);
    }
    inst
}

/// What an importer reads of a Model Exchange instance: states, derivatives, outputs.
fn exchange_view(inst: &Inst) -> (Vec<u64>, Vec<u64>, Vec<u64>) {
    let (status, dx) = inst.derivatives();
    assert_eq!(status, OK, "{:?}", inst.last());
    (bits(&inst.continuous_states()), bits(&dx), inst.output_bits())
}

#[test]
fn model_exchange_states_round_trip() {
    for (event_mode, s) in [(true, St::EventMode), (false, St::ContinuousTimeMode)] {
        let a = exchange_state(event_mode);
        let seen = exchange_view(&a);
        // fmi2GetFMUstate and fmi2SetFMUstate on the instance itself, after moving on.
        let state = a.get_state();
        let bytes = a.serialize(state);
        assert_eq!(recorded_state(&bytes), Some(s));
        if event_mode {
            a.enter_continuous_time_mode();
        }
        euler(&a, 1e-7, 1e-8, 5);
        assert_ne!(exchange_view(&a).0, seen.0, "{s:?}: the states moved on");
        assert_eq!(call!(fmi2SetFMUstate(a.c, state)), OK, "{:?}", a.last());
        a.free_state(state);
        assert_eq!(exchange_view(&a), seen, "{s:?}: restored in place");
        assert_eq!(a.serialized(), bytes, "{s:?}");
        // Serialized, deserialized into another instance.
        let b = Inst::model_exchange();
        b.restore(&bytes);
        assert_eq!(b.serialized(), bytes, "{s:?}: serialize(deserialize(x)) == x");
        assert_eq!(exchange_view(&b), seen, "{s:?}: states, derivatives and outputs after the round trip");
        // Both continue identically, bit for bit.
        for inst in [&a, &b] {
            if event_mode {
                inst.enter_continuous_time_mode();
            }
        }
        assert_eq!(euler(&a, 1e-7, 1e-8, 5), euler(&b, 1e-7, 1e-8, 5), "{s:?}: continuation");
        assert!(a.violations().is_empty() && b.violations().is_empty());
    }
}

/// An FMU state of one interface set into an instance of the other: fmi2Error naming the
/// interfaces, and the instance unchanged. Deserializing is allowed (it makes a state, and
/// changes no instance).
#[test]
fn a_state_of_the_other_interface_is_refused() {
    let terminated = exchange_state(false);
    assert_eq!(call!(fmi2Terminate(terminated.c)), OK);
    let (_, cs) = real_state();
    let cases = [
        (Interface::CoSimulation, exchange_state(true).serialized(), "Model Exchange"),
        (Interface::CoSimulation, exchange_state(false).serialized(), "Model Exchange"),
        (Interface::CoSimulation, terminated.serialized(), "Model Exchange"),
        (Interface::ModelExchange, cs, "co-simulation"),
    ];
    for (interface, bytes, other) in cases {
        let inst = Inst::new_for(interface);
        inst.init();
        let before = inst.serialized();
        let (status, s) = inst.deserialize(&bytes);
        assert_eq!(status, OK, "{:?}", inst.last());
        let logged = inst.log_count();
        assert_eq!(call!(fmi2SetFMUstate(inst.c, s)), ERROR, "{other} state into a {interface:?} instance");
        let (st, category, message) = inst.last();
        assert!(inst.log_count() > logged && st == ERROR && category == "logStatusError", "{message}");
        assert!(message.starts_with("fmi2SetFMUstate: ") && message.contains(other), "{message}");
        inst.free_state(s);
        assert_eq!(inst.serialized(), before, "the refused state changed the instance");
        assert!(inst.violations().is_empty(), "{:?}", inst.violations());
    }
}
