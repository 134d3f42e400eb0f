//! A sotl controller node: the [`ControlCore`] behind the sotl CAN protocol, sans-IO.
//!
//! The board hands in received frames, its millisecond clock, its local ticks and (for a board
//! with loop inputs on pins) a way to sample them; the node queues the lamps of every tick it
//! steps ([`Node::poll_lamps`]) and the frames to send ([`Node::poll_transmit`]). A board drives
//! every queued lamp state, in order, after each call: a late tick stepped on a sync has lamps
//! too (its yellow must reach the pins), and the node never steps while [`LAMP_QUEUE`] lamp
//! states wait ([`Node::refused_steps`]).
//!
//! ## Lock-step (the simulator or the HIL harness is the master)
//! Every tick `t` the master sends [`sync`] for `t`, then this node's
//! detector frame for `t` ([`loop_presence`] or [`detector_counts`], per
//! [`DetectorSource`]); the node steps tick `t` when that detector frame arrives (at once on
//! the sync when its loops are on local pins) and answers with its [`lamp_state`] for `t` before
//! the master's next sync. Every [`NodeConfig::heartbeat_ticks`] ticks it also sends its
//! [`status`]. The lamp state is the last frame of a step (status and fault reports of that step
//! come before it), so a master that received it has every frame of the tick. A detector frame that does not come within [`NodeConfig::detector_timeout_ms`]
//! of the sync lets the node step without it: a detector failure, so both approaches
//! are on recall ([`LoopApproachConfig::recall`](sotl_firmware::detector::LoopApproachConfig),
//! served as if vehicles were waiting, never starved) and the fault flag is raised. The steps depend
//! only on the frames, never on timing, so a run is deterministic.
//!
//! A sync with `reset` restarts the controller's rule at its tick before that tick is stepped
//! (the paper's reset experiment, [`ControlCore::reset`]): whatever is green or yellow first runs
//! its configured yellow, then every head is red for the configured all-red (at least one tick),
//! then the rule starts at its start state (demand methods: group A green, `κ = 0`). The conflict
//! monitor is never rebuilt or reset by a sync: a latched fault stays until a manual reset, and a
//! reset during start-up, flash or fail-safe is refused ([`Node::refused_resets`]). With `flash`
//! the tick flashes red and the controller pauses; the first tick without it starts the
//! start-up's all-red (at least the configured all-red, at least one tick) before any green
//! (the supervisor runs a flash order as a start-up flash, so meanwhile the status says
//! [`Mode::Startup`]). With
//! `end` the node reports [`Node::ended`] after stepping the tick.
//!
//! ## Lamp read-back
//! A board whose monitor watches the lamps read back from the drivers calls
//! [`Node::observe_readback`] after driving each lamp state. A trip queues flashing red at once,
//! ahead of anything not yet driven, and sends the latched fault report: the board drives it
//! before the next control step.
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
//! A [`detector_counts`] frame for a bank this two-group node does not serve (bank CD) is checked,
//! counted ([`Node::unserved_bank_frames`], reported in the status's malformed count) and
//! ignored: it never uses up the tick waiting for its bank-AB frame.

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

