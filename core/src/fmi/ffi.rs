//! The C ABI: every function of the FMI 2.0 common and co-simulation API.
//!
//! The functions here are generic over the model; [`export_fmi2!`](crate::export_fmi2)
//! instantiates them once as the `#[no_mangle] extern "C"` symbols of the shared library
//! and checks each signature at compile time against the official header (through
//! `fmi-sys`). Each entry point checks its instance pointer, then (in
//! [`Instance::run`]) the state, then its pointer arguments, and catches any panic so
//! that none crosses the ABI.

use std::any::Any;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub use fmi_sys::fmi2 as sys;

use super::handle;
use super::instance::{Instance, Snapshot, INSTANCE_TAG};
use super::logger::Logger;
use super::model::FmuModel;
use super::state_machine::{Call, Interface};

mod exchange;
pub use exchange::*;

const OK: sys::fmi2Status = sys::fmi2Status_fmi2OK;
const WARNING: sys::fmi2Status = sys::fmi2Status_fmi2Warning;
const ERROR: sys::fmi2Status = sys::fmi2Status_fmi2Error;

/// `ptr[..n]`; `ptr` may be NULL when `n` is 0.
///
/// # Safety
/// Unless NULL, `ptr` points to `n` valid values.
pub unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if ptr.is_null() {
        Err(format!("{what} is NULL"))
    } else {
        Ok(std::slice::from_raw_parts(ptr, n))
    }
}

/// `ptr[..n]`, writable; `ptr` may be NULL when `n` is 0.
///
/// # Safety
/// Unless NULL, `ptr` points to `n` writable values.
pub unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if ptr.is_null() {
        Err(format!("{what} is NULL"))
    } else {
        Ok(std::slice::from_raw_parts_mut(ptr, n))
    }
}

/// `*ptr`, writable.
///
/// # Safety
/// Unless NULL, `ptr` points to a writable value.
pub unsafe fn out<'a, T>(ptr: *mut T, what: &str) -> Result<&'a mut T, String> {
    ptr.as_mut().ok_or_else(|| format!("{what} is NULL"))
}

unsafe fn string<'a>(s: sys::fmi2String) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        CStr::from_ptr(s).to_str().ok()
    }
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

