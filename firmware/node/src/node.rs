//! A sotl controller node: the [`ControlCore`] behind the sotl CAN protocol, sans-IO.
//!
//! The board hands in received frames, its millisecond clock, its local ticks and (for a board
//! with loop inputs on pins) a way to sample them; the node hands back the lamps to drive and the
//! frames to send ([`Node::poll_transmit`]).
//!
//! ## Lock-step (the simulator or the HIL harness is the master)
//! Every tick `t` the master sends [`sync`] for `t`, then this node's
//! detector frame for `t` ([`loop_presence`] or [`detector_counts`], per
//! [`DetectorSource`]); the node steps tick `t` when that detector frame arrives (at once on
//! the sync when its loops are on local pins) and answers with its [`lamp_state`] for `t` before
//! the master's next sync. Every [`NodeConfig::heartbeat_ticks`] ticks it also sends its
//! [`status`]. The lamp state is the last frame of a step (status and fault reports of that step
//! come before it), so a master that received it has every frame of the tick. A detector frame that does not come within [`NodeConfig::detector_timeout_ms`]
//! of the sync lets the node step without it: a detector failure (issue 6), so both approaches
//! are on recall ([`LoopApproachConfig::recall`](sotl_firmware::detector::LoopApproachConfig),
//! served as if vehicles were waiting, never starved) and the fault flag is raised. The steps depend
//! only on the frames, never on timing, so a run is deterministic.
//!
//! A sync with `reset` restarts the controller at its tick before that tick is stepped (the
//! paper's reset experiment, [`ControlCore::reset`]); with `flash` the tick's lamps are
//! flashing red; with `end` the node reports [`Node::ended`] after stepping it.
//!
//! ## Local mode
//! Without a sync for [`NodeConfig::sync_timeout_ms`] (3 periods when the sync states its
//! period) the node runs on the board's own tick ([`Node::local_tick`]): the lamp frames carry
//! `local`, the status says [`Mode::Local`] and [`FaultFlags::SYNC_LOST`], a
//! [`FaultCode::SyncLost`] report goes out once. With [`LocalStart::AtBoot`] it also runs
//! locally until the first sync (a stand-alone cabinet); with [`LocalStart::AfterSyncLoss`] it
//! waits for the master (an emulated board in a lock-step test). A sync brings it back: its tick
//! becomes the node's tick. Without the master's detector frames (sources other than
//! [`DetectorSource::Pins`]) both approaches are on recall meanwhile, so they are served in turn.
//!
//! ## Detector faults
//! A [`loop_presence`] frame's `card_fault` bit and per-loop `loop_fault` bits put the group's
//! approach on recall (`LoopApproach::set_card_fault`) while they are set. Every detector fault
//! raised or cleared goes out as a [`FaultReport`](fault_report) once: a loop diagnostic of the
//! control core (stuck on, no activity, chatter; detail = loop index `4 * group + loop`), a card
//! fault (detail = loop index, `0xFF` for the whole card), detector frames missing (detail = the
//! missing message's function code); the status's [`FaultFlags::DETECTOR`] and
//! [`FaultFlags::DETECTOR_FRAMES_MISSING`] stay set while they last.
//!
//! ## Frames dropped
//! Every received frame is decoded and E2E-checked ([`sotl_protocol::Message::parse`], an
//! [`E2eChecker`] per stream this node listens to); bad CRC, repeated or stale counters and
//! malformed frames are counted in [`RxStats`] (the status frame reports them) and never acted on.

use embedded_can::Frame;
use heapless::Deque;
use sotl_firmware::detector::{LoopDiagnostics, LoopSample};
use sotl_firmware::safety::{MonitorFault, SupervisorMode};
use sotl_firmware::{ApproachDemand, Demand, Lamps, PerGroup};
#[allow(unused_imports)] // `loop_presence` is named by the docs.
use sotl_protocol::frames::{detector_counts, fault_report, lamp_state, loop_presence, status, sync};
use sotl_protocol::{
    AliveCounter, Aspect as WireAspect, Bank, CanFrame, E2eChecker, E2eConfig, FaultCode, FaultFlags,
    Freshness, Group, LoopBits, LoopKind, Message, MethodCode, Mode, Node as NodeId, Received, RxError,
    RxStats, SequenceError, TickEcho, U12, U24,
};

use crate::control::{ControlCore, CoreConfig, CoreError};

/// Where the node's loop samples or zone counts come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DetectorSource {
    /// Loop inputs on the board's own pins, sampled when the node steps.
    Pins,
    /// [`loop_presence`] frames from a loop-detector card (or the simulator).
    LoopPresence,
    /// [`detector_counts`] frames from a zone-counting card (or the simulator's ideal counts).
    DetectorCounts,
}

