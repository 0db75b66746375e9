//! The packaged FMU's C ABI, driven through its raw functions as an importer would:
//! instantiation, the state machine, NULL pointers, unknown value references, refused
//! values, communication points, FMU state and its serialization, logging.
//!
//! Value references and the GUID are read from the FMU's own model description.

mod common;
#[macro_use]
mod harness;

use std::ffi::{c_char, CStr, CString};
use std::ptr::{null, null_mut};

use harness::*;

const OUTPUTS: [&str; 13] = [
    "p_brake", "p_port_B", "p_return", "p_relief", "p_pilot", "x_spool", "theta", "y_piston", "v_piston", "Q_brake",
    "Q_relief", "x_relief", "Q_supply",
];

/// `n` steps of `h` from `t`, returning the outputs after each.
fn run(inst: &Inst, t: f64, h: f64, n: usize) -> Vec<Vec<u64>> {
    (0..n)
        .map(|i| {
            let t = t + i as f64 * h;
            assert_eq!(inst.step(t, h), OK, "step at {t}: {:?}", inst.messages());
            inst.output_bits()
        })
        .collect()
}

// --- tests -----------------------------------------------------------------------------

#[test]
fn platform_and_version() {
    let platform = unsafe { CStr::from_ptr(call!(fmi2GetTypesPlatform())) };
    let version = unsafe { CStr::from_ptr(call!(fmi2GetVersion())) };
    assert_eq!(platform.to_str().unwrap(), "default");
    assert_eq!(version.to_str().unwrap(), "2.0");
}

#[test]
fn instantiate_refuses_and_says_why() {
    // (NULL allocateMemory and freeMemory are accepted: tests/memory_callbacks.rs.)
    let cases: [(Options, &str); 4] = [
        (Options { guid: Some("{00000000-0000-0000-0000-000000000000}".into()), ..Options::default() }, "GUID"),
        (Options { guid: None, ..Options::default() }, "GUID"),
        (Options { fmu_type: Some(2), ..Options::default() }, "neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"),
        (Options { name: Some(String::new()), ..Options::default() }, "instanceName"),
    ];
    for (options, reason) in cases {
        let inst = Inst::with(options);
        assert!(inst.c.is_null());
        let m = inst.last_message();
        assert!(m.starts_with("fmi2Instantiate: ") && m.contains(reason), "{reason}: {m:?}");
    }
    assert!(Inst::with(Options { name: None, ..Options::default() }).c.is_null());
    assert!(Inst::with(Options { logger: false, ..Options::default() }).c.is_null());
    let guid = CString::new(common::guid()).unwrap();
    let c = call!(fmi2Instantiate(c"x".as_ptr(), sys::fmi2Type_fmi2CoSimulation, guid.as_ptr(), null(), null(), 0, 0));
    assert!(c.is_null());
}

#[test]
fn component_environment_may_be_null() {
    let guid = CString::new(common::guid()).unwrap();
    let callbacks = sys::fmi2CallbackFunctions {
        logger: logger(),
        allocateMemory: Some(calloc),
        freeMemory: Some(free),
        stepFinished: None,
        componentEnvironment: null_mut(),
    };
    let c =
        call!(fmi2Instantiate(c"x".as_ptr(), sys::fmi2Type_fmi2CoSimulation, guid.as_ptr(), null(), &callbacks, 0, 0));
    assert!(!c.is_null());
    assert_eq!(call!(fmi2EnterInitializationMode(c)), OK);
    assert_eq!(call!(fmi2ExitInitializationMode(c)), OK);
    assert_eq!(call!(fmi2DoStep(c, 0.0, 1e-3, 1)), OK);
    call!(fmi2FreeInstance(c));
}

