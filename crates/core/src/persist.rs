//! A run's values as bytes and back, bit for bit: what the run cache (the application's
//! `run_cache`) keeps on disk so that a second command does not trace, balance and
//! place the cache again.
//!
//! The layout is plain little-endian: integers as they are, floats as their bits (so
//! −0, subnormals and NaN payloads come back exactly), a `Vec` as its length and its
//! items, an `Option` as a tag byte and its value. Nothing is compressed or aligned.
//! Each type writes its own fields beside its definition (the photon map's and the
//! grids' fields are private); this file holds the vocabulary and the primitives.
//! Reading never panics on bad bytes: it answers `None`, and the cache treats the
//! entry as missing.

use glam::{DVec3, Vec3};
use std::time::Duration;

/// A hash of the pipeline's source (every file under crates/core/src, by build.rs): the
/// run cache keys its entries by it as well as by the version.
pub const SOURCE_HASH: &str = env!("PHOTONSCOPE_CORE_SOURCE");

/// Bytes being written: into memory ([`Writer::new`]), or on to a sink in chunks
/// ([`Writer::streaming`]), so that a large value is written out without a second
/// copy of it in memory.
#[derive(Default)]
pub struct Writer<'s> {
    buf: Vec<u8>,
    sink: Option<Sink<'s>>,
    len: u64,
}

/// Where a streaming writer hands its bytes.
type Sink<'s> = &'s mut dyn FnMut(&[u8]);

/// Bytes a streaming writer gathers before it hands them on.
const CHUNK: usize = 1 << 16;

impl Writer<'static> {
    /// An empty writer into memory.
    pub fn new() -> Self {
        Self::default()
    }
}

impl<'s> Writer<'s> {
    /// A writer that hands its bytes to `sink`, in order, in chunks.
    pub fn streaming(sink: &'s mut dyn FnMut(&[u8])) -> Self {
        Writer {
            buf: Vec::with_capacity(CHUNK),
            sink: Some(sink),
            len: 0,
        }
    }

    /// Appends raw bytes.
    pub fn bytes(&mut self, b: &[u8]) {
        self.len += b.len() as u64;
        self.buf.extend_from_slice(b);
        if self.sink.is_some() && self.buf.len() >= CHUNK {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if let Some(s) = self.sink.as_mut() {
            s(&self.buf);
            self.buf.clear();
        }
    }

    /// Hands on what is left and says how many bytes were written in all.
    pub fn finish(mut self) -> u64 {
        self.flush();
        self.len
    }

    /// The bytes written (all of them for a writer into memory).
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

/// Bytes being read, front to back.
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, at: 0 }
    }

    /// The next `n` bytes, or `None` past the end.
    pub fn take_bytes(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.at.checked_add(n)?;
        let b = self.bytes.get(self.at..end)?;
        self.at = end;
        Some(b)
    }

    /// The next `N` bytes as an array.
    pub fn array<const N: usize>(&mut self) -> Option<[u8; N]> {
        self.take_bytes(N)?.try_into().ok()
    }

    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }
}

/// A value that writes itself as bytes and reads itself back exactly.
pub trait Persist: Sized {
    /// Writes the value.
    fn put(&self, w: &mut Writer);
    /// Reads a value written by [`Persist::put`]; `None` when the bytes are not one.
    fn take(r: &mut Reader) -> Option<Self>;
}

/// The bytes of `v`.
pub fn to_bytes<T: Persist>(v: &T) -> Vec<u8> {
    let mut w = Writer::new();
    v.put(&mut w);
    w.into_bytes()
}

/// Writes `v` to `sink` in chunks, and returns its length in bytes.
pub fn stream<T: Persist>(v: &T, sink: &mut dyn FnMut(&[u8])) -> u64 {
    let mut w = Writer::streaming(sink);
    v.put(&mut w);
    w.finish()
}

/// The length of `v`'s bytes, counted without keeping them.
pub fn byte_len<T: Persist>(v: &T) -> u64 {
    stream(v, &mut |_| {})
}

/// The value of `bytes`, when they hold exactly one `T`.
pub fn from_bytes<T: Persist>(bytes: &[u8]) -> Option<T> {
    let mut r = Reader::new(bytes);
    let v = T::take(&mut r)?;
    (r.remaining() == 0).then_some(v)
}

macro_rules! persist_number {
    ($($t:ty),*) => {$(
        impl Persist for $t {
            fn put(&self, w: &mut Writer) {
                w.bytes(&self.to_le_bytes());
            }
            fn take(r: &mut Reader) -> Option<Self> {
                Some(<$t>::from_le_bytes(r.array()?))
            }
        }
    )*};
}

