//! The in-process virtual CAN bus: many endpoints, broadcast delivery in arbitration order,
//! seeded loss and latency injection, its own clock.
//!
//! # Time model: what "pending at the same time" means
//!
//! The bus keeps a clock ([`BusTime`], nanoseconds) that only the caller moves
//! ([`advance_to`](VirtualBus::advance_to)). A transmitted frame becomes *ready* at the current
//! time plus its injected latency (none by default) and waits in the bus's pending set. A
//! *delivery round* ([`deliver`](VirtualBus::deliver)) runs the wire as a discrete-event model
//! of CAN: whenever the wire goes idle, every ready frame contends and the one with the smallest
//! arbitration field ([`arbitration_key`]: lower id first,
//! data before remote, standard before extended) goes next, occupying the wire for its
//! length at the configured bit rate (worst-case bit stuffing, or exact with
//! [`BusConfig::exact_stuffing`]). A round sends every frame ready by the
//! current time, plus any that becomes ready while the wire is still busy with those; frames
//! that become ready later stay pending for a later round.
//!
//! Without latency injection every frame transmitted since the last round is ready, so a round
//! simply sends the frames queued since the last round in arbitration order. Frames with equal
//! arbitration fields (on a real bus an error: two senders of one id) go in transmit order.
//!
//! Each frame is delivered to every other endpoint whose acceptance filters pass it (and to its
//! sender when that endpoint has loopback on), stamped with the time its transmission ended.
//!
//! # Determinism and cost
//!
//! Loss and latency are drawn from the bus's own PCG32 stream seeded by [`BusConfig::seed`], one
//! draw per transmitted frame per enabled effect, in transmit order; with both disabled no draw
//! is made. So a run is a pure function of the seed and the sequence of calls.
//!
//! No locks and no allocation per frame once the queues have grown to their working size: the
//! pending set, the sort scratch and the per-endpoint receive queues are reused; recipients of
//! each identifier are resolved once and cached.
//!
//! # Which embedded-can trait
//!
//! [`Port`] and [`SharedEndpoint`] implement [`embedded_can::nb::Can`]: the main use is
//! single-threaded lock-step, where a receive that finds nothing must return `WouldBlock` rather
//! than wait for a frame that no other thread can send. `blocking::Can` is implemented by the
//! SocketCAN backend only.

mod config;
mod error;
mod port;
pub(crate) mod recipients;
mod shared;
mod stats;

pub use config::{BusConfig, EndpointConfig, Latency, Probability};
pub use error::BusError;
pub use port::Port;
pub use shared::{SharedBus, SharedEndpoint};
pub use stats::BusStats;

use crate::arbitration::{arbitration_key, raw_id, wire_bits};
use crate::{BusTime, Filter, Tap};
use core::cmp::Reverse;
use core::fmt;
use embedded_can::Frame;
use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg32;
use recipients::Recipients;
use std::collections::{BinaryHeap, VecDeque};

/// Handle of one endpoint on a [`VirtualBus`] (0 ..= 65 534, in order of creation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct EndpointId(u16);

impl EndpointId {
    /// The endpoint's index, in order of creation from 0.
    pub const fn index(self) -> usize {
        self.0 as usize
    }

    /// The first endpoint's id (tests of taps).
    #[cfg(test)]
    pub(crate) const fn first() -> Self {
        EndpointId(0)
    }
}

impl fmt::Display for EndpointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "ep{}", self.0)
    }
}

/// A frame waiting to go on the wire.
#[derive(Clone)]
struct Pending<F> {
    frame: F,
    /// Earliest time it may contend, ns.
    ready: u64,
    /// Arbitration field, see [`arbitration_key`].
    arb: u32,
    /// SocketCAN `can_id`, for the filters.
    raw: u32,
    src: u16,
}

/// One node's controller: its settings and its receive queue.
struct Endpoint<F> {
    config: EndpointConfig,
    rx: VecDeque<(F, BusTime)>,
    overrun: bool,
    in_flight: usize,
}

/// The wire and everything a frame touches when it is sent.
struct Wire<F> {
    endpoints: Vec<Endpoint<F>>,
    recipients: Recipients,
    /// Whether any endpoint has filters (if none, every frame goes to everyone).
    any_filters: bool,
    /// When the wire is next idle, ns.
    idle_at: u64,
    config: BusConfig,
    stats: BusStats,
    tap: Option<Box<dyn Tap<F> + Send>>,
}

