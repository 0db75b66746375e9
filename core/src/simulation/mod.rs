//! A simulation: a [`Model`], its state, its inputs and the integrator's memory, generic
//! over the model (the valve and the brake are two; [`model`] says what a model offers).
//!
//! This is everything a co-simulation FMU instance holds besides the FMI state machine,
//! as plain data: [`Clone`] is fmi2GetFMUstate, [`Simulation::encode`] and
//! [`Simulation::decode`] are the payload of fmi2SerializeFMUstate. It knows nothing of
//! FMI. (The valve crate's documentation has an example: a 40 mA step of the valve.)

// `!(a >= b)` is meant: NaN times must fail the checks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod codec;
mod delay;
mod error;
mod input_ramp;
pub mod model;

pub use delay::Delays;
pub use error::{Cause, SimError};
pub use input_ramp::InputRamp;
pub use model::{Delay, Model, ModelError, Signals, SolverSettings};

use crate::solver::{Options, Radau5, Statistics};

/// A model with its state, inputs and integrator.
///
/// # Communication points
///
/// The simulation is at a communication point `t_out` with state `x_out`
/// (what [`time`](Self::time), [`state`](Self::state) and the outputs
/// report). Where the inputs were left as they were at the last
/// communication point (same values, or the values their slopes predicted,
/// and the same slopes), nothing happens there, and the integrator does not
/// shorten a step to land on it: it steps on at the size the error control
/// chooses, past `t_out` if need be, and `x_out` comes from the last step's
/// collocation polynomial (order 3 dense output). If inputs then do change at
/// `t_out`, the integrator first integrates again from the start of that step
/// to exactly `t_out` with the old inputs, so the trajectory goes on from an
/// integrated state, never from an interpolated one. Inputs that change at
/// every communication point (a closed loop) make it land on every one, and so
/// does the parameter `solver.communication_points = land`.
///
/// # A delay
///
/// A model with a [`Delay`] (a transmission line to another model) sees its delayed inputs
/// from the samples set at the communication points, `T` late, and its delayed outputs
/// reach the importer `T` late ([`Delays`]). Everything the model needs up to `t + T` is
/// known at `t`: the integrator steps past communication points up to that horizon, and new
/// samples of the delayed inputs are no change of the inputs. While the samples stay the
/// same it steps on beyond the horizon, with the history held; a sample that then differs
/// brings it back to the communication point first, as an input change does.
#[derive(Clone, Debug, PartialEq)]
pub struct Simulation<M: Model> {
    model: M,
    /// The integrator, which holds the state (at its own time, `>= t_out`).
    solver: Radau5,
    /// The communication point and the solution there (the state, or its dense output
    /// when the integrator stepped past the point).
    t_out: f64,
    x_out: Vec<f64>,
    /// The inputs were changed at `t_out` (land on the next communication point).
    inputs_changed: bool,
    /// Inputs at `t_inputs`, and their slopes for linear extrapolation.
    inputs: M::Inputs,
    slopes: M::Inputs,
    t_inputs: f64,
    /// The model's delay and its histories.
    delays: Option<Delays>,
}

/// Time step of the central differences along the trajectory [s].
const DT_OUTPUT_DERIVATIVE: f64 = 1e-8;

impl<M: Model> Simulation<M> {
    /// A simulation of the model with these parameters, at rest at t = 0 with the default
    /// inputs until [`Simulation::initialize`] is called.
    pub fn new(params: M::Params) -> Result<Self, SimError> {
        Self::from_model(M::new(params).map_err(|e| SimError::new(Cause::Model(e), 0.0))?)
    }

    /// A simulation of this assembled model (see [`new`](Self::new)).
    pub fn from_model(model: M) -> Result<Self, SimError> {
        let solver =
            Radau5::new(model.dim(), solver_options(&model)).map_err(|e| SimError::new(Cause::Solver(e), 0.0))?;
        let delays = model.delay().map(Delays::new);
        Ok(Simulation {
            x_out: vec![0.0; model.dim()],
            model,
            solver,
            t_out: 0.0,
            inputs_changed: true,
            inputs: M::Inputs::default(),
            slopes: M::Inputs::ZERO,
            t_inputs: 0.0,
            delays,
        })
    }

