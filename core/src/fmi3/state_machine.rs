//! The state machine of FMI 3.0 (section 3.2 Model Exchange, 4.2 Co-Simulation), as the
//! Reference-FMUs read it: each state a flag, each function the mask of the states it may
//! be called in, functions of one interface refused by instances of the other, every call
//! checked before anything else.
//!
//! Configuration, Reconfiguration, Clock Activation and Intermediate Update Mode are never
//! entered: the FMU has no structural parameters, no clocks, no event mode in co-simulation
//! and no intermediate update, so the functions legal only there are refused by the check.

use crate::fmu::handle::Kind;
use crate::fmu::instance::Standard;
use crate::fmu::variable::{Causality, Variability, VariableInfo};
use crate::fmu::Interface;

/// FMI 3.0, for the version-neutral instance.
pub struct Fmi3;

impl Standard for Fmi3 {
    type State = State;
    type Call = Call;
    const INSTANCE_TAG: u64 = 0x4650_4d49_4e53_5433; // "FPMINST3"
    const INSTANTIATED: State = State::Instantiated;
    const ERROR_STATE: State = State::Error;
    const TERMINATED: State = State::Terminated;
    const PREFIX: &'static str = "fmi3";
    const HANDLE: Kind = Kind::Fmi3;
    const STATE_NAME: &'static str = "FMUState";
    const STATUS_NAMES: [&'static str; 3] = ["fmi3OK", "fmi3Warning", "fmi3Discard"];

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
            State::StepMode | State::StepDiscarded => Some(Interface::CoSimulation),
            _ => None,
        }
    }
}

/// An instance state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u16)]
pub enum State {
    /// After fmi3Instantiate* or fmi3Reset.
    Instantiated = 1 << 0,
    /// Between fmi3EnterInitializationMode and fmi3ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// Model Exchange: after fmi3ExitInitializationMode or fmi3EnterEventMode.
    EventMode = 1 << 2,
    /// Model Exchange: after fmi3EnterContinuousTimeMode; the importer integrates.
    ContinuousTimeMode = 1 << 3,
    /// Co-simulation: ready for the next fmi3DoStep.
    StepMode = 1 << 4,
    /// Co-simulation: fmi3DoStep returned fmi3Discard with terminateSimulation; the
    /// instance stays at the last successful time (the Reference-FMUs' StepDiscarded).
    StepDiscarded = 1 << 5,
    /// After fmi3Terminate.
    Terminated = 1 << 6,
    /// A call panicked inside the model: only fmi3Reset, fmi3FreeInstance and the
    /// functions for debugging remain.
    Error = 1 << 7,
}

impl State {
    /// All states, for decoding and for tests.
    pub const ALL: [State; 8] = [
        State::Instantiated,
        State::InitializationMode,
        State::EventMode,
        State::ContinuousTimeMode,
        State::StepMode,
        State::StepDiscarded,
        State::Terminated,
        State::Error,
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

    /// The state fmi3ExitInitializationMode leads to.
    pub fn initialized(interface: Interface) -> State {
        match interface {
            Interface::ModelExchange => State::EventMode,
            Interface::CoSimulation => State::StepMode,
        }
    }
}

impl std::fmt::Display for State {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        std::fmt::Debug::fmt(self, f)
    }
}

const INST: u16 = State::Instantiated.bit();
const INIT: u16 = State::InitializationMode.bit();
const EVENT: u16 = State::EventMode.bit();
const CONT: u16 = State::ContinuousTimeMode.bit();
const STEP: u16 = State::StepMode.bit();
const DISCARDED: u16 = State::StepDiscarded.bit();
const TERM: u16 = State::Terminated.bit();
const ERR: u16 = State::Error.bit();
/// Every state (and the Error state's "for debugging" functions).
const ANY: u16 = INST | INIT | EVENT | CONT | STEP | DISCARDED | TERM | ERR;
/// No state this FMU enters: functions of modes it never has.
const NONE: u16 = 0;

