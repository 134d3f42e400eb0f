//! [`E2eReceiver`]: decode and E2E-check every frame of a bus, one [`E2eChecker`] per stream.
//!
//! A stream is one protected function from one node, i.e. one id: 7 protected functions x 128
//! nodes = 896 checkers, 3 bytes each, held inline (about 2.7 KiB, no heap). Each frame comes out
//! accepted with its [`Freshness`], or rejected with its own [`RxError`] variant, and is counted
//! in [`RxStats`]: the figures a controller reports in its [`crate::frames::status`] heartbeat.

use embedded_can::Frame;

use crate::e2e::{AliveCounter, E2eChecker, E2eConfig, Freshness, SequenceError};
use crate::error::DecodeError;
use crate::id::{Function, NodeId};
use crate::message::Message;

/// Number of nodes a receiver tracks: every 7-bit address.
const NODES: usize = 128;
/// Number of protected functions (codes `0..=4`, `6..=7` and `9`; Status, code 5, and
/// EventRecord, code 8, carry no alive counter).
const PROTECTED: usize = 8;

/// The checker row of a protected function, `None` for Status and EventRecord.
const fn stream_row(function: Function) -> Option<usize> {
    match function.code() {
        code @ 0..=4 => Some(code as usize),
        code @ 6..=7 => Some(code as usize - 1),
        9 => Some(7),
        _ => None,
    }
}

/// A frame that passed every check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Received {
    /// The decoded message.
    pub message: Message,
    /// How it relates to its stream's previous frame.
    pub freshness: Freshness,
}

/// Why [`E2eReceiver::receive`] dropped a frame: one variant per check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum RxError {
    /// The frame is not a valid catalogue message: unknown id, remote frame, wrong length,
    /// CRC error or invalid value ([`DecodeError`]).
    Decode(DecodeError),
    /// The stream's alive counter did not advance: a repeated frame.
    Repeated {
        /// The message.
        function: Function,
        /// The sender.
        node: NodeId,
        /// The repeated counter.
        counter: AliveCounter,
    },
    /// The stream's alive counter jumped by more than the configured maximum: frames were lost
    /// or an old frame came back. The stream resynchronizes on this counter.
    Stale {
        /// The message.
        function: Function,
        /// The sender.
        node: NodeId,
        /// The counter an in-sequence frame would have carried.
        expected: AliveCounter,
        /// The counter received.
        received: AliveCounter,
    },
}

impl From<DecodeError> for RxError {
    fn from(e: DecodeError) -> RxError {
        RxError::Decode(e)
    }
}

impl core::fmt::Display for RxError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            RxError::Decode(e) => write!(f, "{e}"),
            RxError::Repeated { function, node, counter } => {
                write!(f, "{function} from node {}: repeated alive counter {}", node.get(), counter.get())
            }
            RxError::Stale { function, node, expected, received } => write!(
                f,
                "{function} from node {}: stale or skipped, alive counter {} (expected {})",
                node.get(),
                received.get(),
                expected.get()
            ),
        }
    }
}

impl core::error::Error for RxError {}

/// Counts of accepted and dropped frames, all wrapping `u32`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RxStats {
    /// Frames accepted.
    pub accepted: u32,
    /// Frames missing inside accepted sequences (counter steps above 1).
    pub lost: u32,
    /// Dropped: id not in the catalogue.
    pub unknown_id: u32,
    /// Dropped: remote frame.
    pub remote: u32,
    /// Dropped: wrong length.
    pub wrong_length: u32,
    /// Dropped: CRC error.
    pub crc: u32,
    /// Dropped: undefined field value or reserved bit set.
    pub invalid_value: u32,
    /// Dropped: repeated alive counter.
    pub repeated: u32,
    /// Dropped: stale or skipped alive counter.
    pub stale: u32,
}

