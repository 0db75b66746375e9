//! The state machines of the FMI 2.0 standard, Model Exchange (section 3.2.3) and
//! co-simulation (section 4.2.4): each state is a flag, each function carries the mask of
//! the states it may be called in (the union over both interfaces: an instance is only ever
//! in the states of its own), functions of one interface are refused by instances of the
//! other, and every call is checked before anything else.

use crate::fmu::variable::{Causality, Variability, VariableInfo};

/// An instance state. `StepInProgress` and `StepCanceled` are never entered: `fmi2DoStep`
/// is synchronous.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1 << 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// Ready for the next fmi2DoStep.
    StepComplete = 1 << 2,
    /// An asynchronous step is running (unused).
    StepInProgress = 1 << 3,
    /// fmi2DoStep returned fmi2Discard; the instance stays at the last successful time.
    StepFailed = 1 << 4,
    /// fmi2CancelStep stopped an asynchronous step (unused).
    StepCanceled = 1 << 5,
    /// After fmi2Terminate.
    Terminated = 1 << 6,
    /// A call returned fmi2Error after a partial change of the instance.
    Error = 1 << 7,
    /// A call returned fmi2Fatal.
    Fatal = 1 << 8,
    /// Model Exchange: after fmi2ExitInitializationMode or fmi2EnterEventMode.
    EventMode = 1 << 9,
    /// Model Exchange: after fmi2EnterContinuousTimeMode; the importer integrates.
    ContinuousTimeMode = 1 << 10,
}

use crate::fmu::handle::Kind;
use crate::fmu::instance::Standard;
pub use crate::fmu::Interface;

/// FMI 2.0, for the version-neutral instance.
pub struct Fmi2;

impl Standard for Fmi2 {
    type State = State;
    type Call = Call;
    const INSTANCE_TAG: u64 = 0x4650_4d49_4e53_5432; // "FPMINST2"
    const INSTANTIATED: State = State::Instantiated;
    const ERROR_STATE: State = State::Error;
    const TERMINATED: State = State::Terminated;
    const PREFIX: &'static str = "fmi2";
    const HANDLE: Kind = Kind::Fmi2;
    const STATE_NAME: &'static str = "FMUstate";
    const STATUS_NAMES: [&'static str; 3] = ["fmi2OK", "fmi2Warning", "fmi2Discard"];

    fn name(call: Call) -> impl std::fmt::Display {
        call.name()
    }
    fn initialized(interface: Interface) -> State {
        State::initialized(interface)
    }
    fn check(call: Call, state: State, interface: Interface) -> Result<(), String> {
        call.check(state, interface)
    }
    fn interface_of(state: State) -> Option<Interface> {
        match state {
            State::EventMode | State::ContinuousTimeMode => Some(Interface::ModelExchange),
            State::StepComplete | State::StepFailed => Some(Interface::CoSimulation),
            _ => None,
        }
    }
}

impl State {
    /// The state fmi2ExitInitializationMode leads to for `interface`.
    pub fn initialized(interface: Interface) -> State {
        match interface {
            Interface::ModelExchange => State::EventMode,
            Interface::CoSimulation => State::StepComplete,
        }
    }
}

impl State {
    /// All states, for decoding.
    pub const ALL: [State; 11] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
        State::EventMode,
        State::ContinuousTimeMode,
    ];

    /// Its flag.
    pub const fn bit(self) -> u16 {
        self as u16
    }

    /// The state with this flag.
    pub fn from_bit(bit: u16) -> Option<State> {
        State::ALL.into_iter().find(|s| s.bit() == bit)
    }

    /// Whether the state is one of `mask`.
    pub fn is_in(self, mask: u16) -> bool {
        self.bit() & mask != 0
    }
}

