//! A site controller node: a [`SiteSupervisor`] (the phase controller behind the start-up
//! sequence and a site monitor) behind the sotl CAN protocol, sans-IO, for any validated site
//! of up to `G` groups, `P` phases and `L` detectors.
//!
//! It is the two-group [`crate::node::Node`] for real intersections, with the same lock-step
//! and the same inputs and outputs: received frames ([`SiteNode::handle_frame`]), the board's
//! detector inputs when they are on its own pins ([`SiteNode::handle_samples`]), its local tick
//! ([`SiteNode::handle_local_tick`]) and passed deadlines ([`SiteNode::handle_timeout`]) in;
//! the lamps of every stepped tick ([`SiteNode::poll_lamps`]) and the frames to send
//! ([`SiteNode::poll_transmit`]) out.
//!
//! ## Lock-step
//! Every tick `t` the master sends [`sync`] for `t`, then this node's [`site_detectors`] pages
//! for `t` (`ceil(detectors / 16)` of them, the last flagged); the node steps tick `t` once it
//! holds every page of `t` (at once on the sync when its detectors are on its pins) and answers
//! with its [`site_lamp_state`] pages for `t` (`ceil(groups / 8)`, the last flagged; every
//! [`SiteNodeConfig::heartbeat_ticks`] ticks a [`status`] frame before them). A tick whose pages
//! do not all come within [`SiteNodeConfig::detector_timeout_ms`] steps without them: every
//! group is on recall ([`SiteLoops`](sotl_firmware::detector::SiteLoops)), the status says [`FaultFlags::DETECTOR_FRAMES_MISSING`].
//! A sync's `reset` restarts the controller's rule behind the clearance of whatever is lit
//! (never the monitor; refused outside normal running), `flash` flashes and then runs the
//! all-red before the controller takes over from red, `end` ends the run ([`SiteNode::ended`]).
//! Without a sync for [`SiteNodeConfig::sync_timeout_ms`] (3 periods when the sync states one)
//! the node runs on its local tick, as the two-group node does.
//!
//! ## Safety
//! [`SiteNode::new`] builds the controller and the monitor from the site and checks the monitor
//! card it is given against the controller's site: a card that does not match refuses to start
//! ([`SiteNodeError::Supervisor`]). A monitor trip latches the site's flash: its fault report
//! goes out once ([`FaultCode::ConflictingGreens`], [`FaultCode::ShortYellow`] or
//! [`FaultCode::MissingRed`] by the fault's class; the lamp pages carry `fail_safe`).
//!
//! ## Frames dropped
//! Every received frame is decoded and E2E-checked per stream (the master's sync, this node's
//! detector pages): bad CRC, repeated or stale counters and malformed frames are counted
//! ([`SiteNode::stats`]) and never acted on; so is a page that does not fit the pages held for
//! its tick ([`SiteNode::bad_pages`]).

pub mod site_core;
mod site_rx;
pub mod site_wire;
mod slot_queue;

use core::mem::MaybeUninit;

use sotl_firmware::detector::SiteLoopsConfig;
use sotl_firmware::phase_control::PhaseLamps;
use sotl_firmware::safety::supervisor::MonitorSource;
use sotl_firmware::safety::{
    LampReading, MonitorProfile, MonitorProgram, SiteMonitorFault, SiteSupervisor, SiteSupervisorError,
    SiteSupervisorMode, StartupSequence,
};
use sotl_firmware::site::Intersection;
use sotl_firmware::{Instant, Method, Params, PhaseControllerError, Site};
#[allow(unused_imports)] // `site_detectors` and `sync` are named by the docs.
use sotl_protocol::frames::{fault_report, site_detectors, site_lamp_state, status, sync};
use sotl_protocol::{
    AliveCounter, CanFrame, FaultCode, FaultFlags, Message, MethodCode, Mode, NodeId, RxStats, U24,
};

pub use self::site_core::SiteCore;
use self::site_rx::{SiteAccepted, SiteRx};
use self::slot_queue::SlotQueue;
use crate::clock::Millis;
use crate::node::LocalStart;
use crate::node::lock_step::{LockStep, Pending, Timeout};