/// Whether the node runs on its own tick before the first sync.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum LocalStart {
    /// Run locally from power-on until a master appears (a stand-alone cabinet).
    AtBoot,
    /// Wait for the first sync; run locally only after losing the master.
    AfterSyncLoss,
}

/// A node's configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct NodeConfig {
    /// This intersection's node address (1..=127).
    pub node: NodeId,
    /// The control core.
    pub core: CoreConfig,
    /// Where detector data comes from.
    pub detectors: DetectorSource,
    /// Local running before the first sync.
    pub local_start: LocalStart,
    /// No sync for this long means the master is lost, when syncs state no period (untimed).
    pub sync_timeout_ms: u32,
    /// After a sync, how long to wait for this tick's detector frame before stepping without it.
    pub detector_timeout_ms: u32,
    /// A status frame every this many steps (≥ 1; the protocol's nominal period is 10).
    pub heartbeat_ticks: u32,
}

/// A synced tick waiting for its detector frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct Pending {
    tick: u32,
    since_ms: u32,
    flash: bool,
    end: bool,
}

/// What a step was fed.
enum Input {
    Samples(PerGroup<LoopSample>),
    Counts(Demand),
    Missing,
}

/// Frames queued for sending; a board drains them every loop turn.
pub const TX_QUEUE: usize = 8;

/// One intersection's controller node.
#[derive(Clone, Debug)]
pub struct Node {
    config: NodeConfig,
    core: ControlCore,
    sync_rx: E2eChecker,
    detector_rx: E2eChecker,
    stats: RxStats,
    pending: Option<Pending>,
    /// Time of the last valid sync; `None` before the first one.
    last_sync_ms: Option<u32>,
    /// The master's control period from its last sync (0 = untimed).
    period_ms: u16,
    local: bool,
    lamp_counter: AliveCounter,
    fault_counter: AliveCounter,
    last_lamps: Option<Lamps>,
    last_change_tick: u32,
    faults: FaultFlags,
    reported_trip: bool,
    /// Loop diagnostics of the last step, per group and loop (reported on change).
    loop_diagnostics: [[LoopDiagnostics; 4]; 2],
    /// The card-reported loop faults of the last presence frame, and its card-fault bit.
    card_faults: (LoopBits, bool),
    steps: u32,
    /// Reset orders refused (start-up or fail-safe), wrapping.
    refused_resets: u32,
    ended: bool,
    tx: Deque<CanFrame, TX_QUEUE>,
    tx_overflows: u32,
}

impl Node {
    /// A node that has seen no frame; `now_ms` is the board's clock.
    ///
    /// # Errors
    /// [`CoreError`] when the controller or monitor refuse the configuration.
    pub fn new(config: &NodeConfig) -> Result<Node, CoreError> {
        Ok(Node::with_core(config, ControlCore::new(&config.core)?))
    }

    /// A node that has seen no frame, around an already built `core` (e.g.
    /// [`ControlCore::with_controller`]); `config.core` must be the configuration `core` was
    /// built with (a reset sync reuses its monitor settings).
    #[must_use]
    pub fn with_core(config: &NodeConfig, core: ControlCore) -> Node {
        Node {
            config: *config,
            core,
            sync_rx: E2eChecker::new(E2eConfig::DEFAULT),
            detector_rx: E2eChecker::new(E2eConfig::DEFAULT),
            stats: RxStats::default(),
            pending: None,
            last_sync_ms: None,
            period_ms: 0,
            local: config.local_start == LocalStart::AtBoot,
            lamp_counter: AliveCounter::ZERO,
            fault_counter: AliveCounter::ZERO,
            last_lamps: None,
            last_change_tick: 0,
            faults: FaultFlags::NONE,
            reported_trip: false,
            loop_diagnostics: [[LoopDiagnostics::default(); 4]; 2],
            card_faults: (LoopBits::default(), false),
            steps: 0,
            refused_resets: 0,
            ended: false,
            tx: Deque::new(),
            tx_overflows: 0,
        }
    }

    /// Handles one received frame at `now_ms`; returns the lamps to drive when it completed a
    /// tick. `pins` samples the board's loop inputs ([`DetectorSource::Pins`] only).
    pub fn receive(
        &mut self,
        now_ms: u32,
        frame: &impl Frame,
        pins: impl FnOnce() -> PerGroup<LoopSample>,
    ) -> Option<Lamps> {
        match Message::parse(frame) {
            Ok(message) => self.receive_message(now_ms, message, pins),
            Err(e) => {
                self.stats.record(&Err(RxError::Decode(e)));
                None
            }
        }
    }

