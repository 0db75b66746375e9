//! The C ABI of the Model Exchange functions (FMI 2.0 section 3.2), checked like the rest:
//! instance pointer, state, pointer arguments, and no panic across the ABI.

use super::{out, slice, slice_mut, sys, with};
use crate::fmi::instance::exchange::EventInfo;
use crate::fmi::model::FmuModel;
use crate::fmi::state_machine::Call;

/// fmi2NewDiscreteStates.
///
/// # Safety
/// As [`with`]; `info` writable.
pub unsafe fn new_discrete_states<M: FmuModel>(
    c: sys::fmi2Component,
    info: *mut sys::fmi2EventInfo,
) -> sys::fmi2Status {
    with::<M>(c, Call::NewDiscreteStates, |inst| {
        let info = out(info, "fmi2eventInfo")?;
        let mut e = EventInfo::default();
        let status = inst.new_discrete_states(&mut e)?;
        info.newDiscreteStatesNeeded = e.new_discrete_states_needed as sys::fmi2Boolean;
        info.terminateSimulation = e.terminate_simulation as sys::fmi2Boolean;
        info.nominalsOfContinuousStatesChanged = e.nominals_changed as sys::fmi2Boolean;
        info.valuesOfContinuousStatesChanged = e.values_changed as sys::fmi2Boolean;
        info.nextEventTimeDefined = e.next_event_time.is_some() as sys::fmi2Boolean;
        info.nextEventTime = e.next_event_time.unwrap_or(0.0);
        Ok(status)
    })
}

/// fmi2CompletedIntegratorStep.
///
/// # Safety
/// As [`with`]; both flags writable.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: sys::fmi2Component,
    enter_event_mode: *mut sys::fmi2Boolean,
    terminate_simulation: *mut sys::fmi2Boolean,
) -> sys::fmi2Status {
    with::<M>(c, Call::CompletedIntegratorStep, |inst| {
        let enter = out(enter_event_mode, "enterEventMode")?;
        let terminate = out(terminate_simulation, "terminateSimulation")?;
        let (status, e, t) = inst.completed_integrator_step()?;
        *enter = e as sys::fmi2Boolean;
        *terminate = t as sys::fmi2Boolean;
        Ok(status)
    })
}

/// fmi2SetTime.
///
/// # Safety
/// As [`with`].
pub unsafe fn set_time<M: FmuModel>(c: sys::fmi2Component, time: f64) -> sys::fmi2Status {
    with::<M>(c, Call::SetTime, |inst| inst.set_time(time))
}

/// fmi2SetContinuousStates.
///
/// # Safety
/// As [`with`]; `x` points to `nx` values.
pub unsafe fn set_continuous_states<M: FmuModel>(c: sys::fmi2Component, x: *const f64, nx: usize) -> sys::fmi2Status {
    with::<M>(c, Call::SetContinuousStates, |inst| inst.set_continuous_states(slice(x, nx, "x")?))
}

/// fmi2GetContinuousStates, fmi2GetDerivatives, fmi2GetEventIndicators and
/// fmi2GetNominalsOfContinuousStates: a vector of `n` values out.
///
/// # Safety
/// As [`with`]; `values` points to `n` writable values.
pub unsafe fn vector_out<M: FmuModel>(
    c: sys::fmi2Component,
    call: Call,
    values: *mut f64,
    n: usize,
) -> sys::fmi2Status {
    with::<M>(c, call, |inst| {
        let what = match call {
            Call::GetDerivatives => "derivatives",
            Call::GetEventIndicators => "eventIndicators",
            Call::GetNominalsOfContinuousStates => "x_nominal",
            _ => "x",
        };
        let values = slice_mut(values, n, what)?;
        match call {
            Call::GetContinuousStates => inst.get_continuous_states(values),
            Call::GetDerivatives => inst.get_derivatives(values),
            Call::GetEventIndicators => inst.get_event_indicators(values),
            Call::GetNominalsOfContinuousStates => inst.get_nominals(values),
            _ => Err("not a vector function".into()),
        }
    })
}
