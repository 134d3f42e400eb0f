//! The site node's receive checks: every frame decoded and E2E-checked per stream (the
//! master's syncs, this node's detector pages), and a tick's detector pages put together.
//!
//! A tick's sample is handed on once every page `0..=last` of one tick echo is held
//! ([`PageSet`]); a page that does not fit (twice the same, past the last) is dropped and
//! counted, and the tick keeps the pages it had.

use embedded_can::Frame;
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::sync;
use sotl_protocol::{
    E2eChecker, E2eConfig, Freshness, Message, NodeId, PageSet, RxError, RxStats, SequenceError, TickEcho,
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

    /// Decodes and checks `frame`.
    pub(super) fn frame(&mut self, frame: &impl Frame) -> Option<SiteAccepted> {
        match Message::parse(frame) {
            Ok(message) => self.message(&message),
            Err(e) => {
                self.stats.record(&Err(RxError::Decode(e)));
                None
            }
        }
    }

    /// Checks a decoded message: whom it is for, its stream's alive counter, its page.
    pub(super) fn message(&mut self, message: &Message) -> Option<SiteAccepted> {
        let (checker, function, node) = match message {
            Message::Sync(_) => (&mut self.sync_rx, message.function(), message.node()),
            Message::SiteDetectors(d) if d.node == self.node && self.listens_to_detectors => {
                (&mut self.detector_rx, message.function(), message.node())
            }
            _ => return None,
        };
        if let Some(counter) = message.counter() {
            let checked = match checker.check(counter) {
                Ok(_) => Ok(()),
                Err(SequenceError::Stale { expected, received }) => {
                    Err(RxError::Stale { function, node, expected, received })
                }
                Err(_) => Err(RxError::Repeated { function, node, counter }),
            };
            if let Err(e) = checked {
                self.stats.record(&Err(e));
                return None;
            }
        }
        self.stats.record_accepted(Freshness::Unprotected);
        match message {
            Message::Sync(s) => Some(SiteAccepted::Sync(*s)),
            Message::SiteDetectors(d) => self.page(d),
            _ => None,
        }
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