/// Runs `f` on the instance behind `c` through [`Instance::run`]. A NULL or foreign
/// pointer gives fmi2Error; a panic gives fmi2Error and leaves the instance in state Error.
///
/// # Safety
/// `c` is NULL or was returned by [`instantiate`] for the same model and not freed.
pub unsafe fn with<M: FmuModel>(
    c: sys::fmi2Component,
    call: Call,
    f: impl FnOnce(&mut Instance<M>) -> Result<sys::fmi2Status, String>,
) -> sys::fmi2Status {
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

/// fmi2GetTypesPlatform.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate, for co-simulation or Model Exchange: NULL, after logging why where a
/// logger exists, for a NULL or empty name, a wrong GUID, an unknown fmuType, or no
/// callbacks or logger. allocateMemory and
/// freeMemory may be NULL: they are never used.
///
/// # Safety
/// Pointer arguments are NULL or valid as the standard requires.
pub unsafe fn instantiate<M: FmuModel>(
    instance_name: sys::fmi2String,
    fmu_type: sys::fmi2Type,
    guid: sys::fmi2String,
    _resource_location: sys::fmi2String,
    functions: *const sys::fmi2CallbackFunctions,
    _visible: sys::fmi2Boolean,
    logging_on: sys::fmi2Boolean,
) -> sys::fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let Some(functions) = functions.as_ref() else { return std::ptr::null_mut() };
        let name = string(instance_name).unwrap_or("");
        let logger = Logger::new(functions.logger, functions.componentEnvironment, name, logging_on != 0);
        let refuse = |why: String| {
            logger.log(ERROR, &format!("fmi2Instantiate: {why}"));
            std::ptr::null_mut()
        };
        if functions.logger.is_none() {
            return std::ptr::null_mut();
        }
        if instance_name.is_null() || name.is_empty() {
            return refuse("instanceName is NULL, empty or not UTF-8".into());
        }
        let interface = match fmu_type {
            sys::fmi2Type_fmi2ModelExchange => Interface::ModelExchange,
            sys::fmi2Type_fmi2CoSimulation => Interface::CoSimulation,
            _ => {
                return refuse(format!("fmuType {fmu_type} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"))
            }
        };
        match string(guid) {
            Some(g) if g == M::GUID => {}
            Some(g) => return refuse(format!("GUID \"{g}\" does not match this FMU's GUID {}", M::GUID)),
            None => return refuse(format!("the GUID is NULL or not UTF-8; this FMU's GUID is {}", M::GUID)),
        }
        // allocateMemory and freeMemory are never called (canNotUseMemoryManagementFunctions
        // = "true"), so NULL is accepted, as FMI 2.0 (2.1.5) allows for such an FMU.
        let instance = Box::new(Instance::<M>::new(logger.clone(), interface));
        Box::into_raw(instance) as sys::fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance.
///
/// # Safety
/// `c` is NULL or a live instance of `M`; it is not used afterwards.
pub unsafe fn free_instance<M: FmuModel>(c: sys::fmi2Component) {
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

/// fmi2SetDebugLogging.
///
/// # Safety
/// As [`with`]; `categories` points to `n` C strings.
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: sys::fmi2Component,
    on: sys::fmi2Boolean,
    n: usize,
    categories: *const sys::fmi2String,
) -> sys::fmi2Status {
    with::<M>(c, Call::SetDebugLogging, |inst| {
        let mut names = Vec::with_capacity(n);
        for &p in slice(categories, n, "categories")? {
            names.push(string(p).ok_or("a category is NULL or not UTF-8")?);
        }
        inst.set_debug_logging(on != 0, &names)
    })
}

/// fmi2SetupExperiment.
///
/// # Safety
/// As [`with`].
pub unsafe fn setup_experiment<M: FmuModel>(
    c: sys::fmi2Component,
    tolerance_defined: sys::fmi2Boolean,
    tolerance: f64,
    start: f64,
    stop_defined: sys::fmi2Boolean,
    stop: f64,
) -> sys::fmi2Status {
    with::<M>(c, Call::SetupExperiment, |inst| {
        inst.setup_experiment((tolerance_defined != 0).then_some(tolerance), start, (stop_defined != 0).then_some(stop))
    })
}

/// fmi2EnterInitializationMode, fmi2ExitInitializationMode, fmi2Terminate, fmi2Reset,
/// fmi2CancelStep, fmi2EnterEventMode, fmi2EnterContinuousTimeMode.
///
/// # Safety
/// As [`with`].
pub unsafe fn transition<M: FmuModel>(c: sys::fmi2Component, call: Call) -> sys::fmi2Status {
    with::<M>(c, call, |inst| match call {
        Call::EnterInitializationMode => inst.enter_initialization_mode(),
        Call::ExitInitializationMode => inst.exit_initialization_mode(),
        Call::Terminate => inst.terminate(),
        Call::Reset => inst.reset(),
        Call::EnterEventMode => inst.enter_event_mode(),
        Call::EnterContinuousTimeMode => inst.enter_continuous_time_mode(),
        // Legal only in StepInProgress, which a synchronous fmi2DoStep never enters: the
        // state check has refused the call already.
        _ => Err("no step is in progress".into()),
    })
}

/// fmi2GetReal.
///
/// # Safety
/// As [`with`]; `vr` and `value` point to `nvr` values.
pub unsafe fn get_real<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *mut f64,
) -> sys::fmi2Status {
    with::<M>(c, Call::GetReal, |inst| inst.get_real(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?))
}

/// fmi2SetReal.
///
/// # Safety
/// As [`get_real`].
pub unsafe fn set_real<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
) -> sys::fmi2Status {
    with::<M>(c, Call::SetReal, |inst| inst.set_real(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?))
}

/// fmi2GetInteger.
///
/// # Safety
/// As [`get_real`].
pub unsafe fn get_integer<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *mut i32,
) -> sys::fmi2Status {
    with::<M>(c, Call::GetInteger, |inst| inst.get_integer(slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?))
}

/// fmi2SetInteger.
///
/// # Safety
/// As [`get_real`].
pub unsafe fn set_integer<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *const i32,
) -> sys::fmi2Status {
    with::<M>(c, Call::SetInteger, |inst| inst.set_integer(slice(vr, nvr, "vr")?, slice(value, nvr, "value")?))
}

/// fmi2GetBoolean.
///
/// # Safety
/// As [`get_real`].
pub unsafe fn get_boolean<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *mut sys::fmi2Boolean,
) -> sys::fmi2Status {
    with::<M>(c, Call::GetBoolean, |inst| {
        let (vrs, out) = (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?);
        let mut values = vec![false; nvr];
        let status = inst.get_boolean(vrs, &mut values)?;
        for (o, v) in out.iter_mut().zip(values) {
            *o = v as sys::fmi2Boolean;
        }
        Ok(status)
    })
}

