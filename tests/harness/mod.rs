//! Shared by the hardening tests (call matrix, fuzzing, serialization, threads, memory):
//! the packaged FMU's C ABI loaded once (here), instances of either interface with a
//! recording logger (`instance`, `log`), the variable table read from the FMU's own model
//! description (`variables`), the FMI 2.0 state tables of Model Exchange and co-simulation
//! written from the standard (`table`), the serialized-state frame (`frame`) and a seeded
//! PRNG with nasty values (`rng`).
//!
//! Include it next to `common` (`mod common; #[macro_use] mod harness;`).

#![allow(dead_code, non_snake_case)]

use std::sync::OnceLock;

pub use fmi_sys::fmi2 as sys;

use crate::common;

pub const OK: u32 = sys::fmi2Status_fmi2OK;
pub const WARNING: u32 = sys::fmi2Status_fmi2Warning;
pub const DISCARD: u32 = sys::fmi2Status_fmi2Discard;
pub const ERROR: u32 = sys::fmi2Status_fmi2Error;
pub const FATAL: u32 = sys::fmi2Status_fmi2Fatal;

macro_rules! api {
    ($($name:ident : $ty:ident),* $(,)?) => {
        /// Every exported function of the FMU's binary.
        #[allow(non_snake_case)]
        pub struct Api {
            _lib: libloading::Library,
            $(pub $name: sys::$ty,)*
        }
        /// The FMU's binary, loaded once per process.
        pub fn api() -> &'static Api {
            static API: OnceLock<Api> = OnceLock::new();
            API.get_or_init(|| unsafe {
                let lib = libloading::Library::new(common::binary()).expect("load the FMU's binary");
                $(
                    let $name: sys::$ty = *lib
                        .get::<sys::$ty>(concat!(stringify!($name), "\0").as_bytes())
                        .expect(concat!("the FMU exports ", stringify!($name)));
                    assert!($name.is_some());
                )*
                Api { _lib: lib, $($name,)* }
            })
        }
    };
}

api! {
    fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    fmi2GetVersion: fmi2GetVersionTYPE,
    fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    fmi2Instantiate: fmi2InstantiateTYPE,
    fmi2FreeInstance: fmi2FreeInstanceTYPE,
    fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
    fmi2GetReal: fmi2GetRealTYPE,
    fmi2GetInteger: fmi2GetIntegerTYPE,
    fmi2GetBoolean: fmi2GetBooleanTYPE,
    fmi2GetString: fmi2GetStringTYPE,
    fmi2SetReal: fmi2SetRealTYPE,
    fmi2SetInteger: fmi2SetIntegerTYPE,
    fmi2SetBoolean: fmi2SetBooleanTYPE,
    fmi2SetString: fmi2SetStringTYPE,
    fmi2GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
    fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
    fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
    fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
    fmi2DoStep: fmi2DoStepTYPE,
    fmi2CancelStep: fmi2CancelStepTYPE,
    fmi2GetStatus: fmi2GetStatusTYPE,
    fmi2GetRealStatus: fmi2GetRealStatusTYPE,
    fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
    fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
    fmi2GetStringStatus: fmi2GetStringStatusTYPE,
    fmi2EnterEventMode: fmi2EnterEventModeTYPE,
    fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE,
    fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE,
    fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE,
    fmi2SetTime: fmi2SetTimeTYPE,
    fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE,
    fmi2GetDerivatives: fmi2GetDerivativesTYPE,
    fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE,
    fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE,
    fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE,
}

/// Calls an exported function by name.
macro_rules! call {
    ($name:ident($($arg:expr),* $(,)?)) => {
        {
            #[allow(unused_unsafe)]
            let r = unsafe { ($crate::harness::api().$name.unwrap_unchecked())($($arg),*) };
            r
        }
    };
}

mod frame;
mod instance;
mod log;
mod rng;
mod table;
mod variables;

// Each test uses its own part of the harness.
#[allow(unused_imports)]
pub use {frame::*, instance::*, log::*, rng::*, table::*, variables::*};
