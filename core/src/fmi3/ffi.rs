//! The C ABI: every function of the FMI 3.0 header, generic over the model.
//!
//! [`export_fmi3!`](crate::export_fmi3) instantiates them once as the `#[no_mangle] extern
//! "C"` symbols of the shared library and checks each signature at compile time against
//! the official header (through `fmi-sys`). Each entry point checks its instance pointer,
//! then (in [`Instance::run`]) the state, then its pointer arguments, and catches any
//! panic so that none crosses the ABI. Functions of what this FMU does not provide (clocks,
//! scheduled execution, configuration mode, per-element dependencies, variables of types
//! it has none of) return fmi3Error with a message through the log callback.

use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub use fmi_sys::fmi3 as sys;

use super::instance::{Instance, Snapshot, StepEnd, ERROR, INSTANCE_TAG, OK, WARNING};
use super::state_machine::Call;
use super::Fmi3Model;
use crate::fmi::ffi::{out, slice, slice_mut};
use crate::fmi::handle;
use crate::fmi::logger::Logger;
use crate::fmi::state_machine::Interface;

mod exchange;
mod values;
pub use exchange::*;
pub use values::*;

unsafe fn string<'a>(s: sys::fmi3String) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        CStr::from_ptr(s).to_str().ok()
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

/// Runs `f` on the instance behind `c` through [`Instance::run`]. A NULL or foreign
/// pointer gives fmi3Error; a panic gives fmi3Error and leaves the instance in state Error.
///
/// # Safety
/// `c` is NULL or was returned by an instantiate function for the same model and not freed.
pub unsafe fn with<M: Fmi3Model>(
    c: sys::fmi3Instance,
    call: Call,
    f: impl FnOnce(&mut Instance<M>) -> Result<sys::fmi3Status, String>,
) -> sys::fmi3Status {
    let p = c as *mut Instance<M>;
    if p.is_null() || (*p).tag != INSTANCE_TAG {
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| (*p).run(call, f))) {
        Ok(status) => status,
        Err(payload) => {
            let message = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| (*p).poison(call, &message)));
            ERROR
        }
    }
}

/// fmi3GetVersion.
pub fn version() -> *const c_char {
    c"3.0".as_ptr()
}

/// What an importer asks of a co-simulation instance beyond Model Exchange's arguments.
pub struct CoSimulationRequest {
    /// `eventModeUsed`: refused, as `hasEventMode` is false.
    pub event_mode_used: bool,
    /// `nRequiredIntermediateVariables`: refused above 0 (no intermediate update).
    pub intermediate_variables: usize,
}

/// fmi3InstantiateModelExchange and fmi3InstantiateCoSimulation: NULL, after logging why
/// where a logger exists, for a NULL or empty name, a wrong instantiation token, or a
/// co-simulation request this FMU cannot serve (event mode, intermediate variables).
///
/// # Safety
/// Pointer arguments are NULL or valid as the standard requires.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate<M: Fmi3Model>(
    interface: Interface,
    instance_name: sys::fmi3String,
    token: sys::fmi3String,
    logging_on: bool,
    environment: sys::fmi3InstanceEnvironment,
    log_message: sys::fmi3LogMessageCallback,
    request: Option<CoSimulationRequest>,
) -> sys::fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let name = string(instance_name).unwrap_or("");
        let logger = Logger::fmi3(log_message, environment, name, logging_on);
        let function = match interface {
            Interface::ModelExchange => "fmi3InstantiateModelExchange",
            Interface::CoSimulation => "fmi3InstantiateCoSimulation",
        };
        let refuse = |why: String| {
            logger.log(ERROR, &format!("{function}: {why}"));
            std::ptr::null_mut()
        };
        if instance_name.is_null() || name.is_empty() {
            return refuse("instanceName is NULL, empty or not UTF-8".into());
        }
        match string(token) {
            Some(t) if t == M::GUID => {}
            Some(t) => return refuse(format!("instantiationToken \"{t}\" does not match this FMU's {}", M::GUID)),
            None => return refuse(format!("the instantiationToken is NULL or not UTF-8; this FMU's is {}", M::GUID)),
        }
        if let Some(r) = request {
            if r.event_mode_used {
                return refuse("eventModeUsed = true, and this FMU has no event mode (hasEventMode = false)".into());
            }
            if r.intermediate_variables > 0 {
                return refuse(format!(
                    "{} required intermediate variables, and this FMU provides no intermediate update",
                    r.intermediate_variables
                ));
            }
        }
        Box::into_raw(Box::new(Instance::<M>::new(logger, interface))) as sys::fmi3Instance
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// fmi3InstantiateScheduledExecution: not provided (no `<ScheduledExecution>` element);
/// NULL after logging why.
///
/// # Safety
/// Pointer arguments are NULL or valid as the standard requires.
pub unsafe fn instantiate_scheduled_execution(
    instance_name: sys::fmi3String,
    environment: sys::fmi3InstanceEnvironment,
    log_message: sys::fmi3LogMessageCallback,
) -> sys::fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let logger = Logger::fmi3(log_message, environment, string(instance_name).unwrap_or(""), false);
        logger.log(
            ERROR,
            "fmi3InstantiateScheduledExecution: this FMU provides Co-Simulation and Model Exchange, not Scheduled Execution",
        );
    }));
    std::ptr::null_mut()
}