/// Every fmi3 function an instance is called through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Call {
    SetDebugLogging,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    /// fmi3Get of a type (the name says which).
    Get(&'static str),
    /// fmi3Set of a type.
    Set(&'static str),
    /// fmi3GetClock, the interval and shift functions: the FMU has no clocks.
    Clock(&'static str),
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    ActivateModelPartition,
}

impl Call {
    /// The C name, for messages.
    pub fn name(self) -> String {
        match self {
            Call::Get(ty) => format!("fmi3Get{ty}"),
            Call::Set(ty) => format!("fmi3Set{ty}"),
            Call::Clock(name) => format!("fmi3{name}"),
            _ => format!("fmi3{self:?}"),
        }
    }

    /// The interface the function belongs to; `None` for the common functions.
    pub fn interface(self) -> Option<Interface> {
        match self {
            Call::EnterContinuousTimeMode
            | Call::CompletedIntegratorStep
            | Call::SetTime
            | Call::SetContinuousStates
            | Call::GetContinuousStateDerivatives
            | Call::GetEventIndicators
            | Call::GetContinuousStates
            | Call::GetNominalsOfContinuousStates
            | Call::GetNumberOfEventIndicators
            | Call::GetNumberOfContinuousStates => Some(Interface::ModelExchange),
            Call::EnterStepMode | Call::GetOutputDerivatives | Call::DoStep => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// The states the function may be called in. Setting a variable is further restricted
    /// by [`may_set`].
    pub fn legal_states(self) -> u16 {
        const AFTER_INIT: u16 = EVENT | CONT | STEP | DISCARDED | TERM;
        match self {
            Call::SetDebugLogging | Call::Reset | Call::GetNumberOfVariableDependencies => ANY,
            Call::GetVariableDependencies => ANY,
            Call::EnterInitializationMode => INST,
            Call::ExitInitializationMode => INIT,
            // In co-simulation only with event mode, which this FMU does not have.
            Call::EnterEventMode => CONT,
            Call::Terminate => EVENT | CONT | STEP | DISCARDED,
            Call::Get(_) => INIT | AFTER_INIT | ERR,
            Call::Set(_) => INST | INIT | EVENT | CONT | STEP,
            Call::Clock(_) => ANY,
            Call::GetFMUState
            | Call::SetFMUState
            | Call::FreeFMUState
            | Call::SerializedFMUStateSize
            | Call::SerializeFMUState
            | Call::DeserializeFMUState => ANY,
            Call::GetDirectionalDerivative | Call::GetAdjointDerivative => INIT | EVENT | CONT | STEP | TERM,
            Call::EnterConfigurationMode => INST | EVENT | STEP,
            Call::ExitConfigurationMode | Call::ActivateModelPartition => NONE,
            Call::EvaluateDiscreteStates | Call::UpdateDiscreteStates => EVENT,
            Call::EnterContinuousTimeMode => EVENT,
            Call::CompletedIntegratorStep | Call::SetContinuousStates => CONT,
            Call::SetTime => EVENT | CONT,
            Call::GetContinuousStateDerivatives
            | Call::GetEventIndicators
            | Call::GetContinuousStates
            | Call::GetNominalsOfContinuousStates => INIT | EVENT | CONT | TERM | ERR,
            Call::GetNumberOfEventIndicators | Call::GetNumberOfContinuousStates => ANY,
            Call::EnterStepMode => NONE,
            Call::GetOutputDerivatives => STEP | DISCARDED | TERM | ERR,
            Call::DoStep => STEP,
        }
    }

    /// `Err("illegal call in state Instantiated")` unless `state` is legal and the function
    /// belongs to the instance's interface (the caller prefixes the function's name).
    pub fn check(self, state: State, interface: Interface) -> Result<(), String> {
        if let Some(own) = self.interface().filter(|&own| own != interface) {
            return Err(format!(
                "a {} function, and this instance was instantiated for {}",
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

/// Whether `fmi3Set*` may change this variable in `state`: parameters before
/// initialization is over, tunable parameters also in Step Mode and Event Mode, inputs also
/// in Continuous-Time Mode, outputs and locals never.
pub fn may_set(state: State, variable: &VariableInfo) -> bool {
    match variable.causality {
        Causality::Parameter if variable.variability == Variability::Tunable => state.is_in(INST | INIT | STEP | EVENT),
        Causality::Parameter => state.is_in(INST | INIT),
        Causality::Input => state.is_in(INST | INIT | STEP | EVENT | CONT),
        Causality::Output | Causality::CalculatedParameter | Causality::Local => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_in_step_mode() {
        let cs = Interface::CoSimulation;
        assert!(Call::DoStep.check(State::StepMode, cs).is_ok());
        assert_eq!(Call::DoStep.check(State::StepDiscarded, cs).unwrap_err(), "illegal call in state StepDiscarded");
        let e = Call::DoStep.check(State::EventMode, Interface::ModelExchange).unwrap_err();
        assert!(e.contains("co-simulation function"), "{e}");
        assert!(Call::EnterStepMode.check(State::InitializationMode, cs).is_err());
    }

    #[test]
    fn names_are_the_c_names() {
        assert_eq!(Call::Get("Float64").name(), "fmi3GetFloat64");
        assert_eq!(Call::GetFMUState.name(), "fmi3GetFMUState");
        assert_eq!(Call::Clock("GetIntervalDecimal").name(), "fmi3GetIntervalDecimal");
    }

    #[test]
    fn every_state_round_trips_through_its_bit() {
        for s in State::ALL {
            assert_eq!(State::from_bit(s.bit()), Some(s));
        }
        assert_eq!(State::from_bit(3), None);
    }
}
