//! The illegal-call matrix: every fmi2 function called in every state an instance of this
//! FMU can reach, for both interfaces, through the packaged FMU's C ABI: co-simulation
//! (instantiated, initialization mode, stepComplete, stepFailed, terminated, error) and
//! Model Exchange (instantiated, initialization mode, event mode, continuous-time mode,
//! terminated, error). The expected answer of each cell comes from the standard's tables
//! (`harness::standard`, written from sections 3.2.3 and 4.2.4, not from this FMU's
//! code; the functions of the other interface are forbidden in every state): allowed
//! calls must not return fmi2Error; forbidden ones must return fmi2Error, log a message
//! naming the function under logStatusError, and change nothing (the serialized state
//! before and after is the same byte for byte).
//!
//! stepInProgress and stepCanceled belong to asynchronous slaves (this one is not), and
//! no call returns fmi2Fatal, so those states are never reached. The error state is
//! reached by restoring an FMU state recorded in state error (fmi2GetFMUstate is allowed
//! there): the FMU itself enters it only after an internal panic, and refuses bad
//! arguments without leaving the state it is in.

mod common;
#[macro_use]
mod harness;

use std::ffi::{c_char, CStr};
use std::ptr::{null, null_mut};

use harness::*;

/// A fresh instance of `interface` in state `s`.
fn instance_in(interface: Interface, s: St) -> Inst {
    let inst = Inst::new_for(interface);
    match s {
        St::Instantiated => {}
        St::InitializationMode => {
            assert_eq!(call!(fmi2SetupExperiment(inst.c, 0, 0.0, 0.0, 0, 0.0)), OK);
            assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
        }
        St::StepComplete | St::EventMode => inst.init(),
        St::ContinuousTimeMode => {
            inst.init();
            inst.enter_continuous_time_mode();
        }
        St::StepFailed => {
            assert_eq!(call!(fmi2EnterInitializationMode(inst.c)), OK);
            assert_eq!(inst.set_int("solver.max_steps", 3), OK);
            assert_eq!(call!(fmi2ExitInitializationMode(inst.c)), OK);
            assert_eq!(inst.set("current", 0.04), OK);
            assert_eq!(inst.step(0.0, 1.0), DISCARD, "{:?}", inst.last());
        }
        St::Terminated => {
            advance(&inst);
            assert_eq!(call!(fmi2Terminate(inst.c)), OK);
        }
        St::Error => {
            let donor = Inst::new_for(interface);
            advance(&donor);
            let bytes = with_recorded_state(&donor.serialized(), St::Error);
            inst.restore(&bytes);
        }
        St::StepInProgress | St::StepCanceled | St::Fatal => unreachable!("{s:?} is never reached"),
    }
    inst
}

/// Initializes `inst` and takes it to t = 1e-4 s: a step, or for Model Exchange the
/// importer's own (an explicit Euler step in continuous-time mode).
fn advance(inst: &Inst) {
    inst.init();
    match inst.interface {
        Interface::CoSimulation => assert_eq!(inst.step(0.0, 1e-4), OK),
        Interface::ModelExchange => {
            inst.enter_continuous_time_mode();
            let x = inst.continuous_states();
            let (status, dx) = inst.derivatives();
            assert_eq!(status, OK, "{:?}", inst.last());
            let next: Vec<f64> = x.iter().zip(&dx).map(|(x, dx)| x + 1e-4 * dx).collect();
            assert_eq!(inst.set_time(1e-4), OK);
            assert_eq!(inst.set_continuous_states(&next), OK, "{:?}", inst.last());
        }
    }
}

/// Valid continuous states: those of an instance initialized with the start values.
fn start_states() -> &'static [f64] {
    static X: std::sync::OnceLock<Vec<f64>> = std::sync::OnceLock::new();
    X.get_or_init(|| {
        let inst = Inst::model_exchange();
        inst.init();
        inst.continuous_states()
    })
}

/// The instance's current time, where the standard lets the importer know it (see
/// [`advance`]).
fn time_of(s: St) -> f64 {
    match s {
        St::Terminated | St::Error => 1e-4,
        _ => 0.0,
    }
}