#[test]
fn calls_out_of_sequence_are_refused_and_logged() {
    let inst = Inst::new();
    assert_eq!(inst.step(0.0, 1e-3), ERROR);
    assert_eq!(inst.last_message(), "fmi2DoStep: illegal call in state Instantiated");
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), ERROR);
    let mut v = 0.0;
    assert_eq!(call!(fmi2GetReal(inst.c, &common::vr("p_brake"), 1, &mut v)), ERROR);
    assert_eq!(inst.set("p_brake", 1.0), ERROR, "outputs are never set");

    inst.init();
    assert_eq!(call!(fmi2SetupExperiment(inst.c, 0, 0.0, 0.0, 0, 0.0)), ERROR);
    assert_eq!(inst.last_message(), "fmi2SetupExperiment: illegal call in state StepComplete");
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), ERROR);
    assert_eq!(call!(fmi2CancelStep(inst.c)), ERROR);
    assert_eq!(inst.last_message(), "fmi2CancelStep: illegal call in state StepComplete");
    assert_eq!(inst.set("spool.W", 3e-3), ERROR, "fixed parameters are fixed after initialization");
    assert!(inst.last_message().contains("spool.W is a fixed parameter"), "{}", inst.last_message());
    assert_eq!(inst.set("actuator.Kg", 2e6), OK, "tunable parameters may be set between steps");
    assert_eq!(inst.set("current", 0.01), OK, "inputs may be set between steps");
    assert_eq!(inst.step(0.0, 1e-3), OK);

    assert_eq!(call!(fmi2Terminate(inst.c)), OK);
    assert_eq!(inst.step(1e-3, 1e-3), ERROR);
    assert_eq!(inst.last_message(), "fmi2DoStep: illegal call in state Terminated");
    assert!(inst.get("p_brake").is_finite(), "values can still be read after fmi2Terminate");

    assert_eq!(call!(fmi2Reset(inst.c)), OK);
    assert_eq!(inst.step(0.0, 1e-3), ERROR, "after fmi2Reset the instance is not initialized");
    inst.init();
    assert_eq!(inst.get("current"), 0.0, "fmi2Reset restores the start values");
    assert_eq!(inst.step(0.0, 1e-3), OK);
}

#[test]
fn null_pointers_are_errors() {
    let (vr, mut x, mut i, mut b) = (common::vr("current"), 0.0f64, 0i32, 0i32);
    let c = null_mut();
    assert_eq!(call!(fmi2SetDebugLogging(c, 1, 0, null())), ERROR);
    assert_eq!(call!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)), ERROR);
    assert_eq!(call!(fmi2EnterInitializationMode(c)), ERROR);
    assert_eq!(call!(fmi2DoStep(c, 0.0, 1e-3, 1)), ERROR);
    assert_eq!(call!(fmi2GetReal(c, &vr, 1, &mut x)), ERROR);
    assert_eq!(call!(fmi2GetInteger(c, &vr, 1, &mut i)), ERROR);
    assert_eq!(call!(fmi2GetBoolean(c, &vr, 1, &mut b)), ERROR);
    assert_eq!(call!(fmi2GetRealStatus(c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, &mut x)), ERROR);
    call!(fmi2FreeInstance(c));

    let inst = Inst::initialized();
    assert_eq!(call!(fmi2GetReal(inst.c, null(), 1, &mut x)), ERROR);
    assert_eq!(inst.last_message(), "fmi2GetReal: vr is NULL");
    assert_eq!(call!(fmi2GetReal(inst.c, &vr, 1, null_mut())), ERROR);
    assert_eq!(call!(fmi2SetReal(inst.c, &vr, 1, null())), ERROR);
    assert_eq!(call!(fmi2GetReal(inst.c, null(), 0, null_mut())), OK, "nothing asked, nothing read");
    assert_eq!(call!(fmi2GetString(inst.c, &vr, 1, null_mut())), ERROR);
    assert_eq!(call!(fmi2GetFMUstate(inst.c, null_mut())), ERROR);
    assert_eq!(call!(fmi2SetFMUstate(inst.c, null_mut())), ERROR);
    assert_eq!(call!(fmi2SetDebugLogging(inst.c, 1, 1, null())), ERROR);
    assert_eq!(call!(fmi2GetRealStatus(inst.c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, null_mut())), ERROR);
    assert_eq!(call!(fmi2GetBooleanStatus(inst.c, sys::fmi2StatusKind_fmi2Terminated, null_mut())), ERROR);
    assert_eq!(call!(fmi2GetDirectionalDerivative(inst.c, &vr, 1, &vr, 1, null(), &mut x)), ERROR);
    assert_eq!(inst.step(0.0, 1e-3), OK, "the instance is still usable");
}

