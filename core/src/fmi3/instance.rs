//! One FMI 3.0 instance: the FMI 3.0 state machine around the same model the FMI 2.0
//! layer drives ([`FmuModel`]). Every public method is called through [`Instance::run`],
//! which checks the state first and logs failures; the methods then check their arguments
//! against the variable table and leave the instance unchanged when they return `Err`.

use fmi_sys::fmi3 as sys;

use super::state_machine::{may_set, State};
use super::variables::{check_count, elements, lookup, scalars, Element, Type};
use super::Fmi3Model;
use crate::fmu::logger::{number, Category};
use crate::fmu::model::Failure;
use crate::fmu::variable::{Causality, Variability, VariableInfo};
use crate::fmu::Interface;

use super::state_machine::Fmi3;
pub(crate) use crate::fmu::instance::{DISCARD, ERROR, OK, WARNING};

/// First field of a serialized FMI 3.0 state's payload: an FMI 2.0 state of the same FMU
/// (same GUID, same frame) is refused rather than read with the other state machine.
const PAYLOAD_MARK: u32 = u32::from_le_bytes(*b"FMI3");

/// An FMU instance (the `fmi3Instance`): the version-neutral instance with FMI 3.0's
/// state machine.
pub type Instance<M> = crate::fmu::instance::Instance<M, Fmi3>;
/// A saved FMU state (the `fmi3FMUState`).
pub type Snapshot<M> = crate::fmu::instance::Snapshot<M, Fmi3>;

/// What fmi3DoStep reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEnd {
    /// `terminateSimulation`: the step failed and the FMU cannot go on from here.
    pub terminate: bool,
    /// `lastSuccessfulTime`.
    pub last_successful_time: f64,
}

impl<M: Fmi3Model> Instance<M> {
    // --- lifecycle -----------------------------------------------------------------

    /// fmi3EnterInitializationMode: the start time, and a defined tolerance for the model
    /// to use ([`FmuModel::set_tolerance`](crate::fmu::FmuModel::set_tolerance) says how).
    /// Nothing changes on `Err`.
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<sys::fmi3Status, String> {
        if !start.is_finite() {
            return Err(format!("the start time {start} s is not finite"));
        }
        if let Some(stop) = stop.filter(|&stop| stop.is_nan() || stop < start) {
            return Err(format!("the stop time {stop} s is before the start time {start} s"));
        }
        if let Some(tol) = tolerance.filter(|&tol| !(tol.is_finite() && tol > 0.0)) {
            return Err(format!("the tolerance {tol} is not a positive number"));
        }
        self.model.set_start_time(start);
        let use_of_tolerance = match tolerance {
            Some(tol) => self.model.set_tolerance(tol),
            None => "no tolerance defined".to_string(),
        };
        self.state = State::InitializationMode;
        let stop = stop.map_or_else(|| "no stop time".to_string(), |t| format!("stop time {} s", number(t)));
        self.event(|| {
            format!("fmi3EnterInitializationMode: start time {} s, {stop}, {use_of_tolerance}", number(start))
        });
        Ok(OK)
    }

    /// A function this FMU does not provide (its capability flag is false, or it belongs
    /// to a mode the FMU never enters): fmi3Error with why.
    pub fn not_provided(&mut self, why: &str) -> Result<sys::fmi3Status, String> {
        Err(why.to_string())
    }

    // --- values --------------------------------------------------------------------

    /// `Err` unless every variable of `vrs` may be set now, with the value of element `k`
    /// (when it has one as a number) finite and, for inputs, within bounds.
    fn check_set(&self, ty: Type, vrs: &[u32], value: impl Fn(usize) -> Option<f64>) -> Result<(), String> {
        for (k, element) in elements::<M>(ty, vrs)?.into_iter().enumerate() {
            let Element::Scalar(vr) = element else {
                return Err("time is the independent variable: fmi3SetTime sets it (Model Exchange)".into());
            };
            let v = M::variable(ty.base(), vr).ok_or_else(|| format!("unknown {} value reference {vr}", ty.name()))?;
            if !may_set(self.state, v) {
                return Err(self.not_settable(v));
            }
            if let Some(x) = value(k) {
                v.check_value(x)?;
            }
        }
        Ok(())
    }