/// Frames a site node queues for sending: two ticks of four lamp pages, a status and fault
/// reports.
pub const SITE_TX_QUEUE: usize = 12;

/// Lamp states a site node queues for the outputs (as [`crate::node::LAMP_QUEUE`]).
pub const SITE_LAMP_QUEUE: usize = 4;

/// Where the node's detector inputs come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SiteDetectorSource {
    /// The board's own inputs, handed in with [`SiteNode::handle_samples`].
    Pins,
    /// [`site_detectors`] pages from a detector card (or the simulator).
    Frames,
}

/// A site node's configuration (the site itself is handed to [`SiteNode::new`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SiteNodeConfig {
    /// This intersection's node address (1..=127).
    pub node: NodeId,
    /// The control method.
    pub method: Method,
    /// Its parameters, in site ticks.
    pub params: Params,
    /// The intersection's grid position (read by optim only).
    pub position: Site,
    /// The monitor's fault timing: NEMA TS2 in field profiles, one tick in the paper's.
    pub profile: MonitorProfile,
    /// What the monitor watches.
    pub source: MonitorSource,
    /// Start-up flash and all-red.
    pub startup: StartupSequence,
    /// How loop presence becomes zone counts.
    pub loops: SiteLoopsConfig,
    /// Seed of the no-corr offset draw.
    pub seed: u64,
    /// Where detector inputs come from.
    pub detectors: SiteDetectorSource,
    /// Local running before the first sync.
    pub local_start: LocalStart,
    /// No sync for this long means the master is lost, when syncs state no period.
    pub sync_timeout_ms: u32,
    /// After a sync, how long to wait for this tick's detector pages.
    pub detector_timeout_ms: u32,
    /// A status frame every this many steps (≥ 1).
    pub heartbeat_ticks: u32,
}

impl SiteNodeConfig {
    /// A field cabinet's configuration for node `node` running `method` on a site of `tick`
    /// (a board's compiled-in site): the paper's parameters scaled to the tick (`p`, `θ`,
    /// `φ_min`, the cut-off minimum green, yellow and all-red × ticks per second; a 60 s
    /// maximum green), NEMA TS2 monitor timing on the commanded lamps (the paper profile at the
    /// paper's one-second tick), a 5 s start-up flash and 2 s all-red, loops read with a 2 s
    /// standing time and a 10 s zone clearance at 7.5 m a vehicle, detector pages from the bus,
    /// waiting for the master, a status every 10 ticks.
    #[must_use]
    pub fn field(node: NodeId, method: Method, tick: sotl_firmware::site::TickLength) -> SiteNodeConfig {
        let k = (1000 / tick.millis().max(1)).max(1);
        let p = Params::PAPER;
        let scale = |t: sotl_firmware::Ticks| sotl_firmware::Ticks(t.get().saturating_mul(k));
        let params = Params {
            period: scale(p.period),
            theta: p.theta.saturating_mul(k),
            phi_min: scale(p.phi_min),
            cutoff_min_green: scale(p.cutoff_min_green),
            yellow: scale(p.yellow),
            all_red: scale(p.all_red),
            max_green: Some(sotl_firmware::Ticks(60 * k)),
            ..p
        };
        let paper = tick == sotl_firmware::site::TickLength::PAPER;
        SiteNodeConfig {
            node,
            method,
            params,
            position: Site::default(),
            profile: if paper { MonitorProfile::Paper } else { MonitorProfile::Field },
            source: MonitorSource::Commanded,
            startup: StartupSequence {
                flash: sotl_firmware::Ticks(5 * k),
                all_red: sotl_firmware::Ticks(2 * k),
            },
            loops: SiteLoopsConfig {
                standing: sotl_firmware::Ticks(2 * k),
                zone_clearance: sotl_firmware::Ticks(10 * k),
                vehicle_spacing: sotl_firmware::site::Centimetres(750),
                recall: sotl_firmware::detector::recall_for(&params),
            },
            seed: u64::from(node.get()),
            detectors: SiteDetectorSource::Frames,
            local_start: LocalStart::AfterSyncLoss,
            sync_timeout_ms: 1000,
            detector_timeout_ms: 50,
            heartbeat_ticks: status::HEARTBEAT_PERIOD_TICKS,
        }
    }
}