/// fmi2SetBoolean.
///
/// # Safety
/// As [`get_real`].
pub unsafe fn set_boolean<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    value: *const sys::fmi2Boolean,
) -> sys::fmi2Status {
    with::<M>(c, Call::SetBoolean, |inst| {
        let values: Vec<bool> = slice(value, nvr, "value")?.iter().map(|&b| b != 0).collect();
        inst.set_boolean(slice(vr, nvr, "vr")?, &values)
    })
}

/// fmi2GetString and fmi2SetString (the model has no String variables).
///
/// # Safety
/// As [`with`]; `vr` points to `nvr` values.
pub unsafe fn strings<M: FmuModel>(
    c: sys::fmi2Component,
    call: Call,
    vr: *const u32,
    nvr: usize,
    value_is_null: bool,
) -> sys::fmi2Status {
    with::<M>(c, call, |inst| {
        let vrs = slice(vr, nvr, "vr")?;
        if nvr > 0 && value_is_null {
            return Err("value is NULL".into());
        }
        inst.no_strings(vrs)
    })
}

/// fmi2DoStep.
///
/// # Safety
/// As [`with`].
pub unsafe fn do_step<M: FmuModel>(c: sys::fmi2Component, t: f64, h: f64) -> sys::fmi2Status {
    with::<M>(c, Call::DoStep, |inst| inst.do_step(t, h))
}

/// fmi2SetRealInputDerivatives.
///
/// # Safety
/// As [`with`]; `vr`, `order` and `value` point to `nvr` values.
pub unsafe fn set_real_input_derivatives<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    order: *const i32,
    value: *const f64,
) -> sys::fmi2Status {
    with::<M>(c, Call::SetRealInputDerivatives, |inst| {
        inst.set_input_derivatives(slice(vr, nvr, "vr")?, slice(order, nvr, "order")?, slice(value, nvr, "value")?)
    })
}

/// fmi2GetRealOutputDerivatives.
///
/// # Safety
/// As [`set_real_input_derivatives`], `value` writable.
pub unsafe fn get_real_output_derivatives<M: FmuModel>(
    c: sys::fmi2Component,
    vr: *const u32,
    nvr: usize,
    order: *const i32,
    value: *mut f64,
) -> sys::fmi2Status {
    with::<M>(c, Call::GetRealOutputDerivatives, |inst| {
        inst.get_output_derivatives(slice(vr, nvr, "vr")?, slice(order, nvr, "order")?, slice_mut(value, nvr, "value")?)
    })
}

/// fmi2GetDirectionalDerivative.
///
/// # Safety
/// As [`with`]; the arrays have the lengths given.
pub unsafe fn get_directional_derivative<M: FmuModel>(
    c: sys::fmi2Component,
    unknown: *const u32,
    n_unknown: usize,
    known: *const u32,
    n_known: usize,
    dv_known: *const f64,
    dv_unknown: *mut f64,
) -> sys::fmi2Status {
    with::<M>(c, Call::GetDirectionalDerivative, |inst| {
        inst.directional_derivative(
            slice(unknown, n_unknown, "vUnknown_ref")?,
            slice(known, n_known, "vKnown_ref")?,
            slice(dv_known, n_known, "dvKnown")?,
            slice_mut(dv_unknown, n_unknown, "dvUnknown")?,
        )
    })
}

/// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus: nothing to report (steps
/// are synchronous).
///
/// # Safety
/// As [`with`].
pub unsafe fn status_unavailable<M: FmuModel>(
    c: sys::fmi2Component,
    call: Call,
    kind: sys::fmi2StatusKind,
    value_is_null: bool,
) -> sys::fmi2Status {
    with::<M>(c, call, |inst| {
        if value_is_null {
            return Err("value is NULL".into());
        }
        inst.status_unavailable(call.name(), kind)
    })
}

/// fmi2GetRealStatus.
///
/// # Safety
/// As [`with`]; `value` writable.
pub unsafe fn get_real_status<M: FmuModel>(
    c: sys::fmi2Component,
    kind: sys::fmi2StatusKind,
    value: *mut f64,
) -> sys::fmi2Status {
    with::<M>(c, Call::GetRealStatus, |inst| inst.real_status(kind, out(value, "value")?))
}

/// fmi2GetBooleanStatus.
///
/// # Safety
/// As [`with`]; `value` writable.
pub unsafe fn get_boolean_status<M: FmuModel>(
    c: sys::fmi2Component,
    kind: sys::fmi2StatusKind,
    value: *mut sys::fmi2Boolean,
) -> sys::fmi2Status {
    with::<M>(c, Call::GetBooleanStatus, |inst| {
        let value = out(value, "value")?;
        let mut b = false;
        let status = inst.boolean_status(kind, &mut b)?;
        *value = b as sys::fmi2Boolean;
        Ok(status)
    })
}