    fn not_settable(&self, v: &VariableInfo) -> String {
        match v.causality {
            Causality::Output => format!("{} is an output and cannot be set", v.name),
            Causality::CalculatedParameter => format!("{} is a calculated parameter and cannot be set", v.name),
            Causality::Local => format!("{} is a local variable and cannot be set", v.name),
            Causality::Parameter if self.state.is_in(State::StepMode.bit() | State::EventMode.bit()) => format!(
                "{} is a fixed parameter and cannot be changed after initialization (only tunable parameters can); nothing was set",
                v.name
            ),
            Causality::Parameter if self.state == State::ContinuousTimeMode => format!(
                "{} is a parameter: tunable ones change in Event Mode only (fmi3EnterEventMode first); nothing was set",
                v.name
            ),
            _ => format!("{} cannot be set in state {}", v.name, self.state),
        }
    }

    /// The FMI 2.0 value references of the scalar elements, `time` left out (`None`).
    fn split(list: &[Element]) -> (Vec<u32>, Vec<Option<usize>>) {
        let mut vrs = Vec::with_capacity(list.len());
        let positions = list
            .iter()
            .map(|e| match *e {
                Element::Time => None,
                Element::Scalar(vr) => {
                    vrs.push(vr);
                    Some(vrs.len() - 1)
                }
            })
            .collect();
        (vrs, positions)
    }

    /// fmi3GetFloat64: arrays give their elements in order; `time` the instance's time.
    pub fn get_float64(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<sys::fmi3Status, String> {
        let list = elements::<M>(Type::Float64, vrs)?;
        check_count(values.len(), list.len())?;
        let (scalar_vrs, positions) = Self::split(&list);
        let mut scalar = vec![0.0; scalar_vrs.len()];
        self.model.get_real(&scalar_vrs, &mut scalar)?;
        for (value, position) in values.iter_mut().zip(positions) {
            *value = position.map_or_else(|| self.model.time(), |i| scalar[i]);
        }
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(OK),
            Some(k) => self.not_finite(
                "fmi3GetFloat64",
                format!("value {k} of the values asked for is {} (not finite)", values[k]),
            ),
        }
    }

    /// A value computed from the state that is not finite: in Model Exchange, where the
    /// state is the one the importer's solver set (possibly far outside the physics),
    /// fmi3Discard with the message, as fmi3GetContinuousStateDerivatives (the solver
    /// should try a smaller step; nothing changed); elsewhere the FMU's own state gave it:
    /// fmi3Error.
    pub(crate) fn not_finite(&self, call: &str, message: String) -> Result<sys::fmi3Status, String> {
        let set_by_importer = State::EventMode.bit() | State::ContinuousTimeMode.bit();
        if self.interface != Interface::ModelExchange || !self.state.is_in(set_by_importer) {
            return Err(message);
        }
        self.logger.log(DISCARD, &format!("{call}: {message} at the state set; try a smaller step"));
        Ok(DISCARD)
    }

    /// fmi3SetFloat64: all values or none.
    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> Result<sys::fmi3Status, String> {
        check_count(values.len(), elements::<M>(Type::Float64, vrs)?.len())?;
        self.check_set(Type::Float64, vrs, |k| Some(values[k]))?;
        self.model.set_real(&scalars::<M>(vrs, "set")?, values)?;
        self.tuned(Type::Float64, vrs);
        Ok(OK)
    }

    /// fmi3GetInt32 and fmi3GetInt64 (Enumerations), as i32.
    pub fn get_integers(&mut self, ty: Type, vrs: &[u32], values: &mut [i32]) -> Result<sys::fmi3Status, String> {
        let list = self.scalar_list(ty, vrs, values.len())?;
        self.model.get_integer(&list, values)?;
        Ok(OK)
    }

    /// fmi3SetInt32 and fmi3SetInt64: all values or none.
    pub fn set_integers(&mut self, ty: Type, vrs: &[u32], values: &[i32]) -> Result<sys::fmi3Status, String> {
        let list = self.scalar_list(ty, vrs, values.len())?;
        self.check_set(ty, vrs, |k| Some(f64::from(values[k])))?;
        self.model.set_integer(&list, values)?;
        self.tuned(ty, vrs);
        Ok(OK)
    }

