//! Beyond (function 9, id `0x480 + node`): what the detection past intersection `node`'s stop
//! lines reads, per signal group: spillback on the group's exit and the queue on the downstream
//! links it feeds. From the detector card of intersection `node` to its controller.
//!
//! Only the methods that read these (sotl-2012's spillback rules 5 and 6, max-pressure's
//! downstream term) are sent it, once per tick after the sync, beside that tick's detector
//! frame; the node steps once it has both. A zone-counting card fills `exit_stopped` (vehicles
//! standing within `e` past the intersection); a loop card sets `exit_loop` (the presence of the
//! exit loop on the first patch past the intersection; the controller's exit-loop detector
//! derives spillback from it). `downstream` is the turn-ratio-weighted queue of the downstream
//! approach zones, as those intersections' own detection counts them. E2E protected.
//!
//! | byte | bits | field |
//! |---|---|---|
//! | 0 | 0..=7 | CRC-8 ([`crate::e2e`]) |
//! | 1 | 0..=3 | alive counter |
//! | 1 | 4..=5 | `bank`: 0 = groups A and B, 1 = groups C and D (2, 3 invalid) |
//! | 1 | 6..=7 | reserved, 0 |
//! | 2..=3 | | `tick`, [`TickEcho`]: the tick the readings were taken at |
//! | 4 | 0..=5 | first group: `exit_stopped`, `0..=63` |
//! | 4 | 6 | first group: `exit_loop`, the exit loop's presence |
//! | 4 | 7 | reserved, 0 |
//! | 5 | 0..=7 | first group: `downstream`, `0..=255` |
//! | 6..=7 | | second group, same layout |
//!
//! Saturation keeps every decision: rules 5 and 6 only ask whether `exit_stopped > 0`, and a
//! downstream queue is at most a block's vehicles (the bus refuses blocks longer than 63).

use embedded_can::{Frame, StandardId};

use super::banked::{Bank, Banked};
use super::{bit, flag, reserved_zero};
use crate::e2e::AliveCounter;
use crate::error::DecodeError;
use crate::frame::CanFrame;
use crate::id::{Function, NodeId};
use crate::tick_echo::TickEcho;

/// What one group reads beyond its stop line, saturated to the wire widths.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BeyondCounts {
    exit_stopped: u8,
    exit_loop: bool,
    downstream: u8,
}

impl BeyondCounts {
    /// The largest `exit_stopped` count on the wire.
    pub const MAX_EXIT_STOPPED: u16 = 63;
    /// The largest `downstream` count on the wire.
    pub const MAX_DOWNSTREAM: u16 = 255;

    /// Each count saturated to its wire width: `min(exit_stopped, 63)`, `min(downstream, 255)`.
    /// The one saturation rule of this message; apply it to a direct path to make it
    /// byte-identical to the bus path.
    #[must_use]
    pub const fn saturating(exit_stopped: u16, exit_loop: bool, downstream: u16) -> BeyondCounts {
        const fn sat(v: u16, max: u16) -> u8 {
            (if v > max { max } else { v }) as u8
        }
        BeyondCounts {
            exit_stopped: sat(exit_stopped, BeyondCounts::MAX_EXIT_STOPPED),
            exit_loop,
            downstream: sat(downstream, BeyondCounts::MAX_DOWNSTREAM),
        }
    }

    /// Vehicles standing within `e` past the intersection (`sotl_firmware::ApproachDemand::exit_stopped`).
    #[must_use]
    pub const fn exit_stopped(self) -> u16 {
        self.exit_stopped as u16
    }

    /// The exit loop's presence.
    #[must_use]
    pub const fn exit_loop(self) -> bool {
        self.exit_loop
    }

    /// The weighted downstream queue (`ApproachDemand::downstream`).
    #[must_use]
    pub const fn downstream(self) -> u16 {
        self.downstream as u16
    }

    /// The two wire bytes (exit, downstream).
    const fn to_bytes(self) -> [u8; 2] {
        [self.exit_stopped | flag(self.exit_loop, 6), self.downstream]
    }
}

/// A decoded beyond frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Repr {
    /// The intersection's node.
    pub node: NodeId,
    /// The alive counter.
    pub counter: AliveCounter,
    /// Which groups `groups` are for.
    pub bank: Bank,
    /// The tick the readings were taken at.
    pub tick: TickEcho,
    /// The readings of `bank.groups()[0]` and `bank.groups()[1]`.
    pub groups: [BeyondCounts; 2],
}

