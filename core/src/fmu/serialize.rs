//! The byte format of fmi2SerializeFMUstate: versioned and self-checking, so that bytes
//! from another FMU, another interface version, a truncated file or a flipped bit are
//! refused with a message instead of being read as a state.
//!
//! ```text
//! magic          8 bytes   "FMI2STAT"
//! format version u32 LE    FORMAT_VERSION
//! GUID length    u32 LE
//! GUID           bytes     the model description's guid (the interface hash)
//! payload length u64 LE
//! payload        bytes     the instance's own encoding
//! checksum       u32 LE    CRC-32 (IEEE) of everything before it
//! ```
//!
//! The payload's fields are written with [`Put`] and read with [`Reader`], the crate's
//! one byte codec ([`crate::codec`]).

pub use crate::codec::{Put, Reader};

/// First bytes of every serialized state.
pub const MAGIC: [u8; 8] = *b"FMI2STAT";
/// Version of this layout; bump on any change of the framing or of a payload encoding.
/// Version 4: the Model Exchange payload. Version 5: CRC-32 checksum (was FNV-1a 64),
/// the integrator's memory declared field by field (`solver::Radau5::encode`). Version 7:
/// the integrator's memory of carried input jumps (`after_jump`, `jump_cut`). Version 8:
/// the step size to start at after a carried jump (`h_after_jump`, in place of `jump_cut`).
pub const FORMAT_VERSION: u32 = 8;

/// The frame's checksum: CRC-32, which detects every burst error up to 32 bits.
pub fn checksum(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// Frames `payload` for the FMU with `guid`.
pub fn frame(guid: &str, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(payload.len() + guid.len() + 40);
    out.extend_from_slice(&MAGIC);
    out.put_u32(FORMAT_VERSION);
    out.put_u32(guid.len() as u32);
    out.extend_from_slice(guid.as_bytes());
    out.put_u64(payload.len() as u64);
    out.extend_from_slice(payload);
    let sum = checksum(&out);
    out.put_u32(sum);
    out
}

/// The payload of `bytes`, after checking every field of the frame against `guid`.
pub fn unframe<'a>(bytes: &'a [u8], guid: &str) -> Result<&'a [u8], String> {
    let mut r = Reader::new(bytes);
    let magic = r.take(MAGIC.len()).map_err(|_| "not a serialized FMU state: too short".to_string())?;
    if magic != MAGIC {
        return Err("not a serialized FMU state of this FMU (wrong magic bytes)".into());
    }
    let version = r.u32()?;
    if version != FORMAT_VERSION {
        let written_by = if version < FORMAT_VERSION { " (written by an older build of this FMU)" } else { "" };
        return Err(format!(
            "serialized state format version {version}{written_by}, this FMU reads version {FORMAT_VERSION} only"
        ));
    }
    let guid_len = r.u32()? as usize;
    let their_guid = r.take(guid_len)?;
    let payload_len = r.u64()?;
    let payload_len = usize::try_from(payload_len).map_err(|_| "payload length too large".to_string())?;
    let payload = r.take(payload_len)?;
    let body = bytes.len() - r.remaining();
    let sum = r.u32()?;
    if r.remaining() != 0 {
        return Err(format!("{} bytes after the end of the serialized state", r.remaining()));
    }
    if sum != checksum(&bytes[..body]) {
        return Err("serialized state is corrupted (checksum mismatch)".into());
    }
    if their_guid != guid.as_bytes() {
        return Err(format!(
            "serialized state belongs to the FMU with GUID {}, this FMU has GUID {guid}",
            String::from_utf8_lossy(their_guid)
        ));
    }
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GUID: &str = "{00000000-0000-0000-0000-000000000001}";

    #[test]
    fn round_trip() {
        let framed = frame(GUID, b"payload");
        assert_eq!(unframe(&framed, GUID).unwrap(), b"payload");
    }

    #[test]
    fn every_truncation_and_every_bit_flip_is_refused() {
        let framed = frame(GUID, b"some payload bytes");
        for n in 0..framed.len() {
            assert!(unframe(&framed[..n], GUID).is_err(), "truncated to {n}");
        }
        for i in 0..framed.len() * 8 {
            let mut bad = framed.clone();
            bad[i / 8] ^= 1 << (i % 8);
            assert!(unframe(&bad, GUID).is_err(), "bit {i} flipped");
        }
    }

    #[test]
    fn wrong_guid_magic_and_version_are_named() {
        let framed = frame(GUID, b"x");
        assert!(unframe(&framed, "{other}").unwrap_err().contains("GUID"));
        let mut bad = framed.clone();
        bad[0] = b'X';
        assert!(unframe(&bad, GUID).unwrap_err().contains("magic"));
        let mut bad = framed;
        bad[8] = 9;
        assert!(unframe(&bad, GUID).unwrap_err().contains("version 9"));
    }

    #[test]
    fn the_checksum_is_crc32_and_states_of_the_fnv_format_are_refused_by_name() {
        // The standard check value of CRC-32 (IEEE 802.3).
        assert_eq!(checksum(b"123456789"), 0xCBF4_3926);
        let mut old = frame(GUID, b"x");
        old[8..12].copy_from_slice(&4u32.to_le_bytes());
        let message = unframe(&old, GUID).unwrap_err();
        assert!(message.contains("version 4 (written by an older build of this FMU)"), "{message}");
        assert!(message.contains(&format!("reads version {FORMAT_VERSION} only")), "{message}");
    }
}
