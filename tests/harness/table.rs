//! The state machines of FMI 2.0 for Model Exchange (section 3.2.3) and co-simulation
//! (section 4.2.4), written from the standard's tables (as the Modelica Reference-FMUs
//! read them) and not from this FMU's code. An instance is in the states of its own
//! interface only, and the functions of the other interface are forbidden to it in every
//! state.

use super::{sys, Causality, Var};

/// The interface an instance is instantiated for (fmi2Instantiate's `fmuType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Interface {
    ModelExchange,
    CoSimulation,
}

impl Interface {
    pub const BOTH: [Interface; 2] = [Interface::ModelExchange, Interface::CoSimulation];

    /// As the standard's text names it.
    pub fn name(self) -> &'static str {
        match self {
            Interface::ModelExchange => "Model Exchange",
            Interface::CoSimulation => "co-simulation",
        }
    }

    /// fmi2Instantiate's `fmuType`.
    pub fn fmu_type(self) -> sys::fmi2Type {
        match self {
            Interface::ModelExchange => sys::fmi2Type_fmi2ModelExchange,
            Interface::CoSimulation => sys::fmi2Type_fmi2CoSimulation,
        }
    }

    /// The states a test can bring an instance of this interface into: not the
    /// asynchronous slave's StepInProgress and StepCanceled (canRunAsynchronuously =
    /// false), not Fatal (no call of this FMU returns fmi2Fatal).
    pub fn reachable(self) -> [St; 6] {
        match self {
            Interface::ModelExchange => [
                St::Instantiated,
                St::InitializationMode,
                St::EventMode,
                St::ContinuousTimeMode,
                St::Terminated,
                St::Error,
            ],
            Interface::CoSimulation => {
                [St::Instantiated, St::InitializationMode, St::StepComplete, St::StepFailed, St::Terminated, St::Error]
            }
        }
    }

    /// Where fmi2ExitInitializationMode leads (Figures 6 and 9 of the standard).
    pub fn initialized(self) -> St {
        match self {
            Interface::ModelExchange => St::EventMode,
            Interface::CoSimulation => St::StepComplete,
        }
    }
}

/// The states of both state machines. The first nine are co-simulation's (section 4.2.4;
/// Instantiated, InitializationMode, Terminated, Error and Fatal are Model Exchange's too),
/// EventMode and ContinuousTimeMode Model Exchange's own (section 3.2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum St {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    EventMode,
    ContinuousTimeMode,
}

impl St {
    /// Every state, in the order of their flags in a serialized state.
    pub const ALL: [St; 11] = [
        St::Instantiated,
        St::InitializationMode,
        St::StepComplete,
        St::StepInProgress,
        St::StepFailed,
        St::StepCanceled,
        St::Terminated,
        St::Error,
        St::Fatal,
        St::EventMode,
        St::ContinuousTimeMode,
    ];

    /// Its flag as a serialized state records it: 1 << its position in [`St::ALL`].
    pub fn bit(self) -> u32 {
        1 << St::ALL.iter().position(|&s| s == self).unwrap()
    }

    /// The state with this flag.
    pub fn from_bit(bit: u32) -> Option<St> {
        St::ALL.into_iter().find(|s| s.bit() == bit)
    }
}

/// Whether an instance of some interface can be in `s` (see [`Interface::reachable`]).
pub fn reachable(s: St) -> bool {
    Interface::BOTH.iter().any(|i| i.reachable().contains(&s))
}

/// Every fmi2 function that takes an instance: the common ones, co-simulation's (section
/// 4.2), Model Exchange's (section 3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum F {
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

impl F {
    pub const ALL: [F; 41] = [
        F::SetDebugLogging,
        F::FreeInstance,
        F::SetupExperiment,
        F::EnterInitializationMode,
        F::ExitInitializationMode,
        F::Terminate,
        F::Reset,
        F::GetReal,
        F::GetInteger,
        F::GetBoolean,
        F::GetString,
        F::SetReal,
        F::SetInteger,
        F::SetBoolean,
        F::SetString,
        F::GetFMUstate,
        F::SetFMUstate,
        F::FreeFMUstate,
        F::SerializedFMUstateSize,
        F::SerializeFMUstate,
        F::DeSerializeFMUstate,
        F::GetDirectionalDerivative,
        F::SetRealInputDerivatives,
        F::GetRealOutputDerivatives,
        F::DoStep,
        F::CancelStep,
        F::GetStatus,
        F::GetRealStatus,
        F::GetIntegerStatus,
        F::GetBooleanStatus,
        F::GetStringStatus,
        F::EnterEventMode,
        F::NewDiscreteStates,
        F::EnterContinuousTimeMode,
        F::CompletedIntegratorStep,
        F::SetTime,
        F::SetContinuousStates,
        F::GetDerivatives,
        F::GetEventIndicators,
        F::GetContinuousStates,
        F::GetNominalsOfContinuousStates,
    ];