persist_number!(u8, u16, u32, u64, u128, i32);

impl Persist for f32 {
    fn put(&self, w: &mut Writer) {
        self.to_bits().put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(f32::from_bits(u32::take(r)?))
    }
}

impl Persist for f64 {
    fn put(&self, w: &mut Writer) {
        self.to_bits().put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(f64::from_bits(u64::take(r)?))
    }
}

impl Persist for usize {
    fn put(&self, w: &mut Writer) {
        (*self as u64).put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        usize::try_from(u64::take(r)?).ok()
    }
}

impl Persist for bool {
    fn put(&self, w: &mut Writer) {
        (*self as u8).put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        match u8::take(r)? {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }
}

impl Persist for Vec3 {
    fn put(&self, w: &mut Writer) {
        self.to_array().put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(Vec3::from_array(<[f32; 3]>::take(r)?))
    }
}

impl Persist for DVec3 {
    fn put(&self, w: &mut Writer) {
        self.to_array().put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(DVec3::from_array(<[f64; 3]>::take(r)?))
    }
}

impl Persist for Duration {
    fn put(&self, w: &mut Writer) {
        self.as_secs().put(w);
        self.subsec_nanos().put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let secs = u64::take(r)?;
        let nanos = u32::take(r)?;
        (nanos < 1_000_000_000).then(|| Duration::new(secs, nanos))
    }
}

impl<T: Persist, const N: usize> Persist for [T; N] {
    fn put(&self, w: &mut Writer) {
        for v in self {
            v.put(w);
        }
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let v: Vec<T> = (0..N).map(|_| T::take(r)).collect::<Option<_>>()?;
        v.try_into().ok()
    }
}

impl<T: Persist> Persist for Vec<T> {
    fn put(&self, w: &mut Writer) {
        self.len().put(w);
        for v in self {
            v.put(w);
        }
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let n = usize::take(r)?;
        // Every item takes at least one byte: a length beyond the bytes left is damage,
        // refused before it is allocated.
        if n > r.remaining() {
            return None;
        }
        (0..n).map(|_| T::take(r)).collect()
    }
}

impl<T: Persist> Persist for Option<T> {
    fn put(&self, w: &mut Writer) {
        match self {
            None => 0u8.put(w),
            Some(v) => {
                1u8.put(w);
                v.put(w);
            }
        }
    }
    fn take(r: &mut Reader) -> Option<Self> {
        match u8::take(r)? {
            0 => Some(None),
            1 => Some(Some(T::take(r)?)),
            _ => None,
        }
    }
}

impl Persist for String {
    fn put(&self, w: &mut Writer) {
        self.len().put(w);
        w.bytes(self.as_bytes());
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let n = usize::take(r)?;
        String::from_utf8(r.take_bytes(n)?.to_vec()).ok()
    }
}

impl<A: Persist, B: Persist> Persist for (A, B) {
    fn put(&self, w: &mut Writer) {
        self.0.put(w);
        self.1.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some((A::take(r)?, B::take(r)?))
    }
}

impl<A: Persist, B: Persist, C: Persist> Persist for (A, B, C) {
    fn put(&self, w: &mut Writer) {
        self.0.put(w);
        self.1.put(w);
        self.2.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some((A::take(r)?, B::take(r)?, C::take(r)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values come back bit for bit, and bytes that are short, long or out of range
    /// are refused.
    #[test]
    fn values_read_back_exactly_and_bad_bytes_are_refused() {
        let v: (Vec<f32>, Option<String>, Duration) = (
            vec![-0.0, f32::MIN_POSITIVE / 2.0, f32::from_bits(0x7fc0_1234)],
            Some("ε".to_string()),
            Duration::new(3, 999_999_999),
        );
        let b = to_bytes(&v);
        let back: (Vec<f32>, Option<String>, Duration) = from_bytes(&b).unwrap();
        let bits = |x: &[f32]| x.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.0), bits(&v.0));
        assert_eq!((back.1, back.2), (v.1, v.2));
        assert!(from_bytes::<(Vec<f32>, Option<String>, Duration)>(&b[..b.len() - 1]).is_none());
        let mut long = b.clone();
        long.push(0);
        assert!(from_bytes::<(Vec<f32>, Option<String>, Duration)>(&long).is_none());
        assert!(from_bytes::<bool>(&[2]).is_none());
        // A huge length is refused before anything is allocated.
        assert!(from_bytes::<Vec<u8>>(&u64::MAX.to_le_bytes()).is_none());
    }
}
