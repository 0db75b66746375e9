//! Every FMI 3.0 function in every state an instance of either interface can be in: legal
//! calls (with valid arguments) succeed, illegal ones return fmi3Error with a message and
//! change nothing. The expected legality is the standard's ([`legal`], FMI 3.0 sections 3.2
//! and 4.2, reduced to the states this FMU enters), written independently of the FMU's masks.

mod fmi3_common;

use fmi3_common::*;
use std::ptr::{null, null_mut};

const ME_STATES: [At; 5] =
    [At::Instantiated, At::InitializationMode, At::EventMode, At::ContinuousTimeMode, At::Terminated];
const CS_STATES: [At; 5] = [At::Instantiated, At::InitializationMode, At::StepMode, At::StepDiscarded, At::Terminated];

/// A function under test, called with valid arguments.
type Probe = fn(&Inst) -> u32;

fn probes() -> Vec<(&'static str, Probe)> {
    vec![
        ("fmi3EnterInitializationMode", |i| unsafe {
            f::fmi3EnterInitializationMode(i.c, true, 1e-6, 0.0, false, 0.0)
        }),
        ("fmi3ExitInitializationMode", |i| unsafe { f::fmi3ExitInitializationMode(i.c) }),
        ("fmi3EnterEventMode", |i| unsafe { f::fmi3EnterEventMode(i.c) }),
        ("fmi3Terminate", |i| unsafe { f::fmi3Terminate(i.c) }),
        ("fmi3Reset", |i| unsafe { f::fmi3Reset(i.c) }),
        ("fmi3GetFloat64", |i| {
            let mut v = [0.0; 18];
            let refs = [vr::P_BRAKE(), vr::BRAKE_LINE_P_0()];
            unsafe { f::fmi3GetFloat64(i.c, refs.as_ptr(), 2, v.as_mut_ptr(), 18) }
        }),
        ("fmi3SetFloat64", |i| unsafe { f::fmi3SetFloat64(i.c, &vr::CURRENT(), 1, &0.01, 1) }),
        ("fmi3GetInt32", |i| {
            let mut v = 0;
            unsafe { f::fmi3GetInt32(i.c, &vr::SOLVER_MAX_STEPS(), 1, &mut v, 1) }
        }),
        ("fmi3SetInt32", |i| unsafe { f::fmi3SetInt32(i.c, &vr::SOLVER_MAX_STEPS(), 1, &400_000, 1) }),
        ("fmi3GetInt64", |i| {
            let mut v = 0;
            unsafe { f::fmi3GetInt64(i.c, &vr::VALVE(), 1, &mut v, 1) }
        }),
        ("fmi3GetFMUState", |i| {
            let mut s = null_mut();
            let status = unsafe { f::fmi3GetFMUState(i.c, &mut s) };
            unsafe { f::fmi3FreeFMUState(i.c, &mut s) };
            status
        }),
        ("fmi3GetDirectionalDerivative", |i| {
            let mut out = 0.0;
            unsafe {
                f::fmi3GetDirectionalDerivative(i.c, &vr::DER_SPOOL_X(), 1, &vr::SPOOL_V(), 1, &1.0, 1, &mut out, 1)
            }
        }),
        ("fmi3GetAdjointDerivative", |i| {
            let mut out = 0.0;
            unsafe { f::fmi3GetAdjointDerivative(i.c, &vr::DER_SPOOL_X(), 1, &vr::SPOOL_V(), 1, &1.0, 1, &mut out, 1) }
        }),
        ("fmi3EnterContinuousTimeMode", |i| unsafe { f::fmi3EnterContinuousTimeMode(i.c) }),
        ("fmi3CompletedIntegratorStep", |i| {
            let (mut enter, mut terminate) = (true, true);
            unsafe { f::fmi3CompletedIntegratorStep(i.c, true, &mut enter, &mut terminate) }
        }),
        ("fmi3SetTime", |i| unsafe { f::fmi3SetTime(i.c, 0.0) }),
        ("fmi3SetContinuousStates", |i| {
            let x = vec![0.0; n_states()];
            unsafe { f::fmi3SetContinuousStates(i.c, x.as_ptr(), x.len()) }
        }),
        ("fmi3GetContinuousStateDerivatives", |i| {
            let mut dx = vec![0.0; n_states()];
            unsafe { f::fmi3GetContinuousStateDerivatives(i.c, dx.as_mut_ptr(), dx.len()) }
        }),
        ("fmi3GetContinuousStates", |i| {
            let mut x = vec![0.0; n_states()];
            unsafe { f::fmi3GetContinuousStates(i.c, x.as_mut_ptr(), x.len()) }
        }),
        ("fmi3GetNominalsOfContinuousStates", |i| {
            let mut x = vec![0.0; n_states()];
            unsafe { f::fmi3GetNominalsOfContinuousStates(i.c, x.as_mut_ptr(), x.len()) }
        }),
        ("fmi3GetEventIndicators", |i| unsafe { f::fmi3GetEventIndicators(i.c, null_mut(), 0) }),
        ("fmi3GetNumberOfContinuousStates", |i| {
            let mut n = 0;
            unsafe { f::fmi3GetNumberOfContinuousStates(i.c, &mut n) }
        }),
        ("fmi3UpdateDiscreteStates", |i| {
            let (mut a, mut b, mut c, mut d, mut e, mut t) = (true, true, true, true, true, 0.0);
            unsafe { f::fmi3UpdateDiscreteStates(i.c, &mut a, &mut b, &mut c, &mut d, &mut e, &mut t) }
        }),
        ("fmi3GetOutputDerivatives", |i| {
            let mut v = 0.0;
            unsafe { f::fmi3GetOutputDerivatives(i.c, &vr::P_BRAKE(), 1, &1, &mut v, 1) }
        }),
        ("fmi3DoStep", |i| {
            let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
            let t = i.time_or_zero();
            unsafe { f::fmi3DoStep(i.c, t, 1e-3, true, &mut event, &mut terminate, &mut early, &mut last) }
        }),
        ("fmi3EnterStepMode", |i| unsafe { f::fmi3EnterStepMode(i.c) }),
        ("fmi3EnterConfigurationMode", |i| unsafe { f::fmi3EnterConfigurationMode(i.c) }),
        ("fmi3EvaluateDiscreteStates", |i| unsafe { f::fmi3EvaluateDiscreteStates(i.c) }),
        ("fmi3GetNumberOfVariableDependencies", |i| {
            let mut n = 0;
            unsafe { f::fmi3GetNumberOfVariableDependencies(i.c, vr::P_BRAKE(), &mut n) }
        }),
        ("fmi3GetFloat32 (no such variable)", |i| {
            let mut v = 0.0f32;
            unsafe { f::fmi3GetFloat32(i.c, &vr::P_BRAKE(), 1, &mut v, 1) }
        }),
        ("fmi3GetClock (no clocks)", |i| {
            let mut v = false;
            unsafe { f::fmi3GetClock(i.c, &vr::P_BRAKE(), 1, &mut v) }
        }),
    ]
}

