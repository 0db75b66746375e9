//! The model's continuous states as FMI variables: the local variables of the exported
//! states and their derivatives `der(name)`, and the partial derivatives of
//! fmi2GetDirectionalDerivative.
//!
//! The interface declares the states of the largest configuration; a state the model's
//! configuration does not use is inactive: value 0, derivative 0, and all its partial
//! derivatives 0.

use super::{position, Point};
use crate::fmi::exported::Exported;
use crate::fmi::variable::{BaseType, Causality, VariableInfo};
use crate::simulation::{Model, Signals};

/// The state vector and its time derivative at one instant, for reading local variables.
pub(super) struct Locals {
    x: Vec<f64>,
    dx: Vec<f64>,
    /// Position in `x` of each interface state (`None`: inactive).
    positions: Vec<Option<usize>>,
}

impl Locals {
    /// The state and `x' = f(x, inputs)` at `p`.
    pub(super) fn new<M: Exported>(p: &Point<'_, M>) -> Locals {
        let x = p.x.to_vec();
        let mut dx = vec![0.0; x.len()];
        p.model.derivatives(&x, &p.inputs, &mut dx);
        let positions = (0..M::STATES).map(|k| p.model.state_position(k)).collect();
        Locals { x, dx, positions }
    }

    /// Value of the state or state derivative with this value reference (0 when inactive);
    /// `None` for any other value reference.
    pub(super) fn get<M: Exported>(&self, vr: u32) -> Option<f64> {
        let (k, values) = match (M::state_index(vr), M::derivative_index(vr)) {
            (Some(k), _) => (k, &self.x),
            (None, Some(k)) => (k, &self.dx),
            (None, None) => return None,
        };
        Some(self.positions.get(k).copied().flatten().map_or(0.0, |i| values[i]))
    }
}

/// An unknown of fmi2GetDirectionalDerivative.
#[derive(Clone, Copy)]
enum Unknown {
    /// The output at this position of the outputs.
    Output(&'static VariableInfo, usize),
    /// The derivative of the state at this index; `None` when inactive.
    Rate(Option<usize>),
}

/// A known of fmi2GetDirectionalDerivative.
#[derive(Clone, Copy)]
enum Known {
    /// The input at this position of the inputs.
    Input(&'static VariableInfo, usize),
    /// The state at this index.
    State(usize),
}

fn unknown<M: Exported>(model: &M, vr: u32) -> Result<Unknown, String> {
    match (M::variable(BaseType::Real, vr), M::derivative_index(vr)) {
        (Some(v), _) if matches!(v.causality, Causality::Output | Causality::CalculatedParameter) => {
            Ok(Unknown::Output(v, position(M::OUTPUTS, vr).ok_or("an output without a place")?))
        }
        (_, Some(k)) => Ok(Unknown::Rate(model.state_position(k))),
        _ => Err(format!("unknown {} is neither an output nor a state derivative", name::<M>(vr))),
    }
}

/// The known with value reference `vr`; `None` for an inactive state (a decoupled
/// constant: its column is zero).
fn known<M: Exported>(model: &M, vr: u32) -> Result<Option<Known>, String> {
    match (M::variable(BaseType::Real, vr), M::state_index(vr)) {
        (Some(v), _) if v.causality == Causality::Input => {
            Ok(Some(Known::Input(v, position(M::INPUTS, vr).ok_or("an input without a place")?)))
        }
        (_, Some(k)) => Ok(model.state_position(k).map(Known::State)),
        _ => Err(format!("known {} is neither an input nor a state", name::<M>(vr))),
    }
}

fn name<M: Exported>(vr: u32) -> String {
    M::variable(BaseType::Real, vr).map_or_else(|| format!("value reference {vr}"), |v| v.name.to_string())
}

/// `out[i] = sum_j d(unknown_i)/d(known_j) * seed[j]` at `p`: central differences of the
/// model's derivatives and outputs, one known at a time, with the step
/// `cbrt(eps) * max(|value|, nominal)` (one-sided at an input's bound). Exactly zero where
/// ModelStructure declares no dependency of an output and for inactive states. Works on
/// copies: nothing changes.
pub(super) fn directional_derivative<M: Exported>(
    p: &Point<'_, M>,
    unknowns: &[u32],
    knowns: &[u32],
    seed: &[f64],
    out: &mut [f64],
) -> Result<(), String> {
    let unknowns: Vec<Unknown> = unknowns.iter().map(|&vr| unknown(p.model, vr)).collect::<Result<_, _>>()?;
    let resolved: Vec<Option<Known>> = knowns.iter().map(|&vr| known(p.model, vr)).collect::<Result<_, _>>()?;
    out.fill(0.0);
    let nominal = p.model.nominal();
    for ((&vr, known), &s) in knowns.iter().zip(resolved).zip(seed) {
        let Some(known) = known else { continue };
        if s == 0.0 {
            continue;
        }
        let dependent: Vec<usize> = (0..unknowns.len())
            .filter(|&i| match unknowns[i] {
                Unknown::Output(v, _) => v.depends_on.contains(&vr),
                Unknown::Rate(r) => r.is_some(),
            })
            .collect();
        if dependent.is_empty() {
            continue;
        }
        let (lo, hi) = difference_points(p, known, &nominal)?;
        let at = |z: f64| -> (M::Outputs, Vec<f64>) {
            let (mut x, mut u) = (p.x.to_vec(), p.inputs);
            match known {
                Known::Input(_, i) => *u.at_mut(i) = z,
                Known::State(i) => x[i] = z,
            }
            let mut dx = vec![0.0; x.len()];
            p.model.derivatives(&x, &u, &mut dx);
            (p.model.outputs(&x, &u), dx)
        };
        let ((y_lo, dx_lo), (y_hi, dx_hi)) = (at(lo), at(hi));
        for i in dependent {
            let difference = match unknowns[i] {
                Unknown::Output(_, o) => y_hi.at(o) - y_lo.at(o),
                Unknown::Rate(Some(r)) => dx_hi[r] - dx_lo[r],
                Unknown::Rate(None) => continue,
            };
            out[i] += difference / (hi - lo) * s;
        }
    }
    Ok(())
}

/// The two values of `known` the difference quotient is taken between.
fn difference_points<M: Model>(p: &Point<'_, M>, known: Known, nominal: &[f64]) -> Result<(f64, f64), String> {
    let (value, scale, min, max) = match known {
        Known::Input(v, i) => {
            let u = p.inputs.at(i);
            (u, u.abs().max(v.nominal.unwrap_or(1.0)), v.min, v.max)
        }
        Known::State(i) => (p.x[i], p.x[i].abs().max(nominal[i]), None, None),
    };
    let h = f64::EPSILON.cbrt() * scale;
    Ok(match (min.is_some_and(|m| value - h < m), max.is_some_and(|m| value + h > m)) {
        (true, false) => (value, value + h),
        (false, true) => (value - h, value),
        _ => (value - h, value + h),
    })
}