/// fmi3FreeInstance.
///
/// # Safety
/// `c` is NULL or a live instance of `M`; it is not used afterwards.
pub unsafe fn free_instance<M: Fmi3Model>(c: sys::fmi3Instance) {
    let p = c as *mut Instance<M>;
    if p.is_null() || (*p).tag != INSTANCE_TAG {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        handle::free_owned::<Snapshot<M>>(p as usize);
        (*p).tag = 0;
        drop(Box::from_raw(p));
    }));
}

/// fmi3SetDebugLogging.
///
/// # Safety
/// As [`with`]; `categories` points to `n` C strings.
pub unsafe fn set_debug_logging<M: Fmi3Model>(
    c: sys::fmi3Instance,
    on: bool,
    n: usize,
    categories: *const sys::fmi3String,
) -> sys::fmi3Status {
    with::<M>(c, Call::SetDebugLogging, |inst| {
        let mut names = Vec::with_capacity(n);
        for &p in slice(categories, n, "categories")? {
            names.push(string(p).ok_or("a category is NULL or not UTF-8")?);
        }
        inst.set_debug_logging(on, &names)
    })
}

/// fmi3EnterInitializationMode.
///
/// # Safety
/// As [`with`].
pub unsafe fn enter_initialization_mode<M: Fmi3Model>(
    c: sys::fmi3Instance,
    tolerance_defined: bool,
    tolerance: f64,
    start: f64,
    stop_defined: bool,
    stop: f64,
) -> sys::fmi3Status {
    with::<M>(c, Call::EnterInitializationMode, |inst| {
        inst.enter_initialization_mode(tolerance_defined.then_some(tolerance), start, stop_defined.then_some(stop))
    })
}

/// The functions without arguments: fmi3ExitInitializationMode, fmi3EnterEventMode,
/// fmi3Terminate, fmi3Reset, fmi3EnterContinuousTimeMode, and those of modes this FMU
/// does not have (fmi3EnterStepMode, fmi3EnterConfigurationMode,
/// fmi3ExitConfigurationMode, fmi3EvaluateDiscreteStates).
///
/// # Safety
/// As [`with`].
pub unsafe fn transition<M: Fmi3Model>(c: sys::fmi3Instance, call: Call) -> sys::fmi3Status {
    with::<M>(c, call, |inst| match call {
        Call::ExitInitializationMode => inst.exit_initialization_mode(),
        Call::EnterEventMode => inst.enter_event_mode(),
        Call::Terminate => inst.terminate(),
        Call::Reset => inst.reset(),
        Call::EnterContinuousTimeMode => inst.enter_continuous_time_mode(),
        Call::EnterConfigurationMode | Call::ExitConfigurationMode => {
            inst.not_provided("the FMU has no structural parameters, so no configuration mode")
        }
        Call::EvaluateDiscreteStates => {
            inst.not_provided("the model has no discrete states (providesEvaluateDiscreteStates = false)")
        }
        _ => inst.not_provided("the FMU has no event mode in co-simulation (hasEventMode = false)"),
    })
}

