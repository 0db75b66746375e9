//! FMU-state handles passed back wrongly, through the packaged FMU's C ABI (FMI 2.0) and the
//! packaged FMI 3.0 FMU's (tests/fmi3_common): the calls fmusim 0.0.39 makes (`fmi2FreeFMUstate(c,
//! state)`, `fmi3FreeFMUState(c, state)`: the state where its address belongs), pointers
//! that are neither a state nor its address, a state freed twice, a state of another
//! instance, a state after fmi2Reset / fmi3Reset and after its instance was freed.
//!
//! Each test runs in a process of its own (the test binary runs itself again with
//! `BPSV_ISOLATED` naming the test), so that a crash fails that test, not the run.

mod common;
#[macro_use]
mod harness;
mod fmi3_common;

use std::ffi::c_void;
use std::process::Command;
use std::ptr::null_mut;

use fmi3_common as f3;
use harness::*;

/// Runs `case` in a child process (this binary, running only the test `name`); passes if
/// the child does.
fn isolated(name: &str, case: fn()) {
    if std::env::var("BPSV_ISOLATED").as_deref() == Ok(name) {
        return case();
    }
    let out = Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--nocapture", "--test-threads=1"])
        .env("BPSV_ISOLATED", name)
        .output()
        .expect("run the test binary again");
    let report = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{name} in a process of its own: {}\n{report}", out.status);
    assert!(report.contains("1 passed"), "{name} did not run in the child:\n{report}");
}

/// An FMI 2.0 co-simulation instance stepped to 0.1 s with the 40 mA input.
fn stepped() -> Inst {
    let inst = Inst::initialized();
    assert_eq!(inst.set("current", 0.04), OK);
    assert_eq!(inst.step(0.0, 0.1), OK);
    inst
}

/// fmusim's `--final-fmu-state-file`: get, size, serialize, then free with the state itself.
#[test]
fn fmi2_fmusim_frees_with_the_state_itself() {
    isolated("fmi2_fmusim_frees_with_the_state_itself", || {
        let inst = stepped();
        let s = inst.get_state();
        let bytes = inst.serialize(s);
        assert_eq!(call!(fmi2FreeFMUstate(inst.c, s as *mut sys::fmi2FMUstate)), WARNING);
        let (status, _, text) = inst.last();
        assert_eq!(status, WARNING);
        assert!(text.starts_with("fmi2FreeFMUstate: the FMUstate itself was passed where"), "{text}");
        assert!(text.contains("it is freed"), "{text}");
        // it was freed: now it is no live state, refused without being read
        assert_eq!(call!(fmi2SetFMUstate(inst.c, s)), ERROR);
        assert!(inst.last_message().contains("freed already"), "{:?}", inst.last());
        // fmusim's `--initial-fmu-state-file`: deserialize, set, free the same way
        let (status, r) = inst.deserialize(&bytes);
        assert_eq!(status, OK);
        assert_eq!(call!(fmi2SetFMUstate(inst.c, r)), OK);
        assert_eq!(call!(fmi2FreeFMUstate(inst.c, r as *mut sys::fmi2FMUstate)), WARNING);
        assert_eq!(inst.step(0.1, 0.1), OK, "{:?}", inst.last());
    });
}

/// The same mistake in fmi2GetFMUstate and fmi2DeSerializeFMUstate: the state is written in
/// place, with fmi2Warning.
#[test]
fn fmi2_state_itself_as_the_address_in_get_and_deserialize() {
    isolated("fmi2_state_itself_as_the_address_in_get_and_deserialize", || {
        let inst = stepped();
        let s = inst.get_state();
        let at_01 = inst.serialize(s);
        assert_eq!(inst.step(0.1, 0.1), OK);
        assert_eq!(call!(fmi2GetFMUstate(inst.c, s as *mut sys::fmi2FMUstate)), WARNING);
        assert!(inst.last_message().contains("written into that state, in place"), "{:?}", inst.last());
        let at_02 = inst.serialize(s);
        assert_ne!(at_01, at_02, "the state now holds t = 0.2 s");
        let status =
            call!(fmi2DeSerializeFMUstate(inst.c, at_01.as_ptr().cast(), at_01.len(), s as *mut sys::fmi2FMUstate));
        assert_eq!(status, WARNING, "{:?}", inst.last());
        assert_eq!(inst.serialize(s), at_01);
        inst.free_state(s);
    });
}

