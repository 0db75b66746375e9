//! The C ABI of the Model Exchange functions (FMI 3.0 section 3.2), checked like the rest:
//! instance pointer, state, pointer arguments, and no panic across the ABI.

use super::{out, slice, slice_mut, sys, with, OK};
use crate::fmi3::instance::exchange::DiscreteUpdate;
use crate::fmi3::state_machine::Call;
use crate::fmi3::Fmi3Model;

/// fmi3UpdateDiscreteStates.
///
/// # Safety
/// As [`with`]; every flag and the time writable.
pub unsafe fn update_discrete_states<M: Fmi3Model>(
    c: sys::fmi3Instance,
    again: *mut bool,
    terminate: *mut bool,
    nominals_changed: *mut bool,
    values_changed: *mut bool,
    next_event_time_defined: *mut bool,
    next_event_time: *mut f64,
) -> sys::fmi3Status {
    with::<M>(c, Call::UpdateDiscreteStates, |inst| {
        let again = out(again, "discreteStatesNeedUpdate")?;
        let terminate = out(terminate, "terminateSimulation")?;
        let nominals_changed = out(nominals_changed, "nominalsOfContinuousStatesChanged")?;
        let values_changed = out(values_changed, "valuesOfContinuousStatesChanged")?;
        let defined = out(next_event_time_defined, "nextEventTimeDefined")?;
        let next = out(next_event_time, "nextEventTime")?;
        let mut u = DiscreteUpdate::default();
        let status = inst.update_discrete_states(&mut u)?;
        (*again, *terminate, *nominals_changed, *values_changed) =
            (u.again, u.terminate, u.nominals_changed, u.values_changed);
        (*defined, *next) = (u.next_event_time.is_some(), u.next_event_time.unwrap_or(0.0));
        Ok(status)
    })
}

/// fmi3CompletedIntegratorStep.
///
/// # Safety
/// As [`with`]; both flags writable.
pub unsafe fn completed_integrator_step<M: Fmi3Model>(
    c: sys::fmi3Instance,
    enter_event_mode: *mut bool,
    terminate_simulation: *mut bool,
) -> sys::fmi3Status {
    with::<M>(c, Call::CompletedIntegratorStep, |inst| {
        let enter = out(enter_event_mode, "enterEventMode")?;
        let terminate = out(terminate_simulation, "terminateSimulation")?;
        (*enter, *terminate) = inst.completed_integrator_step()?;
        Ok(OK)
    })
}

/// fmi3SetTime.
///
/// # Safety
/// As [`with`].
pub unsafe fn set_time<M: Fmi3Model>(c: sys::fmi3Instance, time: f64) -> sys::fmi3Status {
    with::<M>(c, Call::SetTime, |inst| inst.set_time(time))
}

/// fmi3SetContinuousStates.
///
/// # Safety
/// As [`with`]; `x` points to `nx` values.
pub unsafe fn set_continuous_states<M: Fmi3Model>(c: sys::fmi3Instance, x: *const f64, nx: usize) -> sys::fmi3Status {
    with::<M>(c, Call::SetContinuousStates, |inst| inst.set_continuous_states(slice(x, nx, "continuousStates")?))
}

/// fmi3GetContinuousStates, fmi3GetContinuousStateDerivatives, fmi3GetEventIndicators and
/// fmi3GetNominalsOfContinuousStates: a vector of `n` values out.
///
/// # Safety
/// As [`with`]; `values` points to `n` writable values.
pub unsafe fn vector_out<M: Fmi3Model>(
    c: sys::fmi3Instance,
    call: Call,
    values: *mut f64,
    n: usize,
) -> sys::fmi3Status {
    with::<M>(c, call, |inst| {
        let what = match call {
            Call::GetContinuousStateDerivatives => "derivatives",
            Call::GetEventIndicators => "eventIndicators",
            Call::GetNominalsOfContinuousStates => "nominals",
            _ => "continuousStates",
        };
        let values = slice_mut(values, n, what)?;
        match call {
            Call::GetContinuousStates => inst.get_continuous_states(values),
            Call::GetContinuousStateDerivatives => inst.get_derivatives(values),
            Call::GetEventIndicators => inst.get_event_indicators(values),
            Call::GetNominalsOfContinuousStates => inst.get_nominals(values),
            _ => Err("not a vector function".into()),
        }
    })
}

/// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
///
/// # Safety
/// As [`with`]; `n` writable.
pub unsafe fn count<M: Fmi3Model>(c: sys::fmi3Instance, call: Call, n: *mut usize) -> sys::fmi3Status {
    with::<M>(c, call, |_| {
        *out(n, "the count")? = if call == Call::GetNumberOfContinuousStates { M::STATES } else { 0 };
        Ok(OK)
    })
}
