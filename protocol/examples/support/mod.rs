//! What the protocol's examples share: their seeded generator.

/// xorshift64*: a small seeded generator, enough to spread values over their ranges (the
/// examples' outputs are fixed by their seeds, so it must stay this generator).
pub struct Rng(pub u64);

// Each example uses part of it.
#[allow(dead_code)]
impl Rng {
    /// The next 64 bits.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A value in `0..n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    /// A value in `0..n`, `n` at most 65 536.
    pub fn below_u16(&mut self, n: u64) -> u16 {
        (self.next() % n) as u16
    }

    /// A fair coin.
    pub fn flag(&mut self) -> bool {
        self.next() & 1 == 1
    }
}