    /// The C name.
    pub fn name(self) -> String {
        format!("fmi2{self:?}")
    }

    /// The interface whose section of the standard defines the function; `None` for the
    /// common functions (section 2.1).
    pub fn interface(self) -> Option<Interface> {
        match self {
            F::SetRealInputDerivatives
            | F::GetRealOutputDerivatives
            | F::DoStep
            | F::CancelStep
            | F::GetStatus
            | F::GetRealStatus
            | F::GetIntegerStatus
            | F::GetBooleanStatus
            | F::GetStringStatus => Some(Interface::CoSimulation),
            F::EnterEventMode
            | F::NewDiscreteStates
            | F::EnterContinuousTimeMode
            | F::CompletedIntegratorStep
            | F::SetTime
            | F::SetContinuousStates
            | F::GetDerivatives
            | F::GetEventIndicators
            | F::GetContinuousStates
            | F::GetNominalsOfContinuousStates => Some(Interface::ModelExchange),
            _ => None,
        }
    }
}

/// What the standard's table says about a function in a state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// Not allowed: the FMU must return fmi2Error.
    No,
    /// Allowed ("x", or footnotes 2, 7 and 8: allowed, for some variables or values for
    /// debugging only).
    Yes,
    /// fmi2SetXXX: allowed for some variables only (footnotes 1, 3, 4, 5 and 6); see
    /// [`may_set`].
    SomeVariables,
}

/// The standard's verdict on calling `f` in state `s` of an instance of `interface`.
pub fn standard(interface: Interface, f: F, s: St) -> Cell {
    match interface {
        Interface::CoSimulation => co_simulation(f, s),
        Interface::ModelExchange => model_exchange(f, s),
    }
}

/// The table "State machine of calling sequence from master to slave" of FMI 2.0
/// (co-simulation, section 4.2.4), row by row. Columns: instantiated, initialization mode,
/// stepComplete, stepInProgress, stepFailed, stepCanceled, terminated, error, fatal. The
/// start/end column (fmi2GetTypesPlatform, fmi2GetVersion, fmi2Instantiate) has no
/// instance. Model Exchange's functions are in none of its rows: never allowed.
fn co_simulation(f: F, s: St) -> Cell {
    use Cell::{No as o, SomeVariables as v, Yes as x};
    //                                       inst init done busy fail cncl term err  fatal
    let row: [Cell; 9] = match f {
        F::SetDebugLogging => [x, x, x, x, x, x, x, x, o],
        F::FreeInstance => [x, x, x, o, x, x, x, x, o],
        F::SetupExperiment => [x, o, o, o, o, o, o, o, o],
        F::EnterInitializationMode => [x, o, o, o, o, o, o, o, o],
        F::ExitInitializationMode => [o, x, o, o, o, o, o, o, o],
        F::Terminate => [o, o, x, o, x, o, o, o, o],
        F::Reset => [x, x, x, o, x, x, x, x, o],
        // Footnote 2 (initialization mode: outputs), 8 (stepFailed), 7 (canceled, error).
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => [o, x, x, o, x, x, x, x, o],
        // Footnotes 1 (instantiated), 3 (initialization mode), 6 (stepComplete).
        F::SetReal | F::SetInteger | F::SetBoolean | F::SetString => [v, v, v, o, o, o, o, o, o],
        F::GetFMUstate => [x, x, x, o, x, x, x, x, o],
        F::SetFMUstate
        | F::FreeFMUstate
        | F::SerializedFMUstateSize
        | F::SerializeFMUstate
        | F::DeSerializeFMUstate => [x, x, x, o, x, x, x, x, o],
        F::GetDirectionalDerivative => [o, x, x, o, x, x, x, x, o],
        F::SetRealInputDerivatives => [x, x, x, o, o, o, o, o, o],
        F::GetRealOutputDerivatives => [o, o, x, o, x, x, x, x, o],
        F::DoStep => [o, o, x, o, o, o, o, o, o],
        F::CancelStep => [o, o, o, x, o, o, o, o, o],
        F::GetStatus | F::GetRealStatus | F::GetIntegerStatus | F::GetBooleanStatus | F::GetStringStatus => {
            [o, o, x, x, x, o, x, o, o]
        }
        F::EnterEventMode
        | F::NewDiscreteStates
        | F::EnterContinuousTimeMode
        | F::CompletedIntegratorStep
        | F::SetTime
        | F::SetContinuousStates
        | F::GetDerivatives
        | F::GetEventIndicators
        | F::GetContinuousStates
        | F::GetNominalsOfContinuousStates => [o; 9],
    };
    let column = match s {
        St::Instantiated => 0,
        St::InitializationMode => 1,
        St::StepComplete => 2,
        St::StepInProgress => 3,
        St::StepFailed => 4,
        St::StepCanceled => 5,
        St::Terminated => 6,
        St::Error => 7,
        St::Fatal => 8,
        St::EventMode | St::ContinuousTimeMode => return o,
    };
    row[column]
}

