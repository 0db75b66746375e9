//! The FMU states handed to the importer behind opaque pointers (FMI 2.0's `fmi2FMUstate`,
//! FMI 3.0's `fmi3FMUState`), known by a registry of the live ones instead of guessed from
//! what a pointer points to.
//!
//! Every state this library makes is registered (its address, which ABI's it is, the
//! instance that made it) until it is freed. A pointer the importer passes back is looked
//! up before anything is read through it:
//!
//! - as a state (fmi2SetFMUstate, fmi2SerializeFMUstate, ...): it must be a live state of
//!   that ABI; otherwise fmi2Error, and nothing is read through it;
//! - as the address of a state (fmi2GetFMUstate, fmi2FreeFMUstate, fmi2DeSerializeFMUstate
//!   take an `fmi2FMUstate*`): a live state itself is the importer's mistake, recognised
//!   without reading anything (fmusim 0.0.39 frees its states so); otherwise the pointer is
//!   taken as the address the standard asks for, checked to be non-NULL and aligned, and
//!   the pointer read there must be NULL or a live state.
//!
//! What cannot be checked: an address argument that is neither a live state nor readable
//! memory (the standard's contract is that it is the importer's variable) is read once
//! (eight bytes) before it is refused; the registry remembers the last 4096 states freed,
//! so that one of them passed again is refused without being read. A freed state whose
//! memory a new state reuses is that new state. A state used by one thread while another frees it is the importer's
//! race, as with any FMI object.

use std::collections::BTreeMap;
use std::ffi::c_void;
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Which ABI a state belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Fmi2,
    Fmi3,
}

impl Kind {
    fn describe(self) -> &'static str {
        match self {
            Kind::Fmi2 => "an FMI 2.0 fmi2FMUstate",
            Kind::Fmi3 => "an FMI 3.0 fmi3FMUState",
        }
    }
}

/// A value handed to the importer as an FMU state.
pub trait Handle: Sized {
    /// The ABI it belongs to.
    const KIND: Kind;
    /// What the standard calls it, for messages ("FMUstate", "FMUState").
    const NAME: &'static str;
}

/// What the registry holds of a live state.
struct Entry {
    kind: Kind,
    /// The address of the instance that made it ([`free_owned`]).
    owner: usize,
}

/// The live states, and the addresses of the last states freed (so that a state passed
/// again after it was freed is named so, and not read as an address). It holds heap memory
/// only while states are live: the freed addresses are a ring in static memory.
struct Registry {
    live: BTreeMap<usize, Entry>,
    freed: [usize; FREED_KEPT],
    /// Where the next freed address goes in `freed`.
    next: usize,
}

/// How many freed addresses the registry remembers.
const FREED_KEPT: usize = 4096;

static REGISTRY: Mutex<Registry> = Mutex::new(Registry { live: BTreeMap::new(), freed: [0; FREED_KEPT], next: 0 });

/// The registry (a panic while it was held cannot have left it inconsistent: every update
/// is one map operation).
fn registry() -> MutexGuard<'static, Registry> {
    REGISTRY.lock().unwrap_or_else(PoisonError::into_inner)
}

impl Registry {
    fn insert(&mut self, p: usize, entry: Entry) {
        self.freed.iter_mut().filter(|q| **q == p).for_each(|q| *q = 0);
        self.live.insert(p, entry);
    }

    fn remove(&mut self, p: usize) {
        self.live.remove(&p);
        if self.live.is_empty() {
            // An empty map may keep its last node: nothing stays on the heap.
            self.live = BTreeMap::new();
        }
        self.freed[self.next] = p;
        self.next = (self.next + 1) % FREED_KEPT;
    }
}

/// What the registry says of a pointer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Known {
    /// A live state of the ABI asked about.
    Live,
    /// A live state of the other ABI.
    Other(Kind),
    /// A state freed (recently).
    Freed,
    Unknown,
}

