//! Model Exchange (FMI 2.0 section 3): the instance in Event Mode and Continuous-Time
//! Mode, the importer's solver reading derivatives at the states it sets.
//!
//! The model has no event indicators and no time events: every non-smooth point of the
//! physics (end stops, metering edges opening, the relief cone lifting, the oil at its
//! vapour pressure) is regularised to be continuously differentiable over a width below
//! the tolerance (validation/MODEL.md), so a variable-step solver steps through them
//! without locating them.

use fmi_sys::fmi2 as sys;

use super::{finite, Instance, OK};
use crate::fmi::logger::number;
use crate::fmi::model::FmuModel;
use crate::fmi::state_machine::State;

const DISCARD: sys::fmi2Status = sys::fmi2Status_fmi2Discard;

/// What fmi2NewDiscreteStates and fmi2CompletedIntegratorStep report: nothing is ever
/// pending, as the model has no discrete states and no events; the values of the
/// continuous states count as changed where an input jumped across the event.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EventInfo {
    /// `newDiscreteStatesNeeded`.
    pub new_discrete_states_needed: bool,
    /// `terminateSimulation`.
    pub terminate_simulation: bool,
    /// `nominalsOfContinuousStatesChanged`.
    pub nominals_changed: bool,
    /// `valuesOfContinuousStatesChanged`.
    pub values_changed: bool,
    /// `nextEventTime`, when `nextEventTimeDefined`.
    pub next_event_time: Option<f64>,
}

impl<M: FmuModel> Instance<M> {
    /// `Err` unless `n` is the model's number of continuous states.
    fn check_states(n: usize, what: &str) -> Result<(), String> {
        if n == M::STATES {
            Ok(())
        } else {
            Err(format!("{what} = {n}, and the model has {} continuous states", M::STATES))
        }
    }

    /// fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Result<sys::fmi2Status, String> {
        self.state = State::EventMode;
        self.model.enter_event_mode();
        Ok(OK)
    }

    /// fmi2NewDiscreteStates: nothing to update; `valuesOfContinuousStatesChanged` where an
    /// input was set in Event Mode to a value other than the one it had before (an
    /// importer that restarts its integrator only when told so restarts it).
    pub fn new_discrete_states(&mut self, info: &mut EventInfo) -> Result<sys::fmi2Status, String> {
        *info = EventInfo { values_changed: self.model.continuous_states_changed(), ..EventInfo::default() };
        if info.values_changed {
            self.event(|| {
                format!(
                    "fmi2NewDiscreteStates: inputs changed across the event at time {} s: valuesOfContinuousStatesChanged = true (restart the integrator from the states)",
                    number(self.model.time())
                )
            });
        }
        Ok(OK)
    }

    /// fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<sys::fmi2Status, String> {
        self.state = State::ContinuousTimeMode;
        self.event(|| {
            format!("fmi2EnterContinuousTimeMode: continuous-time mode at time {} s", number(self.model.time()))
        });
        Ok(OK)
    }

    /// fmi2CompletedIntegratorStep: `(enterEventMode, terminateSimulation)`, never needed.
    pub fn completed_integrator_step(&mut self) -> Result<(sys::fmi2Status, bool, bool), String> {
        self.model.completed_integrator_step();
        Ok((OK, false, false))
    }

    /// fmi2SetTime.
    pub fn set_time(&mut self, t: f64) -> Result<sys::fmi2Status, String> {
        if !t.is_finite() {
            return Err(format!("time = {t} s is not finite"));
        }
        self.model.set_time(t)?;
        Ok(OK)
    }

    /// fmi2SetContinuousStates: all finite, or nothing is set.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<sys::fmi2Status, String> {
        Self::check_states(x.len(), "nx")?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!("x[{k}] = {} is not finite; nothing was set", x[k]));
        }
        self.model.set_continuous_states(x)?;
        Ok(OK)
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<sys::fmi2Status, String> {
        Self::check_states(x.len(), "nx")?;
        self.model.continuous_states(x)?;
        Ok(OK)
    }

    /// fmi2GetDerivatives. Derivatives that are not finite (a state the importer's solver
    /// tried far outside the physics) give fmi2Discard: it should try a smaller step.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<sys::fmi2Status, String> {
        Self::check_states(dx.len(), "nx")?;
        self.model.derivatives(dx)?;
        if dx.iter().all(|d| d.is_finite()) {
            return Ok(OK);
        }
        // Named for the message only: the derivatives' value references in their order.
        let vrs: Vec<u32> = M::variables().iter().filter(|v| v.derivative.is_some()).map(|v| v.vr).collect();
        if let Err(e) = finite::<M>("", &vrs, dx) {
            self.logger.log(DISCARD, &format!("fmi2GetDerivatives: {e} at the state set; try a smaller step"));
            return Ok(DISCARD);
        }
        Ok(OK)
    }

    /// fmi2GetEventIndicators: the model has none.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<sys::fmi2Status, String> {
        if !z.is_empty() {
            return Err(format!("ni = {}, and the model has no event indicators", z.len()));
        }
        Ok(OK)
    }

    /// fmi2GetNominalsOfContinuousStates.
    pub fn get_nominals(&mut self, nominal: &mut [f64]) -> Result<sys::fmi2Status, String> {
        Self::check_states(nominal.len(), "nx")?;
        self.model.nominals(nominal);
        Ok(OK)
    }
}
