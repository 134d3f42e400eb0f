//! End-to-end protection in the spirit of AUTOSAR E2E profile 1/2: a CRC-8 over a per-stream
//! data id and the payload, and a 4-bit alive counter.
//!
//! Layout of every protected frame (Sync, FaultReport, LampState, DetectorCounts, LoopPresence):
//!
//! | byte | bits | field |
//! |---|---|---|
//! | 0 | 0..=7 | CRC-8/AUTOSAR over `data_id` (2 bytes, little-endian) then bytes 1..=7 |
//! | 1 | 0..=3 | alive counter, `0..=15`, +1 (mod 16) per frame sent on the id |
//! | 1 | 4..=7 | message-specific |
//! | 2..=7 | | message-specific |
//!
//! The data id is `0x1000 | id` (protocol revision 1 in the top nibble, then the 11-bit CAN id):
//! it is never sent, but a frame built for another id, or by another protocol revision, fails
//! the CRC. The CRC is CRC-8/AUTOSAR (polynomial 0x2F, init 0xFF, xor-out 0xFF, the CRC of E2E
//! profile 2), table-driven (a 256-byte table in flash, one lookup per byte; the tests check it
//! against the `crc` crate); over our 64-bit codeword it detects every error of up to 3
//! bits (Hamming distance 4, checked exhaustively in the tests), where SAE J1850's 0x1D (profile
//! 1) misses some 3-bit errors.
//!
//! Receivers keep one [`E2eChecker`] per stream (function and node, i.e. per id); see
//! [`crate::E2eReceiver`], which holds them for the whole bus.

use embedded_can::StandardId;

use crate::error::DecodeError;
use crate::id::{Function, NodeId};

/// The protocol revision, mixed into every data id.
pub const PROTOCOL_REVISION: u16 = 1;

/// CRC-8/AUTOSAR as the `crc` crate's catalogue states it (polynomial 0x2F MSB first, initial
/// value 0xFF, final xor 0xFF, no reflection).
const CRC8_ALGORITHM: &crc::Algorithm<u8> = &crc::CRC_8_AUTOSAR;
const CRC8_POLY: u8 = CRC8_ALGORITHM.poly;
const CRC8_INIT: u8 = CRC8_ALGORITHM.init;
const CRC8_XOR_OUT: u8 = CRC8_ALGORITHM.xorout;

/// The CRC register after shifting byte `i` through it from 0: entry `i` of the table.
// Evaluated at compile time: an index out of range fails the build, it never runs.
#[allow(clippy::indexing_slicing)]
const CRC8_TABLE: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u8;
        let mut bit = 0;
        while bit < 8 {
            crc = if crc & 0x80 != 0 { (crc << 1) ^ CRC8_POLY } else { crc << 1 };
            bit += 1;
        }
        table[i] = crc;
        i += 1;
    }
    table
};

/// `crc` after the bytes of `data`, one table lookup per byte.
fn crc8_update(mut crc: u8, data: &[u8]) -> u8 {
    for &b in data {
        // An index of a u8: always inside the 256 entries.
        crc = CRC8_TABLE.get(usize::from(crc ^ b)).copied().unwrap_or(0);
    }
    crc
}

/// The E2E data id of a stream: `PROTOCOL_REVISION << 12 | id`.
#[must_use]
pub fn data_id(id: StandardId) -> u16 {
    (PROTOCOL_REVISION << 12) | id.as_raw()
}

/// The CRC-8/AUTOSAR over `data_id` (little-endian) followed by `protected` (bytes 1..=7 of the
/// payload).
#[must_use]
pub fn crc8(data_id: u16, protected: &[u8]) -> u8 {
    let crc = crc8_update(CRC8_INIT, &data_id.to_le_bytes());
    crc8_update(crc, protected) ^ CRC8_XOR_OUT
}

/// [`crc8`] of a frame's 7 protected bytes, unrolled: the 9 bytes in registers, one table
/// lookup each, no loop (the CRC of every frame sent and received).
fn crc8_of_frame(data_id: u16, protected: &[u8; 7]) -> u8 {
    let step = |crc: u8, b: u8| CRC8_TABLE.get(usize::from(crc ^ b)).copied().unwrap_or(0);
    let [i0, i1] = data_id.to_le_bytes();
    let [b1, b2, b3, b4, b5, b6, b7] = *protected;
    let crc = step(step(step(CRC8_INIT, i0), i1), b1);
    let crc = step(step(step(crc, b2), b3), b4);
    step(step(step(crc, b5), b6), b7) ^ CRC8_XOR_OUT
}