/// Pointers that are neither a state nor the address of one: fmi2Error with a message, and
/// nothing read through them.
#[test]
fn fmi2_pointers_that_are_no_state_are_refused() {
    isolated("fmi2_pointers_that_are_no_state_are_refused", || {
        let inst = stepped();
        let s = inst.get_state();
        // the address of a variable holding something that is no state
        let mut garbage: [usize; 4] = [0x10, 0xdead_beef_0000, 8, 0];
        let mut fake = garbage.as_mut_ptr() as sys::fmi2FMUstate;
        for p in [garbage.as_mut_ptr() as *mut sys::fmi2FMUstate, &mut fake as *mut _] {
            assert_eq!(call!(fmi2FreeFMUstate(inst.c, p)), ERROR);
            assert!(inst.last_message().contains("nothing was read through it"), "{:?}", inst.last());
            assert_eq!(call!(fmi2GetFMUstate(inst.c, p)), ERROR);
        }
        // as a state: an address of a state, memory of the importer, a wild pointer
        let mut held = s;
        for p in [&mut held as *mut _ as sys::fmi2FMUstate, fake, 0x8 as sys::fmi2FMUstate] {
            assert_eq!(call!(fmi2SetFMUstate(inst.c, p)), ERROR);
            assert!(inst.last_message().contains("nothing was read through it"), "{:?}", inst.last());
            let mut size = 0usize;
            assert_eq!(call!(fmi2SerializedFMUstateSize(inst.c, p, &mut size)), ERROR);
        }
        // misaligned: refused before it is read
        let misaligned = (garbage.as_mut_ptr() as usize + 1) as *mut sys::fmi2FMUstate;
        assert_eq!(call!(fmi2FreeFMUstate(inst.c, misaligned)), ERROR);
        assert!(inst.last_message().contains("misaligned"), "{:?}", inst.last());
        // the real state is untouched by all of it, and so is the instance
        assert_eq!(call!(fmi2SetFMUstate(inst.c, s)), OK);
        assert_eq!(inst.step(0.1, 0.1), OK);
        inst.free_state(s);
        assert_eq!(garbage, [0x10, 0xdead_beef_0000, 8, 0], "nothing written either");
    });
}

/// A state freed twice (through a copy of its pointer): the standard forbids using a freed
/// state; the FMU refuses it with fmi2Error. Freeing NULL (the pointer the first free left)
/// is ignored, as the standard says.
#[test]
fn fmi2_state_freed_twice() {
    isolated("fmi2_state_freed_twice", || {
        let inst = stepped();
        let s = inst.get_state();
        let mut copy = s;
        inst.free_state(s);
        assert_eq!(call!(fmi2FreeFMUstate(inst.c, &mut copy)), ERROR);
        assert!(inst.last_message().contains("freed already"), "{:?}", inst.last());
        assert_eq!(copy, s, "left as it was");
        let mut nothing: sys::fmi2FMUstate = null_mut();
        assert_eq!(call!(fmi2FreeFMUstate(inst.c, &mut nothing)), OK);
        assert_eq!(call!(fmi2FreeFMUstate(inst.c, s as *mut sys::fmi2FMUstate)), ERROR, "freed, even as itself");
    });
}

/// A state of another instance of the same FMU: a full copy, as its bytes are, so set,
/// serialized and freed through any instance of the interface it was taken in (the
/// standard ties a state to no instance); a state of the other interface is refused.
#[test]
fn fmi2_state_of_another_instance() {
    isolated("fmi2_state_of_another_instance", || {
        let a = stepped();
        let s = a.get_state();
        let b = Inst::initialized();
        assert_eq!(call!(fmi2SetFMUstate(b.c, s)), OK, "{:?}", b.last());
        assert_eq!(b.output_bits(), a.output_bits());
        assert_eq!(b.last_successful_time(), 0.1);
        assert_eq!(b.serialize(s), a.serialize(s));
        let me = Inst::model_exchange();
        me.init();
        assert_eq!(call!(fmi2SetFMUstate(me.c, s)), ERROR);
        assert!(me.last_message().contains("co-simulation"), "{:?}", me.last());
        b.free_state(s);
        assert_eq!(call!(fmi2SetFMUstate(a.c, s)), ERROR, "freed through the other instance");
    });
}

/// fmi2Reset returns the instance to the start values; the states the importer holds stay
/// its own (the standard frees them only with the instance): set after the reset, the
/// instance is where it was when the state was taken.
#[test]
fn fmi2_state_after_reset() {
    isolated("fmi2_state_after_reset", || {
        let inst = stepped();
        let s = inst.get_state();
        let before = inst.output_bits();
        assert_eq!(call!(fmi2Reset(inst.c)), OK);
        assert_eq!(call!(fmi2SetFMUstate(inst.c, s)), OK, "{:?}", inst.last());
        assert_eq!(inst.output_bits(), before);
        assert_eq!(inst.step(0.1, 0.1), OK, "{:?}", inst.last());
        inst.free_state(s);
    });
}

/// fmi2FreeInstance frees the states the instance made and the importer did not free (the
/// standard: all memory its functions allocated); using one afterwards is fmi2Error.
#[test]
fn fmi2_state_after_its_instance_is_freed() {
    isolated("fmi2_state_after_its_instance_is_freed", || {
        let a = stepped();
        let s = a.get_state();
        drop(a);
        let b = Inst::initialized();
        assert_eq!(call!(fmi2SetFMUstate(b.c, s)), ERROR);
        let mut p = s;
        assert_eq!(call!(fmi2FreeFMUstate(b.c, &mut p)), ERROR);
        assert_eq!(call!(fmi2FreeFMUstate(b.c, s as *mut sys::fmi2FMUstate)), ERROR);
        assert!(b.last_message().contains("nothing was read through it"), "{:?}", b.last());
    });
}