/// Lamp states queued for the outputs; a board drains them every loop turn. One received frame
/// steps at most two ticks (a late tick and a sync's own with local pins) and a read-back trip
/// adds one, so a board that drains after every call never finds it full.
pub const LAMP_QUEUE: usize = 4;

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
    /// Every stepped tick's lamps, oldest first, until the board drives them.
    lamps: Deque<Lamps, LAMP_QUEUE>,
    /// Steps not taken because the lamp queue was full, wrapping.
    refused_steps: u32,
    /// Detector frames for a bank this node does not serve, ignored, wrapping.
    unserved_bank_frames: u32,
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
    /// built with.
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
            lamps: Deque::new(),
            refused_steps: 0,
            unserved_bank_frames: 0,
        }
    }

    /// Handles one received frame at `now_ms`; the lamps of every tick it stepped are queued
    /// for [`poll_lamps`](Self::poll_lamps). `pins` samples the board's loop inputs
    /// ([`DetectorSource::Pins`] only).
    pub fn receive(&mut self, now_ms: u32, frame: &impl Frame, pins: impl FnOnce() -> PerGroup<LoopSample>) {
        match Message::parse(frame) {
            Ok(message) => self.receive_message(now_ms, message, pins),
            Err(e) => self.stats.record(&Err(RxError::Decode(e))),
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
    ) {
        let message = match self.check(message) {
            Ok(Some(message)) => {
                let accepted = Ok(Received { message, freshness: Freshness::Unprotected });
                self.stats.record(&accepted);
                message
            }
            Ok(None) => return,
            Err(e) => {
                self.stats.record(&Err(e));
                return;
            }
        };
        match message {
            Message::Sync(s) => self.on_sync(now_ms, &s, pins),
            Message::LoopPresence(p) => {
                let Some(pending) = self.take_pending_for(p.tick) else { return };
                self.core.set_next_tick(sotl_firmware::Instant(pending.tick));
                self.card_fault(p.loop_fault, p.card_fault);
                self.step(pending, Input::Samples(samples_of(p.presence)));
            }
            // A two-group intersection is served by bank AB alone: another bank's counts are
            // valid traffic of the stream (its counter was checked) that says nothing about this
            // tick's demand, so the tick keeps waiting for bank AB.
            Message::DetectorCounts(c) if c.bank != Bank::AB => {
                self.unserved_bank_frames = self.unserved_bank_frames.wrapping_add(1);
            }
            Message::DetectorCounts(c) => {
                let Some(pending) = self.take_pending_for(c.tick) else { return };
                self.step(pending, Input::Counts(demand_of(&c)));
            }
            _ => {}
        }
    }

    /// A tick of the board's own clock: steps (lamps to [`poll_lamps`](Self::poll_lamps)) only
    /// in local mode.
    pub fn local_tick(&mut self, pins: impl FnOnce() -> PerGroup<LoopSample>) {
        if !self.local {
            return;
        }
        let tick = self.core.next_tick().ticks();
        let input = match self.config.detectors {
            DetectorSource::Pins => Input::Samples(pins()),
            // Detector frames belong to the master's ticks: without it, the approaches are on
            // recall (served in turn, none starved) until the master returns.
            DetectorSource::LoopPresence | DetectorSource::DetectorCounts => Input::Missing,
        };
        self.step(Pending { tick, since_ms: 0, flash: false, end: false }, input);
    }

    /// Timeouts at `now_ms`: a pending tick whose detector frame is late steps without it (its
    /// lamps to [`poll_lamps`](Self::poll_lamps)); a master silent past its timeout sends the
    /// node into local mode.
    pub fn poll(&mut self, now_ms: u32) {
        if let (Some(last), false) = (self.last_sync_ms, self.local)
            && now_ms.wrapping_sub(last) > self.sync_timeout_ms()
        {
            self.local = true;
            self.pending = None;
            self.faults.insert(FaultFlags::SYNC_LOST);
            self.report(FaultCode::SyncLost, 0xFF, true, false);
        }
        let Some(pending) = self.pending else { return };
        if now_ms.wrapping_sub(pending.since_ms) <= self.config.detector_timeout_ms {
            return;
        }
        self.pending = None;
        self.frames_missing();
        self.step(pending, Input::Missing);
    }

    /// The earliest board time (the same wrapping millisecond clock as `now_ms`) at which
    /// [`poll`](Self::poll) has something to do: the pending tick's detector timeout, or the
    /// master's sync timeout; `None` when only a frame or a local tick can change anything. A
    /// board may sleep until then (local ticks are its own timer's).
    #[must_use]
    pub fn poll_timeout(&self) -> Option<u32> {
        let detector =
            self.pending.map(|p| p.since_ms.wrapping_add(self.config.detector_timeout_ms).wrapping_add(1));
        let sync = match (self.last_sync_ms, self.local) {
            (Some(last), false) => Some(last.wrapping_add(self.sync_timeout_ms()).wrapping_add(1)),
            _ => None,
        };
        match (detector, sync) {
            // Both lie ahead of the same recent sync, so the nearer one is the smaller distance.
            (Some(d), Some(s)) => {
                let base = self.last_sync_ms.unwrap_or(0);
                Some(if d.wrapping_sub(base) <= s.wrapping_sub(base) { d } else { s })
            }
            (d, s) => d.or(s),
        }
    }

    /// The next frame to send, oldest first.
    pub fn poll_transmit(&mut self) -> Option<CanFrame> {
        self.tx.pop_front()
    }

    /// The lamps of the next stepped tick to drive, oldest first: a board drives every one, in
    /// order, after each call that can step ([`receive`](Self::receive), [`poll`](Self::poll),
    /// [`local_tick`](Self::local_tick), [`observe_readback`](Self::observe_readback)). While
    /// [`LAMP_QUEUE`] lamp states wait, the node takes no step ([`refused_steps`](Self::refused_steps)).
    pub fn poll_lamps(&mut self) -> Option<Lamps> {
        self.lamps.pop_front()
    }

    /// Feeds the lamps read back from the drivers (a board with
    /// [`MonitorSource::ReadBack`](sotl_firmware::safety::supervisor::MonitorSource)) after
    /// driving a lamp state. When this reading tripped the monitor, flashing red on every head
    /// is queued at once (ahead of any lamp state not driven yet: flashing red is safe after any
    /// of them), the latched fault report goes out, and the fault is returned.
    pub fn observe_readback(
        &mut self,
        readings: PerGroup<sotl_firmware::safety::LampReading>,
    ) -> Option<MonitorFault> {
        let lamps = self.core.observe_readback(readings)?;
        self.lamps.clear();
        let _ = self.lamps.push_back(lamps);
        let fault = self.core.supervisor().fault();
        self.report_trip();
        fault
    }

    /// Steps refused because [`LAMP_QUEUE`] lamp states were waiting to be driven, wrapping.
    #[must_use]
    pub const fn refused_steps(&self) -> u32 {
        self.refused_steps
    }

    /// Detector frames ignored because they were for a bank this node does not serve (it
    /// serves bank AB), wrapping; the status frame counts them as malformed.
    #[must_use]
    pub const fn unserved_bank_frames(&self) -> u32 {
        self.unserved_bank_frames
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

    fn on_sync(&mut self, now_ms: u32, s: &sync::Repr, pins: impl FnOnce() -> PerGroup<LoopSample>) {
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
            self.step(late, Input::Missing);
        }
        if s.reset {
            // The paper's reset experiment: the controller's rule restarts at this sync's tick,
            // behind the clearance of whatever is lit.
            if !self.core.reset(sotl_firmware::Instant(s.tick)) {
                self.refused_resets = self.refused_resets.wrapping_add(1);
            }
        }
        if self.config.detectors == DetectorSource::Pins {
            self.pending = None;
            self.step(pending, Input::Samples(pins()));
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

    /// Steps `pending`'s tick and queues its lamps; no step when the lamp queue is full.
    fn step(&mut self, pending: Pending, input: Input) {
        if self.lamps.is_full() {
            self.refused_steps = self.refused_steps.wrapping_add(1);
            return;
        }
        self.core.set_next_tick(sotl_firmware::Instant(pending.tick));
        if pending.flash {
            self.core.order_flash();
        }
        let lamps = match input {
            Input::Samples(s) => self.core.tick(s),
            Input::Counts(d) => self.core.tick_counts(&d),
            // No detector data for this tick: a detector failure, both approaches on recall
            // (the loops are not sampled: what they saw meanwhile is unknown).
            Input::Missing => self.core.tick_counts(&PerGroup::splat(self.config.core.loops.recall)),
        };
        let _ = self.lamps.push_back(lamps);
        if self.last_lamps != Some(lamps) {
            self.last_change_tick = pending.tick;
            self.last_lamps = Some(lamps);
        }
        let mode = self.core.supervisor().mode();
        self.report_trip();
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
    }

    /// In the fail-safe: raises the conflict flag and sends the latched fault report once.
    fn report_trip(&mut self) {
        if let SupervisorMode::FailSafe(fault) = self.core.supervisor().mode() {
            self.faults.insert(FaultFlags::CONFLICT);
            if !self.reported_trip {
                self.reported_trip = true;
                let (code, detail) = fault_code(fault);
                self.report(code, detail, true, true);
            }
        }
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
            malformed: low(self.stats.malformed().wrapping_add(self.unserved_bank_frames)),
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
        fn flash(&mut self, tick: u32) -> CanFrame {
            self.sync = self.sync.next();
            sync::Repr { counter: self.sync, tick, period_ms: 0, reset: false, flash: true, end: false }
                .emit()
        }
        /// Zone counts for `bank`: nobody at the first group, `cars` approaching the second.
        fn counts(&mut self, tick: u32, bank: Bank, cars: u16) -> CanFrame {
            self.card = self.card.next();
            detector_counts::Repr {
                node: NodeId::new(7).unwrap(),
                counter: self.card,
                bank,
                tick: TickEcho::of(tick),
                counts: [
                    sotl_protocol::ZoneCounts::saturating(0, 0, 0),
                    sotl_protocol::ZoneCounts::saturating(cars, 0, 0),
                ],
                ..Default::default()
            }
            .emit()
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

    /// Every lamp state the node handed out since the last call, oldest first.
    fn handed(node: &mut Node) -> Vec<Lamps> {
        core::iter::from_fn(|| node.poll_lamps()).collect()
    }

    /// The lamps `node` handed out last since the last call, if any.
    fn last(node: &mut Node) -> Option<Lamps> {
        handed(node).last().copied()
    }

    fn rx(
        node: &mut Node,
        now: u32,
        frame: &CanFrame,
        pins: impl FnOnce() -> PerGroup<LoopSample>,
    ) -> Option<Lamps> {
        node.receive(now, frame, pins);
        last(node)
    }

    fn poll(node: &mut Node, now: u32) -> Option<Lamps> {
        node.poll(now);
        last(node)
    }

    fn local(node: &mut Node, pins: impl FnOnce() -> PerGroup<LoopSample>) -> Option<Lamps> {
        node.local_tick(pins);
        last(node)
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
        assert_eq!(local(&mut node, no_pins), None, "waits for the master");
        let mut changes = Vec::new();
        let mut statuses = 0;
        for t in 0..30u32 {
            let now = t * 5;
            assert_eq!(
                rx(&mut node, now, &m.sync(t, t == 29), no_pins),
                None,
                "steps only with its detector frame"
            );
            let lamps = rx(&mut node, now + 1, &m.presence(t, SOTL_REQUEST.sample(t)), no_pins).unwrap();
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
        assert_eq!(rx(&mut node, 0, &corrupted, no_pins), None);
        assert_eq!(node.stats().crc, 1);
        rx(&mut node, 0, &sync, no_pins);
        rx(&mut node, 0, &sync, no_pins);
        assert_eq!(node.stats().repeated, 1);
        // Another node's presence frame: valid traffic, not ours, not counted.
        let other = loop_presence::Repr { node: NodeId::new(8).unwrap(), ..Default::default() }.emit();
        assert_eq!(rx(&mut node, 0, &other, no_pins), None);
        assert_eq!(node.stats().dropped(), 2);
        assert!(rx(&mut node, 1, &m.presence(0, no_pins()), no_pins).is_some());
    }

    #[test]
    fn a_missing_detector_frame_times_out_and_a_lost_master_means_local_mode() {
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        rx(&mut node, 0, &m.sync(0, false), no_pins);
        assert_eq!(poll(&mut node, 100), None, "within the detector timeout");
        assert!(poll(&mut node, 101).is_some(), "steps without the late frame");
        assert!(node.status().faults.contains(FaultFlags::DETECTOR_FRAMES_MISSING));
        drain(&mut node);
        assert_eq!(poll(&mut node, 1001), None);
        assert!(node.is_local());
        let (_, other) = drain(&mut node);
        assert!(
            other
                .iter()
                .any(|m| matches!(m, Message::FaultReport(r) if r.code == FaultCode::SyncLost && r.active))
        );
        assert!(local(&mut node, no_pins).is_some());
        let (lamps, _) = drain(&mut node);
        assert!(lamps[0].local);
        assert_eq!(node.status().mode, Mode::Local);
        // The master comes back: its tick becomes the node's.
        rx(&mut node, 2000, &m.sync(50, false), no_pins);
        assert!(!node.is_local());
        rx(&mut node, 2001, &m.presence(50, no_pins()), no_pins).unwrap();
        let (lamps, _) = drain(&mut node);
        assert_eq!(lamps.last().unwrap().tick, TickEcho::of(50));
    }

    #[test]
    fn poll_timeout_names_the_first_time_poll_acts_even_across_the_clock_wrap() {
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        assert_eq!(node.poll_timeout(), None, "nothing to wait for before the first sync");
        let start = u32::MAX - 40;
        node.receive(start, &m.sync(0, false), no_pins);
        // Detector timeout 100 ms, sync timeout 1000 ms: the detector frame is due first.
        let due = start.wrapping_add(101);
        assert_eq!(node.poll_timeout(), Some(due));
        node.poll(due.wrapping_sub(1));
        assert_eq!(handed(&mut node), vec![], "not yet");
        node.poll(due);
        assert_eq!(handed(&mut node).len(), 1, "stepped without the frame at the deadline");
        assert_eq!(node.poll_timeout(), Some(start.wrapping_add(1001)), "then the sync timeout");
        node.poll(start.wrapping_add(1001));
        assert!(node.is_local());
        assert_eq!(node.poll_timeout(), None);
    }

    #[test]
    fn missing_detector_frames_put_both_approaches_on_recall_and_local_mode_serves_both() {
        let mut node = Node::new(&config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut card = AliveCounter::ZERO;
        let mut yellow_at = None;
        for t in 0..30u32 {
            let now = t * 200;
            rx(&mut node, now, &m.sync(t, false), no_pins);
            let lamps = if t < 10 {
                card = card.next();
                let empty = detector_counts::Repr {
                    node: NodeId::new(7).unwrap(),
                    counter: card,
                    tick: TickEcho::of(t),
                    ..Default::default()
                };
                rx(&mut node, now + 1, &empty.emit(), no_pins).unwrap()
            } else {
                poll(&mut node, now + 101).unwrap()
            };
            if lamps.a == sotl_firmware::Aspect::Yellow && yellow_at.is_none() {
                yellow_at = Some(t);
            }
        }
        // Nobody anywhere: A's green holds while counts come. From tick 10 the frames time out:
        // recall, ⌈θ / φ_min⌉ = 3 vehicles at B's red, κ = 3, 6, ..., 42 ≥ θ = 41 on tick 23.
        assert_eq!(yellow_at, Some(23));
        // The master goes: local mode, still on recall, so the greens keep alternating.
        assert!(poll(&mut node, 30 * 200 + 1001).is_none());
        assert!(node.is_local());
        let greens: std::vec::Vec<_> = (0..60)
            .filter_map(|_| local(&mut node, no_pins))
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
        assert!(local(&mut node, pins).is_some(), "stand-alone before any master");
        let mut m = Master::new();
        assert!(rx(&mut node, 0, &m.sync(5, false), pins).is_some());
        assert_eq!(sampled.get(), 2);
        assert!(local(&mut node, pins).is_none(), "synced: the local tick is ignored");
    }

    #[test]
    fn card_faults_put_the_approach_on_recall_and_faults_are_reported_before_the_lamps() {
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut yellow_at = None;
        let mut reports = Vec::new();
        for t in 0..40u32 {
            rx(&mut node, t, &m.sync(t, false), no_pins);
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
            let lamps = rx(&mut node, t, &p.emit(), no_pins).unwrap();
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
            rx(&mut node, t, &m.sync(t, false), no_pins);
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
            let lamps = rx(&mut node, t, &counts.emit(), no_pins).unwrap();
            if lamps.a == sotl_firmware::Aspect::Yellow && yellow_at.is_none() {
                yellow_at = Some(t);
            }
        }
        // Ten cars at B's red: κ = 10 (t + 1) ≥ 41 first on tick 4.
        assert_eq!(yellow_at, Some(4));
    }

    #[test]
    fn a_reset_sync_clears_the_green_then_restarts_kappa() {
        // sotl-request scenario, reset at tick 5 during A's green: A's yellow on 5, all-red on 6,
        // A green again on 7 with κ restarted from n(7) = 4: 4, 9, 14, ..., 44 ≥ θ = 41 on tick 15
        // (without the reset: tick 12).
        let mut node = Node::new(&config(DetectorSource::LoopPresence, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut changes = Vec::new();
        for t in 0..20u32 {
            rx(&mut node, t, &m.sync_with(t, false, t == 5), no_pins);
            let l = rx(&mut node, t, &m.presence(t, SOTL_REQUEST.sample(t)), no_pins).unwrap();
            if changes.last().map(|&(_, c)| c) != Some(l) {
                changes.push((t, l));
            }
        }
        let expected = [
            (0, lamps(G, R)),
            (5, lamps(Y, R)),
            (6, lamps(R, R)),
            (7, lamps(G, R)),
            (15, lamps(Y, R)),
            (16, lamps(R, G)),
        ];
        assert_eq!(changes, expected);
        assert_eq!(node.refused_resets(), 0);
    }

    use sotl_firmware::Aspect::{FlashingRed as F, Green as G, Red as R, Yellow as Y};

    fn lamps(a: sotl_firmware::Aspect, b: sotl_firmware::Aspect) -> Lamps {
        PerGroup::new(a, b)
    }

    fn frame_lamps(l: &lamp_state::Repr) -> Lamps {
        let aspect = |g| sotl_firmware::Aspect::from_code(l.aspect(g).code()).unwrap();
        PerGroup::new(aspect(Group::A), aspect(Group::B))
    }

    #[test]
    fn a_reset_sync_during_a_green_runs_its_yellow_and_all_red_before_the_restart() {
        let mut node = Node::new(&config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut seen = Vec::new();
        for t in 0..12u32 {
            rx(&mut node, t, &m.sync_with(t, false, t == 8), no_pins);
            // Ten cars at B's red: κ = 10 (t + 1) ≥ θ = 41 on tick 4, B green from tick 5.
            seen.push(rx(&mut node, t, &m.counts(t, Bank::AB, 10), no_pins).unwrap());
        }
        assert_eq!(seen[7], lamps(R, G));
        // The reset on tick 8 clears B (yellow, one tick of all-red), then A is green again.
        assert_eq!(&seen[8..], &[lamps(R, Y), lamps(R, R), lamps(G, R), lamps(G, R)]);
        assert_eq!(node.refused_resets(), 0);
    }

    #[test]
    fn a_reset_sync_never_clears_what_the_monitor_has_seen() {
        let mut c = config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss);
        c.core.source = MonitorSource::ReadBack;
        c.core.monitor.conflict_trip = sotl_firmware::Ticks(2);
        let mut node = Node::new(&c).unwrap();
        let mut m = Master::new();
        let conflict = PerGroup::splat(sotl_firmware::safety::LampReading::of(G));
        for t in 0..2u32 {
            rx(&mut node, t, &m.sync_with(t, false, t == 1), no_pins);
            rx(&mut node, t, &m.counts(t, Bank::AB, 0), no_pins).unwrap();
            let _ = node.core_mut().supervisor_mut().observe_readback(conflict);
        }
        // Two ticks of conflict read back, a reset sync between them: the monitor trips.
        assert_eq!(node.core().supervisor().fault(), Some(MonitorFault::Conflict));
    }

    #[test]
    fn the_lamps_of_a_late_step_reach_the_outputs_in_order() {
        let mut c = config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss);
        c.core.params.yellow = sotl_firmware::Ticks(3);
        c.core.params.all_red = sotl_firmware::Ticks(2);
        let mut node = Node::new(&c).unwrap();
        let mut m = Master::new();
        let mut handed_out = Vec::new();
        let mut framed = Vec::new();
        for t in 0..20u32 {
            // Syncs 10 ms apart; the detector frames stop after tick 2, so every sync steps the
            // tick before it late (the detector timeout is 100 ms).
            node.receive(10 * t, &m.sync(t, false), no_pins);
            handed_out.extend(handed(&mut node));
            if t <= 2 {
                node.receive(10 * t, &m.counts(t, Bank::AB, 30), no_pins);
                handed_out.extend(handed(&mut node));
            }
            framed.extend(drain(&mut node).0.iter().map(frame_lamps));
        }
        assert_eq!(framed.len(), 19, "ticks 0..=18 stepped");
        assert!(framed.contains(&lamps(Y, R)) && framed.contains(&lamps(R, R)));
        assert_eq!(handed_out, framed, "every stepped tick's lamps, in order");
        assert_eq!(node.refused_steps(), 0);
    }

    #[test]
    fn a_frame_for_a_bank_the_node_does_not_serve_never_uses_up_the_tick() {
        let mut node = Node::new(&config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut yellow_at = None;
        for t in 0..10u32 {
            rx(&mut node, t, &m.sync(t, false), no_pins);
            assert_eq!(rx(&mut node, t, &m.counts(t, Bank::CD, 10), no_pins), None);
            let l = rx(&mut node, t, &m.counts(t, Bank::AB, 10), no_pins).unwrap();
            if l.a == Y && yellow_at.is_none() {
                yellow_at = Some(t);
            }
        }
        // As with the bank-AB frames alone: κ = 10 (t + 1) ≥ 41 first on tick 4.
        assert_eq!(yellow_at, Some(4));
        assert_eq!(node.unserved_bank_frames(), 10);
        assert_eq!(node.status().malformed, 10, "the status reports them");
    }

    #[test]
    fn leaving_a_flash_order_goes_through_all_red_before_any_green() {
        let mut node = Node::new(&config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss)).unwrap();
        let mut m = Master::new();
        let mut seen = Vec::new();
        for t in 0..10u32 {
            let sync = if (3..6).contains(&t) { m.flash(t) } else { m.sync(t, false) };
            rx(&mut node, t, &sync, no_pins);
            seen.push(rx(&mut node, t, &m.counts(t, Bank::AB, 0), no_pins).unwrap());
        }
        assert_eq!(
            &seen[2..8],
            &[lamps(G, R), lamps(F, F), lamps(F, F), lamps(F, F), lamps(R, R), lamps(G, R)]
        );
    }

    #[test]
    fn a_read_back_trip_hands_out_flashing_red_at_once() {
        let mut c = config(DetectorSource::DetectorCounts, LocalStart::AfterSyncLoss);
        c.core.source = MonitorSource::ReadBack;
        let mut node = Node::new(&c).unwrap();
        let mut m = Master::new();
        rx(&mut node, 0, &m.sync(0, false), no_pins);
        assert_eq!(rx(&mut node, 0, &m.counts(0, Bank::AB, 0), no_pins), Some(lamps(G, R)));
        let conflict = PerGroup::splat(sotl_firmware::safety::LampReading::of(G));
        assert_eq!(node.observe_readback(conflict), Some(MonitorFault::Conflict));
        assert_eq!(handed(&mut node), vec![lamps(F, F)], "flashing red before the next step");
        assert_eq!(node.core().lamps(), lamps(F, F));
        let (_, reports) = drain(&mut node);
        assert!(
            reports.iter().any(|m| matches!(m, Message::FaultReport(r) if r.code == FaultCode::ConflictingGreens && r.latched)),
            "the trip is reported at once"
        );
    }

    /// The lamp-sequence rules every handed-out lamp state must keep (for one node's config):
    /// a deliberately small, local check of what the reset, late-step, bank and flash defects
    /// broke.
    struct HandedOut {
        yellow: u32,
        all_red: u32,
        prev: Option<Lamps>,
        yellow_run: [u32; 2],
        all_red_run: u32,
    }

    impl HandedOut {
        fn new(params: &sotl_firmware::Params) -> HandedOut {
            HandedOut {
                yellow: params.yellow.get(),
                all_red: params.all_red.get(),
                prev: None,
                yellow_run: [0; 2],
                all_red_run: u32::MAX,
            }
        }

        fn see(&mut self, l: Lamps) -> Result<(), String> {
            let perm = |a: sotl_firmware::Aspect| matches!(a, G | Y);
            if perm(l.a) && perm(l.b) {
                return Err(format!("conflicting {l:?}"));
            }
            if let Some(p) = self.prev {
                for (i, (was, now, other_was)) in [(p.a, l.a, p.b), (p.b, l.b, p.a)].into_iter().enumerate() {
                    match (was, now) {
                        (G | Y, R) if self.yellow_run[i] < self.yellow => {
                            return Err(format!(
                                "group {i}: {was:?} -> red after {} ticks of yellow",
                                self.yellow_run[i]
                            ));
                        }
                        (Y, G) => return Err(format!("group {i}: yellow -> green")),
                        (R | F, Y) => return Err(format!("group {i}: {was:?} -> yellow")),
                        (F, G) => return Err(format!("group {i}: flashing red -> green")),
                        (R, G) if other_was == Y && self.all_red > 0 => {
                            return Err(format!("group {i}: green with no all-red"));
                        }
                        (R, G) if other_was == R && self.all_red_run < self.all_red.max(1) => {
                            return Err(format!(
                                "group {i}: green after {} ticks of all-red",
                                self.all_red_run
                            ));
                        }
                        _ => {}
                    }
                }
            }
            for (i, a) in [l.a, l.b].into_iter().enumerate() {
                self.yellow_run[i] = if a == Y { self.yellow_run[i] + 1 } else { 0 };
            }
            let all_red = l == lamps(R, R);
            self.all_red_run = match (all_red, self.prev) {
                (true, None) => u32::MAX,
                (true, Some(_)) => self.all_red_run.saturating_add(1),
                (false, _) => 0,
            };
            self.prev = Some(l);
            Ok(())
        }
    }

    #[test]
    fn random_frames_with_resets_flash_banks_and_late_syncs_keep_the_handed_out_lamps_safe() {
        let mut rng = crate::rng::SplitMix64::new(9);
        let mut below = |n: u64| rng.next() % n;
        for run in 0..300u32 {
            let mut c = config(
                if run % 3 == 0 { DetectorSource::Pins } else { DetectorSource::DetectorCounts },
                LocalStart::AfterSyncLoss,
            );
            c.core.method = Method::ALL[below(7) as usize];
            c.core.params.yellow = sotl_firmware::Ticks(1 + below(4) as u32);
            c.core.params.all_red = sotl_firmware::Ticks(below(4) as u32);
            c.core.monitor.min_yellow = c.core.params.yellow;
            c.core.startup = StartupSequence {
                flash: sotl_firmware::Ticks(below(4) as u32),
                all_red: sotl_firmware::Ticks(below(4) as u32),
            };
            let mut node = Node::new(&c).unwrap();
            let mut rules = HandedOut::new(&c.core.params);
            let mut m = Master::new();
            let (mut now, mut tick, mut flashing) = (0u32, 0u32, false);
            for op in 0..400 {
                now = now.wrapping_add(1 + below(20) as u32);
                match below(10) {
                    0..=3 => {
                        tick = if below(20) == 0 {
                            tick.wrapping_add(below(50) as u32)
                        } else {
                            tick.wrapping_add(1)
                        };
                        if below(10) == 0 {
                            flashing = !flashing;
                        }
                        m.sync = m.sync.next();
                        let sync = sync::Repr {
                            counter: m.sync,
                            tick,
                            period_ms: 0,
                            reset: below(15) == 0,
                            flash: flashing,
                            end: false,
                        };
                        let cars = below(20) as u16;
                        node.receive(now, &sync.emit(), || samples_of(bits_of_cars(cars)));
                    }
                    4..=6 => {
                        let bank = if below(6) == 0 { Bank::CD } else { Bank::AB };
                        let echo = if below(5) == 0 { tick.wrapping_sub(1) } else { tick };
                        let frame = m.counts(echo, bank, below(20) as u16);
                        node.receive(now, &frame, no_pins);
                    }
                    7 => {
                        now = now.wrapping_add(below(300) as u32);
                        node.poll(now);
                    }
                    _ => node.local_tick(no_pins),
                }
                for l in handed(&mut node) {
                    if let Err(e) = rules.see(l) {
                        panic!("run {run} op {op} ({:?}, {:?}): {e}", c.core.method, c.core.params);
                    }
                }
                assert!(
                    !matches!(node.core().supervisor().mode(), SupervisorMode::FailSafe(_)),
                    "run {run} op {op}: the monitor tripped on a correct controller"
                );
            }
            assert_eq!(node.refused_steps(), 0, "a caller that drains never fills the lamp queue");
        }
    }

    /// Loop bits with `cars & 1` on A's entry loop and `cars & 2` on B's queue loop.
    fn bits_of_cars(cars: u16) -> LoopBits {
        let mut bits = LoopBits::default();
        bits.set(Group::A, LoopKind::Entry, cars & 1 != 0);
        bits.set(Group::B, LoopKind::Queue, cars & 2 != 0);
        bits
    }
}