    /// [`receive`](Self::receive) for a frame that [`Message::parse`] already decoded (its CRC
    /// checked): a host that serves several nodes from one interface decodes a broadcast sync
    /// once. The node still checks the stream's alive counter.
    pub fn receive_message(
        &mut self,
        now_ms: u32,
        message: Message,
        pins: impl FnOnce() -> PerGroup<LoopSample>,
    ) -> Option<Lamps> {
        let message = match self.check(message) {
            Ok(Some(message)) => {
                let accepted = Ok(Received { message, freshness: Freshness::Unprotected });
                self.stats.record(&accepted);
                message
            }
            Ok(None) => return None,
            Err(e) => {
                self.stats.record(&Err(e));
                return None;
            }
        };
        match message {
            Message::Sync(s) => self.on_sync(now_ms, &s, pins),
            Message::LoopPresence(p) => {
                let pending = self.take_pending_for(p.tick)?;
                self.core.set_next_tick(sotl_firmware::Instant(pending.tick));
                self.card_fault(p.loop_fault, p.card_fault);
                Some(self.step(pending, Input::Samples(samples_of(p.presence))))
            }
            Message::DetectorCounts(c) => {
                let pending = self.take_pending_for(c.tick)?;
                Some(self.step(pending, Input::Counts(demand_of(&c))))
            }
            _ => None,
        }
    }

    /// A tick of the board's own clock: steps (and returns the lamps) only in local mode.
    pub fn local_tick(&mut self, pins: impl FnOnce() -> PerGroup<LoopSample>) -> Option<Lamps> {
        if !self.local {
            return None;
        }
        let tick = self.core.next_tick().ticks();
        let input = match self.config.detectors {
            DetectorSource::Pins => Input::Samples(pins()),
            // Detector frames belong to the master's ticks: without it, the approaches are on
            // recall (served in turn, none starved) until the master returns.
            DetectorSource::LoopPresence | DetectorSource::DetectorCounts => Input::Missing,
        };
        Some(self.step(Pending { tick, since_ms: 0, flash: false, end: false }, input))
    }

    /// Timeouts at `now_ms`: a pending tick whose detector frame is late steps without it; a
    /// master silent past its timeout sends the node into local mode. Returns the lamps when a
    /// tick was stepped.
    pub fn poll(&mut self, now_ms: u32) -> Option<Lamps> {
        if let (Some(last), false) = (self.last_sync_ms, self.local)
            && now_ms.wrapping_sub(last) > self.sync_timeout_ms()
        {
            self.local = true;
            self.pending = None;
            self.faults.insert(FaultFlags::SYNC_LOST);
            self.report(FaultCode::SyncLost, 0xFF, true, false);
        }
        let pending = self.pending?;
        if now_ms.wrapping_sub(pending.since_ms) <= self.config.detector_timeout_ms {
            return None;
        }
        self.pending = None;
        self.frames_missing();
        Some(self.step(pending, Input::Missing))
    }

    /// The next frame to send, oldest first.
    pub fn poll_transmit(&mut self) -> Option<CanFrame> {
        self.tx.pop_front()
    }

    /// True once a sync with the `end` flag was stepped (the master's run is over).
    #[must_use]
    pub const fn ended(&self) -> bool {
        self.ended
    }

    /// Sync reset orders refused because the supervisor was not running, wrapping.
    #[must_use]
    pub const fn refused_resets(&self) -> u32 {
        self.refused_resets
    }

    /// True while the node runs on its own tick.
    #[must_use]
    pub const fn is_local(&self) -> bool {
        self.local
    }

    /// Received-frame counts, dropped frames by reason.
    #[must_use]
    pub const fn stats(&self) -> &RxStats {
        &self.stats
    }

    /// The control core (lamps, supervisor, loops).
    #[must_use]
    pub const fn core(&self) -> &ControlCore {
        &self.core
    }

    /// The control core, for lamp read-back.
    pub const fn core_mut(&mut self) -> &mut ControlCore {
        &mut self.core
    }

    /// Frames dropped because the transmit queue was full, wrapping.
    #[must_use]
    pub const fn tx_overflows(&self) -> u32 {
        self.tx_overflows
    }

    fn sync_timeout_ms(&self) -> u32 {
        if self.period_ms > 0 { 3 * u32::from(self.period_ms) } else { self.config.sync_timeout_ms }
    }

    /// When a decoded frame is meant for this node, checks its stream's alive counter;
    /// `Ok(None)` for valid traffic of other nodes or functions.
    fn check(&mut self, message: Message) -> Result<Option<Message>, RxError> {
        let ours = |node: NodeId, source: DetectorSource| {
            node == self.config.node && self.config.detectors == source
        };
        let checker = match message {
            Message::Sync(_) => &mut self.sync_rx,
            Message::LoopPresence(p) if ours(p.node, DetectorSource::LoopPresence) => &mut self.detector_rx,
            Message::DetectorCounts(c) if ours(c.node, DetectorSource::DetectorCounts) => {
                &mut self.detector_rx
            }
            _ => return Ok(None),
        };
        let (function, node) = (message.function(), message.node());
        let Some(counter) = message.counter() else { return Ok(Some(message)) };
        match checker.check(counter) {
            Ok(_) => Ok(Some(message)),
            Err(SequenceError::Repeated { counter }) => Err(RxError::Repeated { function, node, counter }),
            Err(SequenceError::Stale { expected, received }) => {
                Err(RxError::Stale { function, node, expected, received })
            }
            // A sequence error of a later protocol revision: out of sequence, never acted on.
            Err(_) => Err(RxError::Repeated { function, node, counter }),
        }
    }

