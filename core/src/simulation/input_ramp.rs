//! The model with its inputs extrapolated linearly over a step, as the integrator's ODE
//! system.

use super::delay::Delays;
use super::{Model, Signals};
use crate::solver::OdeSystem;

/// A model whose inputs start at `inputs` at time `t0` and change with `slopes`.
pub struct InputRamp<'a, M: Model> {
    /// The model.
    pub model: &'a M,
    /// Inputs at `t0`.
    pub inputs: M::Inputs,
    /// Time derivatives of the inputs.
    pub slopes: M::Inputs,
    /// Time the inputs refer to.
    pub t0: f64,
    /// The model's delay: its delayed inputs come from the samples the importer set.
    pub delay: Option<&'a Delays>,
}

impl<M: Model> InputRamp<'_, M> {
    /// Inputs at time `t`.
    pub fn inputs_at(&self, t: f64) -> M::Inputs {
        let dt = t - self.t0;
        let mut u = self.inputs;
        for i in 0..M::Inputs::LEN {
            *u.at_mut(i) = self.inputs.at(i) + self.slopes.at(i) * dt;
        }
        if let Some(d) = self.delay {
            d.seen(t, &mut u);
        }
        u
    }
}

impl<M: Model> OdeSystem for InputRamp<'_, M> {
    fn dim(&self) -> usize {
        self.model.dim()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.model.derivatives(x, &self.inputs_at(t), dx);
    }
}