unsafe fn snapshot_ref<'a, M>(state: sys::fmi2FMUstate) -> Result<&'a mut Snapshot<M>, String> {
    handle::state::<Snapshot<M>>(state)
}

/// fmi2OK, or fmi2Warning with the warning logged where [`handle`] recognised the
/// importer's mistake (a state passed where its address belongs) and did what was asked.
fn recognised<M: FmuModel>(inst: &Instance<M>, call: Call, warning: Option<String>) -> sys::fmi2Status {
    match warning {
        None => OK,
        Some(w) => {
            inst.logger.log(WARNING, &format!("{}: {w}", call.name()));
            WARNING
        }
    }
}

unsafe fn store<M: FmuModel>(
    inst: &Instance<M>,
    call: Call,
    slot: *mut sys::fmi2FMUstate,
    snapshot: Snapshot<M>,
) -> Result<sys::fmi2Status, String> {
    let owner = inst as *const Instance<M> as usize;
    Ok(recognised(inst, call, handle::store(slot, snapshot, owner)?))
}

/// fmi2GetFMUstate.
///
/// # Safety
/// As [`with`]; `state` is a live state or the address the standard asks for (see
/// [`handle`]: it is looked up before it is read).
pub unsafe fn get_fmu_state<M: FmuModel>(c: sys::fmi2Component, state: *mut sys::fmi2FMUstate) -> sys::fmi2Status {
    with::<M>(c, Call::GetFMUstate, |inst| store(inst, Call::GetFMUstate, state, inst.snapshot()))
}

/// fmi2SetFMUstate.
///
/// # Safety
/// As [`with`]; `state` may be anything: it is looked up in [`handle`]'s registry first.
pub unsafe fn set_fmu_state<M: FmuModel>(c: sys::fmi2Component, state: sys::fmi2FMUstate) -> sys::fmi2Status {
    with::<M>(c, Call::SetFMUstate, |inst| inst.restore(snapshot_ref::<M>(state)?))
}

/// fmi2FreeFMUstate.
///
/// # Safety
/// As [`with`]; `state` is a live state or the address the standard asks for (see
/// [`handle`]: it is looked up before it is read); the state is not used afterwards.
pub unsafe fn free_fmu_state<M: FmuModel>(c: sys::fmi2Component, state: *mut sys::fmi2FMUstate) -> sys::fmi2Status {
    with::<M>(c, Call::FreeFMUstate, |inst| {
        Ok(recognised(inst, Call::FreeFMUstate, handle::free::<Snapshot<M>>(state)?))
    })
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// As [`set_fmu_state`]; `size` writable.
pub unsafe fn serialized_size<M: FmuModel>(
    c: sys::fmi2Component,
    state: sys::fmi2FMUstate,
    size: *mut usize,
) -> sys::fmi2Status {
    with::<M>(c, Call::SerializedFMUstateSize, |_| {
        let bytes = snapshot_ref::<M>(state)?.serialize();
        *out(size, "size")? = bytes.len();
        Ok(OK)
    })
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// As [`set_fmu_state`]; `bytes` points to `size` writable bytes.
pub unsafe fn serialize<M: FmuModel>(
    c: sys::fmi2Component,
    state: sys::fmi2FMUstate,
    bytes: *mut sys::fmi2Byte,
    size: usize,
) -> sys::fmi2Status {
    with::<M>(c, Call::SerializeFMUstate, |_| {
        let data = snapshot_ref::<M>(state)?.serialize();
        if size < data.len() {
            return Err(format!("buffer of {size} bytes, the state needs {} (fmi2SerializedFMUstateSize)", data.len()));
        }
        slice_mut(bytes as *mut u8, data.len(), "serializedState")?.copy_from_slice(&data);
        Ok(OK)
    })
}

/// fmi2DeSerializeFMUstate.
///
/// # Safety
/// As [`with`]; `bytes` points to `size` bytes; `state` as in [`get_fmu_state`].
pub unsafe fn deserialize<M: FmuModel>(
    c: sys::fmi2Component,
    bytes: *const sys::fmi2Byte,
    size: usize,
    state: *mut sys::fmi2FMUstate,
) -> sys::fmi2Status {
    with::<M>(c, Call::DeSerializeFMUstate, |inst| {
        let data = slice(bytes as *const u8, size, "serializedState")?;
        store(inst, Call::DeSerializeFMUstate, state, Snapshot::<M>::deserialize(data)?)
    })
}