/// The 4-bit alive counter of a protected stream, `0..=15`, incremented (mod 16) by the sender
/// for every frame it sends on the id.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct AliveCounter(u8);

impl AliveCounter {
    /// The largest counter value.
    pub const MAX: AliveCounter = AliveCounter(15);
    /// Counter value 0, where a sender starts.
    pub const ZERO: AliveCounter = AliveCounter(0);

    /// The counter `raw`, or `None` when `raw > 15`.
    #[must_use]
    pub const fn new(raw: u8) -> Option<AliveCounter> {
        if raw <= 15 { Some(AliveCounter(raw)) } else { None }
    }

    /// The counter `raw mod 16`.
    #[must_use]
    pub const fn wrapping(raw: u8) -> AliveCounter {
        AliveCounter(raw & 0x0F)
    }

    /// The value, `0..=15`.
    #[must_use]
    pub const fn get(self) -> u8 {
        self.0
    }

    /// The next value, wrapping from 15 to 0.
    #[must_use]
    pub const fn next(self) -> AliveCounter {
        AliveCounter::wrapping(self.0.wrapping_add(1))
    }

    /// How many steps `later` lies after `self`, `0..=15` (mod 16).
    #[must_use]
    pub const fn delta_to(self, later: AliveCounter) -> u8 {
        later.0.wrapping_sub(self.0) & 0x0F
    }
}

/// Writes the counter into byte 1's low nibble and the CRC into byte 0 of a payload for `id`.
pub(crate) fn seal(id: StandardId, counter: AliveCounter, bytes: [u8; 8]) -> [u8; 8] {
    let [_, b1, b2, b3, b4, b5, b6, b7] = bytes;
    let b1 = (b1 & 0xF0) | counter.get();
    let crc = crc8_of_frame(data_id(id), &[b1, b2, b3, b4, b5, b6, b7]);
    [crc, b1, b2, b3, b4, b5, b6, b7]
}

/// Checks the CRC of a protected payload received on `id` and returns its alive counter.
pub(crate) fn verify(
    id: StandardId,
    function: Function,
    node: NodeId,
    bytes: &[u8; 8],
) -> Result<AliveCounter, DecodeError> {
    let [received, rest @ ..] = bytes;
    let computed = crc8_of_frame(data_id(id), rest);
    if computed != *received {
        return Err(DecodeError::CrcError { function, node, computed, received: *received });
    }
    let [b1, ..] = rest;
    Ok(AliveCounter::wrapping(*b1))
}

/// Receiver configuration: how far the alive counter may jump and still count as in sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct E2eConfig {
    max_delta: u8,
}

impl E2eConfig {
    /// Accept up to two lost frames in a row (`max_delta = 3`).
    pub const DEFAULT: E2eConfig = E2eConfig { max_delta: 3 };

    /// A configuration accepting counter steps `1..=max_delta` (AUTOSAR `MaxDeltaCounter`), i.e.
    /// up to `max_delta - 1` lost frames in a row; `None` unless `1 <= max_delta <= 14` (15 would
    /// make a jump indistinguishable from a repeat after wrap-around).
    #[must_use]
    pub const fn new(max_delta: u8) -> Option<E2eConfig> {
        if max_delta >= 1 && max_delta <= 14 { Some(E2eConfig { max_delta }) } else { None }
    }

    /// The largest accepted counter step.
    #[must_use]
    pub const fn max_delta(self) -> u8 {
        self.max_delta
    }
}

impl Default for E2eConfig {
    fn default() -> E2eConfig {
        E2eConfig::DEFAULT
    }
}

/// How an accepted frame relates to its stream's previous one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Freshness {
    /// The first frame since the checker started or was [reset](E2eChecker::reset): accepted
    /// without a reference (AUTOSAR `INITIAL`).
    Initial,
    /// Counter step `1..=max_delta`: `lost` frames were skipped (`0` = `OK`, more =
    /// `OKSOMELOST`).
    InSequence {
        /// Frames missing before this one.
        lost: u8,
    },
    /// The message carries no E2E header (status/heartbeat).
    Unprotected,
}

