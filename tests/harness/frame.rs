//! The serialized FMU state's frame (magic, format version, GUID, payload, checksum) and
//! the instance state it records.

use super::St;

/// FNV-1a 64, written independently of the FMU's.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x100000001b3))
}

/// `bytes` with a recomputed checksum (for deliberately altered states).
pub fn reseal(mut bytes: Vec<u8>) -> Vec<u8> {
    if bytes.len() >= 8 {
        let n = bytes.len() - 8;
        let sum = fnv1a64(&bytes[..n]);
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
    assert_eq!(payload.end + 8, bytes.len());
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
