//! What Model Exchange tells the importer's solver, through the packaged FMU's C ABI (FMI
//! 2.0) and the packaged FMI 3.0 FMU's (tests/fmi3_common):
//!
//! - at a state the importer set where the model's values are not finite (every state a
//!   hundred orders of magnitude beyond the equilibrium: Q_brake is NaN), fmi2GetReal and
//!   fmi2GetDirectionalDerivative return fmi2Discard, as fmi2GetDerivatives does, with a
//!   message and the state unchanged; FMI 3.0 likewise (fmi3GetFloat64, directional and
//!   adjoint derivatives). In co-simulation the same overflow stays fmi2Error (the FMU's
//!   own state gave it; tests/bad_input.rs);
//! - an input that jumps across an event is reported as new values of the continuous
//!   states (valuesOfContinuousStatesChanged), so that an importer restarting its
//!   integrator only on that flag restarts it (tests/python/test_importer_restart.py runs
//!   such an importer).

mod common;
#[macro_use]
mod harness;
mod fmi3_common;

use fmi3_common as f3;
use harness::*;

/// The lumped states (in FMI 2.0 and 3.0 alike scalars), as the knowns of a directional
/// derivative, with a seed of 1 each.
fn lumped_states() -> (Vec<u32>, Vec<f64>) {
    let vrs: Vec<u32> = f3::states().iter().filter(|s| s.size == 1).map(|s| s.vr).collect();
    let seed = vec![1.0; vrs.len()];
    (vrs, seed)
}

/// The equilibrium scaled by 1e300.
fn far_out(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| v * 1e300).collect()
}

#[test]
fn fmi2_values_not_finite_at_the_importers_state_are_discarded() {
    let inst = Inst::model_exchange();
    inst.init();
    inst.enter_continuous_time_mode();
    let x = far_out(&inst.continuous_states());
    assert_eq!(inst.set_continuous_states(&x), OK);
    let vrs = output_vrs();
    let mut y = vec![0.0; vrs.len()];
    assert_eq!(call!(fmi2GetReal(inst.c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr())), DISCARD);
    let (status, _, m) = inst.last();
    assert_eq!(status, DISCARD);
    assert!(m.starts_with("fmi2GetReal: Q_brake is NaN (not finite) at the state set"), "{m}");
    assert_eq!(inst.continuous_states(), x, "the state is unchanged");
    // Directional derivatives there: fmi2Discard too
    let (unknown, (knowns, seed)) = (var("Q_brake").vr, lumped_states());
    let mut d = 0.0;
    let status =
        call!(fmi2GetDirectionalDerivative(inst.c, &unknown, 1, knowns.as_ptr(), knowns.len(), seed.as_ptr(), &mut d));
    assert_eq!(status, DISCARD, "{d} {:?}", inst.last());
    assert!(inst.last_message().starts_with("fmi2GetDirectionalDerivative: the directional derivative of Q_brake"));
    assert_eq!(inst.derivatives().0, DISCARD);
    assert_eq!(inst.continuous_states(), x);
    // Back at a sensible state the same calls answer.
    assert_eq!(call!(fmi2EnterEventMode(inst.c)), OK);
    assert_eq!(call!(fmi2Reset(inst.c)), OK);
    inst.init();
    assert_eq!(call!(fmi2GetReal(inst.c, vrs.as_ptr(), vrs.len(), y.as_mut_ptr())), OK);
    assert!(y.iter().all(|v| v.is_finite()));
}

#[test]
fn fmi3_values_not_finite_at_the_importers_state_are_discarded() {
    let inst = f3::Inst::at(f3::At::ContinuousTimeMode, true);
    let c = inst.c;
    unsafe {
        let mut n = 0usize;
        assert_eq!(f3::f::fmi3GetNumberOfContinuousStates(c, &mut n), f3::OK);
        let mut x = vec![0.0; n];
        assert_eq!(f3::f::fmi3GetContinuousStates(c, x.as_mut_ptr(), n), f3::OK);
        let x = far_out(&x);
        assert_eq!(f3::f::fmi3SetContinuousStates(c, x.as_ptr(), n), f3::OK);
        let mut q = 0.0;
        assert_eq!(f3::f::fmi3GetFloat64(c, &f3::vr::Q_BRAKE(), 1, &mut q, 1), f3::DISCARD);
        let discarded = inst.messages(f3::DISCARD);
        assert!(discarded.last().is_some_and(|m| m.starts_with("fmi3GetFloat64: ") && m.contains("not finite")));
        let (unknown, (knowns, seed)) = (f3::vr::Q_BRAKE(), lumped_states());
        let (k, mut d, mut adjoint) = (knowns.len(), 0.0, vec![0.0; knowns.len()]);
        let status =
            f3::f::fmi3GetDirectionalDerivative(c, &unknown, 1, knowns.as_ptr(), k, seed.as_ptr(), k, &mut d, 1);
        assert_eq!(status, f3::DISCARD, "{:?}", inst.messages(f3::ERROR));
        let status =
            f3::f::fmi3GetAdjointDerivative(c, &unknown, 1, knowns.as_ptr(), k, &1.0, 1, adjoint.as_mut_ptr(), k);
        assert_eq!(status, f3::DISCARD, "{:?}", inst.messages(f3::ERROR));
        assert_eq!(inst.messages(f3::DISCARD).len(), 3);
        assert!(inst.messages(f3::ERROR).is_empty());
        let mut now = vec![0.0; n];
        assert_eq!(f3::f::fmi3GetContinuousStates(c, now.as_mut_ptr(), n), f3::OK);
        assert_eq!(now, x, "the state is unchanged");
    }
}

