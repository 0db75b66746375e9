//! What the fuzzer believes about each instance and FMU state.

use std::collections::HashMap;

use crate::harness::*;

/// What the fuzzer believes about an instance or an FMU state.
#[derive(Clone, Debug)]
pub struct Shadow {
    pub state: St,
    /// The instance's time, when known.
    pub t: Option<f64>,
    /// Parameter values set since fmi2Instantiate / fmi2Reset, when known.
    pub params: Option<HashMap<u32, f64>>,
    /// Input values set since fmi2Instantiate / fmi2Reset, when known.
    pub inputs: Option<HashMap<u32, f64>>,
    /// The interface the model is initialized for: it decides which instances accept the
    /// FMU states taken from it.
    pub built: Built,
    /// Model Exchange: the continuous states were set by the importer (with values that may
    /// be far outside the physics), or are not known to be the model's own.
    pub states_set: bool,
    /// Model Exchange: a variable was set since fmi2EnterEventMode (without one, the
    /// continuous states' values cannot have changed at fmi2NewDiscreteStates).
    pub set_in_event: bool,
}

/// Whether and for which interface an instance's model is initialized.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Built {
    /// Not yet (state Instantiated or InitializationMode): its states fit either interface.
    Not,
    For(Interface),
    /// A state deserialized from altered bytes.
    Unknown,
}

impl Built {
    /// Whether an FMU state of a model built so may be set into an instance of `interface`:
    /// `None` when not known.
    pub fn fits(self, interface: Interface) -> Option<bool> {
        match self {
            Built::Not => Some(true),
            Built::For(i) => Some(i == interface),
            Built::Unknown => None,
        }
    }
}

impl Shadow {
    pub fn fresh() -> Shadow {
        Shadow {
            state: St::Instantiated,
            t: Some(0.0),
            params: Some(HashMap::new()),
            inputs: Some(HashMap::new()),
            built: Built::Not,
            states_set: false,
            set_in_event: false,
        }
    }

    /// What is known of an FMU state deserialized from bytes that were altered: the
    /// instance state it records, and what that tells of the interface.
    pub fn recorded(state: St) -> Shadow {
        let built = match state {
            St::Instantiated | St::InitializationMode => Built::Not,
            St::EventMode | St::ContinuousTimeMode => Built::For(Interface::ModelExchange),
            St::StepComplete | St::StepFailed => Built::For(Interface::CoSimulation),
            _ => Built::Unknown,
        };
        let states_set = !matches!(built, Built::Not | Built::For(Interface::CoSimulation));
        Shadow { state, t: None, params: None, inputs: None, built, states_set, set_in_event: true }
    }

    /// The parameters and inputs set, as `name=value` (shortest round-trip form, so that a
    /// test can take them over), for the slowest-call report.
    pub fn settings(&self) -> String {
        let value = |x: f64| if x.fract() == 0.0 && x.abs() < 1e6 { format!("{x}") } else { format!("{x:e}") };
        let name = |vr: u32, bases: &[Base]| {
            variables()
                .iter()
                .find(|v| v.vr == vr && bases.contains(&v.base))
                .map_or(format!("vr{vr}"), |v| v.name.clone())
        };
        let mut out = Vec::new();
        match &self.params {
            Some(p) => {
                out.extend(p.iter().map(|(&vr, x)| format!("{}={}", name(vr, &[Base::Real, Base::Integer]), value(*x))))
            }
            None => out.push("parameters unknown (restored state)".to_string()),
        }
        match &self.inputs {
            Some(u) => out.extend(u.iter().map(|(&vr, x)| format!("{}={}", name(vr, &[Base::Real]), value(*x)))),
            None => out.push("inputs unknown (restored state)".to_string()),
        }
        out.sort();
        out.join(" ")
    }

    pub fn param(&self, name: &str) -> Option<f64> {
        let v = var(name);
        self.params.as_ref().map(|p| p.get(&v.vr).copied().or(v.start).unwrap_or(f64::NAN))
    }

    /// Some parameter is outside its bounds (as far as known).
    pub fn params_out_of_bounds(&self) -> bool {
        self.params
            .as_ref()
            .is_some_and(|p| p.iter().any(|(vr, x)| variables().iter().any(|v| v.vr == *vr && !v.in_bounds(*x))))
    }
}

pub struct Slot {
    pub inst: Inst,
    pub shadow: Shadow,
}

pub struct Snap {
    pub ptr: sys::fmi2FMUstate,
    pub shadow: Shadow,
    /// The instance that made it: fmi2FreeInstance frees it.
    pub owner: sys::fmi2Component,
}
