//! A small seeded random source for the one draw a controller makes (no-corr's phase offset).
//!
//! SplitMix64 (Steele, Lea and Flood 2014): 8 bytes of state, good enough for choosing an offset,
//! seeded per node so that nodes of one grid get different offsets and a rerun gets the same ones.

use core::convert::Infallible;

/// SplitMix64, seeded by the caller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose sequence is fixed by `seed`.
    #[must_use]
    pub const fn new(seed: u64) -> SplitMix64 {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub const fn next(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

impl rand_core::TryRng for SplitMix64 {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        // The high half: the better-mixed bits.
        Ok((self.next() >> 32) as u32)
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.next())
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(8) {
            for (d, s) in chunk.iter_mut().zip(self.next().to_le_bytes()) {
                *d = s;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_core::Rng;

    #[test]
    fn matches_the_reference_sequence() {
        // SplitMix64 of seed 0: the first outputs of the reference C implementation.
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next(), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn fills_odd_lengths_and_is_seed_dependent() {
        let mut a = SplitMix64::new(7);
        let mut buf = [0u8; 11];
        a.fill_bytes(&mut buf);
        assert_ne!(buf, [0u8; 11]);
        assert_ne!(SplitMix64::new(1).next_u32(), SplitMix64::new(2).next_u32());
    }
}
