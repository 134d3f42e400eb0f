//! [`SiteBus`]: one site's controller node on the in-process virtual CAN bus, with the master's
//! side of the lock-step (what `sotl-sim run --site FILE --bus virtual` uses).
//!
//! Each tick `t` starts at bus time `t · period`: the master sends its [`sync`] for `t` and the
//! site's [`site_detectors`] pages for `t` in one delivery round; the node takes each frame at
//! the time its transmission ended ([`SiteNode::handle_frame`]) and answers at that time; a
//! second round carries its [`site_lamp_state`] pages (and its status) back. The master decodes
//! and E2E-checks every page and hands back the tick's lamps once it holds every page of `t`
//! ([`PageSet`]). With `--candump FILE` every frame on the wire goes to a candump `-L` log at
//! a fixed epoch, so logs of seeded runs are byte-identical.

use std::path::{Path, PathBuf};

use sotl_bus::candump::CandumpTap;
use sotl_bus::{BusConfig, BusTime, EndpointConfig, EndpointId, Filter, VirtualBus};
use sotl_firmware::phase_control::PhaseLamps;
use sotl_firmware::safety::MonitorProgram;
use sotl_firmware::site::{Indication, Intersection};
use sotl_firmware_node::clock::Millis;
use sotl_firmware_node::site_node::site_wire::indication_of;
use sotl_firmware_node::site_node::{SiteNode, SiteNodeConfig, SiteNodeError};
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::site_lamp_state::{self, GROUPS_PER_PAGE};
use sotl_protocol::frames::sync;
use sotl_protocol::{
    AliveCounter, CanFrame, DecodeError, E2eChecker, E2eConfig, Message, Page, PageSet, TickEcho,
};

use crate::bus_link::CANDUMP_EPOCH;

/// Why a site bus run stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SiteBusError {
    /// The node refused the site, the parameters or the monitor card.
    #[error("site node refused to start: {0}")]
    Node(SiteNodeError),
    /// The candump log could not be written.
    #[error("candump log {path}: {source}")]
    Candump {
        /// The log.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A frame on the wire did not decode.
    #[error("tick {tick}: a frame from the node did not decode: {source}")]
    Decode {
        /// The tick.
        tick: u32,
        /// The cause.
        #[source]
        source: DecodeError,
    },
    /// The node's lamp pages for a tick did not all arrive (or were out of sequence).
    #[error("tick {tick}: the node's lamp pages did not all arrive")]
    LampsMissing {
        /// The tick.
        tick: u32,
    },
    /// The virtual bus refused a frame (its queues are far above what a tick needs).
    #[error("tick {tick}: the virtual bus refused a frame")]
    Overrun {
        /// The tick.
        tick: u32,
    },
}

/// What crossed the bus.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SiteBusStats {
    /// Syncs the master sent.
    pub syncs: u64,
    /// Detector pages the master sent.
    pub detector_pages: u64,
    /// Lamp pages the master received.
    pub lamp_pages: u64,
    /// Status frames the master received.
    pub statuses: u64,
}

/// The master and one site node on a virtual bus.
pub struct SiteBus {
    bus: VirtualBus<CanFrame>,
    master: EndpointId,
    node_ep: EndpointId,
    node: SiteNode,
    node_id: sotl_protocol::NodeId,
    detectors: usize,
    groups: usize,
    period_ns: u64,
    sync_counter: AliveCounter,
    detector_counter: AliveCounter,
    lamp_rx: E2eChecker,
    candump: Option<PathBuf>,
    stats: SiteBusStats,
}

impl core::fmt::Debug for SiteBus {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SiteBus").field("node", &self.node_id).field("stats", &self.stats).finish()
    }
}

impl SiteBus {
    /// The master and a node for `site` (monitor card `card`), ticks `period_ms` apart in bus
    /// time; every frame goes to `candump` when given.
    ///
    /// # Errors
    /// [`SiteBusError::Node`] when the node refuses to start, [`SiteBusError::Candump`] when
    /// the log cannot be created.
    pub fn new(
        config: &SiteNodeConfig,
        site: &Intersection,
        card: MonitorProgram,
        period_ms: u16,
        candump: Option<&Path>,
    ) -> Result<SiteBus, SiteBusError> {
        let node = SiteNode::new(config, site, card).map_err(SiteBusError::Node)?;
        let mut bus = VirtualBus::new(BusConfig::DEFAULT);
        let wide = EndpointConfig::new().with_rx_capacity(1 << 10).with_tx_capacity(1 << 10);
        let node_id = config.node;
        let filters = [
            Filter::exact(sync::Repr::FUNCTION.id(sotl_protocol::NodeId::MASTER)),
            Filter::exact(site_detectors::Repr::FUNCTION.id(node_id)),
        ];
        let (Some(master), Some(node_ep)) =
            (bus.add_endpoint(wide.clone()), bus.add_endpoint(wide.with_filters(&filters)))
        else {
            return Err(SiteBusError::Overrun { tick: 0 });
        };
        if let Some(path) = candump {
            let tap = CandumpTap::create(path, "vcan0", CANDUMP_EPOCH)
                .map_err(|source| SiteBusError::Candump { path: path.to_owned(), source })?;
            bus.set_tap(Some(Box::new(tap)));
        }
        Ok(SiteBus {
            bus,
            master,
            node_ep,
            node,
            node_id,
            detectors: site.detectors().len(),
            groups: site.groups().len(),
            period_ns: u64::from(period_ms) * 1_000_000,
            sync_counter: AliveCounter::ZERO,
            detector_counter: AliveCounter::ZERO,
            lamp_rx: E2eChecker::new(E2eConfig::DEFAULT),
            candump: candump.map(Path::to_owned),
            stats: SiteBusStats::default(),
        })
    }

