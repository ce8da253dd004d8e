//! A small, versioned little-endian byte format for serialized FMU states.

/// Appends values to a byte buffer.
#[derive(Debug, Default)]
pub struct Writer {
    /// The bytes written so far.
    pub buf: Vec<u8>,
}

impl Writer {
    /// One byte.
    pub fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    /// A u64.
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// An i64.
    pub fn i64(&mut self, v: i64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// An f64, bit for bit.
    pub fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    /// A length-prefixed slice of f64.
    pub fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.f64(*x);
        }
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.buf.extend_from_slice(v);
    }
    /// A bool.
    pub fn bool(&mut self, v: bool) {
        self.u8(v as u8);
    }
    /// Bools, without a length (the reader knows it).
    pub fn bools(&mut self, v: &[bool]) {
        for x in v {
            self.bool(*x);
        }
    }
}

/// Reads values written by [`Writer`]; every read checks the remaining length.
#[derive(Debug)]
pub struct Reader<'a> {
    buf: &'a [u8],
}

impl<'a> Reader<'a> {
    /// Reads from `buf`.
    pub fn new(buf: &'a [u8]) -> Self {
        Reader { buf }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.buf.len() < n {
            return Err(format!(
                "serialized state truncated: need {n} more bytes, {} left",
                self.buf.len()
            ));
        }
        let (head, tail) = self.buf.split_at(n);
        self.buf = tail;
        Ok(head)
    }
    /// One byte.
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    /// A u64.
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    /// An i64.
    pub fn i64(&mut self) -> Result<i64, String> {
        Ok(i64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    /// An f64.
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    /// A length-prefixed slice of f64.
    pub fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.u64()? as usize;
        if n > self.buf.len() / 8 {
            return Err("serialized state corrupt: array longer than the data".into());
        }
        (0..n).map(|_| self.f64()).collect()
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self) -> Result<Vec<u8>, String> {
        let n = self.u64()? as usize;
        Ok(self.take(n)?.to_vec())
    }
    /// A bool.
    pub fn bool(&mut self) -> Result<bool, String> {
        Ok(self.u8()? != 0)
    }
    /// A length-prefixed array of exactly N f64 (as [`Writer::f64s`] wrote it).
    pub fn f64_array<const N: usize>(&mut self) -> Result<[f64; N], String> {
        let v = self.f64s()?;
        v.try_into().map_err(|v: Vec<f64>| {
            format!(
                "serialized state corrupt: {} values where {N} belong",
                v.len()
            )
        })
    }
    /// N bools (as [`Writer::bools`] wrote them).
    pub fn bool_array<const N: usize>(&mut self) -> Result<[bool; N], String> {
        let mut out = [false; N];
        for x in &mut out {
            *x = self.bool()?;
        }
        Ok(out)
    }
    /// Bytes left.
    pub fn remaining(&self) -> usize {
        self.buf.len()
    }
}
