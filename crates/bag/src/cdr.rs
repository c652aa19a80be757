//! CDR, the serialization of ROS 2 messages on the wire and in bags (OMG DDS-XTypes "XCDR1",
//! plain CDR): a 4-byte encapsulation header, then the fields in order, each primitive
//! aligned to its own size (counted from the end of the header), strings as a `uint32`
//! length counting the closing NUL, sequences as a `uint32` count then the elements.
//!
//! [`CdrWriter`] writes little-endian (what every ROS 2 middleware on x86 and ARM writes);
//! [`CdrReader`] reads either byte order, as the header says.

/// The encapsulation header of little-endian plain CDR (`CDR_LE`).
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];
/// The encapsulation header of big-endian plain CDR (`CDR_BE`).
pub const CDR_BE: [u8; 4] = [0x00, 0x00, 0x00, 0x00];

/// Why a CDR message could not be decoded: the field at fault and where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("field `{field}` at byte {offset}: {kind}")]
pub struct CdrError {
    /// The field being read, as a path (`points[3].positions`).
    pub field: String,
    /// Byte offset in the message (header included) where it starts.
    pub offset: usize,
    /// What was wrong.
    pub kind: CdrErrorKind,
}

/// What was wrong with a CDR field.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum CdrErrorKind {
    /// The message is shorter than the 4-byte encapsulation header.
    #[error("the message has {0} bytes, fewer than the 4 of the CDR header")]
    NoHeader(usize),
    /// An encapsulation other than plain CDR (e.g. XCDR2 or a parameter list).
    #[error("encapsulation {0:#06x} is not plain CDR (0x0000 big-endian or 0x0001 little-endian)")]
    Encapsulation(u16),
    /// The message ends inside the field.
    #[error("the message ends: {need} bytes needed, {left} left")]
    End {
        /// Bytes the field needs.
        need: usize,
        /// Bytes left in the message.
        left: usize,
    },
    /// A string without its closing NUL, or with a zero length.
    #[error("a string must end with NUL and count it in its length")]
    Unterminated,
    /// A string that is not UTF-8.
    #[error("the string is not UTF-8")]
    NotUtf8,
    /// A sequence longer than the bytes left could hold.
    #[error("a sequence of {count} elements of {size} bytes cannot fit in the {left} bytes left")]
    TooLong {
        /// Elements the sequence says it holds.
        count: u32,
        /// Smallest size of one element, bytes.
        size: usize,
        /// Bytes left.
        left: usize,
    },
    /// A field whose value the message type does not allow.
    #[error("{0}")]
    Value(String),
}

impl CdrError {
    /// The same error with `outer` prefixed to its field path (`points[3]` + `positions`).
    pub fn within(mut self, outer: &str) -> CdrError {
        self.field = if self.field.is_empty() {
            outer.to_string()
        } else {
            format!("{outer}.{}", self.field)
        };
        self
    }
}

/// Writes one message in little-endian plain CDR.
#[derive(Debug, Clone)]
pub struct CdrWriter {
    buf: Vec<u8>,
}

impl Default for CdrWriter {
    fn default() -> Self {
        CdrWriter::new()
    }
}

impl CdrWriter {
    /// A message with its encapsulation header written.
    pub fn new() -> CdrWriter {
        CdrWriter::with_capacity(64)
    }

    /// [`CdrWriter::new`] with room for `n` bytes of fields.
    pub fn with_capacity(n: usize) -> CdrWriter {
        let mut buf = Vec::with_capacity(n + 4);
        buf.extend_from_slice(&CDR_LE);
        CdrWriter { buf }
    }