    fn on_sync(
        &mut self,
        now_ms: u32,
        s: &sync::Repr,
        pins: impl FnOnce() -> PerGroup<LoopSample>,
    ) -> Option<Lamps> {
        self.last_sync_ms = Some(now_ms);
        self.period_ms = s.period_ms;
        if self.local {
            self.local = false;
            self.faults.remove(FaultFlags::SYNC_LOST);
            self.report(FaultCode::SyncLost, 0xFF, false, false);
        }
        let pending = Pending { tick: s.tick, since_ms: now_ms, flash: s.flash, end: s.end };
        if let Some(late) = self.pending.replace(pending) {
            // The previous tick's detector frame never came: step it without, then wait anew.
            self.pending = Some(pending);
            self.frames_missing();
            let _ = self.step(late, Input::Missing);
        }
        if s.reset {
            // The paper's reset experiment: the controller restarts at this sync's tick.
            let core = self.config.core;
            if !self.core.reset(&core, sotl_firmware::Instant(s.tick)) {
                self.refused_resets = self.refused_resets.wrapping_add(1);
            }
        }
        match self.config.detectors {
            DetectorSource::Pins => {
                self.pending = None;
                Some(self.step(pending, Input::Samples(pins())))
            }
            DetectorSource::LoopPresence | DetectorSource::DetectorCounts => None,
        }
    }

    fn take_pending_for(&mut self, echo: TickEcho) -> Option<Pending> {
        let pending = self.pending?;
        if !echo.matches(pending.tick) {
            return None;
        }
        self.pending = None;
        if self.faults.contains(FaultFlags::DETECTOR_FRAMES_MISSING) {
            self.faults.remove(FaultFlags::DETECTOR_FRAMES_MISSING);
            self.report(FaultCode::DetectorFramesMissing, self.detector_function(), false, false);
        }
        Some(pending)
    }

    /// The function code of the detector frames this node listens to (a fault report's detail).
    fn detector_function(&self) -> u8 {
        match self.config.detectors {
            DetectorSource::DetectorCounts => detector_counts::Repr::FUNCTION.code(),
            DetectorSource::LoopPresence | DetectorSource::Pins => loop_presence::Repr::FUNCTION.code(),
        }
    }

    /// This tick's detector frame did not come: flag it, and report it when it starts.
    fn frames_missing(&mut self) {
        if !self.faults.contains(FaultFlags::DETECTOR_FRAMES_MISSING) {
            self.faults.insert(FaultFlags::DETECTOR_FRAMES_MISSING);
            self.report(FaultCode::DetectorFramesMissing, self.detector_function(), true, false);
        }
    }

    /// Applies the card-reported faults of a presence frame (recall on a faulty group's
    /// approach) and reports each one raised or cleared.
    fn card_fault(&mut self, loop_fault: LoopBits, card: bool) {
        for g in [Group::A, Group::B] {
            let group = if g == Group::A { sotl_firmware::Group::A } else { sotl_firmware::Group::B };
            self.core.loops_mut().set_card_fault(group, card || loop_fault.group(g) != 0);
        }
        let (was_bits, was_card) = self.card_faults;
        self.card_faults = (loop_fault, card);
        if was_card != card {
            self.report(FaultCode::DetectorCardFault, 0xFF, card, false);
        }
        for g in [Group::A, Group::B] {
            for kind in LoopKind::ALL {
                let (was, now) = (was_bits.get(g, kind), loop_fault.get(g, kind));
                if was != now {
                    self.report(FaultCode::DetectorCardFault, LoopBits::index(g, kind), now, false);
                }
            }
        }
    }

    /// Reports every loop diagnostic raised or cleared since the last step.
    fn report_loop_diagnostics(&mut self, tick: u32) {
        for (gi, g) in [sotl_firmware::Group::A, sotl_firmware::Group::B].into_iter().enumerate() {
            let d = self.core.loops().approach(g).diagnostics();
            let now = [d.entry, d.near, d.queue, d.stop];
            let was = self.loop_diagnostics.get(gi).copied().unwrap_or_default();
            for (li, (n, w)) in now.iter().zip(was.iter()).enumerate() {
                // gi < 2, li < 4: the loop index fits in a u8.
                let detail = (4 * gi + li) as u8;
                for (code, n, w) in [
                    (FaultCode::DetectorStuckOn, n.max_presence, w.max_presence),
                    (FaultCode::DetectorNoActivity, n.no_activity, w.no_activity),
                    (FaultCode::DetectorChatter, n.erratic, w.erratic),
                ] {
                    if n != w {
                        self.report_at(tick, code, detail, n, false);
                    }
                }
            }
            if let Some(slot) = self.loop_diagnostics.get_mut(gi) {
                *slot = now;
            }
        }
    }

