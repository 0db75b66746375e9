//! The generic FMU of an ODE model: [`OdeFmu`] presents any [`Exported`] model as an
//! [`FmuModel`], for co-simulation (a [`Simulation`] integrates between communication
//! points) and Model Exchange (the importer integrates the states it reads and sets).
//! What is specific to a model is its [`Exported`] tables; nothing here is.
//!
//! Before initialization it holds the parameters and inputs the importer sets; at
//! fmi2ExitInitializationMode it builds the model in equilibrium at those inputs.

mod codec;
mod exchange;
mod states;

use super::exported::{Exported, ParameterTable};
use super::logger::{number, quantity};
use super::model::{Failure, FmuModel};
use super::state_machine::Interface;
use super::variable::{BaseType, Causality, VariableInfo};
use crate::simulation::{Cause, Model, Signals, SimError, Simulation};
use crate::solver::SolverError;

/// The model's state for Model Exchange: the importer owns time and state and sets them.
#[derive(Clone, Debug, PartialEq)]
struct Continuous<M> {
    model: M,
    t: f64,
    x: Vec<f64>,
    /// Room for the model's derivatives (fmi2GetDerivatives is the importer's inner loop:
    /// it allocates nothing); not part of the state.
    rates: Vec<f64>,
}

impl<M: Model> Continuous<M> {
    fn new(model: M, t: f64, x: Vec<f64>) -> Self {
        let rates = vec![0.0; x.len()];
        Continuous { model, t, x, rates }
    }
}

/// Where an instance's model is in its life.
#[derive(Clone, Debug, PartialEq)]
enum Phase<M: Model> {
    /// Before fmi2ExitInitializationMode: a preview of the initial state, built when
    /// outputs are asked for in initialization mode, discarded by any change.
    Setup { preview: Option<Simulation<M>> },
    /// Co-simulation: the FMU integrates.
    Stepping(Simulation<M>),
    /// Model Exchange: the importer integrates.
    Continuous(Continuous<M>),
}

/// An FMU instance's model, generic over the exported model.
#[derive(Clone)]
pub struct OdeFmu<M: Exported> {
    params: M::Params,
    /// Start time (fmi2SetupExperiment).
    t0: f64,
    /// Input values at the current time: as set by the importer, or as reached by
    /// extrapolation over the last step.
    inputs: M::Inputs,
    /// Input derivatives for the next co-simulation step only (fmi2SetRealInputDerivatives).
    input_slopes: M::Inputs,
    /// Co-simulation: `inputs` or `input_slopes` differ from what the simulation holds.
    inputs_unapplied: bool,
    phase: Phase<M>,
    /// The importer was told that an input exceeds what the model is rated for (once per
    /// instance; not part of the serialized state).
    input_warning_given: bool,
    /// The importer was told that a communication step exceeds the model's delay (once per
    /// instance; not part of the serialized state).
    delay_warning_given: bool,
    /// Warnings for the layer to log after the call (see `FmuModel::take_warnings`).
    warnings: Vec<String>,
    /// The tolerance parameter was set with fmi2SetReal: it wins over
    /// fmi2SetupExperiment's tolerance, whichever comes first.
    tolerance_set: bool,
    /// Model Exchange: the inputs and parameters at fmi2EnterEventMode, which those set in
    /// Event Mode are compared with (not part of the serialized state).
    event_entry: Option<(M::Inputs, M::Params)>,
}

/// The model, state and inputs at the current time.
struct Point<'a, M: Model> {
    model: &'a M,
    x: &'a [f64],
    inputs: M::Inputs,
}

/// `Err` naming a value reference of `base` that the model does not have.
fn lookup<M: Exported>(base: BaseType, vr: u32) -> Result<&'static VariableInfo, String> {
    M::variable(base, vr).ok_or_else(|| format!("unknown {} value reference {vr}", base.name()))
}

/// Position of an input or output in its [`Signals`] from its value reference.
fn position(vrs: &[u32], vr: u32) -> Option<usize> {
    vrs.iter().position(|&v| v == vr)
}