impl<F: Frame + Clone> Wire<F> {
    /// Send `p` starting at `start`; returns when the wire is idle again.
    #[inline]
    fn send(&mut self, p: &Pending<F>, start: u64) -> u64 {
        let bits = if self.config.exact_stuffing {
            sotl_protocol::bit_timing::frame_bits(&p.frame)
        } else {
            wire_bits(&p.frame)
        };
        let ns = self.config.wire_ns(bits);
        let end = start.saturating_add(ns);
        self.idle_at = end;
        self.stats.on_wire += 1;
        self.stats.busy_ns += ns;
        let at = BusTime(end);
        if let Some(src) = self.endpoints.get_mut(usize::from(p.src)) {
            src.in_flight = src.in_flight.saturating_sub(1);
        }
        if let Some(tap) = self.tap.as_mut() {
            tap.frame(at, EndpointId(p.src), &p.frame);
        }
        let any_filters = self.any_filters;
        let Wire { endpoints, recipients, stats, .. } = self;
        if any_filters {
            let list = recipients.lookup(p.raw, endpoints.iter().map(|e| e.config.filters.as_slice()));
            for &r in list {
                if let Some(e) = endpoints.get_mut(usize::from(r))
                    && (r != p.src || e.config.loopback)
                {
                    Self::push(e, stats, &p.frame, at);
                }
            }
        } else {
            for (i, e) in endpoints.iter_mut().enumerate() {
                if i != usize::from(p.src) || e.config.loopback {
                    Self::push(e, stats, &p.frame, at);
                }
            }
        }
        end
    }

    #[inline]
    fn push(e: &mut Endpoint<F>, stats: &mut BusStats, frame: &F, at: BusTime) {
        if e.rx.len() < e.config.rx_capacity {
            e.rx.push_back((frame.clone(), at));
            stats.received += 1;
        } else {
            e.overrun = true;
            stats.overruns += 1;
        }
    }
}

/// An in-process CAN bus shared by many endpoints; see the [module docs](self) for the time
/// model. Use it directly (`bus.transmit(ep, &f)`, `bus.deliver()`, `bus.receive(ep)`), through
/// a borrowed [`Port`] (`bus.port(ep)`, an `embedded_can::nb::Can`), or through owned
/// [`SharedEndpoint`]s of a [`SharedBus`].
pub struct VirtualBus<F> {
    config: BusConfig,
    now: BusTime,
    rng: Pcg32,
    pending: Vec<Pending<F>>,
    /// Scratch: sort keys `(arbitration << 32) | index`.
    order: Vec<u64>,
    /// Scratch: `(ready, index)` for rounds with latency.
    by_ready: Vec<(u64, u32)>,
    heap: BinaryHeap<Reverse<u64>>,
    spare: Vec<Pending<F>>,
    wire: Wire<F>,
}

impl<F> fmt::Debug for VirtualBus<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("VirtualBus")
            .field("config", &self.config)
            .field("now", &self.now)
            .field("endpoints", &self.wire.endpoints.len())
            .field("pending", &self.pending.len())
            .field("stats", &self.wire.stats)
            .field("tap", &self.wire.tap.is_some())
            .finish()
    }
}

impl<F: Frame + Clone> VirtualBus<F> {
    /// A bus with no endpoints at time 0.
    pub fn new(config: BusConfig) -> Self {
        VirtualBus {
            config,
            now: BusTime::ZERO,
            rng: Pcg32::seed_from_u64(config.seed),
            pending: Vec::new(),
            order: Vec::new(),
            by_ready: Vec::new(),
            heap: BinaryHeap::new(),
            spare: Vec::new(),
            wire: Wire {
                endpoints: Vec::new(),
                recipients: Recipients::default(),
                any_filters: false,
                idle_at: 0,
                config,
                stats: BusStats::default(),
                tap: None,
            },
        }
    }

    /// The bus's settings.
    pub fn config(&self) -> &BusConfig {
        &self.config
    }