    fn step(&mut self, pending: Pending, input: Input) -> Lamps {
        self.core.set_next_tick(sotl_firmware::Instant(pending.tick));
        let mut lamps = match input {
            Input::Samples(s) => self.core.tick(s),
            Input::Counts(d) => self.core.tick_counts(&d),
            // No detector data for this tick: a detector failure, both approaches on recall
            // (the loops are not sampled: what they saw meanwhile is unknown).
            Input::Missing => self.core.tick_counts(&PerGroup::splat(self.config.core.loops.recall)),
        };
        if pending.flash {
            lamps = PerGroup::splat(sotl_firmware::Aspect::FlashingRed);
        }
        if self.last_lamps != Some(lamps) {
            self.last_change_tick = pending.tick;
            self.last_lamps = Some(lamps);
        }
        let mode = self.core.supervisor().mode();
        if let SupervisorMode::FailSafe(fault) = mode {
            self.faults.insert(FaultFlags::CONFLICT);
            if !self.reported_trip {
                self.reported_trip = true;
                let (code, detail) = fault_code(fault);
                self.report(code, detail, true, true);
            }
        }
        let detectors_faulty = [sotl_firmware::Group::A, sotl_firmware::Group::B]
            .iter()
            .any(|&g| self.core.loops().approach(g).failed());
        if detectors_faulty {
            self.faults.insert(FaultFlags::DETECTOR);
        } else {
            self.faults.remove(FaultFlags::DETECTOR);
        }
        self.steps = self.steps.wrapping_add(1);
        if self.steps.is_multiple_of(self.config.heartbeat_ticks.max(1)) {
            let status = self.status_repr(mode);
            self.send(status.emit());
        }
        self.report_loop_diagnostics(pending.tick);
        // The lamp state goes last: a master that has it has every frame of this step.
        self.lamp_counter = self.lamp_counter.next();
        let lamp = lamp_state::Repr {
            node: self.config.node,
            counter: self.lamp_counter,
            aspects: [wire(lamps.a), wire(lamps.b), WireAspect::Red, WireAspect::Red],
            tick: TickEcho::of(pending.tick),
            kappa: U12::saturating(self.core.supervisor().controller().kappa()),
            phase: U12::saturating(pending.tick.wrapping_sub(self.last_change_tick)),
            fail_safe: matches!(mode, SupervisorMode::FailSafe(_)),
            local: self.local,
        };
        self.send(lamp.emit());
        if pending.end {
            self.ended = true;
        }
        lamps
    }

    /// The status frame this node would send now.
    #[must_use]
    pub fn status(&self) -> status::Repr {
        self.status_repr(self.core.supervisor().mode())
    }

    fn status_repr(&self, mode: SupervisorMode) -> status::Repr {
        let wire_mode = match mode {
            SupervisorMode::StartupFlash { .. } | SupervisorMode::StartupAllRed { .. } => Mode::Startup,
            SupervisorMode::FailSafe(_) => Mode::FailSafe,
            SupervisorMode::Running if self.local => Mode::Local,
            SupervisorMode::Running => Mode::Normal,
        };
        let low = |v: u32| (v & 0xFF) as u8;
        status::Repr {
            node: self.config.node,
            method: MethodCode::new(self.config.core.method.code()).unwrap_or(MethodCode::NONE),
            mode: wire_mode,
            faults: self.faults,
            uptime: U24::wrapping(self.steps),
            crc_errors: low(self.stats.crc),
            sequence_errors: low(self.stats.sequence_errors()),
            malformed: low(self.stats.malformed()),
        }
    }

    fn report(&mut self, code: FaultCode, detail: u8, active: bool, latched: bool) {
        self.report_at(self.core.next_tick().ticks(), code, detail, active, latched);
    }

    fn report_at(&mut self, tick: u32, code: FaultCode, detail: u8, active: bool, latched: bool) {
        self.fault_counter = self.fault_counter.next();
        let r = fault_report::Repr {
            node: self.config.node,
            counter: self.fault_counter,
            code,
            detail,
            active,
            latched,
            tick,
        };
        self.send(r.emit());
    }

    fn send(&mut self, frame: CanFrame) {
        if self.tx.is_full() {
            // Drop the oldest: the newest lamp state supersedes it.
            let _ = self.tx.pop_front();
            self.tx_overflows = self.tx_overflows.wrapping_add(1);
        }
        let _ = self.tx.push_back(frame);
    }
}