/// What one probe of a cell expects.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Expect {
    /// Allowed: fmi2OK.
    Ok,
    /// Allowed, but the FMU may say it cannot answer (fmi2Discard, standard 2.1.3: "the
    /// slave is not able to return the required status information").
    OkOrDiscard,
    /// Forbidden: fmi2Error.
    Error,
}

/// One call of `f` with arguments that are valid for the function, on `inst` (in state
/// `s`); `variable` picks the variable of fmi2SetReal / fmi2SetInteger. Returns the status
/// (fmi2OK for fmi2FreeInstance, which returns nothing).
fn probe(inst: &mut Inst, s: St, f: F, variable: Option<&Var>) -> u32 {
    match f {
        _ if f.interface() == Some(Interface::CoSimulation) => probe_co_simulation(inst.c, s, f),
        _ if f.interface() == Some(Interface::ModelExchange) => probe_model_exchange(inst.c, s, f),
        F::GetFMUstate
        | F::SetFMUstate
        | F::FreeFMUstate
        | F::SerializedFMUstateSize
        | F::SerializeFMUstate
        | F::DeSerializeFMUstate => probe_fmu_state(inst, f),
        F::FreeInstance => {
            call!(fmi2FreeInstance(inst.c));
            inst.c = null_mut();
            OK
        }
        _ => probe_common(inst.c, s, f, variable),
    }
}

/// The common functions but those of the FMU state.
fn probe_common(c: sys::fmi2Component, s: St, f: F, variable: Option<&Var>) -> u32 {
    let mut x = [0.0f64; 4];
    let mut i = [0i32; 4];
    let b = [0i32; 4];
    let mut strings: [*const c_char; 4] = [null(); 4];
    match f {
        F::SetDebugLogging => call!(fmi2SetDebugLogging(c, 1, 0, null())),
        F::SetupExperiment => call!(fmi2SetupExperiment(c, 1, 1e-6, 0.0, 1, 3.0)),
        F::EnterInitializationMode => call!(fmi2EnterInitializationMode(c)),
        F::ExitInitializationMode => call!(fmi2ExitInitializationMode(c)),
        F::Terminate => call!(fmi2Terminate(c)),
        F::Reset => call!(fmi2Reset(c)),
        F::GetReal => call!(fmi2GetReal(c, &var("p_brake").vr, 1, x.as_mut_ptr())),
        // Footnote 2 allows only outputs (and states) in initialization mode; the model has
        // no Integer outputs: an empty request there, the enumeration parameter elsewhere.
        F::GetInteger if s == St::InitializationMode => call!(fmi2GetInteger(c, null(), 0, i.as_mut_ptr())),
        F::GetInteger => call!(fmi2GetInteger(c, &var("valve").vr, 1, i.as_mut_ptr())),
        // No Boolean and no String variables: empty requests, still subject to the state.
        F::GetBoolean => call!(fmi2GetBoolean(c, null(), 0, i.as_mut_ptr())),
        F::GetString => call!(fmi2GetString(c, null(), 0, strings.as_mut_ptr())),
        F::SetReal => {
            let v = variable.expect("a Real variable");
            let value = v.start.unwrap_or(1.0);
            call!(fmi2SetReal(c, &v.vr, 1, &value))
        }
        F::SetInteger => {
            let v = variable.expect("an Integer variable");
            let value = v.start.unwrap() as i32;
            call!(fmi2SetInteger(c, &v.vr, 1, &value))
        }
        F::SetBoolean => call!(fmi2SetBoolean(c, null(), 0, b.as_ptr())),
        F::SetString => call!(fmi2SetString(c, null(), 0, strings.as_ptr())),
        F::GetDirectionalDerivative => {
            let (q_brake, p_supply) = (var("Q_brake").vr, var("p_supply").vr);
            call!(fmi2GetDirectionalDerivative(c, &q_brake, 1, &p_supply, 1, &1.0, x.as_mut_ptr()))
        }
        _ => unreachable!("{f:?} is probed elsewhere"),
    }
}

