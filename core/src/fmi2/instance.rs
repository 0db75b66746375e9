//! One FMU instance: the state machine around a model. Every public method is called
//! through [`Instance::run`], which checks the state first and logs failures; the
//! methods then check their arguments against the variable table and leave the
//! instance unchanged when they return `Err`.

use fmi_sys::fmi2 as sys;

use super::state_machine::{may_set, Interface, State};
use crate::fmu::logger::{number, quantity, Category};
use crate::fmu::model::{Failure, FmuModel};
use crate::fmu::serialize::{self, Put, Reader};
use crate::fmu::variable::{BaseType, Causality, Variability, VariableInfo};

use super::state_machine::Fmi2;
pub(crate) use crate::fmu::instance::{DISCARD, OK};

/// An FMU instance (the `fmi2Component`): the version-neutral instance with FMI 2.0's
/// state machine.
pub type Instance<M> = crate::fmu::instance::Instance<M, Fmi2>;
/// A saved FMU state (the `fmi2FMUstate`).
pub type Snapshot<M> = crate::fmu::instance::Snapshot<M, Fmi2>;

/// The variable behind a value reference, or a message naming the unknown reference.
fn lookup<M: FmuModel>(base: BaseType, vr: u32) -> Result<&'static VariableInfo, String> {
    M::variable(base, vr).ok_or_else(|| format!("unknown {} value reference {vr}", base.name()))
}

impl<M: FmuModel> Instance<M> {
    // --- lifecycle -----------------------------------------------------------------

