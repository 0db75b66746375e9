//! The model's part of a serialized FMU state: the phase, every parameter (in the variable
//! table's order), the start time, inputs and their slopes, then the simulation (after
//! co-simulation initialization) or the time and state the importer set (Model Exchange).

use super::{Continuous, OdeFmu, Phase};
use crate::codec::{Put, Reader};
use crate::fmi::exported::{Exported, ParameterTable};
use crate::fmi::model::FmuModel;
use crate::fmi::variable::{BaseType, Causality, VariableInfo};
use crate::simulation::{Model, Signals, Simulation};

const SETUP: u8 = 0;
const STEPPING: u8 = 1;
const CONTINUOUS: u8 = 2;

fn parameters<M: Exported>() -> impl Iterator<Item = &'static VariableInfo> {
    M::variables().iter().filter(|v| v.causality == Causality::Parameter)
}

pub(super) fn encode<M: Exported>(fmu: &OdeFmu<M>, out: &mut Vec<u8>) {
    out.put_u8(match fmu.phase {
        Phase::Setup { .. } => SETUP,
        Phase::Stepping(_) => STEPPING,
        Phase::Continuous(_) => CONTINUOUS,
    });
    for v in parameters::<M>() {
        match v.base {
            BaseType::Real => out.put_f64(fmu.params.real(v.vr).unwrap_or(f64::NAN)),
            BaseType::Integer => out.put_i32(fmu.params.integer(v.vr).unwrap_or(i32::MIN)),
            BaseType::Boolean => out.put_bool(fmu.params.boolean(v.vr).unwrap_or(false)),
        }
    }
    out.put_f64(fmu.t0);
    for signals in [fmu.inputs, fmu.input_slopes] {
        for i in 0..M::Inputs::LEN {
            out.put_f64(signals.at(i));
        }
    }
    out.put_bool(fmu.inputs_unapplied);
    out.put_bool(fmu.tolerance_set);
    match &fmu.phase {
        Phase::Setup { .. } => {}
        Phase::Stepping(sim) => {
            let mut payload = Vec::new();
            sim.encode(&mut payload);
            out.put_bytes(&payload);
        }
        Phase::Continuous(c) => {
            out.put_f64(c.t);
            out.put_u32(c.x.len() as u32);
            out.put_f64s(&c.x);
        }
    }
}

/// The parameters, finite, as fmi2SetXXX would have them (the model checks the bounds
/// once it is built from them).
fn decode_parameters<M: Exported>(r: &mut Reader<'_>) -> Result<M::Params, String> {
    let mut params = M::Params::default();
    for v in parameters::<M>() {
        let value = match v.base {
            BaseType::Real => {
                let x = r.f64()?;
                params.set_real(v.vr, x)?;
                x
            }
            BaseType::Integer => {
                let i = r.i32()?;
                params.set_integer(v.vr, i).map_err(|e| format!("{}: {e}", v.name))?;
                i as f64
            }
            BaseType::Boolean => {
                params.set_boolean(v.vr, r.bool()?)?;
                continue;
            }
        };
        if !value.is_finite() {
            return Err(format!("serialized state: {} = {value} is not finite", v.name));
        }
    }
    Ok(params)
}

fn decode_inputs<M: Model>(r: &mut Reader<'_>) -> Result<M::Inputs, String> {
    let mut u = M::Inputs::ZERO;
    for i in 0..M::Inputs::LEN {
        *u.at_mut(i) = r.f64()?;
    }
    Ok(u)
}

fn decode_continuous<M: Exported>(r: &mut Reader<'_>, params: &M::Params) -> Result<Continuous<M>, String> {
    let model = M::new(params.clone()).map_err(|e| format!("serialized state: {e}"))?;
    let t = r.f64()?;
    let n = r.u32()? as usize;
    if n != model.dim() {
        return Err(format!("serialized state has {n} states, the model {}", model.dim()));
    }
    let x = r.f64s(n, "state")?;
    if !t.is_finite() || !x.iter().all(|v| v.is_finite()) {
        return Err("serialized state: non-finite time or state".into());
    }
    Ok(Continuous::new(model, t, x))
}

pub(super) fn decode<M: Exported>(bytes: &[u8]) -> Result<OdeFmu<M>, String> {
    let mut r = Reader::new(bytes);
    let tag = r.u8()?;
    let params = decode_parameters::<M>(&mut r)?;
    let t0 = r.f64()?;
    let inputs = decode_inputs::<M>(&mut r)?;
    let input_slopes = decode_inputs::<M>(&mut r)?;
    let inputs_unapplied = r.bool()?;
    let tolerance_set = r.bool()?;
    let phase = match tag {
        SETUP => Phase::Setup { preview: None },
        STEPPING => Phase::Stepping(Simulation::<M>::decode(r.bytes()?, &params)?),
        CONTINUOUS => Phase::Continuous(decode_continuous::<M>(&mut r, &params)?),
        x => return Err(format!("serialized state: phase {x} is none of 0, 1, 2")),
    };
    r.finish()?;
    let mut fmu = OdeFmu::<M>::new();
    fmu.params = params;
    fmu.t0 = t0;
    fmu.inputs = inputs;
    fmu.input_slopes = input_slopes;
    fmu.inputs_unapplied = inputs_unapplied;
    fmu.tolerance_set = tolerance_set;
    fmu.phase = phase;
    Ok(fmu)
}
