//! [`Reader`]: a cursor over a TraCI reply; every read checks the bytes left, so no malformed
//! reply can panic.

use crate::traci::error::TraciError;

/// Big-endian reads over a byte slice, failing with [`TraciError::ShortRead`] at its end.
#[derive(Clone, Debug)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `bytes`.
    #[must_use]
    pub const fn new(bytes: &'a [u8]) -> Reader<'a> {
        Reader { bytes, pos: 0 }
    }

    /// Bytes not read yet.
    #[must_use]
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// The offset of the next byte.
    #[must_use]
    pub const fn position(&self) -> usize {
        self.pos
    }

    /// The next `n` bytes.
    ///
    /// # Errors
    /// [`TraciError::ShortRead`] when fewer are left.
    pub fn take(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], TraciError> {
        let left = self.remaining();
        // The error is built only on failure: a step reads every loop's answer through here.
        let short = || TraciError::ShortRead { what, offset: self.pos, needed: n, left };
        let end = self.pos.checked_add(n).filter(|_| n <= left).ok_or_else(short)?;
        let slice = self.bytes.get(self.pos..end).ok_or_else(short)?;
        self.pos = end;
        Ok(slice)
    }

    /// True when the bytes left start with `bytes` (nothing is read).
    #[must_use]
    pub fn starts_with(&self, bytes: &[u8]) -> bool {
        self.bytes.get(self.pos..).is_some_and(|rest| rest.starts_with(bytes))
    }

    fn array<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], TraciError> {
        let mut out = [0; N];
        out.copy_from_slice(self.take(N, what)?);
        Ok(out)
    }

    /// One unsigned byte.
    ///
    /// # Errors
    /// [`TraciError::ShortRead`].
    pub fn u8(&mut self, what: &'static str) -> Result<u8, TraciError> {
        Ok(self.array::<1>(what)?[0])
    }

    /// A big-endian `i32`.
    ///
    /// # Errors
    /// [`TraciError::ShortRead`].
    pub fn i32(&mut self, what: &'static str) -> Result<i32, TraciError> {
        Ok(i32::from_be_bytes(self.array(what)?))
    }

    /// A big-endian IEEE 754 double.
    ///
    /// # Errors
    /// [`TraciError::ShortRead`].
    pub fn f64(&mut self, what: &'static str) -> Result<f64, TraciError> {
        Ok(f64::from_be_bytes(self.array(what)?))
    }

    /// A count or length written as an `i32`, refused when negative.
    ///
    /// # Errors
    /// [`TraciError::ShortRead`], [`TraciError::NegativeLength`].
    pub fn count(&mut self, what: &'static str) -> Result<usize, TraciError> {
        let value = self.i32(what)?;
        usize::try_from(value).map_err(|_| TraciError::NegativeLength { what, value })
    }

    /// A string's bytes, borrowed: an `i32` length and that many bytes (not checked as UTF-8;
    /// for comparing with an expected id without allocating).
    ///
    /// # Errors
    /// [`TraciError::ShortRead`], [`TraciError::NegativeLength`].
    pub fn string_bytes(&mut self, what: &'static str) -> Result<&'a [u8], TraciError> {
        let n = self.count(what)?;
        self.take(n, what)
    }

    /// A string: an `i32` length and UTF-8 bytes.
    ///
    /// # Errors
    /// [`TraciError::ShortRead`], [`TraciError::NegativeLength`], [`TraciError::BadUtf8`].
    pub fn string(&mut self, what: &'static str) -> Result<String, TraciError> {
        let n = self.count(what)?;
        let bytes = self.take(n, what)?;
        String::from_utf8(bytes.to_vec()).map_err(|source| TraciError::BadUtf8 { what, source })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_read_past_the_end_names_what_was_read_and_where() {
        let mut r = Reader::new(&[0, 0, 0, 5, b'a']);
        match r.string("lane id") {
            Err(TraciError::ShortRead { what: "lane id", offset: 4, needed: 5, left: 1 }) => {}
            other => panic!("expected a short read, got {other:?}"),
        }
    }

    #[test]
    fn a_negative_length_is_refused() {
        let mut r = Reader::new(&[0xff, 0xff, 0xff, 0xfe]);
        assert!(matches!(r.count("links"), Err(TraciError::NegativeLength { value: -2, .. })));
    }

    #[test]
    fn a_prefix_is_compared_without_reading_it() {
        let mut r = Reader::new(&[1, 2, 3]);
        assert_eq!(r.u8("first").ok(), Some(1));
        assert!(r.starts_with(&[2, 3]));
        assert!(!r.starts_with(&[2, 3, 4]), "longer than what is left");
        assert!(!r.starts_with(&[3]));
        assert_eq!(r.position(), 1);
    }

    #[test]
    fn numbers_are_big_endian() {
        let mut r = Reader::new(&[0, 0, 0, 22, 0x40, 0x45, 0, 0, 0, 0, 0, 0]);
        assert_eq!(r.i32("version").ok(), Some(22));
        assert_eq!(r.f64("duration").ok(), Some(42.0));
        assert_eq!(r.remaining(), 0);
    }
}