fn wire(a: sotl_firmware::Aspect) -> WireAspect {
    WireAspect::from_code(a.code()).unwrap_or(WireAspect::FlashingRed)
}

fn fault_code(f: MonitorFault) -> (FaultCode, u8) {
    let g = |group: sotl_firmware::Group| group.index();
    match f {
        MonitorFault::Conflict => (FaultCode::ConflictingGreens, 0b11),
        MonitorFault::ShortYellow { group, .. } => (FaultCode::ShortYellow, g(group)),
        MonitorFault::MissingRed { group } | MonitorFault::MultipleLamps { group } => {
            (FaultCode::MissingRed, g(group))
        }
        _ => (FaultCode::ConflictingGreens, 0xFF),
    }
}

/// The two groups' loop samples from a presence frame's bits.
#[must_use]
pub fn samples_of(bits: LoopBits) -> PerGroup<LoopSample> {
    let approach = |g: Group| LoopSample {
        entry: bits.get(g, LoopKind::Entry),
        near: bits.get(g, LoopKind::Near),
        queue: bits.get(g, LoopKind::Queue),
        stop: bits.get(g, LoopKind::StopLine),
    };
    PerGroup::new(approach(Group::A), approach(Group::B))
}

/// The presence bits of two groups' loop samples (what a loop card or the harness sends).
#[must_use]
pub fn bits_of(samples: PerGroup<LoopSample>) -> LoopBits {
    let mut bits = LoopBits::default();
    for (g, s) in [(Group::A, samples.a), (Group::B, samples.b)] {
        bits.set(g, LoopKind::Entry, s.entry);
        bits.set(g, LoopKind::Near, s.near);
        bits.set(g, LoopKind::Queue, s.queue);
        bits.set(g, LoopKind::StopLine, s.stop);
    }
    bits
}

