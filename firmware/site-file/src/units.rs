//! Site-file numbers into the firmware's units: seconds into whole milliseconds, metres into
//! whole centimetres. Nothing is rounded: a value that does not convert exactly is refused.

use sotl_firmware::site::{Centimetres, Millis};

/// Why a number did not convert.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnitError {
    /// Negative, not a number or infinite.
    NotANonNegativeNumber,
    /// Not a whole number of milliseconds (seconds) or centimetres (metres).
    TooFine,
    /// Above what the firmware stores.
    TooLarge,
}

impl UnitError {
    /// Says what is wrong, for an error message.
    pub(crate) fn reason(self, unit: &'static str) -> &'static str {
        match (self, unit) {
            (UnitError::NotANonNegativeNumber, _) => "must be a number, zero or more",
            (UnitError::TooFine, "s") => "must be a whole number of milliseconds",
            (UnitError::TooFine, _) => "must be a whole number of centimetres",
            (UnitError::TooLarge, "s") => "is too long",
            (UnitError::TooLarge, _) => "is too long (at most 655.35 m)",
        }
    }
}

/// `value` in thousandths, exactly.
fn thousandths(value: f64, scale: f64, max: u64) -> Result<u64, UnitError> {
    if !value.is_finite() || value < 0.0 {
        return Err(UnitError::NotANonNegativeNumber);
    }
    let scaled = value * scale;
    let whole = scaled.round();
    // Decimal fractions are not exact in binary: accept what is a whole number up to the last
    // bits of the f64 (a millionth of a unit), refuse anything coarser.
    if (scaled - whole).abs() > 1e-6 {
        return Err(UnitError::TooFine);
    }
    if whole > max as f64 {
        return Err(UnitError::TooLarge);
    }
    // In range and whole, so the cast is exact.
    Ok(whole as u64)
}

/// Seconds into milliseconds.
pub(crate) fn seconds(value: f64) -> Result<Millis, UnitError> {
    thousandths(value, 1000.0, u64::from(u32::MAX)).map(|ms| Millis(ms as u32))
}

/// Metres into centimetres.
pub(crate) fn metres(value: f64) -> Result<Centimetres, UnitError> {
    thousandths(value, 100.0, u64::from(u16::MAX)).map(|cm| Centimetres(cm as u16))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_seconds_convert_exactly_and_finer_ones_are_refused() {
        assert_eq!(seconds(0.1), Ok(Millis(100)));
        assert_eq!(seconds(3.3), Ok(Millis(3300)));
        assert_eq!(seconds(14.95), Ok(Millis(14_950)));
        assert_eq!(seconds(0.0005), Err(UnitError::TooFine));
        assert_eq!(seconds(-1.0), Err(UnitError::NotANonNegativeNumber));
        assert_eq!(seconds(f64::NAN), Err(UnitError::NotANonNegativeNumber));
        assert_eq!(seconds(5e6), Err(UnitError::TooLarge));
    }

    #[test]
    fn metres_convert_to_centimetres() {
        assert_eq!(metres(16.25), Ok(Centimetres(1625)));
        assert_eq!(metres(1.005), Err(UnitError::TooFine));
        assert_eq!(metres(700.0), Err(UnitError::TooLarge));
    }
}
