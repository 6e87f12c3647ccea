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

    /// geometry_msgs/Vector3 (or Point): three float64.
    #[inline]
    pub fn vec3(&mut self, v: [f64; 3]) -> &mut Self {
        self.f64(v[0]).f64(v[1]).f64(v[2])
    }

    /// std_msgs/Header: builtin_interfaces/Time stamp (int32 sec, uint32 nanosec), string frame_id.
    #[inline]
    pub fn header(&mut self, t: f64, frame_id: &str) -> &mut Self {
        let ns = (t * 1e9).round() as u64;
        self.i32((ns / 1_000_000_000) as i32)
            .u32((ns % 1_000_000_000) as u32)
            .string(frame_id)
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

    /// string.
    pub fn string(&mut self) -> Result<String, CdrError> {
        let n = self.u32()? as usize;
        let b = self.take(n, 1)?;
        Ok(String::from_utf8_lossy(&b[..n.saturating_sub(1)]).into_owned())
    }

    /// Three float64.
    pub fn vec3(&mut self) -> Result<[f64; 3], CdrError> {
        Ok([self.f64()?, self.f64()?, self.f64()?])
    }

    /// std_msgs/Header: (time [s], frame_id).
    pub fn header(&mut self) -> Result<(f64, String), CdrError> {
        let sec = self.i32()? as f64;
        let ns = self.u32()? as f64;
        Ok((sec + ns * 1e-9, self.string()?))
    }
}
