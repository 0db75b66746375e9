//! FMU states: get, set, free, serialize, and deserialize real, damaged and forged bytes.

use std::ffi::c_char;
use std::ptr::null_mut;

use super::shadow::{Shadow, Snap};
use super::world::World;
use crate::harness::*;

impl World<'_> {
    pub fn get_fmu_state(&mut self, slot: usize) {
        if !self.snaps.is_empty() && self.rng.chance(0.05) {
            return self.get_into_state_itself(slot);
        }
        let in_place = !self.snaps.is_empty() && self.rng.chance(0.3);
        let null_slot = self.null(0.03);
        let idx = if in_place { self.rng.below(self.snaps.len()) } else { 0 };
        let mut ptr: sys::fmi2FMUstate = if in_place { self.snaps[idx].ptr } else { null_mut() };
        self.record("fmi2GetFMUstate", slot, in_place as u8 as f64, 0.0, 0);
        let status = self.run(slot, F::GetFMUstate, null_slot, |c| {
            call!(fmi2GetFMUstate(c, if null_slot { null_mut() } else { &mut ptr }))
        });
        if status == OK {
            let shadow = self.shadow(slot).clone();
            if in_place {
                if ptr != self.snaps[idx].ptr {
                    self.fail("fmi2GetFMUstate into an existing state moved it".into());
                }
                self.snaps[idx].shadow = shadow;
            } else {
                let owner = self.c(slot);
                self.snaps.push(Snap { ptr, shadow, owner });
            }
        }
    }

    /// fmi2GetFMUstate with a state itself where its address belongs: written in place,
    /// fmi2Warning.
    fn get_into_state_itself(&mut self, slot: usize) {
        let idx = self.rng.below(self.snaps.len());
        let ptr = self.snaps[idx].ptr;
        self.record("fmi2GetFMUstate(state itself)", slot, idx as f64, 0.0, 0);
        let status =
            self.run(slot, F::GetFMUstate, false, |c| call!(fmi2GetFMUstate(c, ptr as *mut sys::fmi2FMUstate)));
        match status {
            WARNING => self.snaps[idx].shadow = self.shadow(slot).clone(),
            ERROR if !allowed(self.interface(slot), F::GetFMUstate, self.shadow(slot).state) => {}
            _ => self.fail(format!("fmi2GetFMUstate(c, state) returned {status}, not fmi2Warning")),
        }
    }

    pub fn set_fmu_state(&mut self, slot: usize) {
        if self.snaps.is_empty() || self.rng.chance(0.05) {
            let foreign = self.foreign.as_mut_ptr() as sys::fmi2FMUstate;
            let p = if self.rng.chance(0.5) { null_mut() } else { foreign };
            self.record("fmi2SetFMUstate(bad)", slot, 0.0, 0.0, 0);
            self.run(slot, F::SetFMUstate, true, |c| call!(fmi2SetFMUstate(c, p)));
            return;
        }
        let idx = self.rng.below(self.snaps.len());
        let ptr = self.snaps[idx].ptr;
        self.record("fmi2SetFMUstate", slot, idx as f64, 0.0, 0);
        // A state of a model built for the other interface is refused.
        let fits = self.snaps[idx].shadow.built.fits(self.interface(slot));
        let status = self.run(slot, F::SetFMUstate, fits == Some(false), |c| call!(fmi2SetFMUstate(c, ptr)));
        if status == OK {
            let shadow = self.snaps[idx].shadow.clone();
            *self.shadow(slot) = shadow;
        } else if fits == Some(true) && allowed(self.interface(slot), F::SetFMUstate, self.shadow(slot).state) {
            self.fail("fmi2SetFMUstate of a valid state refused".into());
        }
    }

    pub fn free_fmu_state(&mut self, slot: usize) {
        match self.rng.below(10) {
            0 => return self.stale_state(slot),
            1 if !self.snaps.is_empty() => return self.free_as_fmusim_does(slot),
            _ => {}
        }
        if self.snaps.is_empty() || self.rng.chance(0.1) {
            let mut p: sys::fmi2FMUstate = null_mut();
            let null_slot = self.rng.chance(0.5);
            self.record("fmi2FreeFMUstate(NULL)", slot, 0.0, 0.0, 0);
            // Freeing NULL is a no-op; a NULL slot is an error.
            self.run(slot, F::FreeFMUstate, null_slot, |c| {
                call!(fmi2FreeFMUstate(c, if null_slot { null_mut() } else { &mut p }))
            });
            return;
        }
        let idx = self.rng.below(self.snaps.len());
        let mut ptr = self.snaps[idx].ptr;
        self.record("fmi2FreeFMUstate", slot, idx as f64, 0.0, 0);
        let status = self.run(slot, F::FreeFMUstate, false, |c| call!(fmi2FreeFMUstate(c, &mut ptr)));
        if status == OK {
            if !ptr.is_null() {
                self.fail("fmi2FreeFMUstate left the pointer".into());
            }
            self.stale.push(self.snaps.swap_remove(idx).ptr);
        }
    }

    /// fmi2FreeFMUstate(c, state), fmusim 0.0.39's call: the state is freed, fmi2Warning.
    fn free_as_fmusim_does(&mut self, slot: usize) {
        let idx = self.rng.below(self.snaps.len());
        let ptr = self.snaps[idx].ptr;
        self.record("fmi2FreeFMUstate(c, state)", slot, idx as f64, 0.0, 0);
        let status =
            self.run(slot, F::FreeFMUstate, false, |c| call!(fmi2FreeFMUstate(c, ptr as *mut sys::fmi2FMUstate)));
        match status {
            WARNING => self.stale.push(self.snaps.swap_remove(idx).ptr),
            ERROR if !allowed(self.interface(slot), F::FreeFMUstate, self.shadow(slot).state) => {}
            _ => self.fail(format!("fmi2FreeFMUstate(c, state) returned {status}, not fmi2Warning")),
        }
    }

    /// A freed state (or, if none, a pointer to importer memory that is no state), as a
    /// state and as the address of one: fmi2Error, nothing read through it.
    fn stale_state(&mut self, slot: usize) {
        let live = |p: sys::fmi2FMUstate, snaps: &[Snap]| snaps.iter().any(|s| s.ptr == p);
        // A new state may have been made where a freed one was: that one is live.
        self.stale.retain(|&p| !live(p, &self.snaps));
        let mut memory = [self.rng.next() as usize & !7 | 8, 0usize];
        let p = match self.stale.is_empty() {
            false => self.stale[self.rng.below(self.stale.len())],
            true if !live(memory[0] as sys::fmi2FMUstate, &self.snaps) => memory.as_mut_ptr() as sys::fmi2FMUstate,
            true => return,
        };
        let mut copy = p;
        self.record("fmi2FreeFMUstate(stale)", slot, 0.0, 0.0, 0);
        self.run(slot, F::FreeFMUstate, true, |c| call!(fmi2FreeFMUstate(c, &mut copy)));
        self.record("fmi2FreeFMUstate(c, stale)", slot, 0.0, 0.0, 0);
        self.run(slot, F::FreeFMUstate, true, |c| call!(fmi2FreeFMUstate(c, p as *mut sys::fmi2FMUstate)));
        self.record("fmi2SetFMUstate(stale)", slot, 0.0, 0.0, 0);
        self.run(slot, F::SetFMUstate, true, |c| call!(fmi2SetFMUstate(c, p)));
        if copy != p {
            self.fail("a refused fmi2FreeFMUstate changed the importer's pointer".into());
        }
    }

    pub fn serialize(&mut self, slot: usize) {
        if self.snaps.is_empty() {
            return self.get_fmu_state(slot);
        }
        let idx = self.rng.below(self.snaps.len());
        let ptr = self.snaps[idx].ptr;
        let mut size = 0usize;
        let null_size = self.null(0.03);
        self.record("fmi2SerializedFMUstateSize", slot, idx as f64, 0.0, 0);
        let status = self.run(slot, F::SerializedFMUstateSize, null_size, |c| {
            call!(fmi2SerializedFMUstateSize(c, ptr, if null_size { null_mut() } else { &mut size }))
        });
        if status != OK {
            return;
        }
        let short = self.rng.chance(0.05);
        let null_buffer = self.rng.chance(0.03);
        let n = if short { self.rng.below(size) } else { size };
        let mut bytes = vec![0u8; n];
        self.record("fmi2SerializeFMUstate", slot, idx as f64, n as f64, size);
        let status = self.run(slot, F::SerializeFMUstate, short || null_buffer, |c| {
            call!(fmi2SerializeFMUstate(c, ptr, maybe_null_mut(null_buffer, bytes.as_mut_ptr() as *mut c_char), n))
        });
        if status == OK {
            let shadow = self.snaps[idx].shadow.clone();
            if self.blobs.len() >= 6 {
                let k = self.rng.below(self.blobs.len());
                self.blobs.swap_remove(k);
            }
            self.blobs.push((bytes, shadow));
        }
    }

    /// A serialized state: real, or damaged in one of many ways. The shadow is known only
    /// for real ones.
    pub fn blob(&mut self) -> (Vec<u8>, Option<Shadow>, bool) {
        if self.blobs.is_empty() || self.rng.chance(0.05) {
            let n = self.rng.below(300);
            return (self.rng.bytes(n), None, false);
        }
        let (real, shadow) = self.blobs[self.rng.below(self.blobs.len())].clone();
        if self.rng.chance(0.3) {
            (real, Some(shadow), true)
        } else {
            self.altered(real, shadow)
        }
    }

    /// `real` damaged: truncated, a bit flipped, bytes replaced, altered and sealed again,
    /// recording another instance state, extended. Whether it may still be valid, and its
    /// shadow where it is the real one still.
    fn altered(&mut self, real: Vec<u8>, shadow: Shadow) -> (Vec<u8>, Option<Shadow>, bool) {
        let r = &mut self.rng;
        match r.below(7) {
            0 => {
                let n = r.below(real.len());
                (real[..n].to_vec(), None, false)
            }
            1 => {
                let mut b = real;
                let bit = r.below(b.len() * 8);
                b[bit / 8] ^= 1 << (bit % 8);
                (b, None, false)
            }
            2 => {
                let mut b = real.clone();
                for _ in 0..1 + r.below(8) {
                    let i = r.below(b.len());
                    b[i] = r.next() as u8;
                }
                // A random byte may be the one that was there.
                let same = b == real;
                (b, same.then_some(shadow), same)
            }
            // Altered and sealed again with a correct checksum: deep in the payload.
            3 | 4 => {
                let mut b = real;
                let f = frame(&b);
                for _ in 0..1 + r.below(3) {
                    let i = f.payload.start + r.below(f.payload.len());
                    if r.chance(0.5) {
                        b[i] ^= 1 << r.below(8);
                    } else {
                        b[i] = r.next() as u8;
                    }
                }
                (reseal(b), None, true)
            }
            5 => (with_recorded_state(&real, *r.pick(&St::ALL)), None, true),
            _ => {
                let mut b = real;
                let extra = r.below(16) + 1;
                b.extend(r.bytes(extra));
                (b, None, false)
            }
        }
    }

    pub fn deserialize(&mut self, slot: usize) {
        let (bytes, shadow, may_be_valid) = self.blob();
        let into_existing = !self.snaps.is_empty() && self.rng.chance(0.3);
        let idx = if into_existing { self.rng.below(self.snaps.len()) } else { 0 };
        let mut ptr: sys::fmi2FMUstate = if into_existing { self.snaps[idx].ptr } else { null_mut() };
        let null_bytes = !bytes.is_empty() && self.null(0.02);
        self.record("fmi2DeSerializeFMUstate", slot, into_existing as u8 as f64, 0.0, bytes.len());
        let status = self.run(slot, F::DeSerializeFMUstate, !may_be_valid || null_bytes, |c| {
            call!(fmi2DeSerializeFMUstate(
                c,
                maybe_null(null_bytes, bytes.as_ptr() as *const c_char),
                bytes.len(),
                &mut ptr
            ))
        });
        if status != OK {
            self.stats.blobs_refused += 1;
            if into_existing && ptr != self.snaps[idx].ptr {
                self.fail("a refused state replaced the slot's state".into());
            }
            if !into_existing && !ptr.is_null() {
                self.fail("a refused state made a state".into());
            }
            if shadow.is_some()
                && !null_bytes
                && allowed(self.interface(slot), F::DeSerializeFMUstate, self.shadow(slot).state)
            {
                self.fail("a real serialized state was refused".into());
            }
            return;
        }
        self.stats.blobs_accepted += 1;
        let recorded = recorded_state(&bytes);
        if !recorded.is_some_and(reachable) {
            self.fail(format!("a state recording {recorded:?} was accepted"));
        }
        let shadow = shadow.unwrap_or_else(|| Shadow::recorded(recorded.unwrap()));
        if into_existing {
            if ptr != self.snaps[idx].ptr {
                self.fail("fmi2DeSerializeFMUstate into an existing state moved it".into());
            }
            self.snaps[idx].shadow = shadow;
        } else {
            let owner = self.c(slot);
            self.snaps.push(Snap { ptr, shadow, owner });
        }
    }
}
