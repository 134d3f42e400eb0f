//! The layout the banked messages share ([`detector_counts`](super::detector_counts) and
//! [`beyond`](super::beyond)): one frame carries two signal groups' readings, and the `bank`
//! says which pair.
//!
//! | byte | bits | field |
//! |---|---|---|
//! | 0 | 0..=7 | CRC-8 ([`crate::e2e`]) |
//! | 1 | 0..=3 | alive counter |
//! | 1 | 4..=5 | `bank`: 0 = groups A and B, 1 = groups C and D (2, 3 invalid) |
//! | 1 | 6..=7 | the message's own flags |
//! | 2..=3 | | `tick`, [`TickEcho`]: the tick the readings were taken at |
//! | 4..=5 | | first group, the message's layout |
//! | 6..=7 | | second group, same layout |

use embedded_can::Frame;

use super::{open_protected, seal};
use crate::e2e::AliveCounter;
use crate::error::DecodeError;
use crate::frame::CanFrame;
use crate::id::{Function, NodeId};
use crate::signal_group::GroupSlot;
use crate::tick_echo::TickEcho;

/// Which pair of signal groups a frame carries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Bank {
    /// Groups A and B (bank 0; the only bank of a two-group intersection).
    #[default]
    AB = 0,
    /// Groups C and D (bank 1).
    CD = 1,
}

impl Bank {
    /// The two groups, first and second.
    #[must_use]
    pub const fn groups(self) -> [GroupSlot; 2] {
        match self {
            Bank::AB => [GroupSlot::A, GroupSlot::B],
            Bank::CD => [GroupSlot::C, GroupSlot::D],
        }
    }
}

/// A banked frame's fields before the message reads its own: byte 1 whole (the bank is read by
/// [`Banked::bank`], after the message has checked its reserved bits) and each group's two bytes.
pub(crate) struct Banked {
    /// The intersection's node.
    pub node: NodeId,
    /// The alive counter.
    pub counter: AliveCounter,
    /// Byte 1: counter, bank and the message's flags.
    pub byte1: u8,
    /// The tick the readings were taken at.
    pub tick: TickEcho,
    /// The first and the second group's bytes.
    pub groups: [[u8; 2]; 2],
}

impl Banked {
    /// Checks id, length and E2E of a frame of `function` and splits its payload.
    pub(crate) fn open(frame: &impl Frame, function: Function) -> Result<Banked, DecodeError> {
        let (node, counter, [_, byte1, e0, e1, a0, a1, b0, b1]) = open_protected(frame, function)?;
        Ok(Banked {
            node,
            counter,
            byte1,
            tick: TickEcho(u16::from_le_bytes([e0, e1])),
            groups: [[a0, a1], [b0, b1]],
        })
    }

    /// The bank of byte 1, `Err(InvalidValue)` at byte 1 for 2 and 3.
    pub(crate) fn bank(&self, function: Function) -> Result<Bank, DecodeError> {
        match (self.byte1 >> 4) & 0b11 {
            0 => Ok(Bank::AB),
            1 => Ok(Bank::CD),
            _ => Err(DecodeError::InvalidValue { function, byte: 1 }),
        }
    }

    /// The frame of `function` carrying `bank`, the message's `flags` (bits 6 and 7 of byte 1),
    /// `tick` and the two groups' bytes, counter and CRC sealed in.
    pub(crate) fn seal(
        function: Function,
        (node, counter): (NodeId, AliveCounter),
        (bank, flags): (Bank, u8),
        tick: TickEcho,
        [[a0, a1], [b0, b1]]: [[u8; 2]; 2],
    ) -> CanFrame {
        let byte1 = ((bank as u8) << 4) | (flags & 0xC0);
        let [e0, e1] = tick.0.to_le_bytes();
        seal(function, node, counter, [0, byte1, e0, e1, a0, a1, b0, b1])
    }
}