impl<M: Exported> OdeFmu<M> {
    /// "current = 0.04 A, p_supply = 1.5e7 Pa, ..." for messages.
    fn describe_inputs(&self) -> String {
        let parts: Vec<String> = M::INPUTS
            .iter()
            .enumerate()
            .map(|(i, &vr)| {
                let v = M::variable(BaseType::Real, vr);
                let x = self.inputs.at(i);
                format!("{} = {}", v.map_or("?", |v| v.name), quantity(x, v.and_then(|v| v.unit)))
            })
            .collect();
        parts.join(", ")
    }

    /// The simulation at the initial state. The model checks the parameters: importers may
    /// pass through out-of-range values while setting several (they are refused at
    /// fmi2ExitInitializationMode), and outputs asked for in between have no initial state.
    fn build(&self) -> Result<Simulation<M>, String> {
        let mut sim = Simulation::<M>::new(self.params.clone()).map_err(|e| e.to_string())?;
        sim.initialize(self.t0, self.inputs)
            .map_err(|e| format!("no initial state at {}: {e}", self.describe_inputs()))?;
        Ok(sim)
    }

    /// The model, state and inputs now (the initial state, built as a preview, before
    /// initialization).
    fn point(&mut self) -> Result<Point<'_, M>, String> {
        if let Phase::Setup { preview: None } = self.phase {
            self.phase = Phase::Setup { preview: Some(self.build()?) };
        }
        let inputs = self.inputs;
        Ok(match &self.phase {
            Phase::Setup { preview: Some(sim) } | Phase::Stepping(sim) => {
                Point { model: sim.model(), x: sim.state(), inputs }
            }
            Phase::Continuous(c) => Point { model: &c.model, x: &c.x, inputs },
            Phase::Setup { preview: None } => return Err("no initial state".into()),
        })
    }

    /// The outputs now; a delayed output as the importer sees it (see [`Simulation`]).
    fn outputs_now(&mut self) -> Result<M::Outputs, String> {
        let inputs = self.inputs;
        self.point()?;
        Ok(match &self.phase {
            Phase::Setup { preview: Some(sim) } | Phase::Stepping(sim) => sim.outputs_with_inputs(&inputs),
            Phase::Continuous(c) => c.model.outputs(&c.x, &inputs),
            Phase::Setup { preview: None } => return Err("no initial state".into()),
        })
    }

    /// A warning, the first time a communication step exceeds the model's delay.
    fn check_delay(&mut self, h: f64) {
        let Phase::Stepping(sim) = &self.phase else { return };
        let Some(delay) = sim.delay().copied() else { return };
        if h > delay.time && !self.delay_warning_given {
            self.delay_warning_given = true;
            self.warnings.push(format!(
                "the communication step h = {} exceeds {}, T = {}: the exchange is no longer exact, the FMU \
                 extrapolates the delayed inputs beyond their last sample; {} (reported once per instance)",
                quantity(h, Some("s")),
                delay.what,
                quantity(delay.time, Some("s")),
                delay.remedy
            ));
        }
    }

    /// The built model, once initialized.
    fn model(&self) -> Option<&M> {
        match &self.phase {
            Phase::Setup { .. } => None,
            Phase::Stepping(sim) => Some(sim.model()),
            Phase::Continuous(c) => Some(&c.model),
        }
    }

    /// A warning, the first time an input exceeds what the model is rated for.
    fn check_inputs(&mut self) {
        if self.input_warning_given {
            return;
        }
        if let Some(w) = self.model().and_then(|m| m.input_warning(&self.inputs)) {
            self.input_warning_given = true;
            self.warnings.push(format!("{w} (reported once per instance)"));
        }
    }

    /// Tunable parameters changed after initialization: the model goes on from its state
    /// with `params` (the layer has refused fixed parameters; the model checks bounds and
    /// consistency); a refused set changes nothing.
    fn tune(&mut self, params: &M::Params) -> Result<(), String> {
        match &mut self.phase {
            Phase::Setup { preview } => {
                *preview = None;
                Ok(())
            }
            Phase::Stepping(sim) => sim.set_params(params.clone()).map_err(|e| format!("{e}; nothing was set")),
            Phase::Continuous(c) => {
                c.model = c.model.retune(params.clone()).map_err(|e| format!("{e}; nothing was set"))?;
                Ok(())
            }
        }
    }

    /// What the importer can do about a step that stopped this way.
    fn advice(&self, e: &SimError) -> Option<String> {
        let (Cause::Solver(SolverError::TooManySteps { .. }), Some(vr)) = (&e.cause, M::MAX_STEPS) else {
            return None;
        };
        let name = M::variable(BaseType::Integer, vr).map_or("the step limit", |v| v.name);
        let max = self.params.integer(vr).unwrap_or(0);
        Some(format!(
            "more than {name} = {max} integrator steps; take smaller communication steps or raise it \
             (it is tunable: restore an FMU state from before the failure and set it)"
        ))
    }
}