/// The functions of the FMU state, each on a state of the instance itself, taken in the
/// state under test.
fn probe_fmu_state(inst: &mut Inst, f: F) -> u32 {
    let c = inst.c;
    if f == F::GetFMUstate {
        let mut state = null_mut();
        let status = call!(fmi2GetFMUstate(c, &mut state));
        if status != ERROR {
            assert_eq!(call!(fmi2FreeFMUstate(c, &mut state)), OK);
        }
        return status;
    }
    let mut state = inst.get_state();
    let bytes = inst.serialize(state);
    let status = match f {
        F::SetFMUstate => call!(fmi2SetFMUstate(c, state)),
        F::FreeFMUstate => {
            let status = call!(fmi2FreeFMUstate(c, &mut state));
            assert!(state.is_null());
            return status;
        }
        F::SerializedFMUstateSize => {
            let mut size = 0usize;
            let status = call!(fmi2SerializedFMUstateSize(c, state, &mut size));
            assert_eq!(size, bytes.len());
            status
        }
        F::SerializeFMUstate => {
            let mut out = vec![0u8; bytes.len()];
            let status = call!(fmi2SerializeFMUstate(c, state, out.as_mut_ptr() as *mut c_char, out.len()));
            assert_eq!(out, bytes);
            status
        }
        _ => {
            let mut other = null_mut();
            let status = call!(fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const c_char, bytes.len(), &mut other));
            if !other.is_null() {
                inst.free_state(other);
            }
            status
        }
    };
    inst.free_state(state);
    status
}

/// Co-simulation's functions (section 4.2).
fn probe_co_simulation(c: sys::fmi2Component, s: St, f: F) -> u32 {
    let (p_brake, current) = (var("p_brake").vr, var("current").vr);
    let mut x = [0.0f64; 4];
    let mut i = [0i32; 4];
    let mut string: *const c_char = null();
    match f {
        F::SetRealInputDerivatives => call!(fmi2SetRealInputDerivatives(c, &current, 1, &1, &0.1)),
        F::GetRealOutputDerivatives => call!(fmi2GetRealOutputDerivatives(c, &p_brake, 1, &1, x.as_mut_ptr())),
        F::DoStep => call!(fmi2DoStep(c, time_of(s), 1e-4, 1)),
        F::CancelStep => call!(fmi2CancelStep(c)),
        F::GetStatus => {
            let mut status = 0;
            call!(fmi2GetStatus(c, sys::fmi2StatusKind_fmi2DoStepStatus, &mut status))
        }
        F::GetRealStatus => call!(fmi2GetRealStatus(c, sys::fmi2StatusKind_fmi2LastSuccessfulTime, x.as_mut_ptr())),
        F::GetIntegerStatus => call!(fmi2GetIntegerStatus(c, sys::fmi2StatusKind_fmi2PendingStatus, i.as_mut_ptr())),
        F::GetBooleanStatus => call!(fmi2GetBooleanStatus(c, sys::fmi2StatusKind_fmi2Terminated, i.as_mut_ptr())),
        F::GetStringStatus => call!(fmi2GetStringStatus(c, sys::fmi2StatusKind_fmi2PendingStatus, &mut string)),
        _ => unreachable!("{f:?} is no co-simulation function"),
    }
}

/// Model Exchange's functions (section 3.2), with `nx` states and no event indicators.
fn probe_model_exchange(c: sys::fmi2Component, s: St, f: F) -> u32 {
    let nx = number_of_states();
    let mut x = vec![f64::NAN; nx];
    let mut info = sys::fmi2EventInfo {
        newDiscreteStatesNeeded: 0,
        terminateSimulation: 0,
        nominalsOfContinuousStatesChanged: 0,
        valuesOfContinuousStatesChanged: 0,
        nextEventTimeDefined: 0,
        nextEventTime: 0.0,
    };
    let (mut enter_event_mode, mut terminate) = (0, 0);
    match f {
        F::EnterEventMode => call!(fmi2EnterEventMode(c)),
        F::NewDiscreteStates => call!(fmi2NewDiscreteStates(c, &mut info)),
        F::EnterContinuousTimeMode => call!(fmi2EnterContinuousTimeMode(c)),
        F::CompletedIntegratorStep => call!(fmi2CompletedIntegratorStep(c, 1, &mut enter_event_mode, &mut terminate)),
        F::SetTime => call!(fmi2SetTime(c, time_of(s) + 1e-5)),
        F::SetContinuousStates => call!(fmi2SetContinuousStates(c, start_states().as_ptr(), nx)),
        F::GetDerivatives => call!(fmi2GetDerivatives(c, x.as_mut_ptr(), nx)),
        F::GetEventIndicators => call!(fmi2GetEventIndicators(c, x.as_mut_ptr(), number_of_event_indicators())),
        F::GetContinuousStates => call!(fmi2GetContinuousStates(c, x.as_mut_ptr(), nx)),
        F::GetNominalsOfContinuousStates => call!(fmi2GetNominalsOfContinuousStates(c, x.as_mut_ptr(), nx)),
        _ => unreachable!("{f:?} is no Model Exchange function"),
    }
}

