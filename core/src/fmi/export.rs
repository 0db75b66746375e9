//! The shared library's symbols: [`export_fmi2!`](crate::export_fmi2) instantiates the
//! generic C ABI of [`ffi`](super::ffi) for one model.

/// Exports the FMI 2.0 API, co-simulation and Model Exchange, for `$model` (an [`FmuModel`]) as the
/// `#[no_mangle]` symbols of the shared library, each signature checked against the
/// official header's function type.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        $crate::export_fmi2!(@fns $model;
            fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE () -> *const ::std::ffi::c_char
                => { $crate::fmi::ffi::types_platform() };
            fmi2GetVersion: fmi2GetVersionTYPE () -> *const ::std::ffi::c_char
                => { $crate::fmi::ffi::version() };
            fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE (c: S::fmi2Component, on: S::fmi2Boolean, n: usize, categories: *const S::fmi2String) -> S::fmi2Status
                => { F::set_debug_logging::<$model>(c, on, n, categories) };
            fmi2Instantiate: fmi2InstantiateTYPE (name: S::fmi2String, fmu_type: S::fmi2Type, guid: S::fmi2String, resources: S::fmi2String,
                functions: *const S::fmi2CallbackFunctions, visible: S::fmi2Boolean, logging_on: S::fmi2Boolean) -> S::fmi2Component
                => { F::instantiate::<$model>(name, fmu_type, guid, resources, functions, visible, logging_on) };
            fmi2FreeInstance: fmi2FreeInstanceTYPE (c: S::fmi2Component) -> ()
                => { F::free_instance::<$model>(c) };
            fmi2SetupExperiment: fmi2SetupExperimentTYPE (c: S::fmi2Component, tol_defined: S::fmi2Boolean, tol: f64, start: f64, stop_defined: S::fmi2Boolean, stop: f64) -> S::fmi2Status
                => { F::setup_experiment::<$model>(c, tol_defined, tol, start, stop_defined, stop) };
            fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE (c: S::fmi2Component) -> S::fmi2Status
                => { F::transition::<$model>(c, C::EnterInitializationMode) };
            fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE (c: S::fmi2Component) -> S::fmi2Status
                => { F::transition::<$model>(c, C::ExitInitializationMode) };
            fmi2Terminate: fmi2TerminateTYPE (c: S::fmi2Component) -> S::fmi2Status
                => { F::transition::<$model>(c, C::Terminate) };
            fmi2Reset: fmi2ResetTYPE (c: S::fmi2Component) -> S::fmi2Status
                => { F::transition::<$model>(c, C::Reset) };
            fmi2GetReal: fmi2GetRealTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *mut f64) -> S::fmi2Status
                => { F::get_real::<$model>(c, vr, nvr, value) };
            fmi2GetInteger: fmi2GetIntegerTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *mut S::fmi2Integer) -> S::fmi2Status
                => { F::get_integer::<$model>(c, vr, nvr, value) };
            fmi2GetBoolean: fmi2GetBooleanTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *mut S::fmi2Boolean) -> S::fmi2Status
                => { F::get_boolean::<$model>(c, vr, nvr, value) };
            fmi2GetString: fmi2GetStringTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *mut S::fmi2String) -> S::fmi2Status
                => { F::strings::<$model>(c, C::GetString, vr, nvr, value.is_null()) };
            fmi2SetReal: fmi2SetRealTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *const f64) -> S::fmi2Status
                => { F::set_real::<$model>(c, vr, nvr, value) };
            fmi2SetInteger: fmi2SetIntegerTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *const S::fmi2Integer) -> S::fmi2Status
                => { F::set_integer::<$model>(c, vr, nvr, value) };
            fmi2SetBoolean: fmi2SetBooleanTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *const S::fmi2Boolean) -> S::fmi2Status
                => { F::set_boolean::<$model>(c, vr, nvr, value) };
            fmi2SetString: fmi2SetStringTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, value: *const S::fmi2String) -> S::fmi2Status
                => { F::strings::<$model>(c, C::SetString, vr, nvr, value.is_null()) };
            fmi2GetFMUstate: fmi2GetFMUstateTYPE (c: S::fmi2Component, state: *mut S::fmi2FMUstate) -> S::fmi2Status
                => { F::get_fmu_state::<$model>(c, state) };
            fmi2SetFMUstate: fmi2SetFMUstateTYPE (c: S::fmi2Component, state: S::fmi2FMUstate) -> S::fmi2Status
                => { F::set_fmu_state::<$model>(c, state) };
            fmi2FreeFMUstate: fmi2FreeFMUstateTYPE (c: S::fmi2Component, state: *mut S::fmi2FMUstate) -> S::fmi2Status
                => { F::free_fmu_state::<$model>(c, state) };
            fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE (c: S::fmi2Component, state: S::fmi2FMUstate, size: *mut usize) -> S::fmi2Status
                => { F::serialized_size::<$model>(c, state, size) };
            fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE (c: S::fmi2Component, state: S::fmi2FMUstate, bytes: *mut S::fmi2Byte, size: usize) -> S::fmi2Status
                => { F::serialize::<$model>(c, state, bytes, size) };
            fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE (c: S::fmi2Component, bytes: *const S::fmi2Byte, size: usize, state: *mut S::fmi2FMUstate) -> S::fmi2Status
                => { F::deserialize::<$model>(c, bytes, size, state) };
            fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE (c: S::fmi2Component, unknown: *const u32, n_unknown: usize, known: *const u32, n_known: usize,
                dv_known: *const f64, dv_unknown: *mut f64) -> S::fmi2Status
                => { F::get_directional_derivative::<$model>(c, unknown, n_unknown, known, n_known, dv_known, dv_unknown) };
            fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, order: *const S::fmi2Integer, value: *const f64) -> S::fmi2Status
                => { F::set_real_input_derivatives::<$model>(c, vr, nvr, order, value) };
            fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE (c: S::fmi2Component, vr: *const u32, nvr: usize, order: *const S::fmi2Integer, value: *mut f64) -> S::fmi2Status
                => { F::get_real_output_derivatives::<$model>(c, vr, nvr, order, value) };
            fmi2DoStep: fmi2DoStepTYPE (c: S::fmi2Component, t: f64, h: f64, _no_set_prior: S::fmi2Boolean) -> S::fmi2Status
                => { F::do_step::<$model>(c, t, h) };
            fmi2CancelStep: fmi2CancelStepTYPE (c: S::fmi2Component) -> S::fmi2Status
                => { F::transition::<$model>(c, C::CancelStep) };
            fmi2GetStatus: fmi2GetStatusTYPE (c: S::fmi2Component, kind: S::fmi2StatusKind, value: *mut S::fmi2Status) -> S::fmi2Status
                => { F::status_unavailable::<$model>(c, C::GetStatus, kind, value.is_null()) };
            fmi2GetRealStatus: fmi2GetRealStatusTYPE (c: S::fmi2Component, kind: S::fmi2StatusKind, value: *mut f64) -> S::fmi2Status
                => { F::get_real_status::<$model>(c, kind, value) };
            fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE (c: S::fmi2Component, kind: S::fmi2StatusKind, value: *mut S::fmi2Integer) -> S::fmi2Status
                => { F::status_unavailable::<$model>(c, C::GetIntegerStatus, kind, value.is_null()) };
            fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE (c: S::fmi2Component, kind: S::fmi2StatusKind, value: *mut S::fmi2Boolean) -> S::fmi2Status
                => { F::get_boolean_status::<$model>(c, kind, value) };
            fmi2GetStringStatus: fmi2GetStringStatusTYPE (c: S::fmi2Component, kind: S::fmi2StatusKind, value: *mut S::fmi2String) -> S::fmi2Status
                => { F::status_unavailable::<$model>(c, C::GetStringStatus, kind, value.is_null()) };
            fmi2EnterEventMode: fmi2EnterEventModeTYPE (c: S::fmi2Component) -> S::fmi2Status
                => { F::transition::<$model>(c, C::EnterEventMode) };
            fmi2NewDiscreteStates: fmi2NewDiscreteStatesTYPE (c: S::fmi2Component, info: *mut S::fmi2EventInfo) -> S::fmi2Status
                => { F::new_discrete_states::<$model>(c, info) };
            fmi2EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE (c: S::fmi2Component) -> S::fmi2Status
                => { F::transition::<$model>(c, C::EnterContinuousTimeMode) };
            fmi2CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE (c: S::fmi2Component, _no_set_prior: S::fmi2Boolean, enter_event_mode: *mut S::fmi2Boolean,
                terminate_simulation: *mut S::fmi2Boolean) -> S::fmi2Status
                => { F::completed_integrator_step::<$model>(c, enter_event_mode, terminate_simulation) };
            fmi2SetTime: fmi2SetTimeTYPE (c: S::fmi2Component, time: f64) -> S::fmi2Status
                => { F::set_time::<$model>(c, time) };
            fmi2SetContinuousStates: fmi2SetContinuousStatesTYPE (c: S::fmi2Component, x: *const f64, nx: usize) -> S::fmi2Status
                => { F::set_continuous_states::<$model>(c, x, nx) };
            fmi2GetDerivatives: fmi2GetDerivativesTYPE (c: S::fmi2Component, dx: *mut f64, nx: usize) -> S::fmi2Status
                => { F::vector_out::<$model>(c, C::GetDerivatives, dx, nx) };
            fmi2GetEventIndicators: fmi2GetEventIndicatorsTYPE (c: S::fmi2Component, z: *mut f64, ni: usize) -> S::fmi2Status
                => { F::vector_out::<$model>(c, C::GetEventIndicators, z, ni) };
            fmi2GetContinuousStates: fmi2GetContinuousStatesTYPE (c: S::fmi2Component, x: *mut f64, nx: usize) -> S::fmi2Status
                => { F::vector_out::<$model>(c, C::GetContinuousStates, x, nx) };
            fmi2GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE (c: S::fmi2Component, x_nominal: *mut f64, nx: usize) -> S::fmi2Status
                => { F::vector_out::<$model>(c, C::GetNominalsOfContinuousStates, x_nominal, nx) };
        );
    };
    (@fns $model:ty; $( $name:ident : $check:ident ( $( $arg:ident : $ty:ty ),* ) -> $ret:ty => $body:block ; )* ) => {
        /// The FMI 2.0 C API of this FMU (co-simulation and Model Exchange).
        pub mod fmi2_exports {
            #![allow(non_snake_case, unused_imports, clippy::missing_safety_doc)]
            use super::*;
            use $crate::fmi::ffi as F;
            use $crate::fmi::ffi::sys as S;
            use $crate::fmi::state_machine::Call as C;
            $(
                #[doc = concat!("FMI 2.0 `", stringify!($name), "`.")]
                #[no_mangle]
                pub unsafe extern "C" fn $name( $( $arg : $ty ),* ) -> $ret {
                    #[allow(unused_unsafe)]
                    unsafe { $body }
                }
            )*
            // Each export has the type of the official header's function pointer.
            $( const _: S::$check = Some($name); )*
        }
    };
}
