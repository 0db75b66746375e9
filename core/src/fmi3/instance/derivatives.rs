//! fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative: the partial derivatives of
//! outputs and state derivatives with respect to inputs and states, at the current state
//! and inputs, from the model's directional derivatives. The adjoint product `J^T v` is
//! built column by column from `J e_j`: the model's directional derivative is linear in
//! its seed (a weighted sum of one column per known), so `v^T (J w) = (J^T v)^T w` holds to
//! rounding.

use fmi_sys::fmi3 as sys;

use super::{Instance, OK};
use crate::fmi::variable::{BaseType, Causality};
use crate::fmi3::variables::scalars;
use crate::fmi3::Fmi3Model;

impl<M: Fmi3Model> Instance<M> {
    /// The FMI 2.0 value references of `unknowns` and `knowns`, after checking that the
    /// unknowns are outputs or state derivatives and the knowns inputs or states.
    fn partials(unknowns: &[u32], knowns: &[u32]) -> Result<(Vec<u32>, Vec<u32>), String> {
        let unknowns = scalars::<M>(unknowns, "an unknown")?;
        let knowns = scalars::<M>(knowns, "a known")?;
        let variable =
            |vr| M::variable(BaseType::Real, vr).ok_or_else(|| format!("unknown Float64 value reference {vr}"));
        for &vr in &unknowns {
            let v = variable(vr)?;
            // Calculated parameters are initial unknowns: constants, derivative 0.
            if !matches!(v.causality, Causality::Output | Causality::CalculatedParameter) && v.derivative.is_none() {
                return Err(format!("unknown {} is neither an output nor a state derivative", v.name));
            }
        }
        for &vr in &knowns {
            let v = variable(vr)?;
            let is_state = M::variables().iter().any(|d| d.derivative == Some(vr));
            if v.causality != Causality::Input && !is_state {
                return Err(format!("known {} is neither an input nor a state", v.name));
            }
        }
        Ok((unknowns, knowns))
    }

    /// `Err` unless `n` values were given for `what` with `expected` elements, all finite.
    fn check_vector(what: &str, values: &[f64], expected: usize) -> Result<(), String> {
        if values.len() != expected {
            return Err(format!("n{what} = {}, and the value references given have {expected} values", values.len()));
        }
        match values.iter().position(|s| !s.is_finite()) {
            Some(k) => Err(format!("{what}[{k}] = {} is not finite", values[k])),
            None => Ok(()),
        }
    }

    /// fmi3GetDirectionalDerivative: `sensitivity = J seed`.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<sys::fmi3Status, String> {
        let (unknowns, knowns) = Self::partials(unknowns, knowns)?;
        Self::check_vector("Seed", seed, knowns.len())?;
        if sensitivity.len() != unknowns.len() {
            return Err(format!(
                "nSensitivity = {}, and the unknowns have {} values",
                sensitivity.len(),
                unknowns.len()
            ));
        }
        self.model.directional_derivative(&unknowns, &knowns, seed, sensitivity)?;
        self.finite("fmi3GetDirectionalDerivative", sensitivity)
    }

    /// fmi3GetAdjointDerivative: `sensitivity = J^T seed`, one column `J e_j` per known.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> Result<sys::fmi3Status, String> {
        let (unknowns, knowns) = Self::partials(unknowns, knowns)?;
        Self::check_vector("Seed", seed, unknowns.len())?;
        if sensitivity.len() != knowns.len() {
            return Err(format!("nSensitivity = {}, and the knowns have {} values", sensitivity.len(), knowns.len()));
        }
        let mut column = vec![0.0; unknowns.len()];
        for (s, &known) in sensitivity.iter_mut().zip(&knowns) {
            self.model.directional_derivative(&unknowns, &[known], &[1.0], &mut column)?;
            *s = column.iter().zip(seed).map(|(j, v)| j * v).sum();
        }
        self.finite("fmi3GetAdjointDerivative", sensitivity)
    }

    fn finite(&self, call: &str, values: &[f64]) -> Result<sys::fmi3Status, String> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(OK),
            Some(k) => {
                self.not_finite(call, format!("sensitivity[{k}] is {} (not finite; a seed too large?)", values[k]))
            }
        }
    }
}