/// fmi2NewDiscreteStates' valuesOfContinuousStatesChanged: true where an input (or a
/// tunable parameter) was set in Event Mode to a value other than the one it had at
/// fmi2EnterEventMode, so that an importer restarting its integrator only on that flag
/// restarts it; false where nothing or the same value was set.
#[test]
fn fmi2_an_input_jump_across_an_event_is_reported_as_new_state_values() {
    let inst = Inst::model_exchange().keep_all();
    inst.init();
    let values_changed = || {
        let mut info = sys::fmi2EventInfo {
            newDiscreteStatesNeeded: 1,
            terminateSimulation: 1,
            nominalsOfContinuousStatesChanged: 1,
            valuesOfContinuousStatesChanged: 7,
            nextEventTimeDefined: 1,
            nextEventTime: 0.0,
        };
        assert_eq!(call!(fmi2NewDiscreteStates(inst.c, &mut info)), OK);
        let others = (info.newDiscreteStatesNeeded, info.terminateSimulation, info.nominalsOfContinuousStatesChanged);
        assert_eq!((others, info.nextEventTimeDefined), ((0, 0, 0), 0));
        info.valuesOfContinuousStatesChanged
    };
    assert_eq!(values_changed(), 0, "the initial event: nothing set");
    inst.enter_continuous_time_mode();
    assert_eq!(inst.set("current", 0.01), OK, "set in Continuous-Time Mode");
    let event = |value: f64| {
        assert_eq!(call!(fmi2EnterEventMode(inst.c)), OK);
        assert_eq!(inst.set("current", value), OK);
    };
    event(0.01);
    assert_eq!(values_changed(), 0, "the same value as before the event");
    inst.enter_continuous_time_mode();
    event(0.04);
    assert_eq!(values_changed(), 1, "a jump of the current");
    assert_eq!(values_changed(), 1, "asked again in the same Event Mode");
    inst.enter_continuous_time_mode();
    assert_eq!(call!(fmi2EnterEventMode(inst.c)), OK);
    assert_eq!(values_changed(), 0, "the next event, nothing set");
    let tunable = variables().iter().find(|v| v.tunable && v.base == Base::Real && v.name != "solver.rtol").unwrap();
    assert_eq!(inst.set(&tunable.name, tunable.start.unwrap() * 1.01), OK, "{:?}", inst.last());
    assert_eq!(values_changed(), 1, "{} changed", tunable.name);
}

#[test]
fn fmi3_an_input_jump_across_an_event_is_reported_as_new_state_values() {
    let inst = f3::Inst::at(f3::At::ContinuousTimeMode, true);
    let c = inst.c;
    let values_changed = || unsafe {
        let (mut again, mut terminate, mut nominals, mut values, mut defined, mut next) =
            (true, true, true, false, true, 0.0);
        let status = f3::f::fmi3UpdateDiscreteStates(
            c,
            &mut again,
            &mut terminate,
            &mut nominals,
            &mut values,
            &mut defined,
            &mut next,
        );
        assert_eq!(status, f3::OK);
        assert!(!again && !terminate && !nominals && !defined);
        values
    };
    let event = |value: f64| unsafe {
        assert_eq!(f3::f::fmi3EnterEventMode(c), f3::OK);
        assert_eq!(f3::f::fmi3SetFloat64(c, &f3::vr::CURRENT(), 1, &value, 1), f3::OK);
    };
    event(0.0);
    assert!(!values_changed(), "the start value again");
    unsafe { assert_eq!(f3::f::fmi3EnterContinuousTimeMode(c), f3::OK) };
    event(0.04);
    assert!(values_changed(), "a jump of the current");
}