/// Why a site node refused to start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SiteNodeError {
    /// The controller refused the site or the parameters.
    Controller(PhaseControllerError),
    /// The supervisor refused: the monitor card does not match the controller's site.
    Supervisor(SiteSupervisorError),
    /// The site has more groups or detectors than the protocol's pages carry (32, 64).
    TooLargeForTheBus,
}

impl core::fmt::Display for SiteNodeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SiteNodeError::Controller(e) => write!(f, "controller: {e}"),
            SiteNodeError::Supervisor(e) => write!(f, "supervisor: {e}"),
            SiteNodeError::TooLargeForTheBus => {
                f.write_str("the site has more than 32 groups or 64 detectors, more than its frames carry")
            }
        }
    }
}

impl core::error::Error for SiteNodeError {}

/// What a step was fed.
#[derive(Clone, Copy)]
enum SiteInput {
    /// Presence and fault bits per detector, and the card's fault.
    Sample { presence: u64, fault: u64, card_fault: bool },
    /// No detector data for this tick: every group on recall.
    Missing,
}

/// One site's controller node.
#[derive(Clone, Debug)]
pub struct SiteNode<const G: usize = 32, const P: usize = 16, const L: usize = 64> {
    config: SiteNodeConfig,
    core: SiteCore<G, P, L>,
    rx: SiteRx,
    lock_step: LockStep,
    /// Frames to send, each written in its slot.
    tx: SlotQueue<CanFrame, SITE_TX_QUEUE>,
    /// Lamp states to drive, each written in its slot by the step.
    lamps: SlotQueue<PhaseLamps<G>, SITE_LAMP_QUEUE>,
    /// The board's latest detector reading ([`SiteDetectorSource::Pins`]).
    pins: (u64, u64),
    next_tick: u32,
    lamp_counter: AliveCounter,
    fault_counter: AliveCounter,
    reported_trip: bool,
    frames_missing: bool,
    steps: u32,
    refused_steps: u32,
    refused_resets: u32,
    tx_overflows: u32,
    ended: bool,
}

impl<const G: usize, const P: usize, const L: usize> SiteNode<G, P, L> {
    /// A node for `site` whose monitor is programmed with `card`, having seen no frame.
    ///
    /// # Errors
    /// [`SiteNodeError`] when the controller refuses the site or parameters, the card does not
    /// match the controller's site, or the site does not fit the protocol's pages.
    pub fn new<const SL: usize>(
        config: &SiteNodeConfig,
        site: &Intersection<G, P, SL>,
        card: MonitorProgram<G>,
    ) -> Result<SiteNode<G, P, L>, SiteNodeError> {
        let core = SiteCore::new(config, site, card)?;
        Ok(Self::with_core(config, core))
    }