/// The table "State machine of calling sequence" of FMI 2.0 for Model Exchange (section
/// 3.2.3), row by row. Columns: instantiated, initialization mode, event mode,
/// continuous-time mode, terminated, error, fatal (the start/end column has no instance).
/// Co-simulation's functions are in none of its rows: never allowed.
fn model_exchange(f: F, s: St) -> Cell {
    use Cell::{No as o, SomeVariables as v, Yes as x};
    //                                        inst init evnt cont term err  fatal
    let row: [Cell; 7] = match f {
        F::SetDebugLogging | F::FreeInstance | F::Reset => [x, x, x, x, x, x, o],
        F::SetupExperiment | F::EnterInitializationMode => [x, o, o, o, o, o, o],
        F::ExitInitializationMode => [o, x, o, o, o, o, o],
        F::Terminate => [o, o, x, x, o, o, o],
        // Footnotes 2 (initialization mode: outputs, states and derivatives) and 7 (error).
        F::GetReal | F::GetInteger | F::GetBoolean | F::GetString => [o, x, x, x, x, x, o],
        // Footnotes 1 (instantiated), 3 (initialization mode), 4 (event mode: tunable
        // parameters and inputs), 5 (continuous-time mode: continuous inputs, Real only).
        F::SetReal => [v, v, v, v, o, o, o],
        F::SetInteger | F::SetBoolean | F::SetString => [v, v, v, o, o, o, o],
        F::GetFMUstate
        | F::SetFMUstate
        | F::FreeFMUstate
        | F::SerializedFMUstateSize
        | F::SerializeFMUstate
        | F::DeSerializeFMUstate => [x, x, x, x, x, x, o],
        F::GetDirectionalDerivative => [o, x, x, x, x, x, o],
        F::EnterEventMode | F::SetTime => [o, o, x, x, o, o, o],
        F::NewDiscreteStates | F::EnterContinuousTimeMode => [o, o, x, o, o, o, o],
        F::CompletedIntegratorStep | F::SetContinuousStates => [o, o, o, x, o, o, o],
        F::GetEventIndicators | F::GetContinuousStates => [o, x, x, x, x, x, o],
        F::GetDerivatives => [o, o, x, x, x, x, o],
        F::GetNominalsOfContinuousStates => [x, o, x, x, x, x, o],
        F::SetRealInputDerivatives
        | F::GetRealOutputDerivatives
        | F::DoStep
        | F::CancelStep
        | F::GetStatus
        | F::GetRealStatus
        | F::GetIntegerStatus
        | F::GetBooleanStatus
        | F::GetStringStatus => [o; 7],
    };
    let column = match s {
        St::Instantiated => 0,
        St::InitializationMode => 1,
        St::EventMode => 2,
        St::ContinuousTimeMode => 3,
        St::Terminated => 4,
        St::Error => 5,
        St::Fatal => 6,
        St::StepComplete | St::StepInProgress | St::StepFailed | St::StepCanceled => return o,
    };
    row[column]
}

/// The footnotes on fmi2SetXXX of both tables for this model (parameters are fixed or
/// tunable, no variable is constant; inputs have start values): whether `v` may be set in
/// state `s`. 1 (instantiated): variables with initial = exact or approx, and inputs;
/// 3 (initialization mode): initial = exact, or inputs; 6 (stepComplete) and 4 (event
/// mode): tunable parameters and inputs; 5 (continuous-time mode): continuous inputs.
/// Outputs (initial = calculated) and locals are never set.
pub fn may_set(s: St, v: &Var) -> bool {
    match (s, v.causality) {
        (St::Instantiated | St::InitializationMode, Causality::Parameter | Causality::Input) => true,
        (St::StepComplete | St::EventMode, Causality::Input) => true,
        (St::StepComplete | St::EventMode, Causality::Parameter) => v.tunable,
        (St::ContinuousTimeMode, Causality::Input) => v.continuous,
        _ => false,
    }
}

/// Whether `f` is allowed in `s` for an instance of `interface` (for fmi2SetXXX: for some
/// variables).
pub fn allowed(interface: Interface, f: F, s: St) -> bool {
    standard(interface, f, s) != Cell::No
}