/// fmi3DoStep: never an event, never an early return; `terminateSimulation` after a
/// failed step.
///
/// # Safety
/// As [`with`]; the four flags and the time writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Fmi3Model>(
    c: sys::fmi3Instance,
    t: f64,
    h: f64,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> sys::fmi3Status {
    with::<M>(c, Call::DoStep, |inst| {
        let event = out(event_handling_needed, "eventHandlingNeeded")?;
        let terminate = out(terminate_simulation, "terminateSimulation")?;
        let early = out(early_return, "earlyReturn")?;
        let last = out(last_successful_time, "lastSuccessfulTime")?;
        let mut end = StepEnd { terminate: false, last_successful_time: t };
        let result = inst.do_step(t, h, &mut end);
        (*event, *terminate, *early, *last) = (false, end.terminate, false, end.last_successful_time);
        result
    })
}

/// fmi3GetOutputDerivatives.
///
/// # Safety
/// As [`with`]; `vr` and `order` point to `nvr` values, `value` to `n_values` writable ones.
pub unsafe fn get_output_derivatives<M: Fmi3Model>(
    c: sys::fmi3Instance,
    vr: *const u32,
    nvr: usize,
    order: *const i32,
    value: *mut f64,
    n_values: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::GetOutputDerivatives, |inst| {
        let (vrs, orders) = (slice(vr, nvr, "valueReferences")?, slice(order, nvr, "orders")?);
        inst.get_output_derivatives(vrs, orders, slice_mut(value, n_values, "values")?)
    })
}

/// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative.
///
/// # Safety
/// As [`with`]; the arrays have the lengths given.
#[allow(clippy::too_many_arguments)]
pub unsafe fn partial_derivative<M: Fmi3Model>(
    c: sys::fmi3Instance,
    call: Call,
    unknowns: *const u32,
    n_unknowns: usize,
    knowns: *const u32,
    n_knowns: usize,
    seed: *const f64,
    n_seed: usize,
    sensitivity: *mut f64,
    n_sensitivity: usize,
) -> sys::fmi3Status {
    with::<M>(c, call, |inst| {
        let unknowns = slice(unknowns, n_unknowns, "unknowns")?;
        let knowns = slice(knowns, n_knowns, "knowns")?;
        let seed = slice(seed, n_seed, "seed")?;
        let sensitivity = slice_mut(sensitivity, n_sensitivity, "sensitivity")?;
        if call == Call::GetAdjointDerivative {
            inst.adjoint_derivative(unknowns, knowns, seed, sensitivity)
        } else {
            inst.directional_derivative(unknowns, knowns, seed, sensitivity)
        }
    })
}

/// fmi3GetNumberOfVariableDependencies, fmi3GetVariableDependencies, and
/// fmi3ActivateModelPartition: not provided.
///
/// # Safety
/// As [`with`].
pub unsafe fn not_provided<M: Fmi3Model>(c: sys::fmi3Instance, call: Call) -> sys::fmi3Status {
    with::<M>(c, call, |inst| {
        match call {
        Call::ActivateModelPartition => inst.not_provided("the FMU has no model partitions (no Scheduled Execution)"),
        _ => inst.not_provided(
            "per-element dependencies are not provided (providesPerElementDependencies = false); the model description's ModelStructure lists the dependencies",
        ),
    }
    })
}

unsafe fn snapshot_ref<'a, M>(state: sys::fmi3FMUState) -> Result<&'a mut Snapshot<M>, String> {
    handle::state::<Snapshot<M>>(state)
}

