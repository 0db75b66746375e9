//! Model Exchange: the interface's fixed vector of continuous states mapped onto the
//! model's state vector. A state the configuration does not use (a line segment beyond
//! the configured count) reads 0 and has derivative 0: the importer's solver sees a
//! decoupled constant, its Jacobian row and column zero, so the system stays well posed
//! whatever value the importer integrates there.

use super::{Continuous, OdeFmu, Phase};
use crate::fmi::exported::Exported;

impl<M: Exported> OdeFmu<M> {
    /// The Model Exchange state, once initialized for it.
    pub(super) fn exchange(&mut self) -> Result<&mut Continuous<M>, String> {
        match &mut self.phase {
            Phase::Continuous(c) => Ok(c),
            _ => Err("not initialized for Model Exchange".into()),
        }
    }
}

/// The interface's states from the model's state `x`.
pub(super) fn states_out<M: Exported>(model: &M, x: &[f64], out: &mut [f64]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = model.state_position(k).map_or(0.0, |i| x[i]);
    }
}

/// The model's state `x` from the interface's states (inactive ones ignored).
pub(super) fn states_in<M: Exported>(model: &M, states: &[f64], x: &mut [f64]) {
    for (k, &s) in states.iter().enumerate() {
        if let Some(i) = model.state_position(k) {
            x[i] = s;
        }
    }
}