fn demand_of(c: &detector_counts::Repr) -> Demand {
    let d = |z: sotl_protocol::ZoneCounts| ApproachDemand {
        approaching: z.approaching(),
        near: z.near(),
        stopped: z.stopped(),
    };
    let [first, second] = c.counts;
    match c.bank {
        Bank::AB => PerGroup::new(d(first), d(second)),
        // A two-group intersection has no C and D: their counts change nothing.
        Bank::CD => PerGroup::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::SOTL_REQUEST;
    use sotl_firmware::detector::LoopApproachConfig;
    use sotl_firmware::safety::supervisor::MonitorSource;
    use sotl_firmware::safety::{MonitorConfig, StartupSequence};
    use sotl_firmware::{Method, Params, Site};

    fn config(detectors: DetectorSource, local_start: LocalStart) -> NodeConfig {
        NodeConfig {
            node: NodeId::new(7).unwrap(),
            core: CoreConfig {
                method: Method::SotlRequest,
                params: Params::PAPER,
                site: Site::default(),
                monitor: MonitorConfig::PAPER,
                source: MonitorSource::Commanded,
                startup: StartupSequence::NONE,
                loops: LoopApproachConfig::simulation(Params::PAPER.lambda),
                seed: 7,
            },
            detectors,
            local_start,
            sync_timeout_ms: 1000,
            detector_timeout_ms: 100,
            heartbeat_ticks: 10,
        }
    }

    /// The master's side of a lock-step run.
    struct Master {
        sync: AliveCounter,
        card: AliveCounter,
    }

    impl Master {
        fn new() -> Master {
            Master { sync: AliveCounter::ZERO, card: AliveCounter::ZERO }
        }
        fn sync(&mut self, tick: u32, end: bool) -> CanFrame {
            self.sync_with(tick, end, false)
        }
        fn sync_with(&mut self, tick: u32, end: bool, reset: bool) -> CanFrame {
            self.sync = self.sync.next();
            sync::Repr { counter: self.sync, tick, period_ms: 0, reset, flash: false, end }.emit()
        }
        fn presence(&mut self, tick: u32, samples: PerGroup<LoopSample>) -> CanFrame {
            self.card = self.card.next();
            loop_presence::Repr {
                node: NodeId::new(7).unwrap(),
                counter: self.card,
                presence: bits_of(samples),
                tick: TickEcho::of(tick),
                ..Default::default()
            }
            .emit()
        }
    }

    fn no_pins() -> PerGroup<LoopSample> {
        PerGroup::default()
    }

    fn drain(node: &mut Node) -> (Vec<lamp_state::Repr>, Vec<Message>) {
        let mut lamps = Vec::new();
        let mut other = Vec::new();
        while let Some(f) = node.poll_transmit() {
            match Message::parse(&f).unwrap() {
                Message::LampState(l) => lamps.push(l),
                m => other.push(m),
            }
        }
        (lamps, other)
    }

    #[test]
    fn lock_step_over_the_protocol_matches_the_scenario_tick_for_tick() {
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        assert_eq!(node.local_tick(no_pins), None, "waits for the master");
        let mut changes = Vec::new();
        let mut statuses = 0;
        for t in 0..30u32 {
            let now = t * 5;
            assert_eq!(
                node.receive(now, &m.sync(t, t == 29), no_pins),
                None,
                "steps only with its detector frame"
            );
            let lamps = node.receive(now + 1, &m.presence(t, SOTL_REQUEST.sample(t)), no_pins).unwrap();
            let (sent, other) = drain(&mut node);
            assert_eq!(sent.len(), 1);
            assert_eq!(sent[0].tick, TickEcho::of(t));
            assert_eq!(sent[0].aspect(Group::A).code(), lamps.a.code());
            assert_eq!(sent[0].aspect(Group::B).code(), lamps.b.code());
            assert!(!sent[0].local && !sent[0].fail_safe);
            statuses += other.iter().filter(|m| matches!(m, Message::Status(_))).count();
            if changes.last().map(|&(_, l)| l) != Some(lamps) {
                changes.push((t, lamps));
            }
        }
        let expected: Vec<(u32, Lamps)> =
            SOTL_REQUEST.expected.iter().map(|&(t, a, b)| (t, PerGroup::new(a, b))).collect();
        assert_eq!(changes, expected);
        assert_eq!(statuses, 3, "a status every 10 ticks");
        assert!(node.ended());
        assert_eq!(node.stats().accepted, 60);
    }

    #[test]
    fn corrupted_repeated_and_foreign_frames_are_dropped_and_counted() {
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let sync = m.sync(0, false);
        let mut bad = [0u8; 8];
        bad.copy_from_slice(sync.data());
        bad[3] ^= 0x10;
        let corrupted = CanFrame::new(sync.id(), &bad).unwrap();
        assert_eq!(node.receive(0, &corrupted, no_pins), None);
        assert_eq!(node.stats().crc, 1);
        node.receive(0, &sync, no_pins);
        node.receive(0, &sync, no_pins);
        assert_eq!(node.stats().repeated, 1);
        // Another node's presence frame: valid traffic, not ours, not counted.
        let other = loop_presence::Repr { node: NodeId::new(8).unwrap(), ..Default::default() }.emit();
        assert_eq!(node.receive(0, &other, no_pins), None);
        assert_eq!(node.stats().dropped(), 2);
        assert!(node.receive(1, &m.presence(0, no_pins()), no_pins).is_some());
    }

    #[test]
    fn a_missing_detector_frame_times_out_and_a_lost_master_means_local_mode() {
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        node.receive(0, &m.sync(0, false), no_pins);
        assert_eq!(node.poll(100), None, "within the detector timeout");
        assert!(node.poll(101).is_some(), "steps without the late frame");
        assert!(node.status().faults.contains(FaultFlags::DETECTOR_FRAMES_MISSING));
        drain(&mut node);
        assert_eq!(node.poll(1001), None);
        assert!(node.is_local());
        let (_, other) = drain(&mut node);
        assert!(
            other
                .iter()
                .any(|m| matches!(m, Message::FaultReport(r) if r.code == FaultCode::SyncLost && r.active))
        );
        assert!(node.local_tick(no_pins).is_some());
        let (lamps, _) = drain(&mut node);
        assert!(lamps[0].local);
        assert_eq!(node.status().mode, Mode::Local);
        // The master comes back: its tick becomes the node's.
        node.receive(2000, &m.sync(50, false), no_pins);
        assert!(!node.is_local());
        node.receive(2001, &m.presence(50, no_pins()), no_pins).unwrap();
        let (lamps, _) = drain(&mut node);
        assert_eq!(lamps.last().unwrap().tick, TickEcho::of(50));
    }

    #[test]
    fn missing_detector_frames_put_both_approaches_on_recall_and_local_mode_serves_both() {
        let mut node = Node::new(&config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut card = AliveCounter::ZERO;
        let mut yellow_at = None;
        for t in 0..30u32 {
            let now = t * 200;
            node.receive(now, &m.sync(t, false), no_pins);
            let lamps = if t < 10 {
                card = card.next();
                let empty = detector_counts::Repr {
                    node: NodeId::new(7).unwrap(),
                    counter: card,
                    tick: TickEcho::of(t),
                    ..Default::default()
                };
                node.receive(now + 1, &empty.emit(), no_pins).unwrap()
            } else {
                node.poll(now + 101).unwrap()
            };
            if lamps.a == sotl_firmware::Aspect::Yellow && yellow_at.is_none() {
                yellow_at = Some(t);
            }
        }
        // Nobody anywhere: A's green holds while counts come. From tick 10 the frames time out:
        // recall, ⌈θ / φ_min⌉ = 3 vehicles at B's red, κ = 3, 6, ..., 42 ≥ θ = 41 on tick 23.
        assert_eq!(yellow_at, Some(23));
        // The master goes: local mode, still on recall, so the greens keep alternating.
        assert!(node.poll(30 * 200 + 1001).is_none());
        assert!(node.is_local());
        let greens: std::vec::Vec<_> = (0..60)
            .filter_map(|_| node.local_tick(no_pins))
            .filter(|l| l.b == sotl_firmware::Aspect::Green)
            .collect();
        assert!(!greens.is_empty(), "B is served in local mode");
    }

    #[test]
    fn a_node_with_local_pins_steps_on_the_sync_and_stands_alone_at_boot() {
        let mut node = Node::new(&config(DetectorSource::Pins, LocalStart::AtBoot)).unwrap();
        let sampled = core::cell::Cell::new(0);
        let pins = || {
            sampled.set(sampled.get() + 1);
            PerGroup::default()
        };
        assert!(node.local_tick(pins).is_some(), "stand-alone before any master");
        let mut m = Master::new();
        assert!(node.receive(0, &m.sync(5, false), pins).is_some());
        assert_eq!(sampled.get(), 2);
        assert!(node.local_tick(pins).is_none(), "synced: the local tick is ignored");
    }

    #[test]
    fn card_faults_put_the_approach_on_recall_and_faults_are_reported_before_the_lamps() {
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut yellow_at = None;
        let mut reports = Vec::new();
        for t in 0..40u32 {
            node.receive(t, &m.sync(t, false), no_pins);
            m.card = m.card.next();
            let mut loop_fault = LoopBits::default();
            // B's stop-line loop reported open from tick 5 to 29, no vehicle anywhere.
            loop_fault.set(Group::B, LoopKind::StopLine, (5..30).contains(&t));
            let p = loop_presence::Repr {
                node: NodeId::new(7).unwrap(),
                counter: m.card,
                loop_fault,
                tick: TickEcho::of(t),
                ..Default::default()
            };
            let lamps = node.receive(t, &p.emit(), no_pins).unwrap();
            if lamps.a == sotl_firmware::Aspect::Yellow && yellow_at.is_none() {
                yellow_at = Some(t);
            }
            let mut frames = Vec::new();
            while let Some(f) = node.poll_transmit() {
                frames.push(Message::parse(&f).unwrap());
            }
            assert!(matches!(frames.last(), Some(Message::LampState(_))), "lamp state last");
            reports.extend(frames.iter().filter_map(|m| match m {
                Message::FaultReport(r) => Some((t, r.code, r.detail, r.active)),
                _ => None,
            }));
        }
        // Recall on B: ⌈41 / 20⌉ = 3 vehicles approaching, so κ grows by 3 per tick from tick 5
        // and reaches θ = 41 on tick 18 (14 ticks: 42).
        assert_eq!(yellow_at, Some(18));
        assert_eq!(
            reports,
            vec![(5, FaultCode::DetectorCardFault, 7, true), (30, FaultCode::DetectorCardFault, 7, false)]
        );
    }

    #[test]
    fn zone_counts_frames_feed_the_controller_directly() {
        let mut node = Node::new(&config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut card = AliveCounter::ZERO;
        let mut yellow_at = None;
        for t in 0..20u32 {
            node.receive(t, &m.sync(t, false), no_pins);
            card = card.next();
            let counts = detector_counts::Repr {
                node: NodeId::new(7).unwrap(),
                counter: card,
                tick: TickEcho::of(t),
                counts: [
                    sotl_protocol::ZoneCounts::saturating(0, 0, 0),
                    sotl_protocol::ZoneCounts::saturating(10, 0, 0),
                ],
                ..Default::default()
            };
            let lamps = node.receive(t, &counts.emit(), no_pins).unwrap();
            if lamps.a == sotl_firmware::Aspect::Yellow && yellow_at.is_none() {
                yellow_at = Some(t);
            }
        }
        // Ten cars at B's red: κ = 10 (t + 1) ≥ 41 first on tick 4.
        assert_eq!(yellow_at, Some(4));
    }

    #[test]
    fn a_reset_sync_restarts_kappa_at_its_tick() {
        // sotl-request scenario, reset at tick 5: κ restarts from n(5) = 3 and reaches θ = 41
        // on tick 13 (3, 7, 11, 16, 21, 26, 31, 36, 41) instead of 12.
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut yellow_at = None;
        for t in 0..20u32 {
            node.receive(t, &m.sync_with(t, false, t == 5), no_pins);
            let lamps = node.receive(t, &m.presence(t, SOTL_REQUEST.sample(t)), no_pins).unwrap();
            if lamps.a == sotl_firmware::Aspect::Yellow && yellow_at.is_none() {
                yellow_at = Some(t);
            }
        }
        assert_eq!(yellow_at, Some(13));
        assert_eq!(node.refused_resets(), 0);
    }
}