fn known<T: Handle>(p: *const c_void) -> Known {
    let registry = registry();
    match registry.live.get(&(p as usize)) {
        Some(e) if e.kind == T::KIND => Known::Live,
        Some(e) => Known::Other(e.kind),
        None if registry.freed.contains(&(p as usize)) => Known::Freed,
        None => Known::Unknown,
    }
}

/// The number of live states of `T` (for the tests).
pub fn count<T: Handle>() -> usize {
    registry().live.values().filter(|e| e.kind == T::KIND).count()
}

fn not_live<T: Handle>(p: *const c_void, why: Known) -> String {
    match why {
        Known::Other(kind) => format!("{p:?} is {}, not {}; nothing was read through it", kind.describe(), T::KIND.describe()),
        Known::Freed => format!("{p:?} is an {} freed already; nothing was read through it", T::NAME),
        _ => format!(
            "{p:?} is no {} this FMU made and has not freed (freed already, or never made by it); nothing was read through it",
            T::NAME
        ),
    }
}

/// The state behind `p` (an argument that is a state), refused unless `p` is a live state
/// of `T`. A state of another instance of this library is accepted, as its bytes are.
///
/// # Safety
/// Another thread does not free `p` while the reference lives.
pub unsafe fn state<'a, T: Handle>(p: *mut c_void) -> Result<&'a mut T, String> {
    if p.is_null() {
        return Err(format!("{} is NULL", T::NAME));
    }
    match known::<T>(p) {
        Known::Live => Ok(&mut *(p as *mut T)),
        why => Err(not_live::<T>(p, why)),
    }
}

/// What an argument that is the address of a state (`fmi2FMUstate*`) turned out to be.
enum Slot<T> {
    /// The address of a NULL state.
    Empty(*mut *mut c_void),
    /// The address of a live state.
    Holding(*mut *mut c_void, *mut T),
    /// A live state itself, passed where its address belongs.
    Mistaken(*mut T),
}

/// `p` as the address of a state, or why not: see the module's documentation for what is
/// read when.
///
/// # Safety
/// `p` is a live state, NULL, misaligned, or readable and writable (the standard's
/// contract for this argument).
unsafe fn slot<T: Handle>(p: *mut *mut c_void) -> Result<Slot<T>, String> {
    if p.is_null() {
        return Err(format!("the address of the {} is NULL", T::NAME));
    }
    match known::<T>(p as *const c_void) {
        Known::Live => return Ok(Slot::Mistaken(p as *mut T)),
        Known::Unknown => {}
        why => return Err(not_live::<T>(p as *const c_void, why)),
    }
    if !p.is_aligned() {
        return Err(format!(
            "{p:?} is neither a live {} of this FMU nor the address of one (misaligned); nothing was read through it",
            T::NAME
        ));
    }
    let held = *p;
    if held.is_null() {
        return Ok(Slot::Empty(p));
    }
    match known::<T>(held) {
        Known::Live => Ok(Slot::Holding(p, held as *mut T)),
        why => Err(format!("the {} at {p:?}: {}", T::NAME, not_live::<T>(held, why))),
    }
}

/// The warning for a state passed where its address belongs, and what was done.
fn mistaken<T: Handle>(done: &str) -> String {
    format!("the {name} itself was passed where the standard asks for its address ({name}*): {done}", name = T::NAME)
}

/// Stores `value` behind the address `p`: in place when it holds a state already (as both
/// standards allow), else in a new state registered as `owner`'s. `Ok(Some(warning))`: `p`
/// was a state itself, which now holds `value`.
///
/// # Safety
/// As [`slot`].
pub unsafe fn store<T: Handle>(p: *mut *mut c_void, value: T, owner: usize) -> Result<Option<String>, String> {
    match slot::<T>(p)? {
        Slot::Empty(s) => {
            let state = Box::into_raw(Box::new(value));
            registry().insert(state as usize, Entry { kind: T::KIND, owner });
            *s = state as *mut c_void;
            Ok(None)
        }
        Slot::Holding(_, state) => {
            *state = value;
            Ok(None)
        }
        Slot::Mistaken(state) => {
            *state = value;
            Ok(Some(mistaken::<T>("the state was written into that state, in place")))
        }
    }
}