impl<M: Exported> FmuModel for OdeFmu<M> {
    const MODEL_IDENTIFIER: &'static str = M::MODEL_IDENTIFIER;
    const GUID: &'static str = M::GUID;
    const STATES: usize = M::STATES;

    fn variables() -> &'static [VariableInfo] {
        M::variables()
    }

    fn variable(base: BaseType, vr: u32) -> Option<&'static VariableInfo> {
        M::variable(base, vr)
    }

    fn new() -> Self {
        OdeFmu {
            params: M::Params::default(),
            t0: M::DEFAULT_START_TIME,
            inputs: M::Inputs::default(),
            input_slopes: M::Inputs::ZERO,
            inputs_unapplied: false,
            phase: Phase::Setup { preview: None },
            input_warning_given: false,
            delay_warning_given: false,
            warnings: Vec::new(),
            tolerance_set: false,
            event_entry: None,
        }
    }

    fn set_start_time(&mut self, t0: f64) {
        self.t0 = t0;
        self.phase = Phase::Setup { preview: None };
    }

    /// The experiment's tolerance becomes the tolerance parameter unless the importer set
    /// that with fmi2SetReal; outside its bounds it is clamped to them, with a warning.
    fn set_tolerance(&mut self, tolerance: f64) -> String {
        let Some(v) = M::TOLERANCE.and_then(|vr| M::variable(BaseType::Real, vr)) else {
            return format!("relative tolerance {} (not used by this model)", number(tolerance));
        };
        if self.tolerance_set {
            let set = self.params.real(v.vr).unwrap_or(f64::NAN);
            return format!(
                "relative tolerance {} not used: {} = {} was set with fmi2SetReal and wins",
                number(tolerance),
                v.name,
                number(set)
            );
        }
        let (lo, hi) = (v.min.unwrap_or(0.0), v.max.unwrap_or(f64::INFINITY));
        let used = tolerance.clamp(lo, hi);
        if used != tolerance {
            self.warnings.push(format!(
                "the relative tolerance {} is outside the integrator's range [{}, {}] ({}'s bounds); it uses {}",
                number(tolerance),
                number(lo),
                number(hi),
                v.name,
                number(used)
            ));
        }
        // Within bounds and finite: setting cannot fail.
        let _ = self.params.set_real(v.vr, used);
        self.phase = Phase::Setup { preview: None };
        format!("relative tolerance {} (used by the integrator as {})", number(used), v.name)
    }

    fn initialize(&mut self, interface: Interface) -> Result<(), String> {
        let sim = match std::mem::replace(&mut self.phase, Phase::Setup { preview: None }) {
            Phase::Setup { preview: Some(preview) } => preview,
            _ => self.build()?,
        };
        self.phase = match interface {
            Interface::CoSimulation => {
                self.inputs_unapplied = self.input_slopes != M::Inputs::ZERO;
                Phase::Stepping(sim)
            }
            Interface::ModelExchange => {
                if let Some(delay) = sim.delay() {
                    return Err(format!(
                        "Model Exchange cannot carry {}: the importer's solver integrates without communication \
                         points, at which the delayed samples are taken; use co-simulation for it",
                        delay.what
                    ));
                }
                Phase::Continuous(Continuous::new(sim.model().clone(), sim.time(), sim.state().to_vec()))
            }
        };
        self.check_inputs();
        Ok(())
    }

    fn interface(&self) -> Option<Interface> {
        match self.phase {
            Phase::Setup { .. } => None,
            Phase::Stepping(_) => Some(Interface::CoSimulation),
            Phase::Continuous(_) => Some(Interface::ModelExchange),
        }
    }

    fn time(&self) -> f64 {
        match &self.phase {
            Phase::Setup { .. } => self.t0,
            Phase::Stepping(sim) => sim.time(),
            Phase::Continuous(c) => c.t,
        }
    }

    /// Inputs extrapolated with their derivatives stay within their bounds over the step
    /// (linear: it suffices to check the end), as fmi2SetReal would require of them.
    fn check_step(&self, t_end: f64) -> Result<(), String> {
        if !matches!(self.phase, Phase::Stepping(_)) || self.input_slopes == M::Inputs::ZERO {
            return Ok(());
        }
        let dt = t_end - self.time();
        for (i, &vr) in M::INPUTS.iter().enumerate() {
            let (u, du) = (self.inputs.at(i), self.input_slopes.at(i));
            if du == 0.0 {
                continue;
            }
            let v = lookup::<M>(BaseType::Real, vr)?;
            let end = u + du * dt;
            if !end.is_finite() {
                return Err(format!(
                    "{} extrapolated with the derivative {du:e} /s is not finite at the end of the step",
                    v.name
                ));
            }
            v.check_bounds(end)
                .map_err(|e| format!("extrapolated with the derivative {du:e} /s to the end of the step, {e}"))?;
        }
        Ok(())
    }

    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    fn do_step(&mut self, t_end: f64) -> Result<(), Failure> {
        self.check_delay(t_end - self.time());
        let Phase::Stepping(sim) = &mut self.phase else {
            return Err("not initialized for co-simulation".into());
        };
        if self.inputs_unapplied {
            sim.set_inputs(self.inputs, self.input_slopes);
        }
        let extrapolated = self.input_slopes != M::Inputs::ZERO;
        let result = sim.advance(t_end);
        // Derivatives apply to one step; after an extrapolated step the next one holds
        // the values reached unless the importer sets new ones.
        self.input_slopes = M::Inputs::ZERO;
        self.inputs = sim.inputs();
        self.inputs_unapplied = extrapolated;
        // Extrapolated linearly, an input is largest in magnitude at an end of the step.
        self.check_inputs();
        result.map_err(|error| Failure::Stopped { advice: self.advice(&error), error })
    }

    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        let (mut outputs, mut locals) = (None, None);
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup::<M>(BaseType::Real, vr)?;
            *value = match v.causality {
                Causality::Parameter => self.params.real(vr),
                Causality::Input => position(M::INPUTS, vr).map(|i| self.inputs.at(i)),
                Causality::Output | Causality::CalculatedParameter => {
                    if outputs.is_none() {
                        outputs = Some(self.outputs_now()?);
                    }
                    position(M::OUTPUTS, vr).zip(outputs).map(|(i, y)| y.at(i))
                }
                Causality::Local => {
                    if locals.is_none() {
                        locals = Some(states::Locals::new::<M>(&self.point()?));
                    }
                    locals.as_ref().and_then(|l| l.get::<M>(vr))
                }
            }
            .ok_or_else(|| format!("{} has no value", v.name))?;
        }
        Ok(())
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        let (mut params, mut inputs) = (self.params.clone(), self.inputs);
        let (mut params_changed, mut tolerance_set) = (false, self.tolerance_set);
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = lookup::<M>(BaseType::Real, vr)?;
            match v.causality {
                Causality::Parameter => {
                    params.set_real(vr, value)?;
                    params_changed = true;
                    tolerance_set |= Some(vr) == M::TOLERANCE;
                }
                Causality::Input => {
                    let i = position(M::INPUTS, vr).ok_or_else(|| format!("{} is no input", v.name))?;
                    *inputs.at_mut(i) = value;
                }
                Causality::Output => return Err(format!("{} is an output", v.name)),
                Causality::CalculatedParameter => return Err(format!("{} is a calculated parameter", v.name)),
                Causality::Local => return Err(format!("{} is a local variable and cannot be set", v.name)),
            }
        }
        if params_changed {
            self.tune(&params)?;
        }
        self.params = params;
        self.inputs = inputs;
        self.tolerance_set = tolerance_set;
        match self.phase {
            Phase::Setup { .. } => self.phase = Phase::Setup { preview: None },
            Phase::Stepping(_) => self.inputs_unapplied = true,
            Phase::Continuous(_) => {}
        }
        self.check_inputs();
        Ok(())
    }

    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), String> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            *value = self.params.integer(vr).ok_or_else(|| format!("unknown Integer value reference {vr}"))?;
        }
        Ok(())
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), String> {
        // Every Integer variable is a parameter; an empty call is legal in any state that
        // allows fmi2SetInteger, and changes nothing.
        if vrs.is_empty() {
            return Ok(());
        }
        let mut params = self.params.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let name = lookup::<M>(BaseType::Integer, vr)?.name;
            params.set_integer(vr, value).map_err(|e| format!("{name}: {e}"))?;
        }
        self.tune(&params)?;
        self.params = params;
        Ok(())
    }

    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), String> {
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            *value = self.params.boolean(vr).ok_or_else(|| format!("unknown Boolean value reference {vr}"))?;
        }
        Ok(())
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        let mut params = self.params.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            params.set_boolean(vr, value)?;
        }
        self.tune(&params)?;
        self.params = params;
        Ok(())
    }

    fn set_input_derivatives(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        let mut slopes = self.input_slopes;
        for (&vr, &value) in vrs.iter().zip(values) {
            let i = position(M::INPUTS, vr).ok_or_else(|| format!("value reference {vr} is no input"))?;
            *slopes.at_mut(i) = value;
        }
        self.input_slopes = slopes;
        self.inputs_unapplied |= matches!(self.phase, Phase::Stepping(_));
        Ok(())
    }

    fn get_output_derivatives(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), String> {
        let Phase::Stepping(sim) = &self.phase else {
            return Err("not initialized for co-simulation".into());
        };
        let d = sim.output_derivatives();
        for (&vr, value) in vrs.iter().zip(values.iter_mut()) {
            let i = position(M::OUTPUTS, vr).ok_or_else(|| format!("value reference {vr} is no output"))?;
            *value = d.at(i);
        }
        Ok(())
    }

    /// Central differences of the outputs and state derivatives at the current state and
    /// inputs, one known at a time (one-sided at an input's bound); exactly zero where
    /// ModelStructure declares no dependency of an output and for inactive states.
    fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Result<(), String> {
        states::directional_derivative::<M>(&self.point()?, unknowns, knowns, seed, out)
    }

    fn set_time(&mut self, t: f64) -> Result<(), String> {
        self.exchange()?.t = t;
        Ok(())
    }

    fn continuous_states(&mut self, x: &mut [f64]) -> Result<(), String> {
        let p = self.point()?;
        exchange::states_out::<M>(p.model, p.x, x);
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), String> {
        let c = self.exchange()?;
        exchange::states_in::<M>(&c.model, x, &mut c.x);
        Ok(())
    }

    fn derivatives(&mut self, dx: &mut [f64]) -> Result<(), String> {
        let inputs = self.inputs;
        if let Phase::Continuous(c) = &mut self.phase {
            c.model.derivatives(&c.x, &inputs, &mut c.rates);
            exchange::states_out::<M>(&c.model, &c.rates, dx);
            return Ok(());
        }
        // Another phase (an instance in Error restored to a state before initialization):
        // the preview's, or the simulation's, derivatives.
        let p = self.point()?;
        let mut rates = vec![0.0; p.x.len()];
        p.model.derivatives(p.x, &inputs, &mut rates);
        exchange::states_out::<M>(p.model, &rates, dx);
        Ok(())
    }

    fn nominals(&self, nominal: &mut [f64]) {
        for (k, n) in nominal.iter_mut().enumerate() {
            *n = M::state_nominal(k);
        }
    }

    fn completed_integrator_step(&mut self) {
        self.check_inputs();
    }

    fn enter_event_mode(&mut self) {
        self.event_entry = Some((self.inputs, self.params.clone()));
    }

    /// An input (every one of continuous variability) or a parameter set in Event Mode to
    /// a value other than it had at fmi2EnterEventMode: the right-hand side jumps there. An
    /// integrator that keeps its history across the event (a multistep method that has
    /// stepped past it, say) would go on with the old inputs until its own time is passed;
    /// reported as new state values, every importer restarts it.
    fn continuous_states_changed(&self) -> bool {
        self.event_entry.as_ref().is_some_and(|(u, p)| *u != self.inputs || *p != self.params)
    }

    fn encode(&self, out: &mut Vec<u8>) {
        codec::encode(self, out)
    }

    fn decode(bytes: &[u8]) -> Result<Self, String> {
        codec::decode(bytes)
    }
}