impl RxStats {
    /// Counts one received frame's outcome.
    pub fn record(&mut self, outcome: &Result<Received, RxError>) {
        let slot = match outcome {
            Ok(Received { freshness, .. }) => {
                self.record_accepted(*freshness);
                return;
            }
            Err(RxError::Decode(e)) => match e {
                DecodeError::UnknownId { .. } | DecodeError::WrongFunction { .. } => &mut self.unknown_id,
                DecodeError::RemoteFrame { .. } => &mut self.remote,
                DecodeError::WrongLength { .. } => &mut self.wrong_length,
                DecodeError::CrcError { .. } => &mut self.crc,
                DecodeError::InvalidValue { .. } => &mut self.invalid_value,
            },
            Err(RxError::Repeated { .. }) => &mut self.repeated,
            Err(RxError::Stale { .. }) => &mut self.stale,
        };
        *slot = slot.wrapping_add(1);
    }

    /// Counts one accepted frame of `freshness`, as [`record`](Self::record) does for an
    /// `Ok`, for a receiver that has no [`Received`] to hand (no copy of the message made).
    pub fn record_accepted(&mut self, freshness: Freshness) {
        if let Freshness::InSequence { lost } = freshness {
            self.lost = self.lost.wrapping_add(u32::from(lost));
        }
        self.accepted = self.accepted.wrapping_add(1);
    }

    /// Frames dropped as repeated or stale.
    #[must_use]
    pub const fn sequence_errors(&self) -> u32 {
        self.repeated.wrapping_add(self.stale)
    }

    /// Frames dropped as malformed: unknown id, remote, wrong length, invalid value.
    #[must_use]
    pub const fn malformed(&self) -> u32 {
        self.unknown_id
            .wrapping_add(self.remote)
            .wrapping_add(self.wrong_length)
            .wrapping_add(self.invalid_value)
    }

    /// Every dropped frame.
    #[must_use]
    pub const fn dropped(&self) -> u32 {
        self.malformed().wrapping_add(self.crc).wrapping_add(self.sequence_errors())
    }
}

/// Decodes and E2E-checks every frame of a bus; sans-IO: feed it frames, read the outcome.
#[derive(Clone, Debug)]
pub struct E2eReceiver {
    checkers: [[E2eChecker; NODES]; PROTECTED],
    stats: RxStats,
}

impl E2eReceiver {
    /// A receiver that has seen no frame; every stream uses `config`.
    #[must_use]
    pub const fn new(config: E2eConfig) -> E2eReceiver {
        E2eReceiver {
            checkers: [[E2eChecker::new(config); NODES]; PROTECTED],
            stats: RxStats::default_const(),
        }
    }

    /// Decodes `frame`, checks its stream's alive counter, counts the outcome.
    pub fn receive(&mut self, frame: &impl Frame) -> Result<Received, RxError> {
        let outcome = self.classify(frame);
        self.stats.record(&outcome);
        outcome
    }

    fn classify(&mut self, frame: &impl Frame) -> Result<Received, RxError> {
        let message = Message::parse(frame)?;
        let (function, node) = (message.function(), message.node());
        let (Some(counter), Some(checker)) = (message.counter(), self.checker_mut(function, node)) else {
            return Ok(Received { message, freshness: Freshness::Unprotected });
        };
        match checker.check(counter) {
            Ok(freshness) => Ok(Received { message, freshness }),
            Err(SequenceError::Repeated { counter }) => Err(RxError::Repeated { function, node, counter }),
            Err(SequenceError::Stale { expected, received }) => {
                Err(RxError::Stale { function, node, expected, received })
            }
        }
    }

    /// The checker of one stream, `None` for an unprotected function.
    #[must_use]
    pub fn checker(&self, function: Function, node: NodeId) -> Option<&E2eChecker> {
        self.checkers.get(stream_row(function)?)?.get(usize::from(node.get()))
    }

    fn checker_mut(&mut self, function: Function, node: NodeId) -> Option<&mut E2eChecker> {
        self.checkers.get_mut(stream_row(function)?)?.get_mut(usize::from(node.get()))
    }

