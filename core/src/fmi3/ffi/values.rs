//! fmi3Get/fmi3Set of every type: Float64, Int32, Int64 (the Enumerations), Boolean go to
//! the model; the types it has no variables of (Float32, the other integers, String,
//! Binary) and the clock functions accept no value reference.

use super::{slice, slice_mut, sys, with};
use crate::fmi3::state_machine::Call;
use crate::fmi3::variables::Type;
use crate::fmi3::Fmi3Model;

/// fmi3GetFloat64.
///
/// # Safety
/// As [`with`]; `vr` points to `nvr` values, `value` to `n_values` writable ones.
pub unsafe fn get_float64<M: Fmi3Model>(
    c: sys::fmi3Instance,
    vr: *const u32,
    nvr: usize,
    value: *mut f64,
    n_values: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::Get("Float64"), |inst| {
        inst.get_float64(slice(vr, nvr, "valueReferences")?, slice_mut(value, n_values, "values")?)
    })
}

/// fmi3SetFloat64.
///
/// # Safety
/// As [`get_float64`], `value` readable.
pub unsafe fn set_float64<M: Fmi3Model>(
    c: sys::fmi3Instance,
    vr: *const u32,
    nvr: usize,
    value: *const f64,
    n_values: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::Set("Float64"), |inst| {
        inst.set_float64(slice(vr, nvr, "valueReferences")?, slice(value, n_values, "values")?)
    })
}

/// An integer of the importer's type as the model's i32.
pub trait Integer: Copy {
    /// `None` out of i32's range.
    fn to_i32(self) -> Option<i32>;
    /// From the model's i32.
    fn from_i32(v: i32) -> Self;
}

impl Integer for i32 {
    fn to_i32(self) -> Option<i32> {
        Some(self)
    }
    fn from_i32(v: i32) -> Self {
        v
    }
}

impl Integer for i64 {
    fn to_i32(self) -> Option<i32> {
        i32::try_from(self).ok()
    }
    fn from_i32(v: i32) -> Self {
        i64::from(v)
    }
}

/// fmi3GetInt32 (`ty` Int32) and fmi3GetInt64 (Int64: the Enumerations).
///
/// # Safety
/// As [`get_float64`].
pub unsafe fn get_integer<M: Fmi3Model, I: Integer>(
    c: sys::fmi3Instance,
    ty: Type,
    vr: *const u32,
    nvr: usize,
    value: *mut I,
    n_values: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::Get(ty.name()), |inst| {
        let (vrs, out) = (slice(vr, nvr, "valueReferences")?, slice_mut(value, n_values, "values")?);
        let mut values = vec![0; n_values];
        let status = inst.get_integers(ty, vrs, &mut values)?;
        for (o, v) in out.iter_mut().zip(values) {
            *o = I::from_i32(v);
        }
        Ok(status)
    })
}

/// fmi3SetInt32 and fmi3SetInt64.
///
/// # Safety
/// As [`set_float64`].
pub unsafe fn set_integer<M: Fmi3Model, I: Integer>(
    c: sys::fmi3Instance,
    ty: Type,
    vr: *const u32,
    nvr: usize,
    value: *const I,
    n_values: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::Set(ty.name()), |inst| {
        let values = slice(value, n_values, "values")?;
        let narrow: Option<Vec<i32>> = values.iter().map(|v| v.to_i32()).collect();
        let narrow = narrow.ok_or("a value is outside the range of every variable of this type; nothing was set")?;
        inst.set_integers(ty, slice(vr, nvr, "valueReferences")?, &narrow)
    })
}

/// fmi3GetBoolean.
///
/// # Safety
/// As [`get_float64`].
pub unsafe fn get_boolean<M: Fmi3Model>(
    c: sys::fmi3Instance,
    vr: *const u32,
    nvr: usize,
    value: *mut bool,
    n_values: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::Get("Boolean"), |inst| {
        inst.get_boolean(slice(vr, nvr, "valueReferences")?, slice_mut(value, n_values, "values")?)
    })
}

/// fmi3SetBoolean.
///
/// # Safety
/// As [`set_float64`].
pub unsafe fn set_boolean<M: Fmi3Model>(
    c: sys::fmi3Instance,
    vr: *const u32,
    nvr: usize,
    value: *const bool,
    n_values: usize,
) -> sys::fmi3Status {
    with::<M>(c, Call::Set("Boolean"), |inst| {
        // Read as bytes: a C importer may pass any byte, which is no valid Rust bool.
        let bytes = slice(value as *const u8, n_values, "values")?;
        let values: Vec<bool> = bytes.iter().map(|&b| b != 0).collect();
        inst.set_boolean(slice(vr, nvr, "valueReferences")?, &values)
    })
}

/// fmi3Get/Set of a type the model has no variables of, and the clock, interval and shift
/// functions (no clocks): fmi3OK for no value references, else fmi3Error naming the first.
///
/// # Safety
/// As [`with`]; `vr` points to `nvr` values.
pub unsafe fn no_variables<M: Fmi3Model>(
    c: sys::fmi3Instance,
    call: Call,
    vr: *const u32,
    nvr: usize,
    values_are_null: bool,
) -> sys::fmi3Status {
    with::<M>(c, call, |inst| {
        let vrs = slice(vr, nvr, "valueReferences")?;
        if nvr > 0 && values_are_null {
            return Err("values is NULL".into());
        }
        let ty = match call {
            Call::Get(ty) | Call::Set(ty) => ty,
            _ => "Clock",
        };
        inst.no_variables(ty, vrs)
    })
}