    /// Adds an endpoint (a node's CAN controller); `None` once 65 535 exist.
    pub fn add_endpoint(&mut self, config: EndpointConfig) -> Option<EndpointId> {
        let id = u16::try_from(self.wire.endpoints.len()).ok().filter(|&i| i < u16::MAX)?;
        self.wire.any_filters |= !config.filters.is_empty();
        self.wire.endpoints.push(Endpoint {
            rx: VecDeque::with_capacity(config.rx_capacity.min(64)),
            config,
            overrun: false,
            in_flight: 0,
        });
        self.wire.recipients.clear();
        Some(EndpointId(id))
    }

    /// Number of endpoints.
    pub fn endpoint_count(&self) -> usize {
        self.wire.endpoints.len()
    }

    /// Replaces an endpoint's acceptance filters (empty: receive everything).
    pub fn set_filters(&mut self, ep: EndpointId, filters: &[Filter]) -> Result<(), BusError> {
        let e = self.endpoint_mut(ep)?;
        e.config.filters = filters.to_vec();
        self.wire.any_filters = self.wire.endpoints.iter().any(|e| !e.config.filters.is_empty());
        self.wire.recipients.clear();
        Ok(())
    }

    /// Turns reception of an endpoint's own frames on or off.
    pub fn set_loopback(&mut self, ep: EndpointId, on: bool) -> Result<(), BusError> {
        self.endpoint_mut(ep)?.config.loopback = on;
        Ok(())
    }