// --- FMI 3.0 -------------------------------------------------------------------------

fn fmi3_stepped() -> f3::Inst {
    let inst = f3::Inst::at(f3::At::StepMode, false);
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    unsafe {
        assert_eq!(f3::f::fmi3SetFloat64(inst.c, &f3::vr::CURRENT(), 1, &0.04, 1), f3::OK);
        let status = f3::f::fmi3DoStep(inst.c, 0.0, 0.1, true, &mut event, &mut terminate, &mut early, &mut last);
        assert_eq!(status, f3::OK);
    }
    inst
}

fn fmi3_get(inst: &f3::Inst) -> f3::sys::fmi3FMUState {
    let mut s: f3::sys::fmi3FMUState = null_mut();
    assert_eq!(unsafe { f3::f::fmi3GetFMUState(inst.c, &mut s) }, f3::OK);
    assert!(!s.is_null());
    s
}

fn fmi3_last(inst: &f3::Inst) -> (u32, String) {
    let log = inst.log.0.lock().unwrap();
    log.last().map(|m| (m.0, m.2.clone())).unwrap_or_default()
}

/// fmusim's save and restore paths in FMI 3.0: `fmi3FreeFMUState(c, state)`.
#[test]
fn fmi3_fmusim_frees_with_the_state_itself() {
    isolated("fmi3_fmusim_frees_with_the_state_itself", || unsafe {
        let inst = fmi3_stepped();
        let s = fmi3_get(&inst);
        let mut size = 0usize;
        assert_eq!(f3::f::fmi3SerializedFMUStateSize(inst.c, s, &mut size), f3::OK);
        let mut bytes = vec![0u8; size];
        assert_eq!(f3::f::fmi3SerializeFMUState(inst.c, s, bytes.as_mut_ptr(), size), f3::OK);
        assert_eq!(f3::f::fmi3FreeFMUState(inst.c, s as *mut f3::sys::fmi3FMUState), f3::WARNING);
        let (status, text) = fmi3_last(&inst);
        assert_eq!(status, f3::WARNING);
        assert!(text.starts_with("fmi3FreeFMUState: the FMUState itself was passed where"), "{text}");
        assert_eq!(f3::f::fmi3SetFMUState(inst.c, s), f3::ERROR);
        let mut r: f3::sys::fmi3FMUState = null_mut();
        assert_eq!(f3::f::fmi3DeserializeFMUState(inst.c, bytes.as_ptr(), size, &mut r), f3::OK);
        assert_eq!(f3::f::fmi3SetFMUState(inst.c, r), f3::OK);
        assert_eq!(f3::f::fmi3FreeFMUState(inst.c, r as *mut f3::sys::fmi3FMUState), f3::WARNING);
        assert_eq!(inst.time(), 0.1);
    });
}

/// FMI 3.0: no state, freed twice, of another instance, after fmi3Reset, after its
/// instance was freed (as FMI 2.0 above).
#[test]
fn fmi3_wrong_and_stale_states() {
    isolated("fmi3_wrong_and_stale_states", || unsafe {
        let a = fmi3_stepped();
        let s = fmi3_get(&a);
        let mut garbage: [usize; 2] = [0xdead_beef_0000, 0];
        assert_eq!(f3::f::fmi3FreeFMUState(a.c, garbage.as_mut_ptr() as *mut f3::sys::fmi3FMUState), f3::ERROR);
        assert!(fmi3_last(&a).1.contains("nothing was read through it"));
        assert_eq!(f3::f::fmi3SetFMUState(a.c, garbage.as_mut_ptr() as *mut c_void), f3::ERROR);
        // another instance, then after a reset of the first
        let b = f3::Inst::at(f3::At::StepMode, false);
        assert_eq!(f3::f::fmi3SetFMUState(b.c, s), f3::OK);
        assert_eq!(b.time(), 0.1);
        assert_eq!(f3::f::fmi3Reset(a.c), f3::OK);
        assert_eq!(f3::f::fmi3SetFMUState(a.c, s), f3::OK);
        assert_eq!(a.time(), 0.1);
        // freed twice
        let mut copy = s;
        let mut p = s;
        assert_eq!(f3::f::fmi3FreeFMUState(b.c, &mut p), f3::OK);
        assert!(p.is_null());
        assert_eq!(f3::f::fmi3FreeFMUState(a.c, &mut copy), f3::ERROR);
        assert!(fmi3_last(&a).1.contains("freed already"));
        // freed with its instance
        let t = fmi3_get(&b);
        drop(b);
        assert_eq!(f3::f::fmi3SetFMUState(a.c, t), f3::ERROR);
        assert_eq!(garbage, [0xdead_beef_0000, 0]);
    });
}