    /// fmi2SetupExperiment: the start time, and a defined tolerance for the model to use
    /// ([`FmuModel::set_tolerance`] says how). Nothing changes on `Err`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<sys::fmi2Status, String> {
        if !start.is_finite() {
            return Err(format!("the start time {start} s is not finite"));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(format!("the stop time {stop} s is before the start time {start} s"));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(format!("the tolerance {tol} is not a positive number"));
            }
        }
        self.model.set_start_time(start);
        let use_of_tolerance = match tolerance {
            Some(tol) => self.model.set_tolerance(tol),
            None => "no tolerance defined".to_string(),
        };
        let stop = stop.map_or_else(|| "no stop time".to_string(), |t| format!("stop time {} s", number(t)));
        let message = format!("fmi2SetupExperiment: start time {} s, {stop}, {use_of_tolerance}", number(start));
        self.event(|| message.clone());
        self.trace(|| message);
        Ok(OK)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Result<sys::fmi2Status, String> {
        self.state = State::InitializationMode;
        self.event(|| "fmi2EnterInitializationMode: initialization mode entered".into());
        Ok(OK)
    }

    // --- values --------------------------------------------------------------------

    fn check_get(&self, base: BaseType, vrs: &[u32]) -> Result<(), String> {
        vrs.iter().try_for_each(|&vr| lookup::<M>(base, vr).map(|_| ()))
    }

    fn check_set(&self, base: BaseType, vrs: &[u32], value: impl Fn(usize) -> Option<f64>) -> Result<(), String> {
        for (i, &vr) in vrs.iter().enumerate() {
            let v = lookup::<M>(base, vr)?;
            if !may_set(self.state, v) {
                return Err(match v.causality {
                    Causality::Output => format!("{} is an output and cannot be set", v.name),
                    Causality::CalculatedParameter => format!("{} is a calculated parameter and cannot be set", v.name),
                    Causality::Local => format!("{} is a local variable and cannot be set", v.name),
                    Causality::Parameter if self.state.is_in(State::StepComplete.bit() | State::EventMode.bit()) => {
                        format!(
                            "{} is a fixed parameter and cannot be changed after initialization (only tunable parameters can); nothing was set",
                            v.name
                        )
                    }
                    Causality::Parameter if self.state == State::ContinuousTimeMode => format!(
                        "{} is a parameter: tunable ones change in Event Mode only (fmi2EnterEventMode first); nothing was set",
                        v.name
                    ),
                    _ => format!("{} cannot be set in state {}", v.name, self.state),
                });
            }
            if let Some(x) = value(i) {
                v.check_value(x)?;
            }
        }
        Ok(())
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<sys::fmi2Status, String> {
        self.check_get(BaseType::Real, vrs)?;
        self.model.get_real(vrs, values)?;
        if let Err(e) = finite::<M>("", vrs, values) {
            return self.not_finite("fmi2GetReal", e);
        }
        self.trace(|| format!("fmi2GetReal: {}", describe::<M>(BaseType::Real, vrs, values)));
        Ok(OK)
    }

    /// fmi2SetReal: all values or none.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<sys::fmi2Status, String> {
        self.check_set(BaseType::Real, vrs, |i| Some(values[i]))?;
        self.model.set_real(vrs, values)?;
        self.tuned(BaseType::Real, vrs, values);
        self.trace(|| format!("fmi2SetReal: {}", describe::<M>(BaseType::Real, vrs, values)));
        Ok(OK)
    }

    /// Under logEvents: the tunable parameters a call changed between steps.
    fn tuned(&self, base: BaseType, vrs: &[u32], values: &[f64]) {
        let running = State::StepComplete.bit() | State::EventMode.bit();
        if !self.state.is_in(running) || !self.logger.is_enabled(Category::Events) {
            return;
        }
        let (tuned_vrs, tuned): (Vec<u32>, Vec<f64>) = vrs
            .iter()
            .zip(values)
            .filter(|(&vr, _)| M::variable(base, vr).is_some_and(|v| v.variability == Variability::Tunable))
            .map(|(&vr, &x)| (vr, x))
            .unzip();
        if !tuned.is_empty() {
            let t = number(self.model.time());
            self.event(|| {
                format!("{}: {} from time {t} s on", set_name(base), describe::<M>(base, &tuned_vrs, &tuned))
            });
        }
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<sys::fmi2Status, String> {
        self.check_get(BaseType::Integer, vrs)?;
        self.model.get_integer(vrs, values)?;
        Ok(OK)
    }

    /// fmi2SetInteger: all values or none.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<sys::fmi2Status, String> {
        self.check_set(BaseType::Integer, vrs, |i| Some(f64::from(values[i])))?;
        self.model.set_integer(vrs, values)?;
        let values: Vec<f64> = values.iter().map(|&i| f64::from(i)).collect();
        self.tuned(BaseType::Integer, vrs, &values);
        self.trace(|| format!("fmi2SetInteger: {}", describe::<M>(BaseType::Integer, vrs, &values)));
        Ok(OK)
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<sys::fmi2Status, String> {
        self.check_get(BaseType::Boolean, vrs)?;
        self.model.get_boolean(vrs, values)?;
        Ok(OK)
    }

    /// fmi2SetBoolean: all values or none.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<sys::fmi2Status, String> {
        self.check_set(BaseType::Boolean, vrs, |_| None)?;
        self.model.set_boolean(vrs, values)?;
        let names: Vec<String> = vrs
            .iter()
            .zip(values)
            .map(|(&vr, b)| format!("{} = {b}", lookup::<M>(BaseType::Boolean, vr).map_or("?", |v| v.name)))
            .collect();
        self.trace(|| format!("fmi2SetBoolean: {}", names.join(", ")));
        Ok(OK)
    }

    /// fmi2GetString / fmi2SetString: the model has no String variables.
    pub fn no_strings(&mut self, vrs: &[u32]) -> Result<sys::fmi2Status, String> {
        match vrs.first() {
            None => Ok(OK),
            Some(vr) => Err(format!("unknown String value reference {vr} (the model has no String variables)")),
        }
    }

    // --- co-simulation -------------------------------------------------------------

    /// fmi2DoStep: from the instance's time to exactly `t + h`. An integrator failure
    /// returns fmi2Discard and leaves the instance in StepFailed at the last time reached.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<sys::fmi2Status, String> {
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
        match self.model.do_step(t_end) {
            Ok(()) => {
                self.trace(|| format!("fmi2DoStep: from {} s to {} s", number(t), number(t_end)));
                Ok(OK)
            }
            Err(Failure::Refused(message)) => Err(message),
            Err(stopped @ Failure::Stopped { .. }) => {
                let message = stopped.to_string();
                self.state = State::StepFailed;
                let reached = self.model.time();
                self.logger.log(
                    DISCARD,
                    &format!(
                        "fmi2DoStep: the step from {} s to {} s failed at {} s: {message}",
                        number(t),
                        number(t_end),
                        number(reached)
                    ),
                );
                Ok(DISCARD)
            }
        }
    }

    /// fmi2SetRealInputDerivatives (order 1 only: applies over the next step).
    pub fn set_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Result<sys::fmi2Status, String> {
        for (i, &vr) in vrs.iter().enumerate() {
            let v = lookup::<M>(BaseType::Real, vr)?;
            if v.causality != Causality::Input {
                return Err(format!("{} is not an input", v.name));
            }
            if orders[i] != 1 {
                return Err(format!("{}: derivative order {} is not supported (only 1)", v.name, orders[i]));
            }
            if !values[i].is_finite() {
                return Err(format!("{}: derivative {} is not finite; nothing was set", v.name, values[i]));
            }
        }
        self.model.set_input_derivatives(vrs, values)?;
        Ok(OK)
    }

    /// fmi2GetRealOutputDerivatives (order 1 only).
    pub fn get_output_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &mut [f64],
    ) -> Result<sys::fmi2Status, String> {
        for (i, &vr) in vrs.iter().enumerate() {
            let v = lookup::<M>(BaseType::Real, vr)?;
            if v.causality != Causality::Output {
                return Err(format!("{} is not an output", v.name));
            }
            if orders[i] != 1 {
                return Err(format!(
                    "{}: derivative order {} is not supported (maxOutputDerivativeOrder = 1)",
                    v.name, orders[i]
                ));
            }
        }
        self.model.get_output_derivatives(vrs, values)?;
        finite::<M>("the derivative of ", vrs, values)?;
        Ok(OK)
    }

    /// fmi2GetDirectionalDerivative: outputs and state derivatives with respect to inputs
    /// and states.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<sys::fmi2Status, String> {
        for &vr in unknowns {
            let v = lookup::<M>(BaseType::Real, vr)?;
            // Calculated parameters are initial unknowns (FMI 2.0, 3.2.2): constants, derivative 0.
            if !matches!(v.causality, Causality::Output | Causality::CalculatedParameter) && v.derivative.is_none() {
                return Err(format!("unknown {} is neither an output nor a state derivative", v.name));
            }
        }
        for (j, &vr) in knowns.iter().enumerate() {
            let v = lookup::<M>(BaseType::Real, vr)?;
            let is_state = M::variables().iter().any(|d| d.derivative == Some(vr));
            if v.causality != Causality::Input && !is_state {
                return Err(format!("known {} is neither an input nor a state", v.name));
            }
            if !seed[j].is_finite() {
                return Err(format!("seed for {} is not finite", v.name));
            }
        }
        self.model.directional_derivative(unknowns, knowns, seed, out)?;
        if let Err(e) = finite::<M>("the directional derivative of ", unknowns, out) {
            return self.not_finite("fmi2GetDirectionalDerivative", format!("{e} (a seed too large?)"));
        }
        Ok(OK)
    }

    /// A value computed from the state that is not finite: in Model Exchange, where the
    /// state is the one the importer's solver set (possibly far outside the physics),
    /// fmi2Discard with the message, as fmi2GetDerivatives (the solver should try a smaller
    /// step; nothing changed); elsewhere the FMU's own state gave it: fmi2Error.
    fn not_finite(&self, call: &str, message: String) -> Result<sys::fmi2Status, String> {
        let set_by_importer = State::EventMode.bit() | State::ContinuousTimeMode.bit();
        if self.interface != Interface::ModelExchange || !self.state.is_in(set_by_importer) {
            return Err(message);
        }
        self.logger.log(DISCARD, &format!("{call}: {message} at the state set; try a smaller step"));
        Ok(DISCARD)
    }

    /// fmi2GetRealStatus: fmi2LastSuccessfulTime.
    pub fn real_status(&mut self, kind: sys::fmi2StatusKind, value: &mut f64) -> Result<sys::fmi2Status, String> {
        if kind == sys::fmi2StatusKind_fmi2LastSuccessfulTime {
            *value = self.model.time();
            return Ok(OK);
        }
        self.status_unavailable("fmi2GetRealStatus", kind)
    }

    /// fmi2GetBooleanStatus: fmi2Terminated, true after a failed step.
    pub fn boolean_status(&mut self, kind: sys::fmi2StatusKind, value: &mut bool) -> Result<sys::fmi2Status, String> {
        if kind == sys::fmi2StatusKind_fmi2Terminated {
            *value = self.state == State::StepFailed;
            return Ok(OK);
        }
        self.status_unavailable("fmi2GetBooleanStatus", kind)
    }

    /// A status that does not exist for this FMU (steps are synchronous: nothing is ever
    /// pending): fmi2Discard with a message.
    pub fn status_unavailable(&mut self, function: &str, kind: sys::fmi2StatusKind) -> Result<sys::fmi2Status, String> {
        let name = match kind {
            sys::fmi2StatusKind_fmi2DoStepStatus => "fmi2DoStepStatus",
            sys::fmi2StatusKind_fmi2PendingStatus => "fmi2PendingStatus",
            sys::fmi2StatusKind_fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime",
            sys::fmi2StatusKind_fmi2Terminated => "fmi2Terminated",
            _ => return Err(format!("unknown status kind {kind}")),
        };
        self.logger.log(
            DISCARD,
            &format!("{function}: {name} is not available from this function (fmi2DoStep is synchronous, no step is ever pending)"),
        );
        Ok(DISCARD)
    }

    // --- FMU state -----------------------------------------------------------------
}