/// The variables a probe of `f` is made with (one probe each), or `[None]`.
fn probe_variables(f: F) -> Vec<Option<&'static Var>> {
    match f {
        // A fixed and a tunable parameter, an input and an output.
        F::SetReal => ["spool.W", "solver.rtol", "current", "p_brake"].iter().map(|n| Some(var(n))).collect(),
        // A parameter (the model has no Integer inputs or outputs).
        F::SetInteger => vec![Some(var("valve"))],
        _ => vec![None],
    }
}

fn expectation(interface: Interface, f: F, s: St, variable: Option<&Var>) -> Expect {
    match standard(interface, f, s) {
        Cell::No => Expect::Error,
        Cell::SomeVariables => match variable {
            Some(v) if !may_set(s, v) => Expect::Error,
            _ => Expect::Ok,
        },
        Cell::Yes => match f {
            F::GetStatus | F::GetIntegerStatus | F::GetStringStatus => Expect::OkOrDiscard,
            _ => Expect::Ok,
        },
    }
}

/// One cell: a fresh instance of `interface` in `s`, one probe of `f`; what is wrong with
/// the answer (nothing: an empty list), and whether the call was refused.
fn check_cell(interface: Interface, s: St, f: F, variable: Option<&Var>) -> (Vec<String>, bool) {
    let expect = expectation(interface, f, s, variable);
    let mut inst = instance_in(interface, s);
    let before = (expect == Expect::Error).then(|| inst.serialized());
    let logged = inst.log_count();
    let status = probe(&mut inst, s, f, variable);
    let what = format!(
        "{} in {s:?} ({interface:?}){}",
        f.name(),
        variable.map(|v| format!(" ({})", v.name)).unwrap_or_default()
    );
    let ok = match expect {
        Expect::Ok => status == OK,
        Expect::OkOrDiscard => status == OK || status == DISCARD,
        Expect::Error => status == ERROR,
    };
    if !ok {
        return (vec![format!("{what}: status {status}, expected {expect:?}; last message {:?}", inst.last())], false);
    }
    let mut failures = Vec::new();
    if expect == Expect::Error {
        let (st, category, message) = inst.last();
        if inst.log_count() == logged || st != ERROR || category != "logStatusError" || !message.starts_with(&f.name())
        {
            failures.push(format!("{what}: refused without a message naming it (last: {st} {category} {message:?})"));
        }
        if before.as_deref() != Some(&inst.serialized()[..]) {
            failures.push(format!("{what}: the refused call changed the instance"));
        }
    }
    let violations = inst.violations();
    if !violations.is_empty() {
        failures.push(format!("{what}: logger contract broken: {violations:?}"));
    }
    (failures, expect == Expect::Error)
}

/// Every cell of `interface`'s table; the number of cells and of refused calls.
fn check_table(interface: Interface, failures: &mut Vec<String>) -> (usize, usize) {
    let (mut cells, mut refused) = (0, 0);
    for s in interface.reachable() {
        for f in F::ALL {
            for variable in probe_variables(f) {
                let (wrong, was_refused) = check_cell(interface, s, f, variable);
                failures.extend(wrong);
                cells += 1;
                refused += was_refused as usize;
            }
        }
    }
    // The start/end column: the functions without an instance, in every state.
    for s in interface.reachable() {
        let _inst = instance_in(interface, s);
        let platform = unsafe { CStr::from_ptr(call!(fmi2GetTypesPlatform())) };
        let version = unsafe { CStr::from_ptr(call!(fmi2GetVersion())) };
        assert_eq!((platform.to_str().unwrap(), version.to_str().unwrap()), ("default", "2.0"));
        cells += 2;
    }
    assert!(!Inst::new_for(interface).c.is_null());
    (cells + 1, refused)
}

