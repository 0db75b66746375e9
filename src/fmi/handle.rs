//! Values handed to the importer behind opaque pointers (the FMU states of FMI 2.0 and
//! FMI 3.0), recognised by a tag when they come back, so that a NULL or foreign pointer is
//! an error instead of undefined behaviour (in as far as reading it is possible at all).

use std::ffi::c_void;

/// A value behind an opaque pointer, with its tag.
pub trait Tagged {
    /// The tag of a live value.
    const TAG: u64;
    /// What the standard calls it, for messages ("FMUstate", "FMUState").
    const NAME: &'static str;
    /// Who makes it, for messages ("this FMU").
    const MAKER: &'static str;
    /// Its tag field.
    fn tag_mut(&mut self) -> &mut u64;
}

/// The value behind `p`, refused if `p` is NULL or carries another tag.
///
/// # Safety
/// `p` is NULL or points to readable memory of at least a `T`.
pub unsafe fn handle_ref<'a, T: Tagged>(p: *mut c_void) -> Result<&'a mut T, String> {
    let Some(value) = (p as *mut T).as_mut() else { return Err(format!("{} is NULL", T::NAME)) };
    if *value.tag_mut() != T::TAG {
        return Err(format!("{} was not made by {}", T::NAME, T::MAKER));
    }
    Ok(value)
}

/// Stores `value` in `*slot`: in place when `*slot` holds one already (as both standards
/// allow), else in a new allocation.
///
/// # Safety
/// `slot` is NULL or writable; `*slot` is NULL or a live value of `T`.
pub unsafe fn store<T: Tagged>(slot: *mut *mut c_void, value: T) -> Result<(), String> {
    let slot = slot.as_mut().ok_or_else(|| format!("{} is NULL", T::NAME))?;
    if slot.is_null() {
        *slot = Box::into_raw(Box::new(value)) as *mut c_void;
    } else {
        *handle_ref::<T>(*slot)? = value;
    }
    Ok(())
}

/// Frees the value in `*slot` (nothing if it is NULL) and sets `*slot` to NULL.
///
/// # Safety
/// As [`store`]; the value is not used afterwards.
pub unsafe fn free<T: Tagged>(slot: *mut *mut c_void) -> Result<(), String> {
    let slot = slot.as_mut().ok_or_else(|| format!("{} is NULL", T::NAME))?;
    if !slot.is_null() {
        let value: *mut T = handle_ref::<T>(*slot)?;
        *(*value).tag_mut() = 0;
        drop(Box::from_raw(value));
        *slot = std::ptr::null_mut();
    }
    Ok(())
}