/// Why a frame with a valid CRC was still rejected by its stream's alive counter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SequenceError {
    /// Same counter as the last accepted frame: a repetition (AUTOSAR `REPEATED`).
    Repeated {
        /// The repeated counter.
        counter: AliveCounter,
    },
    /// The counter jumped by more than `max_delta` (too many frames lost, or an old frame
    /// replayed): `WRONGSEQUENCE`. The checker takes this counter as its new reference, so the
    /// stream resynchronizes on the next frame in sequence.
    Stale {
        /// The counter an in-sequence frame would have carried.
        expected: AliveCounter,
        /// The counter received.
        received: AliveCounter,
    },
}

impl core::fmt::Display for SequenceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            SequenceError::Repeated { counter } => write!(f, "repeated alive counter {}", counter.get()),
            SequenceError::Stale { expected, received } => {
                write!(f, "stale or skipped: alive counter {}, expected {}", received.get(), expected.get())
            }
        }
    }
}

impl core::error::Error for SequenceError {}

/// Receiver-side alive-counter state of one stream (one function and node, i.e. one id).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct E2eChecker {
    config: E2eConfig,
    last: Option<AliveCounter>,
}

impl E2eChecker {
    /// A checker that has seen no frame yet.
    #[must_use]
    pub const fn new(config: E2eConfig) -> E2eChecker {
        E2eChecker { config, last: None }
    }

    /// Forget the reference counter, so the next frame is [`Freshness::Initial`]. Call it when the
    /// stream timed out: after 16 or more lost frames the 4-bit counter cannot tell a repeat from
    /// a jump.
    pub fn reset(&mut self) {
        self.last = None;
    }

    /// The counter of the last accepted (or resynchronizing stale) frame.
    #[must_use]
    pub const fn last(&self) -> Option<AliveCounter> {
        self.last
    }