impl std::fmt::Display for State {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

use State as S;

const INST: u16 = S::Instantiated.bit();
const INIT: u16 = S::InitializationMode.bit();
const DONE: u16 = S::StepComplete.bit();
const BUSY: u16 = S::StepInProgress.bit();
const FAILED: u16 = S::StepFailed.bit();
const CANCELED: u16 = S::StepCanceled.bit();
const TERM: u16 = S::Terminated.bit();
const ERR: u16 = S::Error.bit();
const EVENT: u16 = S::EventMode.bit();
const CONT: u16 = S::ContinuousTimeMode.bit();

/// Every fmi2 function an instance is called through, with its legal states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFMUstate,
    SetFMUstate,
    FreeFMUstate,
    SerializedFMUstateSize,
    SerializeFMUstate,
    DeSerializeFMUstate,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    EnterEventMode,
    NewDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
}

impl Call {
    /// The C name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetReal => "fmi2GetReal",
            Call::GetInteger => "fmi2GetInteger",
            Call::GetBoolean => "fmi2GetBoolean",
            Call::GetString => "fmi2GetString",
            Call::SetReal => "fmi2SetReal",
            Call::SetInteger => "fmi2SetInteger",
            Call::SetBoolean => "fmi2SetBoolean",
            Call::SetString => "fmi2SetString",
            Call::GetFMUstate => "fmi2GetFMUstate",
            Call::SetFMUstate => "fmi2SetFMUstate",
            Call::FreeFMUstate => "fmi2FreeFMUstate",
            Call::SerializedFMUstateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFMUstate => "fmi2SerializeFMUstate",
            Call::DeSerializeFMUstate => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::GetRealStatus => "fmi2GetRealStatus",
            Call::GetIntegerStatus => "fmi2GetIntegerStatus",
            Call::GetBooleanStatus => "fmi2GetBooleanStatus",
            Call::GetStringStatus => "fmi2GetStringStatus",
            Call::EnterEventMode => "fmi2EnterEventMode",
            Call::NewDiscreteStates => "fmi2NewDiscreteStates",
            Call::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Call::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Call::SetTime => "fmi2SetTime",
            Call::SetContinuousStates => "fmi2SetContinuousStates",
            Call::GetDerivatives => "fmi2GetDerivatives",
            Call::GetEventIndicators => "fmi2GetEventIndicators",
            Call::GetContinuousStates => "fmi2GetContinuousStates",
            Call::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
        }
    }

    /// The interface the function belongs to; `None` for the common functions.
    pub fn interface(self) -> Option<Interface> {
        match self {
            Call::EnterEventMode
            | Call::NewDiscreteStates
            | Call::EnterContinuousTimeMode
            | Call::CompletedIntegratorStep
            | Call::SetTime
            | Call::SetContinuousStates
            | Call::GetDerivatives
            | Call::GetEventIndicators
            | Call::GetContinuousStates
            | Call::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            Call::SetRealInputDerivatives
            | Call::GetRealOutputDerivatives
            | Call::DoStep
            | Call::CancelStep
            | Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// The states the function may be called in (the standard's tables for both
    /// interfaces, as the Reference-FMUs read them; "for debugging only" entries in Error
    /// included). Setting a variable is further restricted by [`may_set`].
    pub fn legal_states(self) -> u16 {
        const ALL: u16 = INST | INIT | EVENT | CONT | DONE | BUSY | FAILED | CANCELED | TERM | ERR;
        const AFTER_INIT: u16 = EVENT | CONT | DONE | FAILED | CANCELED | TERM | ERR;
        match self {
            Call::SetDebugLogging => ALL,
            Call::FreeInstance => (ALL & !BUSY) | S::Fatal.bit(),
            Call::SetupExperiment | Call::EnterInitializationMode => INST,
            Call::ExitInitializationMode => INIT,
            Call::Terminate => EVENT | CONT | DONE | FAILED | CANCELED,
            Call::Reset => ALL & !BUSY,
            Call::GetReal | Call::GetInteger | Call::GetBoolean | Call::GetString => INIT | AFTER_INIT,
            Call::SetReal => INST | INIT | EVENT | CONT | DONE,
            Call::SetInteger | Call::SetBoolean | Call::SetString => INST | INIT | EVENT | DONE,
            Call::GetFMUstate
            | Call::SetFMUstate
            | Call::FreeFMUstate
            | Call::SerializedFMUstateSize
            | Call::SerializeFMUstate
            | Call::DeSerializeFMUstate => ALL & !BUSY,
            Call::GetDirectionalDerivative => INIT | AFTER_INIT,
            Call::SetRealInputDerivatives => INST | INIT | DONE,
            Call::GetRealOutputDerivatives => DONE | FAILED | CANCELED | TERM | ERR,
            Call::DoStep => DONE,
            Call::CancelStep => BUSY,
            Call::GetStatus
            | Call::GetRealStatus
            | Call::GetIntegerStatus
            | Call::GetBooleanStatus
            | Call::GetStringStatus => DONE | BUSY | FAILED | CANCELED | TERM,
            Call::EnterEventMode | Call::SetTime => EVENT | CONT,
            Call::NewDiscreteStates | Call::EnterContinuousTimeMode => EVENT,
            Call::CompletedIntegratorStep | Call::SetContinuousStates => CONT,
            Call::GetEventIndicators | Call::GetContinuousStates => INIT | EVENT | CONT | TERM | ERR,
            Call::GetDerivatives => EVENT | CONT | TERM | ERR,
            Call::GetNominalsOfContinuousStates => INST | EVENT | CONT | TERM | ERR,
        }
    }

    /// `Err("illegal call in state Instantiated")` unless `state` is legal and the function
    /// belongs to the instance's interface (the caller prefixes the function's name).
    pub fn check(self, state: State, interface: Interface) -> Result<(), String> {
        if let Some(own) = self.interface().filter(|&own| own != interface) {
            return Err(format!(
                "a {} function, and this instance is for {} (fmuType at fmi2Instantiate)",
                own.name(),
                interface.name()
            ));
        }
        if state.is_in(self.legal_states()) {
            Ok(())
        } else {
            Err(format!("illegal call in state {state}"))
        }
    }
}

/// Whether `fmi2Set*` may change this variable in `state` (the notes of both standard's
/// tables): parameters before initialization is over, tunable parameters also between
/// steps and in Event Mode, inputs also in Continuous-Time Mode, outputs and locals never.
pub fn may_set(state: State, variable: &VariableInfo) -> bool {
    match variable.causality {
        Causality::Parameter if variable.variability == Variability::Tunable => state.is_in(INST | INIT | DONE | EVENT),
        Causality::Parameter => state.is_in(INST | INIT),
        Causality::Input => state.is_in(INST | INIT | DONE | EVENT | CONT),
        Causality::Output | Causality::CalculatedParameter | Causality::Local => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization() {
        let cs = Interface::CoSimulation;
        assert!(Call::DoStep.check(State::StepComplete, cs).is_ok());
        let e = Call::DoStep.check(State::Instantiated, cs).unwrap_err();
        assert_eq!(e, "illegal call in state Instantiated");
        assert!(Call::CancelStep.check(State::StepComplete, cs).is_err());
    }

    #[test]
    fn each_interface_refuses_the_others_functions() {
        let me = Interface::ModelExchange;
        assert!(Call::GetDerivatives.check(State::ContinuousTimeMode, me).is_ok());
        assert!(Call::SetContinuousStates.check(State::EventMode, me).is_err());
        let e = Call::DoStep.check(State::EventMode, me).unwrap_err();
        assert!(e.contains("co-simulation function"), "{e}");
        let e = Call::GetContinuousStates.check(State::Terminated, Interface::CoSimulation).unwrap_err();
        assert!(e.contains("Model Exchange function"), "{e}");
    }

    #[test]
    fn every_state_round_trips_through_its_bit() {
        for s in State::ALL {
            assert_eq!(State::from_bit(s.bit()), Some(s));
        }
        assert_eq!(State::from_bit(3), None);
    }
}