#[test]
fn unknown_value_references_are_errors_and_change_nothing() {
    let inst = Inst::initialized();
    let mut x = 0.0;
    assert_eq!(call!(fmi2GetReal(inst.c, &9999, 1, &mut x)), ERROR);
    assert!(inst.last_message().contains("9999"), "{}", inst.last_message());
    let mut i = 0;
    assert_eq!(call!(fmi2GetInteger(inst.c, &common::vr("current"), 1, &mut i)), ERROR, "a Real is no Integer");
    assert_eq!(call!(fmi2GetInteger(inst.c, &common::vr("valve"), 1, &mut i)), OK);
    assert_eq!(i, 1);
    let vrs = [common::vr("current"), 9999];
    assert_eq!(call!(fmi2SetReal(inst.c, vrs.as_ptr(), 2, [0.04, 1.0].as_ptr())), ERROR);
    assert_eq!(inst.get("current"), 0.0, "a refused call sets nothing");
    let mut b = 0;
    assert_eq!(call!(fmi2GetBoolean(inst.c, &0, 1, &mut b)), ERROR);
    assert_eq!(call!(fmi2SetString(inst.c, &0, 1, [c"x".as_ptr()].as_ptr())), ERROR);
}

#[test]
fn non_finite_and_out_of_range_inputs_are_refused_and_change_nothing() {
    let (a, b) = (Inst::initialized(), Inst::initialized());
    assert_eq!(a.set("current", f64::NAN), ERROR);
    assert!(a.last_message().contains("current") && a.last_message().contains("not finite"));
    let vrs = [common::vr("current"), common::vr("p_supply")];
    assert_eq!(call!(fmi2SetReal(a.c, vrs.as_ptr(), 2, [0.04, f64::INFINITY].as_ptr())), ERROR);
    assert_eq!(a.get("current"), 0.0, "nothing was set");
    assert_eq!(a.set("current", 2.0), ERROR);
    assert!(a.last_message().contains("current = 2 A is outside [-1, 1]"), "{}", a.last_message());
    let order = 1;
    assert_eq!(call!(fmi2SetRealInputDerivatives(a.c, &vrs[0], 1, &order, &f64::NAN)), ERROR);
    assert_eq!(call!(fmi2SetRealInputDerivatives(a.c, &vrs[0], 1, &2, &1.0)), ERROR, "only order 1");
    assert_eq!(call!(fmi2SetRealInputDerivatives(a.c, &common::vr("p_brake"), 1, &order, &1.0)), ERROR);

    // The refused calls left no trace: both instances continue identically.
    for inst in [&a, &b] {
        assert_eq!(inst.set("current", 0.04), OK);
    }
    assert_eq!(run(&a, 0.0, 1e-3, 20), run(&b, 0.0, 1e-3, 20));
}

#[test]
fn out_of_range_parameters_are_refused_at_exit_initialization() {
    let inst = Inst::new();
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
    assert_eq!(inst.set("solver.rtol", 0.5), OK, "bounds are checked when initialization ends");
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), ERROR);
    let m = inst.last_message();
    assert!(m.contains("solver.rtol = 0.5 is outside [1e-12, 0.01]"), "{m}");
    assert_eq!(inst.set("solver.rtol", 1e-6), OK);
    let mut bad = 3;
    assert_eq!(call!(fmi2SetInteger(inst.c, &common::vr("valve"), 1, &bad)), ERROR);
    assert!(inst.last_message().contains("ValveType"), "{}", inst.last_message());
    bad = 0;
    assert_eq!(call!(fmi2SetInteger(inst.c, &common::vr("brake_line.segments"), 1, &bad)), OK);
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), ERROR);
    assert!(inst.last_message().contains("brake_line.segments"));
    assert_eq!(call!(fmi2SetInteger(inst.c, &common::vr("brake_line.segments"), 1, &4)), OK);
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK, "{:?}", inst.messages());
}