    /// fmi3GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<sys::fmi3Status, String> {
        let list = self.scalar_list(Type::Boolean, vrs, values.len())?;
        self.model.get_boolean(&list, values)?;
        Ok(OK)
    }

    /// fmi3SetBoolean: all values or none.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<sys::fmi3Status, String> {
        let list = self.scalar_list(Type::Boolean, vrs, values.len())?;
        self.check_set(Type::Boolean, vrs, |_| None)?;
        self.model.set_boolean(&list, values)?;
        Ok(OK)
    }

    /// The FMI 2.0 value references behind `vrs` of type `ty`, `n_values` of them.
    fn scalar_list(&self, ty: Type, vrs: &[u32], n_values: usize) -> Result<Vec<u32>, String> {
        let list: Vec<u32> = elements::<M>(ty, vrs)?
            .into_iter()
            .filter_map(|e| match e {
                Element::Scalar(vr) => Some(vr),
                Element::Time => None,
            })
            .collect();
        check_count(n_values, list.len())?;
        Ok(list)
    }

    /// fmi3Get/Set of a type the model has no variables of (Float32, String, Binary, ...):
    /// OK for none, else the unknown value reference.
    pub fn no_variables(&mut self, ty: &str, vrs: &[u32]) -> Result<sys::fmi3Status, String> {
        match vrs.first() {
            None => Ok(OK),
            Some(vr) => Err(format!("unknown {ty} value reference {vr} (the model has no {ty} variables)")),
        }
    }

    /// Under logEvents: the tunable parameters a call changed after initialization.
    fn tuned(&self, ty: Type, vrs: &[u32]) {
        let running = State::StepMode.bit() | State::EventMode.bit();
        if !self.state.is_in(running) || !self.logger.is_enabled(Category::Events) {
            return;
        }
        let names: Vec<&str> = vrs
            .iter()
            .filter_map(|&vr| lookup::<M>(ty, vr).ok())
            .filter(|v| v.variability == Variability::Tunable)
            .map(|v| v.name)
            .collect();
        if !names.is_empty() {
            let t = number(self.model.time());
            self.event(|| format!("fmi3Set{}: {} changed, from time {t} s on", ty.name(), names.join(", ")));
        }
    }

    // --- co-simulation -------------------------------------------------------------

    /// fmi3DoStep: from the instance's time to exactly `t + h`. An integrator failure
    /// returns fmi3Discard with terminateSimulation and leaves the instance in
    /// StepDiscarded at the last time reached.
    pub fn do_step(&mut self, t: f64, h: f64, end: &mut StepEnd) -> Result<sys::fmi3Status, String> {
        end.last_successful_time = self.model.time();
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("communicationStepSize = {h} must be positive and finite"));
        }
        let now = self.model.time();
        if !t.is_finite() || (t - now).abs() > 1e-12 * now.abs().max(1.0) {
            return Err(format!("currentCommunicationPoint = {t} s differs from the instance's time {now} s"));
        }
        let t_end = t + h;
        if !t_end.is_finite() {
            return Err(format!("currentCommunicationPoint + communicationStepSize = {t:e} s + {h:e} s is not finite"));
        }
        self.model.check_step(t_end).map_err(|e| format!("{e}; nothing was done"))?;
        let result = self.model.do_step(t_end);
        end.last_successful_time = self.model.time();
        match result {
            Ok(()) => Ok(OK),
            Err(Failure::Refused(message)) => Err(message),
            Err(stopped @ Failure::Stopped { .. }) => {
                self.state = State::StepDiscarded;
                end.terminate = true;
                let message = format!(
                    "fmi3DoStep: the step from {} s to {} s failed at {} s: {stopped}",
                    number(t),
                    number(t_end),
                    number(self.model.time())
                );
                self.logger.log(DISCARD, &message);
                Ok(DISCARD)
            }
        }
    }

    /// fmi3GetOutputDerivatives (order 1 only; arrays are no outputs).
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<sys::fmi3Status, String> {
        check_count(values.len(), vrs.len())?;
        for (&vr, &order) in vrs.iter().zip(orders) {
            let v = lookup::<M>(Type::Float64, vr)?;
            if v.causality != Causality::Output {
                return Err(format!("{} is not an output", v.name));
            }
            if order != 1 {
                return Err(format!(
                    "{}: derivative order {order} is not supported (maxOutputDerivativeOrder = 1)",
                    v.name
                ));
            }
        }
        self.model.get_output_derivatives(vrs, values)?;
        Ok(OK)
    }
}

mod derivatives;
pub(crate) mod exchange;
mod fmu_state;
