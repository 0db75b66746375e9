//! The variables as FMI 3.0 addresses them: by FMI 3.0 type (Float64, Int32, Enumerations
//! through the Int64 functions, Boolean), with the state arrays as one value reference
//! each, whose values are the elements in order. Each resolves to the FMI 2.0 scalar
//! variables of the same model ([`FmuModel::variable`]), which the model is called with.

use super::Fmi3Model;
use crate::fmi::variable::{BaseType, VariableInfo};

/// The FMI 3.0 types of the model's variables and the functions they go through.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// fmi3GetFloat64 / fmi3SetFloat64 (FMI 2.0 Real).
    Float64,
    /// fmi3GetInt32 / fmi3SetInt32 (FMI 2.0 Integer).
    Int32,
    /// fmi3GetInt64 / fmi3SetInt64: Enumerations.
    Int64,
    /// fmi3GetBoolean / fmi3SetBoolean.
    Boolean,
}

impl Type {
    /// "Float64", ...: the suffix of its functions.
    pub fn name(self) -> &'static str {
        match self {
            Type::Float64 => "Float64",
            Type::Int32 => "Int32",
            Type::Int64 => "Int64",
            Type::Boolean => "Boolean",
        }
    }

    /// The FMI 2.0 functions of the variables of this type.
    pub fn base(self) -> BaseType {
        match self {
            Type::Float64 => BaseType::Real,
            Type::Int32 | Type::Int64 => BaseType::Integer,
            Type::Boolean => BaseType::Boolean,
        }
    }

    /// Whether `v` (of the matching base type) is of this FMI 3.0 type: Integer variables
    /// are Int32, Enumerations (a declared type name) go through Int64.
    fn holds(self, v: &VariableInfo) -> bool {
        match self {
            Type::Int32 => v.type_name == "Integer",
            Type::Int64 => v.type_name != "Integer",
            Type::Float64 | Type::Boolean => true,
        }
    }
}

/// One value of an fmi3Get/Set call: the independent variable or an FMI 2.0 variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Element {
    /// `time`.
    Time,
    /// The FMI 2.0 variable with this value reference.
    Scalar(u32),
}

/// The number of elements behind FMI 3.0 value reference `vr`: the array's length, or 1.
fn array_len<M: Fmi3Model>(vr: u32) -> Option<usize> {
    M::ARRAYS.iter().find(|&&(first, _)| first == vr).map(|&(_, n)| n)
}

/// Whether `vr` is an element of an array after its first: no FMI 3.0 value reference.
fn inside_array<M: Fmi3Model>(vr: u32) -> bool {
    M::ARRAYS.iter().any(|&(first, n)| vr > first && vr < first + n as u32)
}

/// The FMI 2.0 variable that FMI 3.0 value reference `vr` of type `ty` starts at.
pub fn lookup<M: Fmi3Model>(ty: Type, vr: u32) -> Result<&'static VariableInfo, String> {
    M::variable(ty.base(), vr)
        .filter(|v| ty.holds(v) && !inside_array::<M>(vr))
        .ok_or_else(|| format!("unknown {} value reference {vr}", ty.name()))
}

/// The elements of `vrs` in order (an array expands to its elements), `Err` naming an
/// unknown value reference.
pub fn elements<M: Fmi3Model>(ty: Type, vrs: &[u32]) -> Result<Vec<Element>, String> {
    let mut out = Vec::with_capacity(vrs.len());
    for &vr in vrs {
        if ty == Type::Float64 && vr == M::TIME_VR {
            out.push(Element::Time);
            continue;
        }
        lookup::<M>(ty, vr)?;
        let n = array_len::<M>(vr).unwrap_or(1) as u32;
        out.extend((vr..vr + n).map(Element::Scalar));
    }
    Ok(out)
}

/// The FMI 2.0 value references of `vrs` (an array expands to its elements); `time` is
/// refused with `what` ("a known", ...).
pub fn scalars<M: Fmi3Model>(vrs: &[u32], what: &str) -> Result<Vec<u32>, String> {
    elements::<M>(Type::Float64, vrs)?
        .into_iter()
        .map(|e| match e {
            Element::Scalar(vr) => Ok(vr),
            Element::Time => Err(format!("time cannot be {what}")),
        })
        .collect()
}

/// `Err` unless the caller's `nValues` equals the number of elements.
pub fn check_count(n_values: usize, elements: usize) -> Result<(), String> {
    if n_values == elements {
        Ok(())
    } else {
        Err(format!("nValues = {n_values}, and the value references given have {elements} values"))
    }
}
