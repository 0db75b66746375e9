//! The simulation's bytes for fmi2SerializeFMUstate: the communication point, inputs and
//! the integrator's memory, which holds the state. The parameters are not part of them: the caller keeps those.

// `!(a >= b)` is meant: NaN times must fail the checks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{Model, Signals, Simulation};
use crate::codec::{Put, Reader};
use crate::solver::Radau5;

impl<M: Model> Simulation<M> {
    /// Append the simulation's communication point, inputs and integrator (which holds the
    /// state) as bytes; [`Simulation::decode`] with the same parameters restores it bit for
    /// bit. The parameters are not part of it: the caller keeps them.
    pub fn encode(&self, out: &mut Vec<u8>) {
        out.put_f64(self.t_out);
        out.put_f64(self.t_inputs);
        out.put_bool(self.inputs_changed);
        for signals in [self.inputs, self.slopes] {
            for i in 0..M::Inputs::LEN {
                out.put_f64(signals.at(i));
            }
        }
        out.put_u64(self.x_out.len() as u64);
        out.put_f64s(&self.x_out);
        if let Some(d) = &self.delays {
            d.encode(out);
        }
        self.solver.encode(out);
    }

    /// Restore a simulation of the model with `params` from [`Simulation::encode`]'s
    /// bytes, checking every field.
    pub fn decode(bytes: &[u8], params: &M::Params) -> Result<Self, String> {
        let mut r = Reader::new(bytes);
        let mut sim = Self::new(params.clone()).map_err(|e| e.to_string())?;
        sim.t_out = r.f64()?;
        sim.t_inputs = r.f64()?;
        sim.inputs_changed = r.bool()?;
        for signals in [&mut sim.inputs, &mut sim.slopes] {
            for i in 0..M::Inputs::LEN {
                *signals.at_mut(i) = r.f64()?;
            }
        }
        let n = r.u64()?;
        if n != sim.model.dim() as u64 {
            return Err(format!("state has {n} entries, the model {}", sim.model.dim()));
        }
        sim.x_out = r.f64s(sim.model.dim(), "state at the communication point")?;
        if let Some(d) = &mut sim.delays {
            d.decode(&mut r)?;
        }
        let mut rest = r.rest();
        let solver = Radau5::decode(&mut rest)?;
        if solver.dim() != sim.x_out.len() || solver.options() != sim.solver.options() {
            return Err("integrator memory does not belong to these parameters".into());
        }
        sim.solver = solver;
        if !rest.is_empty() {
            return Err(format!("{} bytes left over", rest.len()));
        }
        let (inputs, slopes) = (sim.inputs, sim.slopes);
        let finite = [sim.solver.time(), sim.t_out, sim.t_inputs]
            .iter()
            .chain(sim.solver.state())
            .chain(&sim.x_out)
            .copied()
            .chain((0..M::Inputs::LEN).flat_map(|i| [inputs.at(i), slopes.at(i)]))
            .all(f64::is_finite);
        if !finite {
            return Err("non-finite time, input or state".into());
        }
        if !(sim.solver.time() >= sim.t_out) {
            return Err("integrator behind the communication point".into());
        }
        Ok(sim)
    }
}