    /// Classifies the counter of a frame whose CRC was good: accepted as fresh, or rejected as
    /// repeated or stale.
    pub fn check(&mut self, counter: AliveCounter) -> Result<Freshness, SequenceError> {
        let Some(last) = self.last else {
            self.last = Some(counter);
            return Ok(Freshness::Initial);
        };
        match last.delta_to(counter) {
            0 => Err(SequenceError::Repeated { counter }),
            delta if delta <= self.config.max_delta => {
                self.last = Some(counter);
                Ok(Freshness::InSequence { lost: delta - 1 })
            }
            _ => {
                self.last = Some(counter);
                Err(SequenceError::Stale { expected: last.next(), received: counter })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(raw: u8) -> AliveCounter {
        AliveCounter::new(raw).unwrap()
    }

    #[test]
    fn the_crc8_has_the_autosar_check_value() {
        // The catalogue check value of CRC-8/AUTOSAR over "123456789".
        assert!(!CRC8_ALGORITHM.refin && !CRC8_ALGORITHM.refout, "the table is MSB first");
        assert_eq!(crc8_update(CRC8_INIT, b"123456789") ^ CRC8_XOR_OUT, 0xDF);
        assert_eq!(CRC8_ALGORITHM.check, 0xDF);
    }

    #[test]
    fn the_table_driven_crc8_matches_the_crc_crate_on_every_data_id_and_many_payloads() {
        let reference = crc::Crc::<u8>::new(&crc::CRC_8_AUTOSAR);
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        for id in 0..=0x1FFFu16 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let payload = x.to_le_bytes();
            let protected = &payload[..1 + usize::from(id % 7)];
            let mut digest = reference.digest();
            digest.update(&id.to_le_bytes());
            digest.update(protected);
            assert_eq!(crc8(id, protected), digest.finalize(), "data id {id:#x}");
        }
    }

    #[test]
    fn the_data_id_is_a_fixed_prefix_and_the_frame_id() {
        let id = Function::LampState.id(NodeId::new(5).unwrap());
        assert_eq!(data_id(id), 0x1105);
    }

    #[test]
    fn a_sealed_frame_verifies_only_under_its_own_id() {
        let id = Function::LampState.id(NodeId::new(7).unwrap());
        let sealed = seal(id, c(9), [0, 0xA0, 1, 2, 3, 4, 5, 6]);
        assert_eq!(sealed[1], 0xA9);
        assert_eq!(verify(id, Function::LampState, NodeId::new(7).unwrap(), &sealed), Ok(c(9)));
        // The same payload on another node's id fails: the data id is in the CRC.
        let other = Function::LampState.id(NodeId::new(8).unwrap());
        assert!(matches!(
            verify(other, Function::LampState, NodeId::new(8).unwrap(), &sealed),
            Err(DecodeError::CrcError { .. })
        ));
    }

    /// Every error pattern of weight 1..=3 over the 64-bit codeword (7 payload bytes + CRC) is
    /// detected: CRC-8/AUTOSAR has Hamming distance >= 4 here. CRCs are affine, so checking one
    /// base payload covers all payloads.
    #[test]
    fn the_unrolled_frame_crc_is_the_table_driven_crc8_on_every_data_id() {
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        for id in 0..=0x1FFFu16 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let [_, b1, b2, b3, b4, b5, b6, b7] = x.to_le_bytes();
            let protected = [b1, b2, b3, b4, b5, b6, b7];
            assert_eq!(crc8_of_frame(id, &protected), crc8(id, &protected), "data id {id:#x}");
        }
    }

    #[test]
    fn every_error_of_up_to_3_bits_is_detected() {
        let id = Function::DetectorCounts.id(NodeId::new(42).unwrap());
        let base = seal(id, c(3), [0, 0x10, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77]);
        let flip = |bits: &[usize]| {
            let mut b = base;
            for &bit in bits {
                b[bit / 8] ^= 1 << (bit % 8);
            }
            b
        };
        let undetected =
            |b: &[u8; 8]| verify(id, Function::DetectorCounts, NodeId::new(42).unwrap(), b).is_ok();
        let mut patterns = 0u32;
        for i in 0..64 {
            assert!(!undetected(&flip(&[i])));
            for j in i + 1..64 {
                assert!(!undetected(&flip(&[i, j])), "bits {i} {j}");
                for k in j + 1..64 {
                    assert!(!undetected(&flip(&[i, j, k])), "bits {i} {j} {k}");
                    patterns += 1;
                }
            }
        }
        assert_eq!(patterns, 41_664);
    }

    /// The reason for not using SAE J1850 (E2E profile 1's CRC): over the same 64-bit codeword it
    /// misses 3-bit errors.
    #[test]
    fn the_sae_j1850_crc_would_miss_3_bit_errors() {
        let j1850 = crc::Crc::<u8>::new(&crc::CRC_8_SAE_J1850);
        let base = [0x10u8, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77];
        let crc0 = j1850.checksum(&base);
        let mut missed = 0u32;
        for i in 0..64 {
            for j in i + 1..64 {
                for k in j + 1..64 {
                    let mut data = base;
                    let mut crc = crc0;
                    for bit in [i, j, k] {
                        if bit < 56 {
                            data[bit / 8] ^= 1 << (bit % 8);
                        } else {
                            crc ^= 1 << (bit - 56);
                        }
                    }
                    missed += u32::from(j1850.checksum(&data) == crc);
                }
            }
        }
        assert!(missed > 0);
    }

    #[test]
    fn the_alive_counter_wraps_after_15() {
        assert_eq!(c(15).next(), c(0));
        assert_eq!(c(14).delta_to(c(1)), 3);
        assert_eq!(AliveCounter::new(16), None);
        assert_eq!(AliveCounter::wrapping(0x1F), c(15));
    }

    #[test]
    fn the_allowed_counter_gap_is_1_to_14() {
        assert!(E2eConfig::new(0).is_none());
        assert!(E2eConfig::new(15).is_none());
        assert_eq!(E2eConfig::new(14).unwrap().max_delta(), 14);
    }

    #[test]
    fn the_checker_tells_in_sequence_repeated_and_stale_counters() {
        let mut ch = E2eChecker::new(E2eConfig::new(2).unwrap());
        assert_eq!(ch.check(c(14)), Ok(Freshness::Initial));
        assert_eq!(ch.check(c(15)), Ok(Freshness::InSequence { lost: 0 }));
        assert_eq!(ch.check(c(15)), Err(SequenceError::Repeated { counter: c(15) }));
        assert_eq!(ch.check(c(1)), Ok(Freshness::InSequence { lost: 1 }));
        assert_eq!(ch.check(c(5)), Err(SequenceError::Stale { expected: c(2), received: c(5) }));
        // Resynchronized on 5.
        assert_eq!(ch.check(c(6)), Ok(Freshness::InSequence { lost: 0 }));
        // An old frame replayed is stale, and so is the next genuine one; then back in sequence.
        assert!(matches!(ch.check(c(2)), Err(SequenceError::Stale { .. })));
        assert!(matches!(ch.check(c(7)), Err(SequenceError::Stale { .. })));
        assert_eq!(ch.check(c(8)), Ok(Freshness::InSequence { lost: 0 }));
        ch.reset();
        assert_eq!(ch.check(c(8)), Ok(Freshness::Initial));
    }
}
