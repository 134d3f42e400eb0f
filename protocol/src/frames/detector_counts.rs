//! DetectorCounts (function 3, id `0x180 + node`): zone counts of two signal groups' approaches,
//! from the zone-counting detector card of intersection `node` to its controller.
//!
//! Sent once per tick, after the sync. The counts are those of `sotl_firmware::ApproachDemand`
//! saturated to the wire widths ([`ZoneCounts::saturating`]); a direct (in-process) path that
//! applies the same function sees exactly what the bus delivers. E2E protected.
//!
//! | byte | bits | field |
//! |---|---|---|
//! | 0 | 0..=7 | CRC-8 ([`crate::e2e`]) |
//! | 1 | 0..=3 | alive counter |
//! | 1 | 4..=5 | `bank`: 0 = groups A and B, 1 = groups C and D (2, 3 invalid) |
//! | 1 | 6 | `degraded`: the card knows some counts are unreliable (a loop failed) |
//! | 1 | 7 | reserved, 0 |
//! | 2..=3 | | `tick`, [`TickEcho`]: the tick the counts were taken at |
//! | 4..=5 | 0..=5 | first group: `approaching`, `0..=63` |
//! | 4..=5 | 6..=9 | first group: `near` (`n_ω`), `0..=15` |
//! | 4..=5 | 10..=15 | first group: `stopped`, `0..=63` |
//! | 6..=7 | | second group, same layout |
//!
//! Saturation keeps every decision of the paper's methods as long as `μ < 15` and `λ < 63`:
//! only `κ` can differ, when more than 63 vehicles wait on one approach.

use embedded_can::{Frame, StandardId};

pub use super::banked::Bank;
use super::banked::Banked;
use super::{bit, flag, reserved_zero};
use crate::e2e::AliveCounter;
use crate::error::DecodeError;
use crate::frame::CanFrame;
use crate::id::{Function, NodeId};
use crate::tick_echo::TickEcho;

/// The zone counts of one approach, saturated to their wire widths.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ZoneCounts {
    approaching: u8,
    near: u8,
    stopped: u8,
}

impl ZoneCounts {
    /// The largest `approaching` count on the wire.
    pub const MAX_APPROACHING: u16 = 63;
    /// The largest `near` count on the wire.
    pub const MAX_NEAR: u16 = 15;
    /// The largest `stopped` count on the wire.
    pub const MAX_STOPPED: u16 = 63;

    /// Each count saturated to its wire width: `min(approaching, 63)`, `min(near, 15)`,
    /// `min(stopped, 63)`. This is the one saturation rule of the protocol; apply it to the
    /// direct path to make it byte-identical to the bus path.
    #[must_use]
    pub const fn saturating(approaching: u16, near: u16, stopped: u16) -> ZoneCounts {
        const fn sat(v: u16, max: u16) -> u8 {
            (if v > max { max } else { v }) as u8
        }
        ZoneCounts {
            approaching: sat(approaching, ZoneCounts::MAX_APPROACHING),
            near: sat(near, ZoneCounts::MAX_NEAR),
            stopped: sat(stopped, ZoneCounts::MAX_STOPPED),
        }
    }

    /// Vehicles in the approach zone, moving or stopped (`sotl_firmware::ApproachDemand::approaching`).
    #[must_use]
    pub const fn approaching(self) -> u16 {
        self.approaching as u16
    }

    /// Vehicles within `ω` of the stop line, `n_ω` (`ApproachDemand::near`).
    #[must_use]
    pub const fn near(self) -> u16 {
        self.near as u16
    }

    /// Vehicles standing in the queue (`ApproachDemand::stopped`).
    #[must_use]
    pub const fn stopped(self) -> u16 {
        self.stopped as u16
    }

    /// The 16-bit wire form.
    const fn to_bits(self) -> u16 {
        self.approaching as u16 | ((self.near as u16) << 6) | ((self.stopped as u16) << 10)
    }

    /// From the 16-bit wire form (total).
    const fn from_bits(bits: u16) -> ZoneCounts {
        ZoneCounts {
            approaching: (bits & 0x3F) as u8,
            near: ((bits >> 6) & 0x0F) as u8,
            stopped: ((bits >> 10) & 0x3F) as u8,
        }
    }
}

