//! The byte codec of the serialized FMU state, shared by the integrator's memory and the
//! FMI layer: fixed-width little-endian fields, `f64` as its IEEE bits (exact, NaN
//! payloads included), flags as one byte `0` or `1`, lengths and indices as `u64`.
//!
//! [`Put`] appends fields to a `Vec<u8>`; [`Reader`] reads them back and refuses, with a
//! message, anything past the end, a flag byte other than `0` or `1`, an index out of
//! range, or a length the remaining bytes cannot hold (checked before anything of that
//! size is allocated). [`Codec`] is a value that writes and reads itself, and
//! [`codec_struct!`](crate::codec_struct) declares a struct whose fields are encoded in
//! the order they are declared, so that each field is named once for its type, its copy
//! and its bytes. Framing (magic, version, checksum) is [`crate::fmi::serialize`]'s.

use nalgebra::Complex;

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
    /// A flag as one byte, `0` or `1`.
    fn put_bool(&mut self, v: bool);
    /// A length-prefixed (u64) byte string.
    fn put_bytes(&mut self, v: &[u8]);
    /// Doubles, without their count.
    fn put_f64s(&mut self, v: &[f64]);
    /// Complex numbers as real and imaginary part each, without their count.
    fn put_complexes(&mut self, v: &[Complex<f64>]);
    /// Indices as u64, without their count.
    fn put_indices(&mut self, v: &[usize]);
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
    fn put_bool(&mut self, v: bool) {
        self.push(u8::from(v));
    }
    fn put_bytes(&mut self, v: &[u8]) {
        self.put_u64(v.len() as u64);
        self.extend_from_slice(v);
    }
    fn put_f64s(&mut self, v: &[f64]) {
        for &x in v {
            self.put_f64(x);
        }
    }
    fn put_complexes(&mut self, v: &[Complex<f64>]) {
        for z in v {
            self.put_f64(z.re);
            self.put_f64(z.im);
        }
    }
    fn put_indices(&mut self, v: &[usize]) {
        for &i in v {
            self.put_u64(i as u64);
        }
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
    /// The bytes not read yet.
    pub fn rest(&self) -> &'a [u8] {
        &self.bytes[self.pos..]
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
    /// The next `count` items of `width` bytes each, checking first that they are there
    /// (so a corrupt count cannot trigger a huge allocation).
    fn items(&mut self, count: usize, width: usize, what: &str) -> Result<&'a [u8], String> {
        let len = count.checked_mul(width).ok_or_else(|| format!("serialized state: bad length of {what}"))?;
        self.take(len).map_err(|e| format!("{e}, reading {what}"))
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
    /// A flag: `Err` for any byte but `0` and `1`.
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("serialized state: invalid flag byte {b}")),
        }
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = usize::try_from(self.u64()?).map_err(|_| "length too large".to_string())?;
        self.take(n)
    }
    /// `n` doubles.
    pub fn f64s(&mut self, n: usize, what: &str) -> Result<Vec<f64>, String> {
        Ok(self.items(n, 8, what)?.chunks_exact(8).map(|c| f64::from_bits(u64_le(c))).collect())
    }
    /// `n` complex numbers.
    pub fn complexes(&mut self, n: usize, what: &str) -> Result<Vec<Complex<f64>>, String> {
        let b = self.items(n, 16, what)?;
        Ok(b.chunks_exact(16)
            .map(|c| Complex::new(f64::from_bits(u64_le(&c[..8])), f64::from_bits(u64_le(&c[8..]))))
            .collect())
    }
    /// `n` indices, each `< bound`.
    pub fn indices(&mut self, n: usize, bound: usize, what: &str) -> Result<Vec<usize>, String> {
        self.items(n, 8, what)?
            .chunks_exact(8)
            .map(|c| {
                let v = u64_le(c);
                usize::try_from(v)
                    .ok()
                    .filter(|&i| i < bound)
                    .ok_or_else(|| format!("serialized state: index {v} out of range in {what}"))
            })
            .collect()
    }
    /// `Err` unless everything was read.
    pub fn finish(self) -> Result<(), String> {
        match self.remaining() {
            0 => Ok(()),
            n => Err(format!("serialized state has {n} unexpected trailing bytes")),
        }
    }
}

fn u64_le(c: &[u8]) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(c);
    u64::from_le_bytes(a)
}