    /// The assembled model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Start at `t0` in the equilibrium of `inputs` (held constant before `t0`).
    pub fn initialize(&mut self, t0: f64, inputs: M::Inputs) -> Result<(), SimError> {
        let x = self.model.equilibrium(&inputs).map_err(|e| SimError::new(Cause::Model(e), self.t_out))?;
        self.restart(t0, &x, inputs)
    }

    /// Start at `t0` from the state `x` (of this model's layout, as [`state`](Self::state)
    /// gives it) with `inputs` held: a run restarted from a recorded state, with a fresh
    /// integrator.
    pub fn start_from(&mut self, t0: f64, x: &[f64], inputs: M::Inputs) -> Result<(), SimError> {
        if x.len() != self.x_out.len() || !t0.is_finite() || !x.iter().all(|v| v.is_finite()) {
            let what = format!("a state of {} finite entries at a finite time is needed", self.x_out.len());
            return Err(SimError::new(Cause::Argument(what), self.t_out));
        }
        self.restart(t0, x, inputs)
    }

    /// The state `x` at `t0` with `inputs` held, and a fresh integrator.
    fn restart(&mut self, t0: f64, x: &[f64], inputs: M::Inputs) -> Result<(), SimError> {
        self.solver.reset();
        self.solver.set_state(t0, x).map_err(|e| SimError::new(Cause::Solver(e), self.t_out))?;
        self.x_out.copy_from_slice(x);
        self.t_out = t0;
        self.inputs_changed = true;
        self.inputs = inputs;
        self.slopes = M::Inputs::ZERO;
        self.t_inputs = t0;
        if let Some(d) = &mut self.delays {
            // Before the first sample, the steady state of `x`.
            let before = self.model.steady_delayed_inputs(x, &inputs);
            d.restart(&before, &self.model.outputs(x, &before));
        }
        Ok(())
    }

    /// The model's delay, if it has one.
    pub fn delay(&self) -> Option<&Delay> {
        self.delays.as_ref().map(|d| &d.delay)
    }