/// A decoded detector-counts frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Repr {
    /// The intersection's node.
    pub node: NodeId,
    /// The alive counter.
    pub counter: AliveCounter,
    /// Which groups `counts` are for.
    pub bank: Bank,
    /// The card knows some counts are unreliable.
    pub degraded: bool,
    /// The tick the counts were taken at.
    pub tick: TickEcho,
    /// The counts of `bank.groups()[0]` and `bank.groups()[1]`.
    pub counts: [ZoneCounts; 2],
}

impl Repr {
    /// The message's function.
    pub const FUNCTION: Function = Function::DetectorCounts;

    /// The id, `0x180 + node`.
    #[must_use]
    pub const fn id(&self) -> StandardId {
        Repr::FUNCTION.id(self.node)
    }

    /// Decodes a detector-counts frame.
    pub fn parse(frame: &impl Frame) -> Result<Repr, DecodeError> {
        let banked = Banked::open(frame, Repr::FUNCTION)?;
        reserved_zero(Repr::FUNCTION, 1, banked.byte1 & 0x80)?;
        let [first, second] = banked.groups;
        Ok(Repr {
            node: banked.node,
            counter: banked.counter,
            bank: banked.bank(Repr::FUNCTION)?,
            degraded: bit(banked.byte1, 6),
            tick: banked.tick,
            counts: [
                ZoneCounts::from_bits(u16::from_le_bytes(first)),
                ZoneCounts::from_bits(u16::from_le_bytes(second)),
            ],
        })
    }

    /// Encodes the frame.
    #[must_use]
    pub fn emit(&self) -> CanFrame {
        let [first, second] = self.counts;
        Banked::seal(
            Repr::FUNCTION,
            (self.node, self.counter),
            (self.bank, flag(self.degraded, 6)),
            self.tick,
            [first.to_bits().to_le_bytes(), second.to_bits().to_le_bytes()],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::*;

    // Node 1, counter 2, bank AB, tick echo 7; A: 10 approaching, 3 near, 5 stopped;
    // B: 63 approaching, 15 near, 0 stopped.
    static BYTES: [u8; 8] = [0x81, 0x02, 0x07, 0x00, 0xca, 0x14, 0xff, 0x03];

    fn repr() -> Repr {
        Repr {
            node: NodeId::new(1).unwrap(),
            counter: AliveCounter::new(2).unwrap(),
            bank: Bank::AB,
            degraded: false,
            tick: TickEcho(7),
            counts: [ZoneCounts::saturating(10, 3, 5), ZoneCounts::saturating(100, 40, 0)],
        }
    }

    #[test]
    fn the_static_vector_parses() {
        let r = Repr::parse(&raw(0x181, &BYTES)).unwrap();
        assert_eq!(r, repr());
        assert_eq!((r.counts[1].approaching(), r.counts[1].near()), (63, 15));
    }

    #[test]
    fn the_static_vector_is_emitted() {
        let f = repr().emit();
        assert_eq!(f.data(), &BYTES);
        assert_eq!(f.raw_id(), 0x181);
    }

    #[test]
    fn counts_saturate_at_the_wires_range() {
        let z = ZoneCounts::saturating(u16::MAX, 16, 64);
        assert_eq!((z.approaching(), z.near(), z.stopped()), (63, 15, 63));
        let z = ZoneCounts::saturating(63, 15, 63);
        assert_eq!((z.approaching(), z.near(), z.stopped()), (63, 15, 63));
        assert_eq!(ZoneCounts::from_bits(z.to_bits()), z);
    }

    #[test]
    fn an_invalid_bank_is_refused() {
        let mut b = BYTES;
        b[1] |= 0x20;
        assert_eq!(
            Repr::parse(&with_crc(Function::DetectorCounts, 1, b)),
            Err(DecodeError::InvalidValue { function: Function::DetectorCounts, byte: 1 })
        );
    }

    #[test]
    fn a_corrupted_crc_is_refused() {
        let f = corrupt(&repr().emit(), 6, 0x80);
        assert!(matches!(Repr::parse(&f), Err(DecodeError::CrcError { .. })));
    }
}