trait TimeOrZero {
    fn time_or_zero(&self) -> f64;
}

impl TimeOrZero for Inst {
    /// The time where it can be read (the communication point a valid fmi3DoStep names).
    fn time_or_zero(&self) -> f64 {
        let mut t = 0.0;
        unsafe { f::fmi3GetFloat64(self.c, &vr_time(), 1, &mut t, 1) };
        t
    }
}

#[test]
fn every_function_in_every_state_of_both_interfaces() {
    let mut checked = 0;
    for (me, states) in [(true, ME_STATES), (false, CS_STATES)] {
        for at in states {
            for (name, probe) in probes() {
                let inst = Inst::at(at, me);
                let time = inst.time_or_zero();
                let status = probe(&inst);
                let errors = inst.messages(ERROR);
                let context =
                    format!("{name} in {at:?} ({}): status {status}, errors {errors:?}", if me { "ME" } else { "CS" });
                match legal(name, at, me) {
                    Some(true) => assert!(status == OK || status == WARNING, "{context}: legal, should succeed"),
                    Some(false) => {
                        assert_eq!(status, ERROR, "{context}: illegal, should fail");
                        let said = errors.last().map_or("", String::as_str);
                        assert!(said.starts_with(name), "{context}: the message names the function");
                        assert!(
                            said.contains("illegal call in state")
                                || said.contains("function, and this instance")
                                || said.contains("nothing was set"),
                            "{context}: the message says why"
                        );
                        assert_eq!(inst.time_or_zero().to_bits(), time.to_bits(), "{context}: nothing changed");
                    }
                    None => {
                        assert_eq!(status, ERROR, "{context}: not provided, should fail");
                        assert!(!errors.is_empty(), "{context}: with a message");
                    }
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 10 * probes().len());
}

#[test]
fn a_null_or_foreign_instance_is_refused_without_a_crash() {
    let mut state = null_mut();
    unsafe {
        assert_eq!(f::fmi3EnterInitializationMode(null_instance(), false, 0.0, 0.0, false, 0.0), ERROR);
        assert_eq!(f::fmi3GetFMUState(null_instance(), &mut state), ERROR);
        let mut not_an_instance = [0u64; 8];
        assert_eq!(f::fmi3Terminate(not_an_instance.as_mut_ptr() as sys::fmi3Instance), ERROR);
        f::fmi3FreeInstance(null_instance());
    }
}

#[test]
fn instantiation_refuses_a_wrong_token_event_mode_and_scheduled_execution() {
    let log = Box::<Log>::default();
    let env = &*log as *const Log as *mut std::ffi::c_void;
    let name = c"x";
    unsafe {
        let c = f::fmi3InstantiateModelExchange(name.as_ptr(), c"{wrong}".as_ptr(), null(), false, false, env, None);
        assert!(c.is_null());
        let token = std::ffi::CString::new(guid()).unwrap();
        let c = f::fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            false,
            false,
            true,
            false,
            null(),
            0,
            env,
            None,
            None,
        );
        assert!(c.is_null(), "eventModeUsed refused: hasEventMode is false");
        let c = f::fmi3InstantiateScheduledExecution(
            name.as_ptr(),
            token.as_ptr(),
            null(),
            false,
            false,
            env,
            None,
            None,
            None,
            None,
        );
        assert!(c.is_null());
        assert_eq!(std::ffi::CStr::from_ptr(f::fmi3GetVersion()).to_str(), Ok("3.0"));
    }
}

/// The tests' view of the FMU is the packaged one: the binary's count of continuous states
/// is the model description's (76 values, 10 of them lumped scalars), and an instance with
/// the model description's instantiation token is accepted.
#[test]
fn the_packaged_binary_and_model_description_agree() {
    assert_eq!(n_states(), 76);
    assert_eq!(states().iter().filter(|s| s.size == 1).count(), 10, "{:?}", states());
    let inst = Inst::at(At::ContinuousTimeMode, true);
    let mut n = 0usize;
    assert_eq!(unsafe { f::fmi3GetNumberOfContinuousStates(inst.c, &mut n) }, OK);
    assert_eq!(n, n_states());
}