    /// Tick `tick` over the bus with detector sample `presence` (bit `k`: detector `k`): the
    /// lamps the node's pages carried.
    ///
    /// # Errors
    /// [`SiteBusError`] when a frame does not decode, the pages do not all come, or the bus
    /// refuses a frame.
    pub fn step(&mut self, tick: u32, presence: u64) -> Result<PhaseLamps, SiteBusError> {
        let start = BusTime::from_nanos(u64::from(tick) * self.period_ns);
        if self.bus.now().as_nanos() < start.as_nanos() {
            self.bus.advance_to(start);
        }
        self.sync_counter = self.sync_counter.next();
        let period_ms = u16::try_from(self.period_ns / 1_000_000).unwrap_or(u16::MAX);
        let s = sync::Repr { counter: self.sync_counter, tick, period_ms, ..Default::default() };
        self.send_master(tick, &s.emit())?;
        self.stats.syncs += 1;
        let pages = Page::count_for(self.detectors, DETECTORS_PER_PAGE).unwrap_or(Page::COUNT);
        for p in 0..pages {
            self.detector_counter = self.detector_counter.next();
            let page = site_detectors::Repr::page_of_word(
                self.node_id,
                self.detector_counter,
                (p, pages),
                presence,
                TickEcho::of(tick),
            );
            self.send_master(tick, &page.emit())?;
            self.stats.detector_pages += 1;
        }
        self.bus.deliver();
        self.serve_node(tick)?;
        self.bus.deliver();
        self.collect_lamps(tick)
    }

    /// Flushes the candump log and returns what crossed the bus.
    ///
    /// # Errors
    /// [`SiteBusError::Candump`] when writing the log failed.
    pub fn finish(mut self) -> Result<SiteBusStats, SiteBusError> {
        if let Some(path) = self.candump.take() {
            self.bus.finish_tap().map_err(|source| SiteBusError::Candump { path, source })?;
        }
        Ok(self.stats)
    }

    /// The node.
    #[must_use]
    pub const fn node(&self) -> &SiteNode {
        &self.node
    }

    fn send_master(&mut self, tick: u32, frame: &CanFrame) -> Result<(), SiteBusError> {
        self.bus.transmit(self.master, frame).map_err(|_| SiteBusError::Overrun { tick })
    }

    /// The node takes every frame its endpoint received at its time and answers at that time.
    fn serve_node(&mut self, tick: u32) -> Result<(), SiteBusError> {
        while let Ok((frame, at)) = self.bus.receive_timestamped(self.node_ep) {
            self.bus.advance_to(at);
            let now = Millis::new(u32::try_from(at.as_nanos() / 1_000_000).unwrap_or(u32::MAX));
            self.node.handle_frame(now, &frame);
            while self.node.poll_lamps().is_some() {}
            while let Some(out) = self.node.poll_transmit() {
                self.bus.transmit(self.node_ep, &out).map_err(|_| SiteBusError::Overrun { tick })?;
            }
        }
        Ok(())
    }

    /// The tick's lamps from the node's pages, checked.
    fn collect_lamps(&mut self, tick: u32) -> Result<PhaseLamps, SiteBusError> {
        let mut pages = PageSet::new();
        let mut shown = [Indication::Dark; 32];
        let mut complete = false;
        while let Ok(frame) = self.bus.receive(self.master) {
            match Message::parse(&frame).map_err(|source| SiteBusError::Decode { tick, source })? {
                Message::SiteLampState(p) => {
                    self.stats.lamp_pages += 1;
                    if p.node != self.node_id
                        || !p.tick.matches(tick)
                        || self.lamp_rx.check(p.counter).is_err()
                    {
                        return Err(SiteBusError::LampsMissing { tick });
                    }
                    complete = pages
                        .insert(p.tick, p.page, p.last)
                        .map_err(|_| SiteBusError::LampsMissing { tick })?;
                    let first = usize::from(p.page.get()) * GROUPS_PER_PAGE;
                    for (cell, aspect) in shown.iter_mut().skip(first).zip(p.aspects) {
                        *cell = indication_of(aspect);
                    }
                }
                Message::Status(_) => self.stats.statuses += 1,
                _ => {}
            }
        }
        if !complete {
            return Err(SiteBusError::LampsMissing { tick });
        }
        let len = u8::try_from(self.groups.min(site_lamp_state::MAX_GROUPS)).unwrap_or(u8::MAX);
        Ok(PhaseLamps::of(shown, len))
    }
}

/// The frames and bits one control tick of a site puts on the bus: the sync (shared by every
/// site on the bus, counted here once), the detector pages and the lamp pages; the status every
/// [`sotl_protocol::frames::status::HEARTBEAT_PERIOD_TICKS`] ticks is left out.
#[must_use]
pub fn frames_per_tick(groups: usize, detectors: usize) -> (u32, u32) {
    let detector_pages = u32::from(Page::count_for(detectors, DETECTORS_PER_PAGE).unwrap_or(Page::COUNT));
    let lamp_pages = u32::from(Page::count_for(groups, GROUPS_PER_PAGE).unwrap_or(Page::COUNT));
    (detector_pages, lamp_pages)
}