impl Repr {
    /// The message's function.
    pub const FUNCTION: Function = Function::Beyond;

    /// The id, `0x480 + node`.
    #[must_use]
    pub const fn id(&self) -> StandardId {
        Repr::FUNCTION.id(self.node)
    }

    /// Decodes a beyond frame.
    pub fn parse(frame: &impl Frame) -> Result<Repr, DecodeError> {
        let banked = Banked::open(frame, Repr::FUNCTION)?;
        let [[x0, d0], [x1, d1]] = banked.groups;
        reserved_zero(Repr::FUNCTION, 1, banked.byte1 & 0xC0)?;
        reserved_zero(Repr::FUNCTION, 4, x0 & 0x80)?;
        reserved_zero(Repr::FUNCTION, 6, x1 & 0x80)?;
        let group =
            |x: u8, d: u8| BeyondCounts { exit_stopped: x & 0x3F, exit_loop: bit(x, 6), downstream: d };
        Ok(Repr {
            node: banked.node,
            counter: banked.counter,
            bank: banked.bank(Repr::FUNCTION)?,
            tick: banked.tick,
            groups: [group(x0, d0), group(x1, d1)],
        })
    }

    /// Encodes the frame.
    #[must_use]
    pub fn emit(&self) -> CanFrame {
        let [first, second] = self.groups;
        Banked::seal(
            Repr::FUNCTION,
            (self.node, self.counter),
            (self.bank, 0),
            self.tick,
            [first.to_bytes(), second.to_bytes()],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::*;

    // Node 3, counter 5, bank AB, tick echo 0x0102; A: 2 stopped past the exit, exit loop
    // occupied, 9 downstream; B: nothing stopped, 255 (saturated) downstream.
    static BYTES: [u8; 8] = [0x00, 0x05, 0x02, 0x01, 0x42, 0x09, 0x00, 0xff];

    fn repr() -> Repr {
        Repr {
            node: NodeId::new(3).unwrap(),
            counter: AliveCounter::new(5).unwrap(),
            bank: Bank::AB,
            tick: TickEcho(0x0102),
            groups: [BeyondCounts::saturating(2, true, 9), BeyondCounts::saturating(0, false, 300)],
        }
    }

    fn bytes_with_crc() -> [u8; 8] {
        bytes(&with_crc(Function::Beyond, 3, BYTES))
    }

    #[test]
    fn the_static_vector_parses() {
        let r = Repr::parse(&raw(0x483, &bytes_with_crc())).unwrap();
        assert_eq!(r, repr());
        assert_eq!((r.groups[0].exit_stopped(), r.groups[0].exit_loop()), (2, true));
        assert_eq!(r.groups[1].downstream(), 255);
    }

    #[test]
    fn the_static_vector_is_emitted() {
        let f = repr().emit();
        assert_eq!(f.data(), &bytes_with_crc());
        assert_eq!(f.raw_id(), 0x483);
    }

    #[test]
    fn counts_saturate_at_the_wires_range() {
        let c = BeyondCounts::saturating(u16::MAX, false, u16::MAX);
        assert_eq!((c.exit_stopped(), c.downstream()), (63, 255));
        let c = BeyondCounts::saturating(63, true, 255);
        assert_eq!((c.exit_stopped(), c.exit_loop(), c.downstream()), (63, true, 255));
    }

    #[test]
    fn reserved_bits_and_an_invalid_bank_are_refused() {
        for (byte, mask) in [(1, 0x40), (1, 0x20), (4, 0x80), (6, 0x80)] {
            let mut b = BYTES;
            b[byte] |= mask;
            assert_eq!(
                Repr::parse(&with_crc(Function::Beyond, 3, b)),
                Err(DecodeError::InvalidValue { function: Function::Beyond, byte: byte as u8 }),
                "byte {byte} mask {mask:#x}"
            );
        }
    }

    #[test]
    fn a_corrupted_crc_is_refused() {
        let f = corrupt(&repr().emit(), 5, 0x01);
        assert!(matches!(Repr::parse(&f), Err(DecodeError::CrcError { .. })));
    }
}