    /// The model with the inputs as they are set, as the integrator's ODE system.
    fn ramp(&self) -> InputRamp<'_, M> {
        InputRamp { model: &self.model, inputs: self.inputs, slopes: self.slopes, t0: self.t_inputs, delay: None }
    }

    /// Set the inputs at the current time and their time derivatives, which
    /// extrapolate them linearly over the next [`Simulation::advance`] (zero:
    /// hold). A jump of the values is a discontinuity of the right-hand side
    /// ([`Radau5::jump`]): the integrator keeps its Jacobian and LU factors; a jump
    /// whose effect the error control carries keeps the step size too (the error
    /// test rejects if it must), a larger one restarts from the first step accepted
    /// after the previous jump. A jump or a change of slopes at a point
    /// the integrator has passed first brings it back there (see the type's
    /// documentation). Continuous inputs change nothing but the cached
    /// right-hand side.
    pub fn set_inputs(&mut self, inputs: M::Inputs, slopes: M::Inputs) {
        // Differences at the level of rounding (values recomputed by the importer,
        // slopes as difference quotients of samples) are no change.
        // Inputs the model ignores change nothing, and new samples of delayed inputs nothing
        // that the model sees before t + T.
        let (delays, model) = (self.delays.as_ref(), &self.model);
        let differ = |a: M::Inputs, b: M::Inputs, rel: f64| {
            (0..M::Inputs::LEN).any(|i| {
                (a.at(i) - b.at(i)).abs() > rel * a.at(i).abs().max(b.at(i).abs())
                    && model.reads_input(i)
                    && !delays.is_some_and(|d| d.delays_input(i))
            })
        };
        let jumped = differ(self.inputs(), inputs, 1e-12);
        let changed = jumped || differ(self.slopes, slopes, 1e-9);
        if changed {
            self.catch_up();
        }
        self.inputs_changed |= changed;
        let slopes_changed = slopes != self.slopes;
        self.inputs = inputs;
        self.slopes = slopes;
        self.t_inputs = self.t_out;
        if jumped {
            // The jump's size decides: carried at the step size, or a restart.
            let ramp = InputRamp { model: &self.model, inputs, slopes, t0: self.t_inputs, delay: self.delays.as_ref() };
            self.solver.jump(&ramp);
        } else if slopes_changed {
            // The right-hand side changes with the slopes; the Jacobian stays valid.
            self.solver.invalidate_rhs();
        }
    }

    /// Change parameters at the current communication point (tunable ones, between
    /// steps): the model is assembled again ([`Model::retune`]), the state stays as it
    /// is, and the integrator treats the change like an input jump
    /// ([`Radau5::discontinuity`]), with a fresh Jacobian; it lands on the next
    /// communication point. On `Err` nothing changes.
    pub fn set_params(&mut self, params: M::Params) -> Result<(), SimError> {
        if &params == self.model.params() {
            return Ok(());
        }
        let t_out = self.t_out;
        let model = self.model.retune(params).map_err(|e| SimError::new(Cause::Model(e), t_out))?;
        let options = solver_options(&model);
        options.validate(model.dim()).map_err(|e| SimError::new(Cause::Solver(e), t_out))?;
        self.catch_up();
        // Cannot fail: validated, and the structure is the same.
        self.solver.retune(options).map_err(|e| SimError::new(Cause::Solver(e), t_out))?;
        self.model = model;
        self.solver.discontinuity();
        self.solver.invalidate_jacobian();
        self.inputs_changed = true;
        Ok(())
    }

    /// Bring the integrator back from beyond the communication point to it:
    /// integrate again, with the inputs as they were, from the start of the
    /// step that passed `t_out` to exactly `t_out`. Should that fail (it
    /// repeats a step that succeeded, shortened), go on from the
    /// interpolated state with a fresh integrator.
    fn catch_up(&mut self) {
        if self.solver.time() == self.t_out {
            return;
        }
        let passed = self.solver.last_step_start().is_some_and(|t0| t0 < self.t_out);
        // The start of the step, as the integrator's state.
        let ok = passed && self.solver.rewind_to_last_step_start() && {
            let ramp = InputRamp {
                model: &self.model,
                inputs: self.inputs,
                slopes: self.slopes,
                t0: self.t_inputs,
                delay: self.delays.as_ref(),
            };
            self.solver.integrate_to(&ramp, self.t_out).is_ok() && self.solver.time() == self.t_out
        };
        if !ok {
            self.solver.reset();
            // The communication point's state is finite and of the solver's dimension.
            let _ = self.solver.set_state(self.t_out, &self.x_out);
        }
        self.x_out.copy_from_slice(self.solver.state());
    }

    /// Advance to exactly `t_end` (see the type's documentation for how the
    /// integrator treats communication points). On failure the simulation
    /// stays at its last good state, at [`SimError::time`].
    pub fn advance(&mut self, t_end: f64) -> Result<(), SimError> {
        if !(t_end >= self.t_out) {
            let what = format!("end time {t_end} before the current time");
            return Err(SimError::new(Cause::Argument(what), self.t_out));
        }
        if t_end == self.t_out {
            return Ok(());
        }
        let horizon = self.receive_delayed_inputs();
        let ramp = InputRamp {
            model: &self.model,
            inputs: self.inputs,
            slopes: self.slopes,
            t0: self.t_inputs,
            delay: self.delays.as_ref(),
        };
        let land = self.inputs_changed || self.model.solver_settings().land_on_communication_points;
        let result = match horizon {
            // Inputs changed at t_out: land on t_end, where they may change again; beyond
            // the delay's horizon the delayed inputs are extrapolated, and may change.
            _ if land => self.solver.integrate_to(&ramp, t_end),
            Some(limit) if t_end > limit => self.solver.integrate_to(&ramp, t_end),
            Some(limit) if limit < f64::INFINITY => self.solver.integrate_past_within(&ramp, t_end, limit),
            Some(_) => self.solver.integrate_past(&ramp, t_end),
            None => self.solver.integrate_past(&ramp, t_end),
        };
        if let Err(e) = result {
            // The integrator stays at its last accepted step, before t_end.
            self.t_out = self.solver.time();
            self.x_out.copy_from_slice(self.solver.state());
            return Err(SimError::new(Cause::Solver(e), self.t_out));
        }
        self.inputs_changed = false;
        self.t_out = t_end;
        if self.solver.time() == t_end {
            self.x_out.copy_from_slice(self.solver.state());
        } else if !self.solver.interpolate(t_end, &mut self.x_out) {
            // Cannot happen: the last step covers t_end.
            let what = "no dense output at the communication point".to_string();
            return Err(SimError::new(Cause::Argument(what), t_end));
        }
        self.send_delayed_outputs();
        Ok(())
    }

    /// With a delay: the delayed inputs' sample at the communication point; where the
    /// integrator has stepped beyond what the samples before it fixed, back to the point
    /// (see [`Simulation::catch_up`]). Returns the time up to which the model's inputs are
    /// known: `t_out + T`, unbounded while the samples stay the same.
    fn receive_delayed_inputs(&mut self) -> Option<f64> {
        let inputs = self.inputs();
        // A catch-up integrates again from the start of the integrator's last step.
        let rewind_to = self.solver.last_step_start().unwrap_or(self.t_out).min(self.t_out);
        let d = self.delays.as_mut()?;
        let differs_from = d.receive(self.t_out, &inputs, rewind_to);
        // Samples that follow their extrapolation (a constant one, or a line) are likely to go
        // on doing so: step on beyond t + T, and come back should the next one not.
        let following = d.steady() || differs_from == f64::INFINITY;
        let horizon = if following { f64::INFINITY } else { self.t_out + d.delay.time };
        if self.solver.time() > differs_from {
            self.catch_up();
        }
        Some(horizon)
    }

    /// With a delay: the delayed outputs' sample at the communication point, as the model
    /// computes them from the inputs it sees.
    fn send_delayed_outputs(&mut self) {
        let Some(d) = &self.delays else { return };
        let mut seen = self.inputs();
        d.seen(self.t_out, &mut seen);
        let outputs = self.model.outputs(&self.x_out, &seen);
        if let Some(d) = &mut self.delays {
            d.send(self.t_out, &outputs);
        }
    }

    /// `outputs` at the current time with the delayed ones as the importer sees them.
    fn delivered(&self, mut outputs: M::Outputs) -> M::Outputs {
        if let Some(d) = &self.delays {
            d.deliver(self.t_out, &mut outputs);
        }
        outputs
    }

    /// Current time: the communication point reached [s].
    pub fn time(&self) -> f64 {
        self.t_out
    }

    /// The state vector at the current time.
    pub fn state(&self) -> &[f64] {
        &self.x_out
    }

    /// Inputs at the current time (extrapolated when slopes are set).
    pub fn inputs(&self) -> M::Inputs {
        self.ramp().inputs_at(self.t_out)
    }

    /// Outputs at the current time.
    pub fn outputs(&self) -> M::Outputs {
        self.delivered(self.model.outputs(&self.x_out, &self.inputs()))
    }

    /// Outputs of the current state with other inputs (direct feedthrough).
    pub fn outputs_with_inputs(&self, inputs: &M::Inputs) -> M::Outputs {
        self.delivered(self.model.outputs(&self.x_out, inputs))
    }

    /// Time derivatives of the outputs: central differences along `x' = f(x, u)`
    /// and the input slopes.
    pub fn output_derivatives(&self) -> M::Outputs {
        let n = self.model.dim();
        let u = self.inputs();
        let mut f = vec![0.0; n];
        let mut seen = u;
        if let Some(d) = &self.delays {
            d.seen(self.t_out, &mut seen);
        }
        self.model.derivatives(&self.x_out, &seen, &mut f);
        let h = DT_OUTPUT_DERIVATIVE;
        let shifted = |sign: f64| {
            let x: Vec<f64> = self.x_out.iter().zip(&f).map(|(x, d)| x + sign * h * d).collect();
            let mut shifted_inputs = u;
            for i in 0..M::Inputs::LEN {
                *shifted_inputs.at_mut(i) += sign * h * self.slopes.at(i);
            }
            self.model.outputs(&x, &shifted_inputs)
        };
        let (plus, minus) = (shifted(1.0), shifted(-1.0));
        let mut d = M::Outputs::ZERO;
        for i in 0..M::Outputs::LEN {
            *d.at_mut(i) = (plus.at(i) - minus.at(i)) / (2.0 * h);
        }
        if let Some(delays) = &self.delays {
            delays.deliver_slopes(self.t_out, &mut d);
        }
        d
    }

    /// Work counters of the integrator.
    pub fn stats(&self) -> Statistics {
        self.solver.statistics()
    }
}

/// The integrator's options for a model: its tolerance and work limit, the absolute
/// tolerances from the states' nominal values, the Jacobian's structure.
fn solver_options<M: Model>(model: &M) -> Options {
    let settings = model.solver_settings();
    let mut options = Options::from_nominals(settings.rtol, &model.nominal());
    options.max_steps = settings.max_steps.max(1);
    options.jacobian_pattern = Some(model.jacobian_pattern());
    options
}
