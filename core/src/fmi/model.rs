//! What a model provides to the FMI layer. The layer checks every call (state, pointers,
//! value references, finiteness, bounds) before it reaches these methods, so an
//! implementation only maps value references to its data and runs its equations.

use super::state_machine::Interface;
use super::variable::{BaseType, VariableInfo};
use crate::simulation::SimError;

/// Why a model call failed, and so what the importer is told.
#[derive(Clone, Debug, PartialEq)]
pub enum Failure {
    /// The call is refused and the model is as before: fmi2Error.
    Refused(String),
    /// The integration stopped before the end of the step, at the time the model now
    /// reports (the solver's error inside), with what the importer can do about it:
    /// fmi2Discard from fmi2DoStep.
    Stopped {
        /// Why, and where the model now is.
        error: SimError,
        /// What to do about it, if the model knows.
        advice: Option<String>,
    },
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Refused(m) => f.write_str(m),
            Failure::Stopped { error, advice: None } => write!(f, "{error}"),
            Failure::Stopped { error, advice: Some(advice) } => write!(f, "{error}: {advice}"),
        }
    }
}

impl From<String> for Failure {
    fn from(message: String) -> Failure {
        Failure::Refused(message)
    }
}

impl From<&str> for Failure {
    fn from(message: &str) -> Failure {
        Failure::Refused(message.to_string())
    }
}

impl From<Failure> for String {
    fn from(f: Failure) -> String {
        f.to_string()
    }
}

/// A model exported as an FMI 2.0 FMU, for co-simulation and Model Exchange.
///
/// The value is the whole simulation: cloning it is fmi2GetFMUstate, and a clone must
/// continue exactly like the original.
pub trait FmuModel: Clone + Send + 'static {
    /// The model description's `modelIdentifier`.
    const MODEL_IDENTIFIER: &'static str;
    /// The model description's `guid`.
    const GUID: &'static str;

    /// Every variable, in `ModelVariables` order.
    fn variables() -> &'static [VariableInfo];
    /// The variable with this base type and value reference.
    fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo>;

    /// Number of continuous states (Model Exchange; the model description's `Derivatives`).
    const STATES: usize;

    /// A new model at start values (fmi2Instantiate, fmi2Reset).
    fn new() -> Self;
    /// The start time of fmi2SetupExperiment (before initialization).
    fn set_start_time(&mut self, t0: f64);
    /// The tolerance fmi2SetupExperiment defined (finite, positive; before
    /// initialization). Returns how it is used, for the log ("relative tolerance 1e-6
    /// (used by the integrator)"); warnings go through [`take_warnings`](Self::take_warnings).
    /// Default: not used.
    fn set_tolerance(&mut self, tolerance: f64) -> String {
        format!("relative tolerance {} (not used by this model)", super::logger::number(tolerance))
    }
    /// fmi2ExitInitializationMode: parameters are final and within bounds; compute the
    /// initial state. On `Err` the model must be as before the call.
    fn initialize(&mut self, interface: Interface) -> Result<(), String>;
    /// The interface [`initialize`](Self::initialize) was called for; `None` before (since
    /// `new`): checked against the instance state recorded in a serialized FMU state.
    fn interface(&self) -> Option<Interface>;
    /// Current time (the start time before initialization).
    fn time(&self) -> f64;
    /// fmi2DoStep's end as the model sees it, before anything changes: `Err` refuses the
    /// step with fmi2Error (an input extrapolated out of its bounds, say). Default: any.
    fn check_step(&self, _t_end: f64) -> Result<(), String> {
        Ok(())
    }
    /// Integrates to exactly `t_end` (co-simulation). On [`Failure::Stopped`] the model
    /// stays at the last time it reached; on [`Failure::Refused`] nothing changed.
    fn do_step(&mut self, t_end: f64) -> Result<(), Failure>;

    /// fmi2SetTime (Model Exchange): the time of the state the importer sets next.
    fn set_time(&mut self, t: f64) -> Result<(), String>;
    /// fmi2GetContinuousStates: `x.len() == STATES`.
    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), String>;
    /// fmi2SetContinuousStates: `x.len() == STATES`, all finite.
    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String>;
    /// fmi2GetDerivatives at the time, state and inputs set: `dx.len() == STATES`.
    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String>;
    /// fmi2GetNominalsOfContinuousStates: `nominal.len() == STATES`.
    fn nominals(&self, nominal: &mut [f64]);
    /// fmi2CompletedIntegratorStep: the importer accepted its step at the state set last.
    fn completed_integrator_step(&mut self) {}
    /// fmi2EnterEventMode (Model Exchange): the importer's integrator stopped here, with the
    /// inputs and parameters as they are now. Default: nothing.
    fn enter_event_mode(&mut self) {}
    /// fmi2NewDiscreteStates' `valuesOfContinuousStatesChanged`: whether the importer must
    /// take the continuous states as new and restart its integrator from them. Default:
    /// never.
    fn continuous_states_changed(&self) -> bool {
        false
    }

    /// Real values. In initialization mode outputs and states are those of the initial
    /// state.
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String>;
    /// Sets Real parameters or inputs (all values finite; inputs within bounds).
    /// On `Err` nothing changes.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String>;
    /// Integer and Enumeration values.
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), String>;
    /// Sets Integer or Enumeration parameters. On `Err` nothing changes.
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String>;
    /// Boolean values.
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), String>;
    /// Sets Boolean parameters. On `Err` nothing changes.
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), String>;

    /// First time derivatives of Real inputs (finite) for linear extrapolation over the
    /// next step only.
    fn set_input_derivatives(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String>;
    /// First time derivatives of Real outputs.
    fn get_output_derivatives(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String>;
    /// `out[i] = sum_j d(unknown_i)/d(known_j) * seed[j]` for `unknowns` that are Real
    /// outputs or state derivatives and `knowns` that are Real inputs or states, at the
    /// current state and inputs; the state does not change.
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), String>;

    /// Warnings about the call just made, which still succeeded (an input beyond what the
    /// model is rated for, say): the layer logs each under logStatusWarning and the call
    /// returns fmi2Warning. None by default.
    fn take_warnings(&mut self) -> Vec<String> {
        Vec::new()
    }

    /// Appends the model's complete state.
    fn encode(&self, out: &mut Vec<u8>);
    /// The model that [`encode`](Self::encode) wrote.
    fn decode(bytes: &[u8]) -> Result<Self, String>;
}