impl<M: FmuModel> Snapshot<M> {
    /// fmi2SerializeFMUstate: the framed bytes.
    pub fn serialize(&self) -> Vec<u8> {
        let mut payload = Vec::new();
        payload.put_u32(self.state.bit() as u32);
        let mut model = Vec::new();
        self.model.encode(&mut model);
        payload.put_bytes(&model);
        serialize::frame(M::GUID, &payload)
    }

    /// fmi2DeSerializeFMUstate.
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let payload = serialize::unframe(bytes, M::GUID)?;
        let mut r = Reader::new(payload);
        let bit = r.u32()?;
        let state = u16::try_from(bit)
            .ok()
            .and_then(State::from_bit)
            .ok_or_else(|| format!("serialized state has no valid instance state ({bit})"))?;
        // fmi2GetFMUstate is refused in StepInProgress and Fatal, and this FMU never enters
        // StepCanceled: no real state records them.
        if matches!(state, State::StepInProgress | State::StepCanceled | State::Fatal) {
            return Err(format!("serialized state records the instance state {state}, in which no FMU state is taken"));
        }
        let model = M::decode(r.bytes()?)?;
        r.finish()?;
        let consistent = matches!(
            (state, model.interface()),
            (State::Instantiated | State::InitializationMode, None)
                | (State::StepComplete | State::StepFailed, Some(Interface::CoSimulation))
                | (State::EventMode | State::ContinuousTimeMode, Some(Interface::ModelExchange))
                | (State::Terminated, Some(_))
                | (State::Error, _)
        );
        if !consistent {
            let model_phase =
                model.interface().map_or("not initialized".to_string(), |i| format!("initialized for {}", i.name()));
            return Err(format!("serialized state is inconsistent: instance state {state} with a model {model_phase}"));
        }
        Ok(Snapshot { state, model })
    }
}

fn set_name(base: BaseType) -> &'static str {
    match base {
        BaseType::Real => "fmi2SetReal",
        BaseType::Integer => "fmi2SetInteger",
        BaseType::Boolean => "fmi2SetBoolean",
    }
}

/// `Err` naming the first value the model computed that is not finite: an importer gets
/// an error, never a NaN or an infinity.
fn finite<M: FmuModel>(what: &str, vrs: &[u32], values: &[f64]) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let name = vrs.get(i).and_then(|&vr| M::variable(BaseType::Real, vr)).map_or("?", |v| v.name);
            Err(format!("{what}{name} is {} (not finite)", values[i]))
        }
    }
}

/// "name = value unit, ..." for a message.
fn describe<M: FmuModel>(base: BaseType, vrs: &[u32], values: &[f64]) -> String {
    let parts: Vec<String> = vrs
        .iter()
        .zip(values)
        .map(|(&vr, &x)| match M::variable(base, vr) {
            Some(v) => format!("{} = {}", v.name, quantity(x, v.unit)),
            None => format!("value reference {vr} = {}", number(x)),
        })
        .collect();
    parts.join(", ")
}

pub(crate) mod exchange;
#[cfg(test)]
mod tests;
