//! Event record (function 8, id `0x400 + node`): one entry of a controller's hi-resolution
//! event log.
//!
//! Sent by a controller only when its event log is switched on (a run's `--event-log`), one
//! frame per event, after the tick's lamp command, in the order the events happened. Logging
//! only, so not E2E protected (the CAN CRC still guards it); the 5-bit sequence number lets a
//! logger count frames it missed.
//!
//! | byte | bits | field |
//! |---|---|---|
//! | 0 | | `code`: the Indiana hi-resolution enumeration number (1 begin green, 82 detector on…) |
//! | 1 | | `parameter`: the phase or detector channel number (1-based, as the site numbers them) |
//! | 2 | 0..=2 | `reason`, [`Reason`]: the controller's own reason beside a termination (4, 5, 6), else 0 |
//! | 2 | 3..=7 | `sequence`, wrapping `0..=31` per node |
//! | 3..=7 | | `time`: tenths of a second since the log's epoch, u40 little-endian |

use embedded_can::{Frame, StandardId};

use super::open_plain;
use crate::error::DecodeError;
use crate::frame::CanFrame;
use crate::id::{Function, NodeId};

/// The controller's reason for ending a green, `0..=7` on the wire (all three bits): 0 none,
/// then threshold, platoon passed, cut-off, max green, plan, reset, a compared method's own rule
/// (`sotl_firmware::event_log::Termination`'s code plus one).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Reason(u8);

impl Reason {
    /// No reason: the event is not a termination.
    pub const NONE: Reason = Reason(0);

    /// The wire code `code`, `None` when `code > 7`.
    #[must_use]
    pub const fn new(code: u8) -> Option<Reason> {
        if code <= 7 { Some(Reason(code)) } else { None }
    }

    /// The wire code.
    #[must_use]
    pub const fn get(self) -> u8 {
        self.0
    }
}

/// A log time in tenths of a second, `0 ..= 2⁴⁰ − 1`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Tenths(u64);

impl Tenths {
    /// The largest time the frame carries.
    pub const MAX: Tenths = Tenths((1 << 40) - 1);

    /// `tenths`, `None` past [`Tenths::MAX`].
    #[must_use]
    pub const fn new(tenths: u64) -> Option<Tenths> {
        if tenths <= Tenths::MAX.0 { Some(Tenths(tenths)) } else { None }
    }

    /// The tenths of a second.
    #[must_use]
    pub const fn get(self) -> u64 {
        self.0
    }
}

/// A decoded event record.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Repr {
    /// The controller's node.
    pub node: NodeId,
    /// The enumeration number.
    pub code: u8,
    /// The phase or detector channel.
    pub parameter: u8,
    /// The controller's reason, on a termination.
    pub reason: Reason,
    /// The sequence number, `0..=31`, wrapping.
    pub sequence: u8,
    /// When it happened.
    pub time: Tenths,
}

impl Repr {
    /// The message's function.
    pub const FUNCTION: Function = Function::EventRecord;

    /// The id, `0x400 + node`.
    #[must_use]
    pub const fn id(&self) -> StandardId {
        Repr::FUNCTION.id(self.node)
    }

    /// Decodes an event record (every 3-bit reason is defined).
    pub fn parse(frame: &impl Frame) -> Result<Repr, DecodeError> {
        let (node, [code, parameter, b2, t0, t1, t2, t3, t4]) = open_plain(frame, Repr::FUNCTION)?;
        let reason = Reason(b2 & 0x07);
        let time = u64::from_le_bytes([t0, t1, t2, t3, t4, 0, 0, 0]);
        Ok(Repr { node, code, parameter, reason, sequence: b2 >> 3, time: Tenths(time) })
    }

    /// Encodes the frame (a sequence number past 31 keeps its low five bits).
    #[must_use]
    pub fn emit(&self) -> CanFrame {
        let [t0, t1, t2, t3, t4, ..] = self.time.0.to_le_bytes();
        let b2 = (self.reason.0 & 0x07) | (self.sequence << 3);
        CanFrame::from_array(self.id(), [self.code, self.parameter, b2, t0, t1, t2, t3, t4])
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::*;

    // Node 5: gap out (4) of phase 2, reason threshold (1), sequence 9, at 0x01_2345_6789 tenths.
    static BYTES: [u8; 8] = [0x04, 0x02, 0x49, 0x89, 0x67, 0x45, 0x23, 0x01];

    fn repr() -> Repr {
        Repr {
            node: NodeId::new(5).unwrap(),
            code: 4,
            parameter: 2,
            reason: Reason::new(1).unwrap(),
            sequence: 9,
            time: Tenths::new(0x01_2345_6789).unwrap(),
        }
    }

    #[test]
    fn the_static_vector_parses() {
        assert_eq!(Repr::parse(&raw(0x405, &BYTES)), Ok(repr()));
    }

    #[test]
    fn the_static_vector_is_emitted() {
        let f = repr().emit();
        assert_eq!(f.data(), &BYTES);
        assert_eq!(f.raw_id(), 0x405);
    }

    #[test]
    fn every_three_bit_reason_decodes_and_a_wider_one_is_refused() {
        let mut b = BYTES;
        b[2] = 0x07;
        assert_eq!(Repr::parse(&raw(0x405, &b)).map(|r| r.reason.get()), Ok(7));
        assert_eq!(Reason::new(8), None);
        assert_eq!(Tenths::new(1 << 40), None);
    }

    #[test]
    fn the_reason_codes_are_the_firmwares_plus_one() {
        for t in sotl_firmware::event_log::Termination::ALL {
            assert_eq!(Reason::new(t.code() + 1).map(Reason::get), Some(t.code() + 1));
        }
        assert_eq!(sotl_firmware::event_log::Termination::ALL.len(), 7);
    }
}