    /// Pads with zeros to a multiple of `n` bytes from the end of the header.
    fn align(&mut self, n: usize) {
        let pos = self.buf.len() - 4;
        let pad = (n - pos % n) % n;
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// An `uint8` (also `byte`, `char`, `bool` as 0/1).
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// An `uint32`.
    pub fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// An `int32`.
    pub fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `float64`.
    pub fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    /// A `string`.
    pub fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// A sequence's element count.
    pub fn count(&mut self, n: usize) {
        self.u32(n as u32);
    }

    /// A `uint8[]`.
    pub fn bytes(&mut self, b: &[u8]) {
        self.count(b.len());
        self.buf.extend_from_slice(b);
    }

    /// A `float64[]`.
    pub fn f64s(&mut self, v: &[f64]) {
        self.count(v.len());
        for &x in v {
            self.f64(x);
        }
    }

    /// A `string[]`.
    pub fn strings(&mut self, v: &[String]) {
        self.count(v.len());
        for s in v {
            self.string(s);
        }
    }

    /// The message: header and fields.
    pub fn finish(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads one plain-CDR message, either byte order; every read names its field for errors.
#[derive(Debug, Clone)]
pub struct CdrReader<'a> {
    buf: &'a [u8],
    pos: usize,
    big_endian: bool,
}

impl<'a> CdrReader<'a> {
    /// Reads the encapsulation header of `buf`.
    pub fn new(buf: &'a [u8]) -> Result<CdrReader<'a>, CdrError> {
        let err = |kind| CdrError { field: "(encapsulation)".into(), offset: 0, kind };
        if buf.len() < 4 {
            return Err(err(CdrErrorKind::NoHeader(buf.len())));
        }
        let big_endian = match u16::from_be_bytes([buf[0], buf[1]]) {
            0x0000 => true,
            0x0001 => false,
            other => return Err(err(CdrErrorKind::Encapsulation(other))),
        };
        Ok(CdrReader { buf, pos: 4, big_endian })
    }

    /// Bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn err(&self, field: &str, kind: CdrErrorKind) -> CdrError {
        CdrError { field: field.to_string(), offset: self.pos, kind }
    }

    fn align(&mut self, n: usize) {
        let rel = self.pos - 4;
        self.pos = (self.pos + (n - rel % n) % n).min(self.buf.len());
    }

    fn take(&mut self, field: &str, n: usize) -> Result<&'a [u8], CdrError> {
        if self.remaining() < n {
            return Err(self.err(field, CdrErrorKind::End { need: n, left: self.remaining() }));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, field: &str) -> Result<[u8; N], CdrError> {
        self.align(N);
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(field, N)?);
        Ok(a)
    }

    /// An `uint8`.
    pub fn u8(&mut self, field: &str) -> Result<u8, CdrError> {
        Ok(self.take(field, 1)?[0])
    }

    /// An `uint32`.
    pub fn u32(&mut self, field: &str) -> Result<u32, CdrError> {
        let a = self.array::<4>(field)?;
        Ok(if self.big_endian { u32::from_be_bytes(a) } else { u32::from_le_bytes(a) })
    }

    /// An `int32`.
    pub fn i32(&mut self, field: &str) -> Result<i32, CdrError> {
        let a = self.array::<4>(field)?;
        Ok(if self.big_endian { i32::from_be_bytes(a) } else { i32::from_le_bytes(a) })
    }

    /// A `float64`.
    pub fn f64(&mut self, field: &str) -> Result<f64, CdrError> {
        let a = self.array::<8>(field)?;
        Ok(if self.big_endian { f64::from_be_bytes(a) } else { f64::from_le_bytes(a) })
    }

    /// A sequence's element count, checked against the bytes left for elements of at least
    /// `size` bytes each (so a corrupt count cannot make a reader allocate gigabytes).
    pub fn count(&mut self, field: &str, size: usize) -> Result<usize, CdrError> {
        let start = self.pos;
        let n = self.u32(field)?;
        if (n as usize).saturating_mul(size) > self.remaining() {
            let left = self.remaining();
            return Err(CdrError {
                field: field.to_string(),
                offset: start,
                kind: CdrErrorKind::TooLong { count: n, size, left },
            });
        }
        Ok(n as usize)
    }

    /// A `string`.
    pub fn string(&mut self, field: &str) -> Result<String, CdrError> {
        let start = self.pos;
        let n = self.count(field, 1)?;
        let at = |kind| CdrError { field: field.to_string(), offset: start, kind };
        let bytes = self.take(field, n)?;
        match bytes.split_last() {
            Some((0, text)) => {
                String::from_utf8(text.to_vec()).map_err(|_| at(CdrErrorKind::NotUtf8))
            }
            _ => Err(at(CdrErrorKind::Unterminated)),
        }
    }

    /// A `uint8[]`.
    pub fn bytes(&mut self, field: &str) -> Result<Vec<u8>, CdrError> {
        let n = self.count(field, 1)?;
        Ok(self.take(field, n)?.to_vec())
    }

    /// A `float64[]`.
    pub fn f64s(&mut self, field: &str) -> Result<Vec<f64>, CdrError> {
        let n = self.count(field, 8)?;
        (0..n).map(|_| self.f64(field)).collect()
    }

    /// A `string[]`.
    pub fn strings(&mut self, field: &str) -> Result<Vec<String>, CdrError> {
        // The smallest string is its length and the NUL.
        let n = self.count(field, 5)?;
        (0..n)
            .map(|i| {
                self.string(field).map_err(|mut e| {
                    e.field = format!("{field}[{i}]");
                    e
                })
            })
            .collect()
    }

    /// A value error at the current position.
    pub fn invalid(&self, field: &str, message: String) -> CdrError {
        self.err(field, CdrErrorKind::Value(message))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn primitives_align_from_the_end_of_the_header() {
        let mut w = CdrWriter::new();
        w.u8(7);
        w.f64(1.5);
        w.string("ab");
        w.u32(9);
        let b = w.finish();
        // header, u8, 7 pad, f64, u32 len 3, "ab\0", 1 pad, u32.
        assert_eq!(b.len(), 4 + 1 + 7 + 8 + 4 + 3 + 1 + 4);
        assert_eq!(&b[..4], &CDR_LE);
        assert_eq!(&b[12..20], &1.5f64.to_le_bytes());
        assert_eq!(&b[20..27], &[3, 0, 0, 0, b'a', b'b', 0]);
        let mut r = CdrReader::new(&b).unwrap();
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.f64("b").unwrap(), 1.5);
        assert_eq!(r.string("c").unwrap(), "ab");
        assert_eq!(r.u32("d").unwrap(), 9);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn big_endian_messages_read_too() {
        let mut b = CDR_BE.to_vec();
        b.extend_from_slice(&0x0102_0304u32.to_be_bytes());
        b.extend_from_slice(&[0; 4]);
        b.extend_from_slice(&2.25f64.to_be_bytes());
        let mut r = CdrReader::new(&b).unwrap();
        assert_eq!(r.u32("x").unwrap(), 0x0102_0304);
        assert_eq!(r.f64("y").unwrap(), 2.25);
    }

    #[test]
    fn bad_messages_name_the_field() {
        assert!(matches!(CdrReader::new(&[0, 1]).unwrap_err().kind, CdrErrorKind::NoHeader(2)));
        let e = CdrReader::new(&[0, 7, 0, 0]).unwrap_err();
        assert!(matches!(e.kind, CdrErrorKind::Encapsulation(7)), "{e}");
        let mut b = CDR_LE.to_vec();
        b.extend_from_slice(&1_000_000u32.to_le_bytes());
        let e = CdrReader::new(&b).unwrap().bytes("data").unwrap_err();
        assert_eq!(e.field, "data");
        assert!(matches!(e.kind, CdrErrorKind::TooLong { count: 1_000_000, .. }), "{e}");
        let mut b = CDR_LE.to_vec();
        b.extend_from_slice(&[2, 0, 0, 0, b'a', b'b']);
        let e = CdrReader::new(&b).unwrap().string("frame_id").unwrap_err();
        assert!(matches!(e.kind, CdrErrorKind::Unterminated), "{e}");
        assert!(e.to_string().contains("frame_id"));
        let e = CdrReader::new(&CDR_LE).unwrap().f64("x").unwrap_err().within("points[2]");
        assert_eq!(e.field, "points[2].x");
    }

    proptest! {
        #[test]
        fn any_bytes_decode_or_fail_without_panicking(b in proptest::collection::vec(any::<u8>(), 0..64)) {
            if let Ok(mut r) = CdrReader::new(&b) {
                let _ = r.string("s");
                let _ = r.f64s("v");
                let _ = r.strings("n");
                let _ = r.bytes("d");
            }
        }

        #[test]
        fn written_values_read_back(s in "\\PC{0,12}", v in proptest::collection::vec(any::<f64>(), 0..6), n in any::<u32>(), k in any::<u8>()) {
            let mut w = CdrWriter::new();
            w.u8(k);
            w.string(&s);
            w.f64s(&v);
            w.u32(n);
            let b = w.finish();
            let mut r = CdrReader::new(&b).unwrap();
            prop_assert_eq!(r.u8("k").unwrap(), k);
            prop_assert_eq!(r.string("s").unwrap(), s);
            let back = r.f64s("v").unwrap();
            prop_assert_eq!(back.len(), v.len());
            for (a, b) in back.iter().zip(&v) {
                prop_assert_eq!(a.to_bits(), b.to_bits());
            }
            prop_assert_eq!(r.u32("n").unwrap(), n);
        }
    }
}