/// Frees the state behind the address `p` (nothing if it is NULL) and sets it to NULL.
/// `Ok(Some(warning))`: `p` was a live state itself; it is freed.
///
/// # Safety
/// As [`slot`]; the state is not used afterwards.
pub unsafe fn free<T: Handle>(p: *mut *mut c_void) -> Result<Option<String>, String> {
    match slot::<T>(p)? {
        Slot::Empty(_) => Ok(None),
        Slot::Holding(s, state) => {
            release(state);
            *s = std::ptr::null_mut();
            Ok(None)
        }
        Slot::Mistaken(state) => {
            release(state);
            Ok(Some(mistaken::<T>("it is freed, and the variable that holds it could not be set to NULL")))
        }
    }
}

/// Unregisters and drops a live state.
///
/// # Safety
/// `state` is a live state of `T`.
unsafe fn release<T: Handle>(state: *mut T) {
    registry().remove(state as usize);
    drop(Box::from_raw(state));
}

/// Frees every live state of `T` that `owner` made (at fmi2FreeInstance: the standard has
/// it free everything its functions allocated); returns how many.
pub fn free_owned<T: Handle>(owner: usize) -> usize {
    let states: Vec<usize> = {
        let mut registry = registry();
        let mine: Vec<usize> =
            registry.live.iter().filter(|(_, e)| e.kind == T::KIND && e.owner == owner).map(|(&p, _)| p).collect();
        for &p in &mine {
            registry.remove(p);
        }
        mine
    };
    for &p in &states {
        // SAFETY: registered by `store` as a Box<T> and just unregistered.
        drop(unsafe { Box::from_raw(p as *mut T) });
    }
    states.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Two(u64);
    impl Handle for Two {
        const KIND: Kind = Kind::Fmi2;
        const NAME: &'static str = "FMUstate";
    }
    struct Three(u64);
    impl Handle for Three {
        const KIND: Kind = Kind::Fmi3;
        const NAME: &'static str = "FMUState";
    }

    #[test]
    fn a_state_of_the_other_abi_is_refused_unread() {
        let mut two: *mut c_void = std::ptr::null_mut();
        unsafe {
            assert_eq!(store(&mut two, Two(2), 1), Ok(None));
            assert_eq!(state::<Two>(two).map(|s| s.0), Ok(2));
            let e = state::<Three>(two).err().unwrap();
            assert!(e.contains("is an FMI 2.0 fmi2FMUstate, not an FMI 3.0 fmi3FMUState"), "{e}");
            // as the address of an FMI 3.0 state: refused, not read
            let e = free::<Three>(two as *mut *mut c_void).unwrap_err();
            assert!(e.contains("nothing was read through it"), "{e}");
            let mut slot = two;
            assert!(free::<Three>(&mut slot).is_err(), "holding an FMI 2.0 state");
            assert_eq!(slot, two);
            assert_eq!(free::<Two>(&mut slot), Ok(None));
            assert!(slot.is_null());
        }
    }

    #[test]
    fn states_are_freed_with_their_owner_only() {
        let (mut a, mut b, mut c) = (std::ptr::null_mut(), std::ptr::null_mut(), std::ptr::null_mut());
        unsafe {
            store(&mut a, Three(1), 0xA0).unwrap();
            store(&mut b, Three(2), 0xB0).unwrap();
            store(&mut c, Two(3), 0xA0).unwrap();
            assert_eq!(free_owned::<Three>(0xA0), 1);
            assert!(state::<Three>(a).err().unwrap().contains("freed already"));
            assert_eq!(state::<Three>(b).map(|s| s.0), Ok(2));
            assert_eq!(state::<Two>(c).map(|s| s.0), Ok(3), "of the other ABI: not this owner's");
            assert_eq!(free::<Three>(b as *mut *mut c_void).map(|w| w.is_some()), Ok(true), "the state itself");
            assert_eq!(free::<Two>(&mut c), Ok(None));
        }
    }
}