#[test]
fn wrong_communication_points_and_steps_are_refused() {
    let inst = Inst::initialized();
    assert_eq!(inst.step(0.1, 1e-3), ERROR);
    assert!(inst.last_message().contains("currentCommunicationPoint"), "{}", inst.last_message());
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        assert_eq!(inst.step(0.0, h), ERROR, "h = {h}");
    }
    assert_eq!(inst.step(f64::NAN, 1e-3), ERROR);
    assert_eq!(inst.step(0.0, 1e-3), OK);
    assert_eq!(inst.step(1e-3 * (1.0 + 1e-15), 1e-3), OK, "rounding of the importer's time is tolerated");
    assert_eq!(inst.last_successful_time(), 1e-3 * (1.0 + 1e-15) + 1e-3, "steps end exactly at t + h");
}

#[test]
fn fmu_state_restores_bit_for_bit() {
    let inst = Inst::initialized();
    run(&inst, 0.0, 0.05, 4);
    assert_eq!(inst.set("current", 0.04), OK);
    let s = inst.get_state();
    let first = run(&inst, 0.2, 1e-3, 60);
    assert_eq!(call!(fmi2SetFMUstate(inst.c, s)), OK);
    assert_eq!(inst.last_successful_time(), 0.2);
    assert_eq!(inst.get("current"), 0.04);
    assert_eq!(run(&inst, 0.2, 1e-3, 60), first, "same steps after fmi2SetFMUstate, same bits");

    // Into another instance that was never initialized.
    let other = Inst::new();
    assert_eq!(call!(fmi2SetFMUstate(other.c, s)), OK);
    assert_eq!(run(&other, 0.2, 1e-3, 60), first);

    // Overwriting a state in place, then freeing it.
    let mut same = s;
    assert_eq!(call!(fmi2GetFMUstate(inst.c, &mut same)), OK);
    assert_eq!(same, s, "an existing state is updated in place");
    inst.free_state(s);
}

#[test]
fn serialized_state_round_trips_and_damage_is_refused() {
    let inst = Inst::initialized();
    assert_eq!(inst.set("current", 0.04), OK);
    run(&inst, 0.0, 0.01, 20);
    let s = inst.get_state();
    let bytes = inst.serialize(s);
    let first = run(&inst, 0.2, 1e-3, 40);

    let other = Inst::new();
    let (status, s2) = other.deserialize(&bytes);
    assert_eq!(status, OK, "{:?}", other.messages());
    assert_eq!(call!(fmi2SetFMUstate(other.c, s2)), OK);
    assert_eq!(run(&other, 0.2, 1e-3, 40), first, "deserialized state continues bit for bit");
    assert_eq!(other.serialize(s2), bytes, "serialization is deterministic");

    let refused = |damaged: &[u8], why: &str| {
        let (status, s) = other.deserialize(damaged);
        assert_eq!(status, ERROR, "{why}");
        assert!(s.is_null());
        other.last_message()
    };
    for n in [0, 7, 12, bytes.len() / 2, bytes.len() - 1] {
        assert!(refused(&bytes[..n], "truncated").contains("fmi2DeSerializeFMUstate"));
    }
    for i in (0..bytes.len()).step_by(11) {
        let mut d = bytes.clone();
        d[i] ^= 1 << (i % 8);
        refused(&d, &format!("bit flipped in byte {i}"));
    }
    let mut longer = bytes.clone();
    longer.push(0);
    refused(&longer, "trailing byte");
    let mut d = bytes.clone();
    d[0] = b'X';
    assert!(refused(&d, "magic").contains("magic"));
    let mut d = bytes.clone();
    d[8..12].copy_from_slice(&99u32.to_le_bytes());
    assert!(refused(&reseal(d), "version").contains("version 99"));
    let mut d = bytes.clone();
    let guid_at = 16;
    d[guid_at + 1] = if d[guid_at + 1] == b'0' { b'1' } else { b'0' };
    assert!(refused(&reseal(d), "GUID").contains("GUID"));
    let mut d = bytes.clone();
    d[40] ^= 0xff;
    assert!(refused(&d, "checksum").contains("corrupted"));

    // Damage to a state given to a slot that holds one leaves that state intact.
    let mut slot = s2;
    let mut d = bytes.clone();
    d[30] ^= 1;
    assert_eq!(call!(fmi2DeSerializeFMUstate(other.c, d.as_ptr() as *const c_char, d.len(), &mut slot)), ERROR);
    assert_eq!(call!(fmi2SetFMUstate(other.c, slot)), OK);
    assert_eq!(run(&other, 0.2, 1e-3, 40), first);
    other.free_state(slot);
    inst.free_state(s);
}

