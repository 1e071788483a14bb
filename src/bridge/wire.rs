//! The bridge's payload codec, by hand: the layout of zenoh-ext's serialisation (numbers
//! little-endian, tuples as their fields in order, lists and strings as a LEB128 count then
//! the items), but every count is checked against the bytes actually present and against a
//! cap before anything is allocated, and trailing bytes are refused. A 17-byte payload that
//! claims 2^63 items is an error here, not an allocation.

/// Reads one payload front to back.
///
/// ```
/// use gsa::bridge::wire::{Reader, Writer};
/// let w = Writer::default().u64(7).f64s(&[1.0, 2.0]);
/// let mut r = Reader::new(&w.0, "example");
/// assert_eq!((r.u64("seq").unwrap(), r.f64s("x", 8).unwrap()), (7, vec![1.0, 2.0]));
/// r.end().unwrap();
/// // A count the bytes cannot hold is refused before anything is allocated.
/// let mut r = Reader::new(&[0xff, 0xff, 0xff, 0xff, 0x0f], "example");
/// assert!(r.f64s("x", usize::MAX).unwrap_err().contains("the bytes hold 0"));
/// ```
pub struct Reader<'a> {
    b: &'a [u8],
    at: usize,
    what: &'static str,
}

impl<'a> Reader<'a> {
    /// A reader of `b`, a payload described as `what` in errors (e.g. "step request").
    pub fn new(b: &'a [u8], what: &'static str) -> Self {
        Reader { b, at: 0, what }
    }

    fn err(&self, m: impl std::fmt::Display) -> String {
        format!("malformed {} ({} bytes): {m}", self.what, self.b.len())
    }

    fn take(&mut self, n: usize, field: &str) -> Result<&'a [u8], String> {
        let left = self.b.len() - self.at;
        if n > left {
            return Err(self.err(format!(
                "{field} needs {n} bytes at offset {}, {left} left",
                self.at
            )));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }

    /// A little-endian u64.
    pub fn u64(&mut self, field: &str) -> Result<u64, String> {
        let s = self.take(8, field)?;
        Ok(u64::from_le_bytes(s.try_into().expect("8 bytes")))
    }

    /// A little-endian f64.
    pub fn f64(&mut self, field: &str) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64(field)?))
    }

    /// A LEB128 count of items of `item_bytes` each, at most `cap` and at most what the
    /// remaining bytes can hold.
    pub fn count(&mut self, field: &str, item_bytes: usize, cap: usize) -> Result<usize, String> {
        let mut n: u64 = 0;
        for k in 0..10 {
            let byte = self.take(1, field)?[0];
            n |= u64::from(byte & 0x7f) << (7 * k);
            if byte & 0x80 == 0 {
                let left = (self.b.len() - self.at) / item_bytes.max(1);
                if n > cap as u64 {
                    return Err(self.err(format!("{field} claims {n} items; at most {cap}")));
                }
                if n > left as u64 {
                    return Err(
                        self.err(format!("{field} claims {n} items; the bytes hold {left}"))
                    );
                }
                return Ok(n as usize);
            }
        }
        Err(self.err(format!("{field}: LEB128 count longer than 10 bytes")))
    }

    /// A list of f64 (LEB128 count, then the values), at most `cap` long.
    pub fn f64s(&mut self, field: &str, cap: usize) -> Result<Vec<f64>, String> {
        let n = self.count(field, 8, cap)?;
        (0..n).map(|_| self.f64(field)).collect()
    }

    /// A list of bytes (LEB128 count, then the bytes), at most `cap` long.
    pub fn bytes(&mut self, field: &str, cap: usize) -> Result<&'a [u8], String> {
        let n = self.count(field, 1, cap)?;
        self.take(n, field)
    }

    /// A UTF-8 string (LEB128 length, then the bytes), at most `cap` bytes.
    pub fn string(&mut self, field: &str, cap: usize) -> Result<String, String> {
        let b = self.bytes(field, cap)?;
        String::from_utf8(b.to_vec()).map_err(|_| self.err(format!("{field} is not UTF-8")))
    }

    /// Ends the payload: bytes left over are an error (a payload of another layout).
    pub fn end(self) -> Result<(), String> {
        let left = self.b.len() - self.at;
        if left > 0 {
            return Err(self.err(format!("{left} trailing bytes")));
        }
        Ok(())
    }
}

/// Writes one payload.
#[derive(Default)]
pub struct Writer(pub Vec<u8>);

impl Writer {
    /// A little-endian u64.
    pub fn u64(mut self, x: u64) -> Self {
        self.0.extend_from_slice(&x.to_le_bytes());
        self
    }
    /// A little-endian f64.
    pub fn f64(self, x: f64) -> Self {
        self.u64(x.to_bits())
    }
    fn count(mut self, mut n: usize) -> Self {
        loop {
            let byte = (n & 0x7f) as u8;
            n >>= 7;
            if n == 0 {
                self.0.push(byte);
                return self;
            }
            self.0.push(byte | 0x80);
        }
    }
    /// A list of f64.
    pub fn f64s(self, xs: &[f64]) -> Self {
        xs.iter().fold(self.count(xs.len()), |w, &x| w.f64(x))
    }
    /// A list of bytes.
    pub fn bytes(mut self, b: &[u8]) -> Self {
        self = self.count(b.len());
        self.0.extend_from_slice(b);
        self
    }
    /// A UTF-8 string.
    pub fn string(self, s: &str) -> Self {
        self.bytes(s.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_round_trip_and_caps_and_lengths_are_checked() {
        for n in [0usize, 1, 127, 128, 300, 16_383, 16_384, 1 << 21] {
            let w = Writer::default().bytes(&vec![9u8; n]);
            let mut r = Reader::new(&w.0, "t");
            assert_eq!(r.bytes("b", n).unwrap().len(), n);
            r.end().unwrap();
            if n > 0 {
                let mut r = Reader::new(&w.0, "t");
                assert!(r.bytes("b", n - 1).unwrap_err().contains("at most"));
                let cut = &w.0[..w.0.len() - 1];
                assert!(Reader::new(cut, "t").bytes("b", n).is_err());
            }
        }
        let s = Writer::default().string("hé");
        assert_eq!(Reader::new(&s.0, "t").string("s", 10).unwrap(), "hé");
        let bad = [2u8, 0xff, 0xfe];
        assert!(Reader::new(&bad, "t").string("s", 10).unwrap_err().contains("UTF-8"));
        let mut r = Reader::new(&[1, 2], "t");
        r.take(1, "x").unwrap();
        assert!(r.end().unwrap_err().contains("1 trailing"));
    }
}
