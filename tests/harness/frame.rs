//! The serialized FMU state's frame (magic, format version, GUID, payload, CRC-32) and
//! the instance state it records.

use super::St;

/// Width of the frame's checksum (CRC-32, little endian, at the end).
pub const CHECKSUM_LEN: usize = 4;

/// `bytes` with a recomputed checksum (for deliberately altered states), computed with the
/// `crc32fast` crate rather than the FMU's own code.
pub fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    if bytes.len() >= CHECKSUM_LEN {
        let n = bytes.len() - CHECKSUM_LEN;
        let sum = crc32fast::hash(&bytes[..n]);
        bytes[n..].copy_from_slice(&sum.to_le_bytes());
    }
    bytes
}

/// The fields of a serialized state's frame (magic, version, GUID, payload, checksum).
pub struct Frame {
    pub version_at: usize,
    pub guid: std::ops::Range<usize>,
    pub payload: std::ops::Range<usize>,
}

/// The frame of a well-formed serialized state.
pub fn frame(bytes: &[u8]) -> Frame {
    assert_eq!(&bytes[..8], b"FMI2STAT");
    let guid_len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let guid = 16..16 + guid_len;
    let len = u64::from_le_bytes(bytes[guid.end..guid.end + 8].try_into().unwrap()) as usize;
    let payload = guid.end + 8..guid.end + 8 + len;
    assert_eq!(payload.end + CHECKSUM_LEN, bytes.len());
    Frame { version_at: 8, guid, payload }
}

/// The instance state recorded in a serialized state (the payload's first field: the
/// state's flag, [`St::bit`]).
pub fn recorded_state(bytes: &[u8]) -> Option<St> {
    let f = frame(bytes);
    St::from_bit(u32::from_le_bytes(bytes[f.payload.start..f.payload.start + 4].try_into().unwrap()))
}

/// `bytes` with the recorded instance state replaced by `s`, checksum recomputed.
pub fn with_recorded_state(bytes: &[u8], s: St) -> Vec<u8> {
    let f = frame(bytes);
    let mut out = bytes.to_vec();
    out[f.payload.start..f.payload.start + 4].copy_from_slice(&s.bit().to_le_bytes());
    reseal(out)
}
