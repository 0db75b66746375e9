//! The simulation's bytes for fmi2SerializeFMUstate: times, inputs, state and the
//! integrator's memory. The parameters are not part of them: the caller keeps those.

// `!(a >= b)` is meant: NaN times must fail the checks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{Model, Signals, Simulation};
use crate::solver::Radau5;

impl<M: Model> Simulation<M> {
    /// Append the simulation's time, inputs, state and integrator memory as
    /// bytes; [`Simulation::decode`] with the same parameters restores it bit for
    /// bit. The parameters are not part of it: the caller keeps them.
    pub fn encode(&self, out: &mut Vec<u8>) {
        put_f64(out, self.t);
        put_f64(out, self.t_out);
        put_f64(out, self.t_inputs);
        out.push(u8::from(self.inputs_changed));
        let (inputs, slopes) = (self.inputs, self.slopes);
        for v in (0..M::Inputs::LEN).map(|i| inputs.at(i)).chain((0..M::Inputs::LEN).map(|i| slopes.at(i))) {
            put_f64(out, v);
        }
        out.extend_from_slice(&(self.x.len() as u64).to_le_bytes());
        for &v in self.x.iter().chain(&self.x_out) {
            put_f64(out, v);
        }
        self.solver.encode(out);
    }

    /// Restore a simulation of the model with `params` from [`Simulation::encode`]'s
    /// bytes, checking every field.
    pub fn decode(bytes: &[u8], params: &M::Params) -> Result<Self, String> {
        let mut r = bytes;
        let mut sim = Self::new(params.clone()).map_err(|e| e.to_string())?;
        sim.t = get_f64(&mut r)?;
        sim.t_out = get_f64(&mut r)?;
        sim.t_inputs = get_f64(&mut r)?;
        sim.inputs_changed = match take(&mut r, 1)?[0] {
            0 => false,
            1 => true,
            b => return Err(format!("invalid flag byte {b}")),
        };
        let (mut inputs, mut slopes) = (M::Inputs::ZERO, M::Inputs::ZERO);
        for i in 0..M::Inputs::LEN {
            *inputs.at_mut(i) = get_f64(&mut r)?;
        }
        for i in 0..M::Inputs::LEN {
            *slopes.at_mut(i) = get_f64(&mut r)?;
        }
        sim.inputs = inputs;
        sim.slopes = slopes;
        let n = u64::from_le_bytes(take(&mut r, 8)?.try_into().map_err(|_| "truncated state")?);
        if n != sim.model.dim() as u64 {
            return Err(format!("state has {n} entries, the model {}", sim.model.dim()));
        }
        for v in sim.x.iter_mut().chain(sim.x_out.iter_mut()) {
            *v = get_f64(&mut r)?;
        }
        let solver = Radau5::decode(&mut r)?;
        if solver.dim() != sim.x.len() || solver.options() != sim.solver.options() {
            return Err("integrator memory does not belong to these parameters".into());
        }
        sim.solver = solver;
        if !r.is_empty() {
            return Err(format!("{} bytes left over", r.len()));
        }
        let finite = [sim.t, sim.t_out, sim.t_inputs]
            .iter()
            .chain(&sim.x)
            .chain(&sim.x_out)
            .copied()
            .chain((0..M::Inputs::LEN).flat_map(|i| [inputs.at(i), slopes.at(i)]))
            .all(f64::is_finite);
        if !finite {
            return Err("non-finite time, input or state".into());
        }
        if !(sim.t >= sim.t_out) {
            return Err("integrator behind the communication point".into());
        }
        Ok(sim)
    }
}

fn put_f64(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn take<'a>(r: &mut &'a [u8], n: usize) -> Result<&'a [u8], String> {
    if r.len() < n {
        return Err("truncated state".into());
    }
    let (head, tail) = r.split_at(n);
    *r = tail;
    Ok(head)
}

fn get_f64(r: &mut &[u8]) -> Result<f64, String> {
    Ok(f64::from_le_bytes(take(r, 8)?.try_into().map_err(|_| "truncated state")?))
}