#[test]
fn every_function_in_every_reachable_state() {
    let mut failures = Vec::new();
    let mut total = 0;
    for interface in Interface::BOTH {
        let (cells, refused) = check_table(interface, &mut failures);
        println!("call matrix, {interface:?}: {cells} cells tested, {refused} of them forbidden calls refused");
        // 6 states, 41 functions (fmi2SetReal probed with 4 variables), the start/end column.
        assert_eq!(cells, 6 * (41 + 3) + 2 * 6 + 1);
        total += cells;
    }
    assert!(failures.is_empty(), "{} of {total} cells wrong:\n{}", failures.len(), failures.join("\n"));
}

/// The instance state after one probe of `f` on an instance of `interface` in `s`, read
/// back from a serialized FMU state.
fn after(interface: Interface, s: St, f: F) -> St {
    let mut inst = instance_in(interface, s);
    let status = probe(&mut inst, s, f, None);
    assert_ne!(status, ERROR, "{} in {s:?}: {:?}", f.name(), inst.last());
    recorded_state(&inst.serialized()).expect("a valid state")
}

/// The transitions of the tables: each allowed call that changes the state leads where the
/// standard's state machine says.
#[test]
fn transitions_lead_where_the_standard_says() {
    use St::*;
    let cs = |s, f| after(Interface::CoSimulation, s, f);
    assert_eq!(cs(Instantiated, F::EnterInitializationMode), InitializationMode);
    assert_eq!(cs(InitializationMode, F::ExitInitializationMode), StepComplete);
    assert_eq!(cs(StepComplete, F::DoStep), StepComplete);
    assert_eq!(cs(StepComplete, F::Terminate), Terminated);
    assert_eq!(cs(StepFailed, F::Terminate), Terminated);
    let me = |s, f| after(Interface::ModelExchange, s, f);
    assert_eq!(me(Instantiated, F::EnterInitializationMode), InitializationMode);
    assert_eq!(me(InitializationMode, F::ExitInitializationMode), EventMode);
    assert_eq!(me(EventMode, F::EnterContinuousTimeMode), ContinuousTimeMode);
    assert_eq!(me(ContinuousTimeMode, F::EnterEventMode), EventMode);
    for f in [F::EnterEventMode, F::NewDiscreteStates, F::SetTime] {
        assert_eq!(me(EventMode, f), EventMode, "{}", f.name());
    }
    for f in [F::CompletedIntegratorStep, F::SetTime, F::SetContinuousStates, F::GetDerivatives] {
        assert_eq!(me(ContinuousTimeMode, f), ContinuousTimeMode, "{}", f.name());
    }
    assert_eq!(me(EventMode, F::Terminate), Terminated);
    assert_eq!(me(ContinuousTimeMode, F::Terminate), Terminated);
    for interface in Interface::BOTH {
        for s in interface.reachable() {
            assert_eq!(after(interface, s, F::Reset), Instantiated, "fmi2Reset in {s:?} ({interface:?})");
            assert_eq!(after(interface, s, F::SetDebugLogging), s);
            assert_eq!(after(interface, s, F::GetFMUstate), s);
        }
    }
}

/// fmi2SetFMUstate goes to the state the FMU state was taken in, from any state.
#[test]
fn restoring_goes_to_the_recorded_state() {
    for (interface, target) in
        [(Interface::CoSimulation, St::StepFailed), (Interface::ModelExchange, St::ContinuousTimeMode)]
    {
        let bytes = instance_in(interface, target).serialized();
        for s in interface.reachable() {
            let inst = instance_in(interface, s);
            inst.restore(&bytes);
            assert_eq!(recorded_state(&inst.serialized()), Some(target), "from {s:?} ({interface:?})");
        }
    }
    let inst = instance_in(Interface::CoSimulation, St::Instantiated);
    inst.restore(&instance_in(Interface::CoSimulation, St::StepFailed).serialized());
    let mut terminated = 0;
    assert_eq!(call!(fmi2GetBooleanStatus(inst.c, sys::fmi2StatusKind_fmi2Terminated, &mut terminated)), OK);
    assert_eq!(terminated, 1);
}
