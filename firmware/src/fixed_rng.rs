//! [`FixedRng`]: a random source that always yields the same value, for the runs and tests
//! whose method draws nothing (every method but no-corr and the random-offset fixed time) or
//! must draw a known value.

/// Yields `self.0` for every `u32` and `u64` draw, and its little-endian bytes over and over for
/// a fill. `FixedRng(0)` is the zero source.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FixedRng(pub u32);

impl rand_core::TryRng for FixedRng {
    type Error = core::convert::Infallible;
    fn try_next_u32(&mut self) -> Result<u32, Self::Error> {
        Ok(self.0)
    }
    fn try_next_u64(&mut self) -> Result<u64, Self::Error> {
        Ok(u64::from(self.0))
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Self::Error> {
        for (d, b) in dst.iter_mut().zip(self.0.to_le_bytes().iter().cycle()) {
            *d = *b;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use rand_core::Rng;

    use super::*;

    #[test]
    fn every_draw_is_the_value_and_a_fill_repeats_its_bytes() {
        let mut rng = FixedRng(0x0403_0201);
        assert_eq!((rng.next_u32(), rng.next_u64()), (0x0403_0201, 0x0403_0201));
        let mut bytes = [0u8; 6];
        rng.fill_bytes(&mut bytes);
        assert_eq!(bytes, [1, 2, 3, 4, 1, 2]);
    }
}