#[test]
fn logger_gets_percent_signs_intact_and_debug_logging_is_honoured() {
    let inst = Inst::initialized().keep_all();
    let category = c"log%s%n%d";
    assert_eq!(call!(fmi2SetDebugLogging(inst.c, 1, 1, &category.as_ptr())), ERROR);
    assert_eq!(inst.last_message(), "fmi2SetDebugLogging: unknown log category \"log%s%n%d\"");

    let events =
        |inst: &Inst| inst.messages().iter().filter(|m| m.1 == "logCalls" && m.2.starts_with("fmi2SetReal")).count();
    assert_eq!(inst.set("current", 0.01), OK);
    assert_eq!(events(&inst), 0, "debug logging is off");
    assert_eq!(call!(fmi2SetDebugLogging(inst.c, 1, 0, null())), OK);
    assert_eq!(inst.set("current", 0.02), OK);
    assert_eq!(events(&inst), 1);
    assert!(inst.last_message().contains("current = 0.02"), "{}", inst.last_message());
    assert_eq!(call!(fmi2SetDebugLogging(inst.c, 0, 1, &c"logCalls".as_ptr())), OK);
    assert_eq!(inst.set("current", 0.03), OK);
    assert_eq!(events(&inst), 1, "logCalls switched off");
    assert_eq!(inst.set("current", f64::NAN), ERROR);
    let (status, category, _) = inst.last();
    assert_eq!((status, category.as_str()), (ERROR, "logStatusError"), "errors are always logged");
    assert_eq!(inst.violations(), Vec::<String>::new(), "every message came as \"%s\", its category fitting");
}

#[test]
fn directional_derivatives_follow_the_model_structure() {
    let inst = Inst::initialized();
    assert_eq!(inst.set("current", 0.04), OK);
    run(&inst, 0.0, 0.01, 10);
    let unknowns: Vec<u32> = OUTPUTS.iter().map(|n| common::vr(n)).collect();
    let knowns = [common::vr("current"), common::vr("p_supply"), common::vr("F_load")];
    for (j, &known) in knowns.iter().enumerate() {
        let mut d = vec![f64::NAN; unknowns.len()];
        let status = call!(fmi2GetDirectionalDerivative(
            inst.c,
            unknowns.as_ptr(),
            unknowns.len(),
            &known,
            1,
            &1.0,
            d.as_mut_ptr()
        ));
        assert_eq!(status, OK);
        for (i, name) in OUTPUTS.iter().enumerate() {
            // As declared in ModelStructure: only Q_brake and Q_supply depend on p_supply.
            let feedthrough = j == 1 && (*name == "Q_brake" || *name == "Q_supply");
            if !feedthrough {
                assert_eq!(d[i], 0.0, "d {name} / d input {j} is structurally zero");
                continue;
            }
            // Compare with a difference quotient taken through fmi2SetReal / fmi2GetReal.
            let p = inst.get("p_supply");
            let dp = 1e-4 * p;
            assert_eq!(inst.set("p_supply", p + dp), OK);
            let hi = inst.get(name);
            assert_eq!(inst.set("p_supply", p - dp), OK);
            let lo = inst.get(name);
            assert_eq!(inst.set("p_supply", p), OK);
            let fd = (hi - lo) / (2.0 * dp);
            // Measured 1.1e-8 (Q_brake) and 4.8e-9 (Q_supply) of the difference quotient.
            assert!(d[i] != 0.0 && (d[i] - fd).abs() <= 1.1e-7 * fd.abs(), "d {name}/d p_supply = {} vs {fd}", d[i]);
        }
    }
    let mut d = 0.0;
    assert_eq!(call!(fmi2GetDirectionalDerivative(inst.c, &9999, 1, &knowns[0], 1, &1.0, &mut d)), ERROR);
    assert_eq!(call!(fmi2GetDirectionalDerivative(inst.c, &unknowns[0], 1, &unknowns[1], 1, &1.0, &mut d)), ERROR);
}