/// fmi3OK, or fmi3Warning with the warning logged where [`handle`] recognised the
/// importer's mistake (a state passed where its address belongs) and did what was asked.
fn recognised<M: Fmi3Model>(inst: &Instance<M>, call: Call, warning: Option<String>) -> sys::fmi3Status {
    match warning {
        None => OK,
        Some(w) => {
            inst.logger.log(WARNING, &format!("{}: {w}", call.name()));
            WARNING
        }
    }
}

unsafe fn store<M: Fmi3Model>(
    inst: &Instance<M>,
    call: Call,
    slot: *mut sys::fmi3FMUState,
    snapshot: Snapshot<M>,
) -> Result<sys::fmi3Status, String> {
    let owner = inst as *const Instance<M> as usize;
    Ok(recognised(inst, call, handle::store(slot, snapshot, owner)?))
}

/// fmi3GetFMUState.
///
/// # Safety
/// As [`with`]; `state` is a live state or the address the standard asks for (see
/// [`handle`]: it is looked up before it is read).
pub unsafe fn get_fmu_state<M: Fmi3Model>(c: sys::fmi3Instance, state: *mut sys::fmi3FMUState) -> sys::fmi3Status {
    with::<M>(c, Call::GetFMUState, |inst| store(inst, Call::GetFMUState, state, inst.snapshot()))
}

/// fmi3SetFMUState.
///
/// # Safety
/// As [`with`]; `state` may be anything: it is looked up in [`handle`]'s registry first.
pub unsafe fn set_fmu_state<M: Fmi3Model>(c: sys::fmi3Instance, state: sys::fmi3FMUState) -> sys::fmi3Status {
    with::<M>(c, Call::SetFMUState, |inst| inst.restore(snapshot_ref::<M>(state)?))
}

/// fmi3FreeFMUState.
///
/// # Safety
/// As [`with`]; `state` is a live state or the address the standard asks for (see
/// [`handle`]: it is looked up before it is read); the state is not used afterwards.
pub unsafe fn free_fmu_state<M: Fmi3Model>(c: sys::fmi3Instance, state: *mut sys::fmi3FMUState) -> sys::fmi3Status {
    with::<M>(c, Call::FreeFMUState, |inst| {
        Ok(recognised(inst, Call::FreeFMUState, handle::free::<Snapshot<M>>(state)?))
    })
}

/// fmi3SerializedFMUStateSize.
///
/// # Safety
/// As [`set_fmu_state`]; `size` writable.
pub unsafe fn serialized_size<M: Fmi3Model>(
    c: sys::fmi3Instance,
    state: sys::fmi3FMUState,
    size: *mut usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::SerializedFMUStateSize, |_| {
        *out(size, "size")? = snapshot_ref::<M>(state)?.serialize().len();
        Ok(OK)
    })
}

/// fmi3SerializeFMUState.
///
/// # Safety
/// As [`set_fmu_state`]; `bytes` points to `size` writable bytes.
pub unsafe fn serialize<M: Fmi3Model>(
    c: sys::fmi3Instance,
    state: sys::fmi3FMUState,
    bytes: *mut u8,
    size: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::SerializeFMUState, |_| {
        let data = snapshot_ref::<M>(state)?.serialize();
        if size < data.len() {
            return Err(format!("buffer of {size} bytes, the state needs {} (fmi3SerializedFMUStateSize)", data.len()));
        }
        slice_mut(bytes, data.len(), "serializedState")?.copy_from_slice(&data);
        Ok(OK)
    })
}

/// fmi3DeserializeFMUState.
///
/// # Safety
/// As [`with`]; `bytes` points to `size` bytes; `state` as in [`get_fmu_state`].
pub unsafe fn deserialize<M: Fmi3Model>(
    c: sys::fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut sys::fmi3FMUState,
) -> sys::fmi3Status {
    with::<M>(c, Call::DeserializeFMUState, |inst| {
        let data = slice(bytes, size, "serializedState")?;
        store(inst, Call::DeserializeFMUState, state, Snapshot::<M>::deserialize(data)?)
    })
}
