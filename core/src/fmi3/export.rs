//! The shared library's fmi3 symbols: [`export_fmi3!`](crate::export_fmi3) instantiates the
//! generic C ABI of [`ffi`](super::ffi) for one model.

/// Exports the FMI 3.0 API, Co-Simulation and Model Exchange (and the functions of what the
/// FMU does not provide, which refuse with a message), for `$model` (an
/// [`Fmi3Model`](crate::fmi3::Fmi3Model)) as the `#[no_mangle]` symbols of the shared
/// library, each signature checked against the official header's function type. One library
/// may export these beside [`export_fmi2!`](crate::export_fmi2)'s.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        $crate::export_fmi3!(@fns $model;
            fmi3GetVersion: fmi3GetVersionTYPE () -> *const ::std::ffi::c_char
                => { F::version() };
            fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE (c: S::fmi3Instance, on: bool, n: usize, categories: *const S::fmi3String) -> S::fmi3Status
                => { F::set_debug_logging::<$model>(c, on, n, categories) };
            fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE (name: S::fmi3String, token: S::fmi3String, _resources: S::fmi3String,
                _visible: bool, logging_on: bool, env: S::fmi3InstanceEnvironment, log: S::fmi3LogMessageCallback) -> S::fmi3Instance
                => { F::instantiate::<$model>(I::ModelExchange, name, token, logging_on, env, log, None) };
            fmi3InstantiateCoSimulation: fmi3InstantiateCoSimulationTYPE (name: S::fmi3String, token: S::fmi3String, _resources: S::fmi3String,
                _visible: bool, logging_on: bool, event_mode_used: bool, _early_return_allowed: bool, _required: *const u32, n_required: usize,
                env: S::fmi3InstanceEnvironment, log: S::fmi3LogMessageCallback, _update: S::fmi3IntermediateUpdateCallback) -> S::fmi3Instance
                => { F::instantiate::<$model>(I::CoSimulation, name, token, logging_on, env, log,
                     Some(F::CoSimulationRequest { event_mode_used, intermediate_variables: n_required })) };
            fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE (name: S::fmi3String, _token: S::fmi3String, _resources: S::fmi3String,
                _visible: bool, _logging_on: bool, env: S::fmi3InstanceEnvironment, log: S::fmi3LogMessageCallback, _clock: S::fmi3ClockUpdateCallback,
                _lock: S::fmi3LockPreemptionCallback, _unlock: S::fmi3UnlockPreemptionCallback) -> S::fmi3Instance
                => { F::instantiate_scheduled_execution(name, env, log) };
            fmi3FreeInstance: fmi3FreeInstanceTYPE (c: S::fmi3Instance) -> ()
                => { F::free_instance::<$model>(c) };
            fmi3EnterInitializationMode: fmi3EnterInitializationModeTYPE (c: S::fmi3Instance, tol_defined: bool, tol: f64, start: f64, stop_defined: bool, stop: f64) -> S::fmi3Status
                => { F::enter_initialization_mode::<$model>(c, tol_defined, tol, start, stop_defined, stop) };
            fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::ExitInitializationMode) };
            fmi3EnterEventMode: fmi3EnterEventModeTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::EnterEventMode) };
            fmi3Terminate: fmi3TerminateTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::Terminate) };
            fmi3Reset: fmi3ResetTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::Reset) };
            fmi3GetFloat64: fmi3GetFloat64TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut f64, nv: usize) -> S::fmi3Status
                => { F::get_float64::<$model>(c, vr, nvr, v, nv) };
            fmi3SetFloat64: fmi3SetFloat64TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const f64, nv: usize) -> S::fmi3Status
                => { F::set_float64::<$model>(c, vr, nvr, v, nv) };
            fmi3GetInt32: fmi3GetInt32TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut i32, nv: usize) -> S::fmi3Status
                => { F::get_integer::<$model, i32>(c, T::Int32, vr, nvr, v, nv) };
            fmi3SetInt32: fmi3SetInt32TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const i32, nv: usize) -> S::fmi3Status
                => { F::set_integer::<$model, i32>(c, T::Int32, vr, nvr, v, nv) };
            fmi3GetInt64: fmi3GetInt64TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut i64, nv: usize) -> S::fmi3Status
                => { F::get_integer::<$model, i64>(c, T::Int64, vr, nvr, v, nv) };
            fmi3SetInt64: fmi3SetInt64TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const i64, nv: usize) -> S::fmi3Status
                => { F::set_integer::<$model, i64>(c, T::Int64, vr, nvr, v, nv) };
            fmi3GetBoolean: fmi3GetBooleanTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut bool, nv: usize) -> S::fmi3Status
                => { F::get_boolean::<$model>(c, vr, nvr, v, nv) };
            fmi3SetBoolean: fmi3SetBooleanTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const bool, nv: usize) -> S::fmi3Status
                => { F::set_boolean::<$model>(c, vr, nvr, v, nv) };
            fmi3GetFloat32: fmi3GetFloat32TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut f32, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("Float32"), vr, nvr, v.is_null()) };
            fmi3SetFloat32: fmi3SetFloat32TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const f32, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("Float32"), vr, nvr, v.is_null()) };
            fmi3GetInt8: fmi3GetInt8TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut i8, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("Int8"), vr, nvr, v.is_null()) };
            fmi3SetInt8: fmi3SetInt8TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const i8, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("Int8"), vr, nvr, v.is_null()) };
            fmi3GetUInt8: fmi3GetUInt8TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut u8, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("UInt8"), vr, nvr, v.is_null()) };
            fmi3SetUInt8: fmi3SetUInt8TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const u8, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("UInt8"), vr, nvr, v.is_null()) };
            fmi3GetInt16: fmi3GetInt16TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut i16, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("Int16"), vr, nvr, v.is_null()) };
            fmi3SetInt16: fmi3SetInt16TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const i16, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("Int16"), vr, nvr, v.is_null()) };
            fmi3GetUInt16: fmi3GetUInt16TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut u16, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("UInt16"), vr, nvr, v.is_null()) };
            fmi3SetUInt16: fmi3SetUInt16TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const u16, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("UInt16"), vr, nvr, v.is_null()) };
            fmi3GetUInt32: fmi3GetUInt32TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut u32, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("UInt32"), vr, nvr, v.is_null()) };
            fmi3SetUInt32: fmi3SetUInt32TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const u32, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("UInt32"), vr, nvr, v.is_null()) };
            fmi3GetUInt64: fmi3GetUInt64TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut u64, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("UInt64"), vr, nvr, v.is_null()) };
            fmi3SetUInt64: fmi3SetUInt64TYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const u64, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("UInt64"), vr, nvr, v.is_null()) };
            fmi3GetString: fmi3GetStringTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut S::fmi3String, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("String"), vr, nvr, v.is_null()) };
            fmi3SetString: fmi3SetStringTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const S::fmi3String, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("String"), vr, nvr, v.is_null()) };
            fmi3GetBinary: fmi3GetBinaryTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, _sizes: *mut usize, v: *mut S::fmi3Binary, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Get("Binary"), vr, nvr, v.is_null()) };
            fmi3SetBinary: fmi3SetBinaryTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, _sizes: *const usize, v: *const S::fmi3Binary, _nv: usize) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Set("Binary"), vr, nvr, v.is_null()) };
            fmi3GetClock: fmi3GetClockTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut bool) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("GetClock"), vr, nvr, v.is_null()) };
            fmi3SetClock: fmi3SetClockTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const bool) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("SetClock"), vr, nvr, v.is_null()) };
            fmi3GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE (c: S::fmi3Instance, _vr: u32, _n: *mut usize) -> S::fmi3Status
                => { F::not_provided::<$model>(c, C::GetNumberOfVariableDependencies) };
            fmi3GetVariableDependencies: fmi3GetVariableDependenciesTYPE (c: S::fmi3Instance, _dependent: u32, _element: *mut usize, _independents: *mut u32,
                _elements: *mut usize, _kinds: *mut S::fmi3DependencyKind, _n: usize) -> S::fmi3Status
                => { F::not_provided::<$model>(c, C::GetVariableDependencies) };
            fmi3GetFMUState: fmi3GetFMUStateTYPE (c: S::fmi3Instance, state: *mut S::fmi3FMUState) -> S::fmi3Status
                => { F::get_fmu_state::<$model>(c, state) };
            fmi3SetFMUState: fmi3SetFMUStateTYPE (c: S::fmi3Instance, state: S::fmi3FMUState) -> S::fmi3Status
                => { F::set_fmu_state::<$model>(c, state) };
            fmi3FreeFMUState: fmi3FreeFMUStateTYPE (c: S::fmi3Instance, state: *mut S::fmi3FMUState) -> S::fmi3Status
                => { F::free_fmu_state::<$model>(c, state) };
            fmi3SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE (c: S::fmi3Instance, state: S::fmi3FMUState, size: *mut usize) -> S::fmi3Status
                => { F::serialized_size::<$model>(c, state, size) };
            fmi3SerializeFMUState: fmi3SerializeFMUStateTYPE (c: S::fmi3Instance, state: S::fmi3FMUState, bytes: *mut u8, size: usize) -> S::fmi3Status
                => { F::serialize::<$model>(c, state, bytes, size) };
            fmi3DeserializeFMUState: fmi3DeserializeFMUStateTYPE (c: S::fmi3Instance, bytes: *const u8, size: usize, state: *mut S::fmi3FMUState) -> S::fmi3Status
                => { F::deserialize::<$model>(c, bytes, size, state) };
            fmi3GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE (c: S::fmi3Instance, unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize,
                seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize) -> S::fmi3Status
                => { F::partial_derivative::<$model>(c, C::GetDirectionalDerivative, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity) };
            fmi3GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE (c: S::fmi3Instance, unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize,
                seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize) -> S::fmi3Status
                => { F::partial_derivative::<$model>(c, C::GetAdjointDerivative, unknowns, n_unknowns, knowns, n_knowns, seed, n_seed, sensitivity, n_sensitivity) };
            fmi3EnterConfigurationMode: fmi3EnterConfigurationModeTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::EnterConfigurationMode) };
            fmi3ExitConfigurationMode: fmi3ExitConfigurationModeTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::ExitConfigurationMode) };
            fmi3GetIntervalDecimal: fmi3GetIntervalDecimalTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut f64, _q: *mut S::fmi3IntervalQualifier) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("GetIntervalDecimal"), vr, nvr, v.is_null()) };
            fmi3GetIntervalFraction: fmi3GetIntervalFractionTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut u64, _r: *mut u64, _q: *mut S::fmi3IntervalQualifier) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("GetIntervalFraction"), vr, nvr, v.is_null()) };
            fmi3GetShiftDecimal: fmi3GetShiftDecimalTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut f64) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("GetShiftDecimal"), vr, nvr, v.is_null()) };
            fmi3GetShiftFraction: fmi3GetShiftFractionTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *mut u64, _r: *mut u64) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("GetShiftFraction"), vr, nvr, v.is_null()) };
            fmi3SetIntervalDecimal: fmi3SetIntervalDecimalTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const f64) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("SetIntervalDecimal"), vr, nvr, v.is_null()) };
            fmi3SetIntervalFraction: fmi3SetIntervalFractionTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const u64, _r: *const u64) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("SetIntervalFraction"), vr, nvr, v.is_null()) };
            fmi3SetShiftDecimal: fmi3SetShiftDecimalTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const f64) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("SetShiftDecimal"), vr, nvr, v.is_null()) };
            fmi3SetShiftFraction: fmi3SetShiftFractionTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, v: *const u64, _r: *const u64) -> S::fmi3Status
                => { F::no_variables::<$model>(c, C::Clock("SetShiftFraction"), vr, nvr, v.is_null()) };
            fmi3EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::EvaluateDiscreteStates) };
            fmi3UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE (c: S::fmi3Instance, again: *mut bool, terminate: *mut bool, nominals_changed: *mut bool,
                values_changed: *mut bool, next_defined: *mut bool, next: *mut f64) -> S::fmi3Status
                => { F::update_discrete_states::<$model>(c, again, terminate, nominals_changed, values_changed, next_defined, next) };
            fmi3EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::EnterContinuousTimeMode) };
            fmi3CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE (c: S::fmi3Instance, _no_set_prior: bool, enter_event_mode: *mut bool, terminate: *mut bool) -> S::fmi3Status
                => { F::completed_integrator_step::<$model>(c, enter_event_mode, terminate) };
            fmi3SetTime: fmi3SetTimeTYPE (c: S::fmi3Instance, time: f64) -> S::fmi3Status
                => { F::set_time::<$model>(c, time) };
            fmi3SetContinuousStates: fmi3SetContinuousStatesTYPE (c: S::fmi3Instance, x: *const f64, nx: usize) -> S::fmi3Status
                => { F::set_continuous_states::<$model>(c, x, nx) };
            fmi3GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE (c: S::fmi3Instance, dx: *mut f64, nx: usize) -> S::fmi3Status
                => { F::vector_out::<$model>(c, C::GetContinuousStateDerivatives, dx, nx) };
            fmi3GetEventIndicators: fmi3GetEventIndicatorsTYPE (c: S::fmi3Instance, z: *mut f64, nz: usize) -> S::fmi3Status
                => { F::vector_out::<$model>(c, C::GetEventIndicators, z, nz) };
            fmi3GetContinuousStates: fmi3GetContinuousStatesTYPE (c: S::fmi3Instance, x: *mut f64, nx: usize) -> S::fmi3Status
                => { F::vector_out::<$model>(c, C::GetContinuousStates, x, nx) };
            fmi3GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE (c: S::fmi3Instance, x: *mut f64, nx: usize) -> S::fmi3Status
                => { F::vector_out::<$model>(c, C::GetNominalsOfContinuousStates, x, nx) };
            fmi3GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE (c: S::fmi3Instance, n: *mut usize) -> S::fmi3Status
                => { F::count::<$model>(c, C::GetNumberOfEventIndicators, n) };
            fmi3GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE (c: S::fmi3Instance, n: *mut usize) -> S::fmi3Status
                => { F::count::<$model>(c, C::GetNumberOfContinuousStates, n) };
            fmi3EnterStepMode: fmi3EnterStepModeTYPE (c: S::fmi3Instance) -> S::fmi3Status
                => { F::transition::<$model>(c, C::EnterStepMode) };
            fmi3GetOutputDerivatives: fmi3GetOutputDerivativesTYPE (c: S::fmi3Instance, vr: *const u32, nvr: usize, order: *const i32, v: *mut f64, nv: usize) -> S::fmi3Status
                => { F::get_output_derivatives::<$model>(c, vr, nvr, order, v, nv) };
            fmi3DoStep: fmi3DoStepTYPE (c: S::fmi3Instance, t: f64, h: f64, _no_set_prior: bool, event_handling_needed: *mut bool, terminate: *mut bool,
                early_return: *mut bool, last_successful_time: *mut f64) -> S::fmi3Status
                => { F::do_step::<$model>(c, t, h, event_handling_needed, terminate, early_return, last_successful_time) };
            fmi3ActivateModelPartition: fmi3ActivateModelPartitionTYPE (c: S::fmi3Instance, _clock: u32, _time: f64) -> S::fmi3Status
                => { F::not_provided::<$model>(c, C::ActivateModelPartition) };
        );
    };
    (@fns $model:ty; $( $name:ident : $check:ident ( $( $arg:ident : $ty:ty ),* ) -> $ret:ty => $body:block ; )* ) => {
        /// The FMI 3.0 C API of this FMU (Co-Simulation and Model Exchange).
        pub mod fmi3_exports {
            #![allow(non_snake_case, unused_imports, clippy::missing_safety_doc, clippy::too_many_arguments)]
            use super::*;
            use $crate::fmi::state_machine::Interface as I;
            use $crate::fmi3::ffi as F;
            use $crate::fmi3::ffi::sys as S;
            use $crate::fmi3::state_machine::Call as C;
            use $crate::fmi3::variables::Type as T;
            $(
                #[doc = concat!("FMI 3.0 `", stringify!($name), "`.")]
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