#[test]
fn output_derivatives_of_order_one_only() {
    let inst = Inst::initialized();
    assert_eq!(inst.set("current", 0.04), OK);
    run(&inst, 0.0, 0.01, 3);
    let vr = common::vr("p_brake");
    let mut d = f64::NAN;
    assert_eq!(call!(fmi2GetRealOutputDerivatives(inst.c, &vr, 1, &1, &mut d)), OK);
    let p0 = inst.get("p_brake");
    assert_eq!(inst.step(0.03, 1e-6), OK);
    let slope = (inst.get("p_brake") - p0) / 1e-6;
    assert!(d > 0.0 && (d - slope).abs() < 1e-2 * slope.abs(), "dp/dt = {d}, difference quotient {slope}");
    assert_eq!(call!(fmi2GetRealOutputDerivatives(inst.c, &vr, 1, &2, &mut d)), ERROR);
    assert_eq!(call!(fmi2GetRealOutputDerivatives(inst.c, &common::vr("current"), 1, &1, &mut d)), ERROR);
}

#[test]
fn input_derivatives_extrapolate_over_the_next_step_only() {
    let inst = Inst::initialized();
    let vr = common::vr("current");
    assert_eq!(call!(fmi2SetRealInputDerivatives(inst.c, &vr, 1, &1, &0.4)), OK);
    assert_eq!(inst.step(0.0, 0.1), OK);
    assert!((inst.get("current") - 0.04).abs() < 1e-15, "current {} after the ramp", inst.get("current"));
    assert_eq!(inst.step(0.1, 0.1), OK);
    assert!((inst.get("current") - 0.04).abs() < 1e-15, "held after the step: {}", inst.get("current"));
}

#[test]
fn status_queries() {
    let inst = Inst::initialized();
    let mut b = 1;
    assert_eq!(call!(fmi2GetBooleanStatus(inst.c, sys::fmi2StatusKind_fmi2Terminated, &mut b)), OK);
    assert_eq!(b, 0);
    let mut s = 0;
    assert_eq!(call!(fmi2GetStatus(inst.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut s)), DISCARD);
    let mut i = 0;
    assert_eq!(call!(fmi2GetIntegerStatus(inst.c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut i)), DISCARD);
    let mut p = null();
    assert_eq!(call!(fmi2GetStringStatus(inst.c, sys::fmi2StatusKind_fmi2PendingStatus, &mut p)), DISCARD);
}

/// An integrator failure: fmi2Discard, the instance stays at the last time it reached and
/// says it wants to terminate.
#[test]
fn integrator_failure_is_a_discard_at_the_last_good_time() {
    let inst = Inst::new();
    assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
    assert_eq!(call!(fmi2SetInteger(inst.c, &common::vr("solver.max_steps"), 1, &3)), OK);
    assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK);
    assert_eq!(inst.set("current", 0.04), OK);
    assert_eq!(inst.step(0.0, 1.0), DISCARD);
    assert!(inst.last_message().starts_with("fmi2DoStep: "), "{}", inst.last_message());
    let mut b = 0;
    assert_eq!(call!(fmi2GetBooleanStatus(inst.c, sys::fmi2StatusKind_fmi2Terminated, &mut b)), OK);
    assert_eq!(b, 1);
    let t = inst.last_successful_time();
    assert!((0.0..1.0).contains(&t), "last successful time {t}");
    assert!(inst.get("p_brake").is_finite());
    assert_eq!(inst.step(t, 1e-3), ERROR, "no step after a failed one");
    assert_eq!(call!(fmi2Terminate(inst.c)), OK);
}