    /// Forgets one stream's reference counter (after its timeout), so its next frame is
    /// [`Freshness::Initial`].
    pub fn reset_stream(&mut self, function: Function, node: NodeId) {
        if let Some(c) = self.checker_mut(function, node) {
            c.reset();
        }
    }

    /// Forgets every stream's reference counter and the statistics.
    pub fn reset(&mut self) {
        for c in self.checkers.iter_mut().flatten() {
            c.reset();
        }
        self.stats = RxStats::default();
    }

    /// The counts so far.
    #[must_use]
    pub const fn stats(&self) -> &RxStats {
        &self.stats
    }
}

impl Default for E2eReceiver {
    fn default() -> E2eReceiver {
        E2eReceiver::new(E2eConfig::DEFAULT)
    }
}

impl RxStats {
    const fn default_const() -> RxStats {
        RxStats {
            accepted: 0,
            lost: 0,
            unknown_id: 0,
            remote: 0,
            wrong_length: 0,
            crc: 0,
            invalid_value: 0,
            repeated: 0,
            stale: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::CanFrame;
    use crate::frames::test_util::{corrupt, raw};
    use crate::frames::{detector_counts, lamp_state, status};

    #[test]
    fn every_function_with_an_alive_counter_has_a_stream_of_its_own() {
        let rows: Vec<Option<usize>> = Function::ALL.iter().map(|f| stream_row(*f)).collect();
        for (f, row) in Function::ALL.iter().zip(&rows) {
            let counted = !matches!(f, Function::Status | Function::EventRecord);
            assert_eq!(row.is_some(), counted, "{f:?}");
            assert!(row.is_none_or(|r| r < PROTECTED), "{f:?}");
        }
        let mut used: Vec<usize> = rows.iter().flatten().copied().collect();
        used.sort_unstable();
        used.dedup();
        assert_eq!(used.len(), PROTECTED, "one row per protected function");
    }

    #[test]
    fn a_repeated_beyond_frame_is_dropped_as_repeated() {
        let beyond = crate::frames::beyond::Repr {
            node: NodeId::new(4).unwrap(),
            counter: AliveCounter::new(3).unwrap(),
            bank: crate::frames::detector_counts::Bank::AB,
            tick: crate::TickEcho::of(7),
            groups: Default::default(),
        }
        .emit();
        let mut rx = E2eReceiver::new(E2eConfig::default());
        assert_eq!(rx.receive(&beyond).unwrap().freshness, Freshness::Initial);
        assert!(matches!(rx.receive(&beyond), Err(RxError::Repeated { .. })));
    }

    fn lamp(node: u8, counter: u8) -> CanFrame {
        lamp_state::Repr {
            node: NodeId::new(node).unwrap(),
            counter: AliveCounter::new(counter).unwrap(),
            ..Default::default()
        }
        .emit()
    }

    #[test]
    fn each_fault_is_its_own_error() {
        let mut rx = E2eReceiver::new(E2eConfig::new(2).unwrap());
        assert_eq!(rx.receive(&lamp(4, 0)).unwrap().freshness, Freshness::Initial);
        assert_eq!(rx.receive(&lamp(4, 1)).unwrap().freshness, Freshness::InSequence { lost: 0 });
        // Repeated counter.
        let node = NodeId::new(4).unwrap();
        assert_eq!(
            rx.receive(&lamp(4, 1)),
            Err(RxError::Repeated {
                function: Function::LampState,
                node,
                counter: AliveCounter::new(1).unwrap()
            })
        );
        // One frame lost: still accepted, loss reported.
        assert_eq!(rx.receive(&lamp(4, 3)).unwrap().freshness, Freshness::InSequence { lost: 1 });
        // Stale: counter 9 after 3.
        assert_eq!(
            rx.receive(&lamp(4, 9)),
            Err(RxError::Stale {
                function: Function::LampState,
                node,
                expected: AliveCounter::new(4).unwrap(),
                received: AliveCounter::new(9).unwrap()
            })
        );
        // Corrupted CRC.
        assert!(matches!(
            rx.receive(&corrupt(&lamp(4, 10), 2, 0x04)),
            Err(RxError::Decode(DecodeError::CrcError { .. }))
        ));
        // Wrong length.
        assert!(matches!(
            rx.receive(&raw(0x104, &[0; 7])),
            Err(RxError::Decode(DecodeError::WrongLength { expected: 8, got: 7, .. }))
        ));
        // Unknown id.
        assert!(matches!(
            rx.receive(&raw(0x544, &[0; 8])),
            Err(RxError::Decode(DecodeError::UnknownId { .. }))
        ));
        // Resynchronized after the stale frame.
        assert_eq!(rx.receive(&lamp(4, 10)).unwrap().freshness, Freshness::InSequence { lost: 0 });

        let s = rx.stats();
        assert_eq!(
            (s.accepted, s.lost, s.repeated, s.stale, s.crc, s.wrong_length, s.unknown_id),
            (4, 1, 1, 1, 1, 1, 1)
        );
        assert_eq!((s.sequence_errors(), s.malformed(), s.dropped()), (2, 2, 5));
    }

    #[test]
    fn the_pages_of_the_site_frames_are_each_one_counter_step_of_their_own_stream() {
        use crate::frames::{page::Page, site_detectors, site_lamp_state};
        let mut rx = E2eReceiver::default();
        let node = NodeId::new(9).unwrap();
        let lamp_page = |counter: u8, page: u8| site_lamp_state::Repr {
            node,
            counter: AliveCounter::new(counter).unwrap(),
            page: Page::new(page).unwrap(),
            last: page == 1,
            ..Default::default()
        };
        assert_eq!(rx.receive(&lamp_page(0, 0).emit()).unwrap().freshness, Freshness::Initial);
        assert_eq!(rx.receive(&lamp_page(1, 1).emit()).unwrap().freshness, Freshness::InSequence { lost: 0 });
        // The detector stream of the same node starts on its own.
        let det = site_detectors::Repr { node, counter: AliveCounter::new(1).unwrap(), ..Default::default() };
        assert_eq!(rx.receive(&det.emit()).unwrap().freshness, Freshness::Initial);
        assert!(matches!(rx.receive(&lamp_page(1, 1).emit()), Err(RxError::Repeated { .. })));
        assert!(rx.checker(Function::SiteLampState, node).is_some());
        assert!(rx.checker(Function::SiteDetectors, node).is_some());
        assert_eq!(rx.checker(Function::Status, node), None);
    }

    #[test]
    fn streams_are_independent() {
        let mut rx = E2eReceiver::default();
        assert!(rx.receive(&lamp(1, 5)).is_ok());
        // Same counter on another node, and on another function of the same node: both fresh.
        assert_eq!(rx.receive(&lamp(2, 5)).unwrap().freshness, Freshness::Initial);
        let det = detector_counts::Repr {
            node: NodeId::new(1).unwrap(),
            counter: AliveCounter::new(5).unwrap(),
            ..Default::default()
        };
        assert_eq!(rx.receive(&det.emit()).unwrap().freshness, Freshness::Initial);
        // Unprotected status frames are accepted as such, however often repeated.
        let st = status::Repr::default().emit();
        for _ in 0..3 {
            assert_eq!(rx.receive(&st).unwrap().freshness, Freshness::Unprotected);
        }
        rx.reset_stream(Function::LampState, NodeId::new(1).unwrap());
        assert_eq!(rx.receive(&lamp(1, 5)).unwrap().freshness, Freshness::Initial);
        assert_eq!(rx.checker(Function::Status, NodeId::MASTER), None);
        rx.reset();
        assert_eq!(rx.stats().accepted, 0);
    }
}
