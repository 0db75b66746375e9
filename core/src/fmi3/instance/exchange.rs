//! Model Exchange (FMI 3.0 section 3): the instance in Event Mode and Continuous-Time
//! Mode, the importer's solver reading derivatives at the states it sets. The model has no
//! event indicators, no time events and no discrete states (its non-smooth points are
//! regularised below the tolerance, validation/MODEL.md): nothing is ever pending; an input
//! that jumps across an event is reported as new values of the continuous states.

use fmi_sys::fmi3 as sys;

use super::{Instance, DISCARD, OK};
use crate::fmi::logger::number;
use crate::fmi3::state_machine::State;
use crate::fmi3::Fmi3Model;

/// What fmi3UpdateDiscreteStates reports: nothing to do, as the model has no events; the
/// values of the continuous states count as changed where an input jumped across the event.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiscreteUpdate {
    /// `discreteStatesNeedUpdate`.
    pub again: bool,
    /// `terminateSimulation`.
    pub terminate: bool,
    /// `nominalsOfContinuousStatesChanged`.
    pub nominals_changed: bool,
    /// `valuesOfContinuousStatesChanged`.
    pub values_changed: bool,
    /// `nextEventTime`, when `nextEventTimeDefined`.
    pub next_event_time: Option<f64>,
}

impl<M: Fmi3Model> Instance<M> {
    /// `Err` unless `n` is the model's number of continuous states.
    fn check_states(n: usize) -> Result<(), String> {
        if n == M::STATES {
            Ok(())
        } else {
            Err(format!("nContinuousStates = {n}, and the model has {} continuous states", M::STATES))
        }
    }

    /// fmi3EnterEventMode.
    pub fn enter_event_mode(&mut self) -> Result<sys::fmi3Status, String> {
        self.state = State::EventMode;
        self.model.enter_event_mode();
        Ok(OK)
    }

    /// fmi3UpdateDiscreteStates: nothing to update; `valuesOfContinuousStatesChanged` where
    /// an input was set in Event Mode to a value other than the one it had before (as FMI
    /// 2.0's fmi2NewDiscreteStates).
    pub fn update_discrete_states(&mut self, update: &mut DiscreteUpdate) -> Result<sys::fmi3Status, String> {
        *update =
            DiscreteUpdate { values_changed: self.model.continuous_states_changed(), ..DiscreteUpdate::default() };
        if update.values_changed {
            self.event(|| {
                format!(
                    "fmi3UpdateDiscreteStates: inputs changed across the event at time {} s: valuesOfContinuousStatesChanged = true (restart the integrator from the states)",
                    number(self.model.time())
                )
            });
        }
        Ok(OK)
    }

    /// fmi3EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<sys::fmi3Status, String> {
        self.state = State::ContinuousTimeMode;
        self.event(|| {
            format!("fmi3EnterContinuousTimeMode: continuous-time mode at time {} s", number(self.model.time()))
        });
        Ok(OK)
    }

    /// fmi3CompletedIntegratorStep: `(enterEventMode, terminateSimulation)`, never needed.
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), String> {
        self.model.completed_integrator_step();
        Ok((false, false))
    }

    /// fmi3SetTime.
    pub fn set_time(&mut self, t: f64) -> Result<sys::fmi3Status, String> {
        if !t.is_finite() {
            return Err(format!("time = {t} s is not finite"));
        }
        self.model.set_time(t)?;
        Ok(OK)
    }

    /// fmi3SetContinuousStates: all finite, or nothing is set.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<sys::fmi3Status, String> {
        Self::check_states(x.len())?;
        if let Some(k) = x.iter().position(|v| !v.is_finite()) {
            return Err(format!("continuousStates[{k}] = {} is not finite; nothing was set", x[k]));
        }
        self.model.set_continuous_states(x)?;
        Ok(OK)
    }

    /// fmi3GetContinuousStates.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<sys::fmi3Status, String> {
        Self::check_states(x.len())?;
        self.model.continuous_states(x)?;
        Ok(OK)
    }

    /// fmi3GetContinuousStateDerivatives. Derivatives that are not finite (a state the
    /// importer's solver tried far outside the physics) give fmi3Discard: it should try a
    /// smaller step.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<sys::fmi3Status, String> {
        Self::check_states(dx.len())?;
        self.model.derivatives(dx)?;
        if let Some(k) = dx.iter().position(|v| !v.is_finite()) {
            let message = format!(
                "fmi3GetContinuousStateDerivatives: derivative {k} is {} at the state set; try a smaller step",
                dx[k]
            );
            self.logger.log(DISCARD, &message);
            return Ok(DISCARD);
        }
        Ok(OK)
    }

    /// fmi3GetEventIndicators: the model has none.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<sys::fmi3Status, String> {
        if !z.is_empty() {
            return Err(format!("nEventIndicators = {}, and the model has no event indicators", z.len()));
        }
        Ok(OK)
    }

    /// fmi3GetNominalsOfContinuousStates.
    pub fn get_nominals(&mut self, nominal: &mut [f64]) -> Result<sys::fmi3Status, String> {
        Self::check_states(nominal.len())?;
        self.model.nominals(nominal);
        Ok(OK)
    }
}
