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
//! checksum       u64 LE    FNV-1a 64 of everything before it
//! ```
//!
//! [`Reader`] and [`Put`] encode the payload's fields (little endian, fixed width).

/// First bytes of every serialized state.
pub const MAGIC: [u8; 8] = *b"FMI2STAT";
/// Version of this layout; bump on any change of the framing or of a payload encoding.
pub const FORMAT_VERSION: u32 = 4;

/// FNV-1a, 64 bit.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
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
    let sum = fnv1a64(&out);
    out.put_u64(sum);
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
        return Err(format!("serialized state format version {version}, this FMU reads version {FORMAT_VERSION}"));
    }
    let guid_len = r.u32()? as usize;
    let their_guid = r.take(guid_len)?;
    let payload_len = r.u64()?;
    let payload_len = usize::try_from(payload_len).map_err(|_| "payload length too large".to_string())?;
    let payload = r.take(payload_len)?;
    let body = bytes.len() - r.remaining();
    let sum = r.u64()?;
    if r.remaining() != 0 {
        return Err(format!("{} bytes after the end of the serialized state", r.remaining()));
    }
    if sum != fnv1a64(&bytes[..body]) {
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

/// Appends fixed-width little-endian fields.
pub trait Put {
    /// One byte.
    fn put_u8(&mut self, v: u8);
    /// u32 LE.
    fn put_u32(&mut self, v: u32);
    /// u64 LE.
    fn put_u64(&mut self, v: u64);
    /// i32 LE.
    fn put_i32(&mut self, v: i32);
    /// f64 as its bits, LE (exact, NaN payloads included).
    fn put_f64(&mut self, v: f64);
    /// A length-prefixed (u64) byte string.
    fn put_bytes(&mut self, v: &[u8]);
}

impl Put for Vec<u8> {
    fn put_u8(&mut self, v: u8) {
        self.push(v);
    }
    fn put_u32(&mut self, v: u32) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_u64(&mut self, v: u64) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_i32(&mut self, v: i32) {
        self.extend_from_slice(&v.to_le_bytes());
    }
    fn put_f64(&mut self, v: f64) {
        self.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    fn put_bytes(&mut self, v: &[u8]) {
        self.put_u64(v.len() as u64);
        self.extend_from_slice(v);
    }
}

/// Reads what [`Put`] wrote; every read past the end is an `Err`.
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// Reads `bytes` from the start.
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, pos: 0 }
    }
    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }
    /// The next `n` bytes.
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if n > self.remaining() {
            return Err(format!(
                "serialized state is truncated ({} bytes where {n} more were expected)",
                self.remaining()
            ));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    /// One byte.
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.array::<1>()?[0])
    }
    /// u32 LE.
    pub fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    /// u64 LE.
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    /// i32 LE.
    pub fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(self.array()?))
    }
    /// f64 from its bits.
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = usize::try_from(self.u64()?).map_err(|_| "length too large".to_string())?;
        self.take(n)
    }
    /// `Err` unless everything was read.
    pub fn finish(self) -> Result<(), String> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(format!("serialized state has {n} unexpected trailing bytes")),
        }
    }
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
        bad[8] = 7;
        assert!(unframe(&bad, GUID).unwrap_err().contains("version 7"));
    }

    #[test]
    fn reader_reads_what_put_wrote() {
        let mut v = Vec::new();
        v.put_u8(7);
        v.put_i32(-3);
        v.put_f64(-0.0);
        v.put_bytes(b"ab");
        let mut r = Reader::new(&v);
        assert_eq!(r.u8().unwrap(), 7);
        assert_eq!(r.i32().unwrap(), -3);
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.bytes().unwrap(), b"ab");
        r.finish().unwrap();
    }
}