    /// A borrowed `embedded_can::nb::Can` handle for one endpoint.
    pub fn port(&mut self, ep: EndpointId) -> Port<'_, F> {
        Port::new(self, ep)
    }

    /// The bus's clock.
    pub fn now(&self) -> BusTime {
        self.now
    }

    /// Moves the clock forward to `t` (never backward).
    pub fn advance_to(&mut self, t: BusTime) {
        self.now = self.now.max(t);
    }

    /// Moves the clock forward by `ns` nanoseconds.
    pub fn advance_by(&mut self, ns: u64) {
        self.now = self.now.plus_nanos(ns);
    }

    /// When the wire is next idle (after the last frame sent so far). Past [`now`](Self::now)
    /// means the bus is behind: more traffic than the bit rate carries in the time given.
    pub fn idle_at(&self) -> BusTime {
        BusTime(self.wire.idle_at)
    }

    /// Running totals.
    pub fn stats(&self) -> BusStats {
        self.wire.stats
    }

    /// Frames waiting for a delivery round (lost frames excluded).
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Frames waiting in an endpoint's receive queue (0 for an unknown endpoint).
    pub fn rx_len(&self, ep: EndpointId) -> usize {
        self.wire.endpoints.get(ep.index()).map_or(0, |e| e.rx.len())
    }

    /// Attaches a tap that sees every frame sent on the wire; returns the previous one.
    /// (Taps are `Send` so that the bus is `Send` when its frames are: a run can move to a
    /// worker thread.)
    #[allow(clippy::type_complexity)]
    pub fn set_tap(&mut self, tap: Option<Box<dyn Tap<F> + Send>>) -> Option<Box<dyn Tap<F> + Send>> {
        core::mem::replace(&mut self.wire.tap, tap)
    }

    /// Flushes the tap and reports its first error; `Ok` when no tap is attached.
    pub fn finish_tap(&mut self) -> std::io::Result<()> {
        self.wire.tap.as_mut().map_or(Ok(()), |t| t.finish())
    }

    fn endpoint_mut(&mut self, ep: EndpointId) -> Result<&mut Endpoint<F>, BusError> {
        self.wire.endpoints.get_mut(ep.index()).ok_or(BusError::UnknownEndpoint)
    }

    /// Queues a frame from `ep` for the next delivery round. `WouldBlock` when the endpoint
    /// already has `tx_capacity` frames pending. A frame hit by loss injection is accepted and
    /// silently dropped (counted in [`BusStats::lost`]).
    pub fn transmit(&mut self, ep: EndpointId, frame: &F) -> nb::Result<(), BusError> {
        let loss = self.config.loss;
        let latency = self.config.latency;
        let e = self.wire.endpoints.get_mut(ep.index()).ok_or(nb::Error::Other(BusError::UnknownEndpoint))?;
        if e.in_flight >= e.config.tx_capacity {
            return Err(nb::Error::WouldBlock);
        }
        self.wire.stats.transmitted += 1;
        if !loss.is_never() && loss.hit(self.rng.next_u32()) {
            self.wire.stats.lost += 1;
            return Ok(());
        }
        let mut delay = latency.min_ns;
        if latency.is_random() {
            let span = latency.max_ns - latency.min_ns + 1;
            // Lemire's multiply-shift: uniform in 0 .. span without a division
            delay += ((u128::from(self.rng.next_u64()) * u128::from(span)) >> 64) as u64;
        }
        e.in_flight += 1;
        self.pending.push(Pending {
            ready: self.now.0.saturating_add(delay),
            arb: arbitration_key(frame.id(), frame.is_remote_frame()),
            raw: raw_id(frame),
            src: ep.0,
            frame: frame.clone(),
        });
        Ok(())
    }

    /// Takes the next frame from `ep`'s receive queue. `WouldBlock` when empty (after running a
    /// delivery round first if [`BusConfig::auto_deliver`] is on); [`BusError::Overrun`] once
    /// after frames were dropped at a full queue.
    pub fn receive(&mut self, ep: EndpointId) -> nb::Result<F, BusError> {
        self.receive_timestamped(ep).map(|(f, _)| f)
    }

    /// As [`receive`](Self::receive), with the time the frame's transmission ended.
    pub fn receive_timestamped(&mut self, ep: EndpointId) -> nb::Result<(F, BusTime), BusError> {
        for attempt in 0..2 {
            let e = self.endpoint_mut(ep).map_err(nb::Error::Other)?;
            if e.overrun {
                e.overrun = false;
                return Err(nb::Error::Other(BusError::Overrun));
            }
            if let Some(got) = e.rx.pop_front() {
                return Ok(got);
            }
            if attempt == 0 && self.config.auto_deliver && !self.pending.is_empty() {
                self.deliver();
            } else {
                break;
            }
        }
        Err(nb::Error::WouldBlock)
    }

    /// Runs one delivery round (see the [module docs](self)): sends, in arbitration order, every
    /// pending frame ready by [`now`](Self::now) and any that becomes ready while the wire is
    /// busy with them. Returns the number of frames sent.
    pub fn deliver(&mut self) -> usize {
        let Some(first) = self.pending.first() else {
            return 0;
        };
        let now = self.now.0;
        let (mut min_ready, mut max_ready) = (first.ready, first.ready);
        for p in &self.pending {
            min_ready = min_ready.min(p.ready);
            max_ready = max_ready.max(p.ready);
        }
        if min_ready > now {
            return 0;
        }
        self.wire.stats.rounds += 1;
        let mut t = self.wire.idle_at.max(min_ready);
        if max_ready <= t {
            // Everything contends at the first arbitration: pure arbitration order.
            self.order.clear();
            self.order
                .extend(self.pending.iter().enumerate().map(|(i, p)| (u64::from(p.arb) << 32) | i as u64));
            self.order.sort_unstable();
            for &k in &self.order {
                if let Some(p) = self.pending.get((k & 0xFFFF_FFFF) as usize) {
                    t = self.wire.send(p, t);
                }
            }
            let sent = self.pending.len();
            self.pending.clear();
            return sent;
        }
        // With latency: frames join the contention as they become ready.
        self.by_ready.clear();
        self.by_ready.extend(self.pending.iter().enumerate().map(|(i, p)| (p.ready, i as u32)));
        self.by_ready.sort_unstable();
        self.heap.clear();
        let mut next = 0;
        let mut sent = 0;
        t = self.wire.idle_at;
        loop {
            if self.heap.is_empty() {
                match self.by_ready.get(next) {
                    Some(&(ready, _)) if ready <= now => t = t.max(ready),
                    _ => break,
                }
            }
            while let Some(&(ready, i)) = self.by_ready.get(next) {
                if ready > t {
                    break;
                }
                let arb = self.pending.get(i as usize).map_or(u32::MAX, |p| p.arb);
                self.heap.push(Reverse((u64::from(arb) << 32) | u64::from(i)));
                next += 1;
            }
            if let Some(Reverse(k)) = self.heap.pop()
                && let Some(p) = self.pending.get((k & 0xFFFF_FFFF) as usize)
            {
                t = self.wire.send(p, t);
                sent += 1;
            }
        }
        self.spare.clear();
        for &(_, i) in self.by_ready.get(next..).unwrap_or(&[]) {
            if let Some(p) = self.pending.get(i as usize) {
                self.spare.push(p.clone());
            }
        }
        core::mem::swap(&mut self.pending, &mut self.spare);
        self.spare.clear();
        sent
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod proptests;