    /// [`new`](Self::new) built in `slot` (a board's static); returns the node in it. Nothing
    /// large crosses the stack or a `Result`: the node is written in the slot with an empty
    /// supervisor, whose controller (program, timing, rule) and monitor are then built in place.
    ///
    /// # Errors
    /// As [`new`](Self::new); the slot then holds a node that is never handed out.
    pub fn new_in<'s, const SL: usize>(
        slot: &'s mut MaybeUninit<SiteNode<G, P, L>>,
        config: &SiteNodeConfig,
        site: &Intersection<G, P, SL>,
        card: MonitorProgram<G>,
    ) -> Result<&'s mut SiteNode<G, P, L>, SiteNodeError> {
        let node = slot.write(Self::with_core(config, SiteCore::unarmed(site, config)));
        node.core.arm(config, site, &card)?;
        Ok(node)
    }

    /// The node of `core` as it is before any frame (inlined: in `new_in` it is built in the
    /// slot itself).
    #[inline(always)]
    fn with_core(config: &SiteNodeConfig, core: SiteCore<G, P, L>) -> SiteNode<G, P, L> {
        SiteNode {
            config: *config,
            core,
            rx: SiteRx::new(config.node, config.detectors == SiteDetectorSource::Frames),
            lock_step: LockStep::with(
                config.detectors == SiteDetectorSource::Pins,
                config.sync_timeout_ms,
                config.detector_timeout_ms,
                config.local_start,
            ),
            tx: SlotQueue::new(BLANK_FRAME),
            lamps: SlotQueue::new(PhaseLamps::NONE),
            pins: (0, 0),
            next_tick: 0,
            lamp_counter: AliveCounter::ZERO,
            fault_counter: AliveCounter::ZERO,
            reported_trip: false,
            frames_missing: false,
            steps: 0,
            refused_steps: 0,
            refused_resets: 0,
            tx_overflows: 0,
            ended: false,
        }
    }

    /// A frame received at `now`: decoded, checked, acted on.
    pub fn handle_frame(&mut self, now: Millis, frame: &impl embedded_can::Frame) {
        if let Some(accepted) = self.rx.frame(frame) {
            self.on_accepted(now, accepted);
        }
    }

    /// [`handle_frame`](Self::handle_frame) for a frame [`Message::parse`] already decoded.
    pub fn handle_message(&mut self, now: Millis, message: Message) {
        if let Some(accepted) = self.rx.message(&message) {
            self.on_accepted(now, accepted);
        }
    }

    /// The board's detector inputs ([`SiteDetectorSource::Pins`]): bit `k` of `presence` and
    /// `fault` for detector `k`, used by every later step until the next reading.
    pub const fn handle_samples(&mut self, _now: Millis, presence: u64, fault: u64) {
        self.pins = (presence, fault);
    }

    /// A tick of the board's own control timer: steps only in local mode.
    pub fn handle_local_tick(&mut self) {
        let Some(pending) = self.lock_step.on_local_tick(self.next_tick) else { return };
        let input = match self.config.detectors {
            SiteDetectorSource::Pins => self.pin_sample(),
            SiteDetectorSource::Frames => SiteInput::Missing,
        };
        self.step(pending, input);
    }

    /// The deadlines passed by `now`: a tick whose detector pages are late steps without them;
    /// a silent master sends the node into local mode.
    pub fn handle_timeout(&mut self, now: Millis) {
        match self.lock_step.on_timeout(now) {
            Timeout::None | Timeout::MasterLost => {}
            Timeout::DetectorFrameLate(pending) => {
                self.frames_missing = true;
                self.step(pending, SiteInput::Missing);
            }
        }
    }

    /// The earliest instant at which [`handle_timeout`](Self::handle_timeout) has something to do.
    #[must_use]
    pub fn poll_timeout(&self) -> Option<Millis> {
        self.lock_step.poll_timeout()
    }

    /// The next frame to send, oldest first.
    pub fn poll_transmit(&mut self) -> Option<CanFrame> {
        self.tx.pop_with(|frame| *frame)
    }

    /// [`poll_transmit`](Self::poll_transmit) read in its queue slot: `send` gets the next
    /// frame by reference (no copy of it out), then it leaves the queue; `None` when none waits.
    pub fn poll_transmit_with<R>(&mut self, send: impl FnOnce(&CanFrame) -> R) -> Option<R> {
        self.tx.pop_with(send)
    }

    /// The lamps of the next stepped tick to drive, oldest first.
    pub fn poll_lamps(&mut self) -> Option<PhaseLamps<G>> {
        self.lamps.pop_with(|lamps| *lamps)
    }

    /// [`poll_lamps`](Self::poll_lamps) read in its queue slot: `drive` gets the next lamp
    /// state by reference, then it leaves the queue; `None` when none waits.
    pub fn poll_lamps_with<R>(&mut self, drive: impl FnOnce(&PhaseLamps<G>) -> R) -> Option<R> {
        self.lamps.pop_with(drive)
    }

    /// The lamps read back from the drivers after driving a lamp state ([`MonitorSource::ReadBack`]),
    /// `readings[g]` for group `g`. A trip queues the flash at once, ahead of any lamp state not
    /// driven yet, sends the fault report, and returns the fault.
    pub fn observe_readback(&mut self, readings: &[LampReading]) -> Option<SiteMonitorFault> {
        let fault = self.core.supervisor_mut().observe_readback(readings)?;
        self.lamps.clear();
        let supervisor = self.core.supervisor();
        let _ = self.lamps.push_with(|slot| supervisor.flash_lamps_into(slot));
        self.report_trip();
        Some(fault)
    }

    /// The supervisor (controller, monitor, mode).
    #[must_use]
    pub const fn supervisor(&self) -> &SiteSupervisor<G, P> {
        self.core.supervisor()
    }

    /// The control core (supervisor and loop front end).
    #[must_use]
    pub const fn core(&self) -> &SiteCore<G, P, L> {
        &self.core
    }

    /// Received-frame counts, dropped frames by reason.
    #[must_use]
    pub const fn stats(&self) -> &RxStats {
        self.rx.stats()
    }

    /// Detector pages dropped because they did not fit the pages held for their tick.
    #[must_use]
    pub const fn bad_pages(&self) -> u32 {
        self.rx.bad_pages()
    }

    /// True once a sync with `end` was stepped.
    #[must_use]
    pub const fn ended(&self) -> bool {
        self.ended
    }

    /// Steps refused because [`SITE_LAMP_QUEUE`] lamp states waited to be driven, wrapping.
    #[must_use]
    pub const fn refused_steps(&self) -> u32 {
        self.refused_steps
    }

    /// Sync reset orders refused because the supervisor was not running, wrapping.
    #[must_use]
    pub const fn refused_resets(&self) -> u32 {
        self.refused_resets
    }

    /// Frames dropped because the transmit queue was full, wrapping.
    #[must_use]
    pub const fn tx_overflows(&self) -> u32 {
        self.tx_overflows
    }

    /// True while the node runs on its own tick.
    #[must_use]
    pub const fn is_local(&self) -> bool {
        self.lock_step.is_local()
    }

    /// The status frame this node would send now.
    #[must_use]
    pub fn status(&self) -> status::Repr {
        let mode = match self.core.supervisor().mode() {
            SiteSupervisorMode::StartupFlash { .. } | SiteSupervisorMode::StartupAllRed { .. } => {
                Mode::Startup
            }
            SiteSupervisorMode::FailSafe(_) => Mode::FailSafe,
            SiteSupervisorMode::Running if self.lock_step.is_local() => Mode::Local,
            SiteSupervisorMode::Running => Mode::Normal,
        };
        let mut faults = FaultFlags::NONE;
        if self.core.supervisor().fault().is_some() {
            faults.insert(FaultFlags::CONFLICT);
        }
        if !self.core.loops().failed().is_empty() {
            faults.insert(FaultFlags::DETECTOR);
        }
        if self.frames_missing {
            faults.insert(FaultFlags::DETECTOR_FRAMES_MISSING);
        }
        if self.lock_step.is_local() {
            faults.insert(FaultFlags::SYNC_LOST);
        }
        let low = |v: u32| (v & 0xFF) as u8;
        let stats = self.rx.stats();
        status::Repr {
            node: self.config.node,
            method: MethodCode::new(self.config.method.code()).unwrap_or(MethodCode::NONE),
            mode,
            faults,
            uptime: U24::wrapping(self.steps),
            crc_errors: low(stats.crc),
            sequence_errors: low(stats.sequence_errors()),
            malformed: low(stats.malformed().wrapping_add(self.rx.bad_pages())),
        }
    }

    fn on_accepted(&mut self, now: Millis, accepted: SiteAccepted) {
        match accepted {
            SiteAccepted::Sync(s) => self.on_sync(now, &s),
            SiteAccepted::Sample { tick, presence, fault, card_fault } => {
                let Some(pending) = self.lock_step.take_for(tick) else { return };
                self.frames_missing = false;
                self.step(pending, SiteInput::Sample { presence, fault, card_fault });
            }
        }
    }

    fn on_sync(&mut self, now: Millis, s: &sync::Repr) {
        let synced = self.lock_step.on_sync(now, s);
        if let Some(late) = synced.late {
            self.frames_missing = true;
            self.step(late, SiteInput::Missing);
        }
        if s.reset && !self.core.supervisor_mut().reset(Instant(s.tick)) {
            self.refused_resets = self.refused_resets.wrapping_add(1);
        }
        if let Some(pending) = synced.step_now {
            let input = self.pin_sample();
            self.step(pending, input);
        }
    }

    const fn pin_sample(&self) -> SiteInput {
        SiteInput::Sample { presence: self.pins.0, fault: self.pins.1, card_fault: false }
    }

    fn send(&mut self, frame: CanFrame) {
        send(&mut self.tx, &mut self.tx_overflows, frame);
    }

    /// Steps `pending`'s tick and queues its lamps and frames; no step while the lamp queue is
    /// full.
    fn step(&mut self, pending: Pending, input: SiteInput) {
        if self.lamps.is_full() {
            self.refused_steps = self.refused_steps.wrapping_add(1);
            return;
        }
        self.next_tick = pending.tick;
        if pending.flash {
            self.core.supervisor_mut().order_flash();
        }
        let (presence, fault, card_fault) = match input {
            SiteInput::Sample { presence, fault, card_fault } => (presence, fault, card_fault),
            // No detector data: a detector failure, every group on recall.
            SiteInput::Missing => (0, 0, true),
        };
        // The lamps are written straight into their queue slot (not full: checked above).
        let (core, now) = (&mut self.core, Instant(pending.tick));
        let _ = self.lamps.push_with(|slot| core.tick_into(now, presence, fault, card_fault, slot));
        self.next_tick = pending.tick.wrapping_add(1);
        self.steps = self.steps.wrapping_add(1);
        if self.core.supervisor().fault().is_some() && !self.reported_trip {
            self.report_trip();
        }
        if self.steps.is_multiple_of(self.config.heartbeat_ticks.max(1)) {
            let status = self.status();
            self.send(status.emit());
        }
        // The lamp pages go last: a master that has the last page has every frame of the step.
        let fail_safe = matches!(self.core.supervisor().mode(), SiteSupervisorMode::FailSafe(_));
        let (tx, overflows) = (&mut self.tx, &mut self.tx_overflows);
        let lamps = self.lamps.back().map_or(&[][..], PhaseLamps::as_slice);
        // Each page straight into the transmit queue (no staging copy).
        site_wire::lamp_pages(
            self.config.node,
            &mut self.lamp_counter,
            pending.tick,
            fail_safe,
            lamps,
            |r| {
                send(tx, overflows, r.emit());
            },
        );
        if pending.end {
            self.ended = true;
        }
    }

    /// The latched fault's report, once.
    fn report_trip(&mut self) {
        let Some(fault) = self.core.supervisor().fault() else { return };
        if self.reported_trip {
            return;
        }
        self.reported_trip = true;
        let (code, detail) = match fault {
            SiteMonitorFault::Conflict { a, .. } => (FaultCode::ConflictingGreens, a.0),
            SiteMonitorFault::ShortYellow { group, .. } => (FaultCode::ShortYellow, group.0),
            SiteMonitorFault::RedFail { group } => (FaultCode::MissingRed, group.0),
            SiteMonitorFault::MultipleIndications { group } => (FaultCode::LampReadBack, group.0),
            SiteMonitorFault::ShortClearance { to, .. } => (FaultCode::ConflictingGreens, to.0),
            _ => (FaultCode::ConflictingGreens, 0xFF),
        };
        self.fault_counter = self.fault_counter.next();
        let report = fault_report::Repr {
            node: self.config.node,
            counter: self.fault_counter,
            code,
            detail,
            active: true,
            latched: true,
            tick: self.next_tick.wrapping_sub(1),
        };
        self.send(report.emit());
    }
}

/// An unused transmit slot.
const BLANK_FRAME: CanFrame = CanFrame::from_array(embedded_can::StandardId::ZERO, [0; 8]);

/// Queues `frame` in `tx`; a full queue drops its oldest frame first, counted in `overflows`.
fn send(tx: &mut SlotQueue<CanFrame, SITE_TX_QUEUE>, overflows: &mut u32, frame: CanFrame) {
    if tx.is_full() {
        tx.pop_front();
        *overflows = overflows.wrapping_add(1);
    }
    let _ = tx.push_with(|slot| *slot = frame);
}