/// A value that writes itself with [`Put`] and reads itself back with [`Reader`].
pub trait Codec: Sized {
    /// Append the value's bytes.
    fn put(&self, out: &mut Vec<u8>);
    /// Read a value written by [`put`](Self::put).
    fn get(r: &mut Reader<'_>) -> Result<Self, String>;
}

impl Codec for f64 {
    fn put(&self, out: &mut Vec<u8>) {
        out.put_f64(*self);
    }
    fn get(r: &mut Reader<'_>) -> Result<Self, String> {
        r.f64()
    }
}

impl Codec for u64 {
    fn put(&self, out: &mut Vec<u8>) {
        out.put_u64(*self);
    }
    fn get(r: &mut Reader<'_>) -> Result<Self, String> {
        r.u64()
    }
}

impl Codec for bool {
    fn put(&self, out: &mut Vec<u8>) {
        out.put_bool(*self);
    }
    fn get(r: &mut Reader<'_>) -> Result<Self, String> {
        r.bool()
    }
}

/// Length-prefixed; the length is checked against the remaining bytes before allocating.
impl Codec for Vec<f64> {
    fn put(&self, out: &mut Vec<u8>) {
        out.put_u64(self.len() as u64);
        out.put_f64s(self);
    }
    fn get(r: &mut Reader<'_>) -> Result<Self, String> {
        let n = r.u64()?;
        let n = usize::try_from(n).map_err(|_| format!("serialized state: length {n} too large"))?;
        r.f64s(n, "a vector")
    }
}

/// A flag, then the value if there is one.
impl<T: Codec> Codec for Option<T> {
    fn put(&self, out: &mut Vec<u8>) {
        out.put_bool(self.is_some());
        if let Some(v) = self {
            v.put(out);
        }
    }
    fn get(r: &mut Reader<'_>) -> Result<Self, String> {
        Ok(if r.bool()? { Some(T::get(r)?) } else { None })
    }
}

/// A struct whose fields are written and read in the order they are declared: each field
/// is named once, for its type, its documentation, its copy (the derives) and its bytes
/// (the generated [`Codec`] implementation). Every field's type must implement [`Codec`].
#[macro_export]
macro_rules! codec_struct {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $( $(#[$field_meta:meta])* $field_vis:vis $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $( $(#[$field_meta])* $field_vis $field: $ty, )*
        }

        impl $crate::codec::Codec for $name {
            fn put(&self, out: &mut Vec<u8>) {
                $( $crate::codec::Codec::put(&self.$field, out); )*
            }
            fn get(r: &mut $crate::codec::Reader<'_>) -> Result<Self, String> {
                Ok($name { $( $field: $crate::codec::Codec::get(r)?, )* })
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    codec_struct! {
        #[derive(Debug, PartialEq)]
        struct Sample {
            a: f64,
            b: Option<f64>,
            c: bool,
            d: Vec<f64>,
            e: u64,
        }
    }

    #[test]
    fn reader_reads_what_put_wrote() {
        let mut v = Vec::new();
        v.put_u8(7);
        v.put_i32(-3);
        v.put_f64(-0.0);
        v.put_bytes(b"ab");
        v.put_bool(true);
        v.put_complexes(&[Complex::new(1.5, -2.0)]);
        v.put_indices(&[4, 0]);
        let mut r = Reader::new(&v);
        assert_eq!(r.u8().unwrap(), 7);
        assert_eq!(r.i32().unwrap(), -3);
        assert_eq!(r.f64().unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.bytes().unwrap(), b"ab");
        assert!(r.bool().unwrap());
        assert_eq!(r.complexes(1, "z").unwrap(), vec![Complex::new(1.5, -2.0)]);
        assert_eq!(r.indices(2, 5, "i").unwrap(), vec![4, 0]);
        r.finish().unwrap();
    }

    #[test]
    fn bad_flags_indices_and_lengths_are_refused() {
        assert!(Reader::new(&[2]).bool().unwrap_err().contains("flag byte 2"));
        let mut v = Vec::new();
        v.put_indices(&[5]);
        assert!(Reader::new(&v).indices(1, 5, "pivots").unwrap_err().contains("index 5 out of range in pivots"));
        // A length far beyond the input is refused before anything is allocated.
        let mut v = Vec::new();
        v.put_u64(u64::MAX / 2);
        assert!(<Vec<f64>>::get(&mut Reader::new(&v)).is_err());
        assert!(Reader::new(&[0; 7]).f64().unwrap_err().contains("truncated"));
    }

    #[test]
    fn a_declared_struct_round_trips_field_by_field() {
        let s = Sample { a: f64::NAN, b: Some(-1.25), c: true, d: vec![1.0, 2.0], e: 9 };
        let mut out = Vec::new();
        s.put(&mut out);
        assert_eq!(out.len(), 8 + 9 + 1 + 8 + 16 + 8);
        let mut r = Reader::new(&out);
        let back = Sample::get(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(back.a.to_bits(), s.a.to_bits());
        assert_eq!((back.b, back.c, &back.d, back.e), (s.b, s.c, &s.d, s.e));
        for n in 0..out.len() {
            assert!(Sample::get(&mut Reader::new(&out[..n])).is_err(), "truncated to {n}");
        }
    }
}
