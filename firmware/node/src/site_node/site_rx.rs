//! The site node's receive checks: every frame decoded and E2E-checked per stream (the
//! master's syncs, this node's detector pages), and a tick's detector pages put together.
//!
//! A tick's sample is handed on once every page `0..=last` of one tick echo is held
//! ([`PageSet`]); a page that does not fit (twice the same, past the last) is dropped and
//! counted, and the tick keeps the pages it had.

use embedded_can::Frame;
use sotl_protocol::classify::classify;
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::sync;
use sotl_protocol::{
    AliveCounter, DecodeError, E2eChecker, E2eConfig, Freshness, Function, Message, NodeId, PageSet, RxError,
    RxStats, SequenceError, TickEcho,
};

/// A checked input meant for this node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SiteAccepted {
    /// The master's sync.
    Sync(sync::Repr),
    /// Every page of one tick's detector sample.
    Sample {
        /// The tick the sample was taken at.
        tick: TickEcho,
        /// Bit `k`: detector `k` occupied or pressed.
        presence: u64,
        /// Bit `k`: detector `k` faulty.
        fault: u64,
        /// The card failed (any page said so).
        card_fault: bool,
    },
}

/// The decoder, the per-stream checks and the page assembly of one site node.
#[derive(Clone, Debug)]
pub(super) struct SiteRx {
    node: NodeId,
    listens_to_detectors: bool,
    sync_rx: E2eChecker,
    detector_rx: E2eChecker,
    stats: RxStats,
    pages: PageSet,
    presence: u64,
    fault: u64,
    card_fault: bool,
    bad_pages: u32,
}

impl SiteRx {
    /// Checks for `node`'s streams; detector pages are listened to when `listens_to_detectors`.
    pub(super) fn new(node: NodeId, listens_to_detectors: bool) -> SiteRx {
        SiteRx {
            node,
            listens_to_detectors,
            sync_rx: E2eChecker::new(E2eConfig::DEFAULT),
            detector_rx: E2eChecker::new(E2eConfig::DEFAULT),
            stats: RxStats::default(),
            pages: PageSet::new(),
            presence: 0,
            fault: 0,
            card_fault: false,
            bad_pages: 0,
        }
    }

    /// Decodes and checks `frame`. The two streams this node acts on, the master's sync and its
    /// own detector pages, are decoded from the id and bytes straight into their checks (no
    /// [`Message`] built and matched); every other frame goes through [`Message::parse`] as
    /// before, so the counts of dropped frames are the same either way.
    pub(super) fn frame(&mut self, frame: &impl Frame) -> Option<SiteAccepted> {
        match classify(frame.id()) {
            Ok((Function::Sync, _)) => match sync::Repr::parse(frame) {
                Ok(s) => self.sync(&s),
                Err(e) => self.decode_error(e),
            },
            Ok((Function::SiteDetectors, node)) if node == self.node && self.listens_to_detectors => {
                match site_detectors::Repr::parse(frame) {
                    Ok(d) => self.detector_page(&d),
                    Err(e) => self.decode_error(e),
                }
            }
            _ => match Message::parse(frame) {
                Ok(message) => self.message(&message),
                Err(e) => self.decode_error(e),
            },
        }
    }

    /// Checks a decoded message: whom it is for, its stream's alive counter, its page.
    pub(super) fn message(&mut self, message: &Message) -> Option<SiteAccepted> {
        match message {
            Message::Sync(s) => self.sync(s),
            Message::SiteDetectors(d) if d.node == self.node && self.listens_to_detectors => {
                self.detector_page(d)
            }
            _ => None,
        }
    }

    /// A decoded sync: accepted once its alive counter is in sequence.
    fn sync(&mut self, s: &sync::Repr) -> Option<SiteAccepted> {
        let in_sequence = Self::in_sequence(
            &mut self.sync_rx,
            &mut self.stats,
            (Function::Sync, NodeId::MASTER, s.counter),
        );
        in_sequence.then_some(SiteAccepted::Sync(*s))
    }

    /// A decoded page of this node's detector sample: held once its alive counter is in
    /// sequence, the tick's sample once it is complete.
    fn detector_page(&mut self, d: &site_detectors::Repr) -> Option<SiteAccepted> {
        let in_sequence = Self::in_sequence(
            &mut self.detector_rx,
            &mut self.stats,
            (Function::SiteDetectors, d.node, d.counter),
        );
        if in_sequence { self.page(d) } else { None }
    }

    /// Checks `counter` of `function` from `node` against its stream's `checker`, and counts
    /// the frame in `stats`, accepted or dropped by reason.
    fn in_sequence(
        checker: &mut E2eChecker,
        stats: &mut RxStats,
        (function, node, counter): (Function, NodeId, AliveCounter),
    ) -> bool {
        let checked = match checker.check(counter) {
            Ok(_) => Ok(()),
            Err(SequenceError::Stale { expected, received }) => {
                Err(RxError::Stale { function, node, expected, received })
            }
            Err(_) => Err(RxError::Repeated { function, node, counter }),
        };
        match checked {
            Ok(()) => {
                stats.record_accepted(Freshness::Unprotected);
                true
            }
            Err(e) => {
                stats.record(&Err(e));
                false
            }
        }
    }

    /// A frame that did not decode: counted by reason, dropped.
    fn decode_error(&mut self, e: DecodeError) -> Option<SiteAccepted> {
        self.stats.record(&Err(RxError::Decode(e)));
        None
    }

    /// One detector page: the tick's sample once it is complete.
    fn page(&mut self, d: &site_detectors::Repr) -> Option<SiteAccepted> {
        let fresh_tick = self.pages.tick() != Some(d.tick);
        match self.pages.insert(d.tick, d.page, d.last) {
            Err(_) => {
                self.bad_pages = self.bad_pages.wrapping_add(1);
                None
            }
            Ok(complete) => {
                if fresh_tick {
                    (self.presence, self.fault, self.card_fault) = (0, 0, false);
                }
                let shift = u32::from(d.page.get()) * u32::try_from(DETECTORS_PER_PAGE).unwrap_or(16);
                self.presence |= u64::from(d.presence).checked_shl(shift).unwrap_or(0);
                self.fault |= u64::from(d.fault).checked_shl(shift).unwrap_or(0);
                self.card_fault |= d.card_fault;
                complete.then_some(SiteAccepted::Sample {
                    tick: d.tick,
                    presence: self.presence,
                    fault: self.fault,
                    card_fault: self.card_fault,
                })
            }
        }
    }

    /// Received-frame counts, dropped frames by reason.
    pub(super) const fn stats(&self) -> &RxStats {
        &self.stats
    }

    /// Pages dropped because they did not fit their tick's pages, wrapping.
    pub(super) const fn bad_pages(&self) -> u32 {
        self.bad_pages
    }
}
