//! A minimal little-endian CDR (XCDR1, "CDR_LE") writer for ROS 2 messages in MCAP.
//!
//! A payload starts with the 4-byte encapsulation header 00 01 00 00; every primitive is
//! aligned to its own size counted from the end of that header; a string is a u32 length that
//! includes the terminating NUL, the bytes, and the NUL; a sequence is a u32 count and its
//! elements (OMG DDS-XTypes 1.3, §7.4.3; the layout rclcpp and the Python `mcap-ros2-support`
//! decoder use).

/// A CDR payload being built.
#[derive(Debug, Clone)]
pub struct Cdr {
    buf: Vec<u8>,
}

impl Default for Cdr {
    fn default() -> Self {
        Cdr::new()
    }
}

impl Cdr {
    /// An empty payload with its encapsulation header.
    pub fn new() -> Cdr {
        let mut buf = Vec::with_capacity(256);
        buf.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
        Cdr { buf }
    }

    #[inline]
    fn align(&mut self, n: usize) {
        // n is 1, 2, 4 or 8: the padding to the next multiple is −offset mod n.
        let offset = self.buf.len() - 4;
        let pad = offset.wrapping_neg() & (n - 1);
        self.buf.resize(self.buf.len() + pad, 0);
    }

    /// int32.
    #[inline]
    pub fn i32(&mut self, v: i32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// uint32.
    #[inline]
    pub fn u32(&mut self, v: u32) -> &mut Self {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// float64.
    #[inline]
    pub fn f64(&mut self, v: f64) -> &mut Self {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
        self
    }

    /// bool (one byte).
    #[inline]
    pub fn bool(&mut self, v: bool) -> &mut Self {
        self.buf.push(v as u8);
        self
    }

    /// string.
    #[inline]
    pub fn string(&mut self, s: &str) -> &mut Self {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
        self
    }

    /// A sequence's element count.
    #[inline]
    pub fn sequence(&mut self, len: usize) -> &mut Self {
        self.u32(len as u32)
    }

    /// The finished payload.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    /// The payload so far.
    #[inline]
    pub fn bytes(&self) -> &[u8] {
        &self.buf
    }

    /// Starts a new payload in the same buffer (the step loop builds every message in one).
    #[inline]
    pub fn clear(&mut self) -> &mut Self {
        self.buf.truncate(4);
        self
    }
}

/// Reads a CDR_LE payload written by [`Cdr`] (or any ROS 2 writer), field by field.
#[derive(Debug, Clone)]
pub struct CdrReader<'a> {
    data: &'a [u8],
    pos: usize,
}

/// A payload shorter than its fields, or with a bad encapsulation header.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CdrError(pub String);

impl std::fmt::Display for CdrError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "CDR: {}", self.0)
    }
}

impl std::error::Error for CdrError {}

impl<'a> CdrReader<'a> {
    /// A reader past the encapsulation header (which must be CDR_LE).
    pub fn new(data: &'a [u8]) -> Result<CdrReader<'a>, CdrError> {
        if data.len() < 4 || data[1] != 0x01 {
            return Err(CdrError("not a little-endian CDR payload".into()));
        }
        Ok(CdrReader { data, pos: 4 })
    }

    fn take(&mut self, n: usize, align: usize) -> Result<&'a [u8], CdrError> {
        let offset = self.pos - 4;
        self.pos += (align - offset % align) % align;
        let end = self.pos + n;
        let s = self
            .data
            .get(self.pos..end)
            .ok_or_else(|| CdrError(format!("payload ends at {} of {end}", self.data.len())))?;
        self.pos = end;
        Ok(s)
    }

    /// int32.
    pub fn i32(&mut self) -> Result<i32, CdrError> {
        Ok(i32::from_le_bytes(self.take(4, 4)?.try_into().expect("4 bytes")))
    }

    /// uint32.
    pub fn u32(&mut self) -> Result<u32, CdrError> {
        Ok(u32::from_le_bytes(self.take(4, 4)?.try_into().expect("4 bytes")))
    }

    /// float64.
    pub fn f64(&mut self) -> Result<f64, CdrError> {
        Ok(f64::from_le_bytes(self.take(8, 8)?.try_into().expect("8 bytes")))
    }

    /// bool.
    pub fn bool(&mut self) -> Result<bool, CdrError> {
        Ok(self.take(1, 1)?[0] != 0)
    }

    /// string, borrowed from the payload (without its terminating NUL).
    pub fn str(&mut self) -> Result<&'a str, CdrError> {
        let n = self.u32()? as usize;
        let b = self.take(n, 1)?;
        std::str::from_utf8(&b[..n.saturating_sub(1)])
            .map_err(|_| CdrError(format!("a string at byte {} is not UTF-8", self.pos - n)))
    }

    /// Bytes left after the current position.
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // XCDR1 (OMG DDS-XTypes 1.3, 7.4.3): each primitive is aligned to its size counted after
    // the 4-byte encapsulation header; a string is a u32 length with the NUL, then the bytes.
    #[test]
    fn layout_matches_xcdr1() {
        let mut w = Cdr::new();
        w.bool(true).f64(1.5).string("ab").u32(7);
        let b = w.bytes();
        assert_eq!(&b[..4], &[0, 1, 0, 0]);
        assert_eq!(b[4], 1);
        assert_eq!(&b[5..12], &[0; 7], "f64 aligned to 8 after the header");
        assert_eq!(&b[12..20], &1.5f64.to_le_bytes());
        assert_eq!(&b[20..24], &3u32.to_le_bytes());
        assert_eq!(&b[24..27], b"ab\0");
        assert_eq!(&b[27..28], &[0], "u32 aligned to 4");
        assert_eq!(&b[28..32], &7u32.to_le_bytes());
        let mut r = CdrReader::new(b).unwrap();
        assert!(r.bool().unwrap());
        assert_eq!(r.f64().unwrap(), 1.5);
        assert_eq!(r.str().unwrap(), "ab");
        assert_eq!(r.u32().unwrap(), 7);
        assert_eq!(r.remaining(), 0);
        assert!(r.u32().is_err(), "reading past the end is an error");
    }

    // Big-endian or foreign payloads, and strings that are not UTF-8, are refused.
    #[test]
    fn bad_payloads_are_errors() {
        assert!(CdrReader::new(&[0, 0, 0, 0]).is_err());
        assert!(CdrReader::new(&[0, 1]).is_err());
        let mut w = Cdr::new();
        w.u32(3);
        let mut b = w.into_bytes();
        b.extend_from_slice(&[0xff, 0xfe, 0]);
        assert!(CdrReader::new(&b).unwrap().str().is_err());
        // A length that runs past the payload.
        let mut w = Cdr::new();
        w.u32(1000);
        assert!(CdrReader::new(w.bytes()).unwrap().str().is_err());
    }

    // `clear` keeps the header: a reused buffer encodes the same bytes as a fresh one.
    #[test]
    fn cleared_buffer_is_a_fresh_payload() {
        let mut w = Cdr::new();
        w.f64(2.0).string("x");
        w.clear().i32(-3);
        let mut fresh = Cdr::new();
        fresh.i32(-3);
        assert_eq!(w.bytes(), fresh.bytes());
    }
}
