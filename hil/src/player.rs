//! Plays a scenario against a device, tick by tick in lock-step, and records what comes back.
//!
//! Each tick `t` of the plan: the injected bad frames that come before the sync (a sync with a
//! bad CRC that orders flashing red, a replayed sync), the sync for `t` (its `end` flag set on
//! the last tick), the injected bad detector frames (bad CRC with every loop occupied or
//! saturated counts, a replay, a 7-byte frame on the detector id), then the node's detector frame
//! for `t` unless it is withheld; then the harness waits for the node's lamp state for `t` (at
//! most the reply timeout), keeping every frame that arrives. A sync may carry the reset or flash
//! order, a valid bank-CD counts frame may come before the node's own, and an early sync leaves
//! out the tick's detector frame and does not wait: the next tick's sync follows at once, and the
//! late tick's lamp state is recorded for its tick when it comes. A silent tick sends nothing and
//! listens for the tick's length. The node sends its lamp state last in a step, so every frame
//! of tick `t` is recorded under `t` on every device.

use std::collections::VecDeque;
use std::time::Duration;

use embedded_can::Frame;
use sotl_protocol::frames::{detector_counts, loop_presence, sync};
use sotl_protocol::{AliveCounter, Bank, CanFrame, LoopBits, Message, TickEcho, ZoneCounts};

use crate::device::{Device, DeviceError};
use crate::recording::{Lamps, Received, Recording};
use crate::scenario::{Input, Scenario, TickPlan};

/// Frames kept per stream for replays.
const HISTORY: usize = 16;

/// The master's side of the run.
struct Master {
    sync_counter: AliveCounter,
    detector_counter: AliveCounter,
    syncs: VecDeque<CanFrame>,
    detectors: VecDeque<CanFrame>,
}

fn remember(history: &mut VecDeque<CanFrame>, f: CanFrame) {
    if history.len() == HISTORY {
        history.pop_front();
    }
    history.push_back(f);
}

/// The frame sent `age` frames ago (1 = the last one).
fn replay(history: &VecDeque<CanFrame>, age: u32) -> Option<CanFrame> {
    let back = usize::try_from(age).ok()?;
    history.len().checked_sub(back).and_then(|i| history.get(i)).copied()
}

/// `frame` with its CRC byte flipped.
fn corrupt(frame: &CanFrame) -> CanFrame {
    let mut data = [0u8; 8];
    data.copy_from_slice(frame.data());
    data[0] ^= 0x5A;
    frame.standard_id().map_or(*frame, |id| CanFrame::from_array(id, data))
}

impl Master {
    fn detector_frame(&self, s: &Scenario, t: u32, plan: &TickPlan, counter: AliveCounter) -> CanFrame {
        match s.node.input {
            Input::Presence => loop_presence::Repr {
                node: s.node.id,
                counter,
                presence: plan.presence,
                loop_fault: plan.loop_fault,
                card_fault: plan.card_fault,
                tick: TickEcho::of(t),
            }
            .emit(),
            Input::Counts => detector_counts::Repr {
                node: s.node.id,
                counter,
                tick: TickEcho::of(t),
                counts: plan.counts,
                ..Default::default()
            }
            .emit(),
        }
    }

    /// The frames to send on a tick, in order.
    fn frames(&mut self, s: &Scenario, t: u32, plan: &TickPlan) -> Vec<CanFrame> {
        let mut out = Vec::new();
        let last = t + 1 == s.run.ticks;
        if plan.corrupt_sync {
            let tempting =
                sync::Repr { counter: self.sync_counter.next(), tick: t, flash: true, ..Default::default() };
            out.push(corrupt(&tempting.emit()));
        }
        if let Some(f) = plan.replay_sync.and_then(|age| replay(&self.syncs, age)) {
            out.push(f);
        }
        self.sync_counter = self.sync_counter.next();
        let sync = sync::Repr {
            counter: self.sync_counter,
            tick: t,
            end: last,
            reset: plan.reset_sync,
            flash: plan.flash_sync,
            ..Default::default()
        }
        .emit();
        remember(&mut self.syncs, sync);
        out.push(sync);
        if plan.corrupt_detector {
            let tempting = TickPlan {
                presence: LoopBits(0x00FF),
                counts: [ZoneCounts::saturating(u16::MAX, u16::MAX, u16::MAX); 2],
                ..*plan
            };
            out.push(corrupt(&self.detector_frame(s, t, &tempting, self.detector_counter.next())));
        }
        if let Some(f) = plan.replay_detector.and_then(|age| replay(&self.detectors, age)) {
            out.push(f);
        }
        if plan.malformed {
            let real = self.detector_frame(s, t, plan, self.detector_counter.next());
            if let Some(short) = real.standard_id().and_then(|id| CanFrame::new(id, &real.data()[..7])) {
                out.push(short);
            }
        }
        if plan.bank_cd_frame {
            self.detector_counter = self.detector_counter.next();
            let other_bank = detector_counts::Repr {
                node: s.node.id,
                counter: self.detector_counter,
                bank: Bank::CD,
                tick: TickEcho::of(t),
                ..Default::default()
            };
            out.push(other_bank.emit());
        }
        if !plan.withhold_detector && !plan.early_sync {
            self.detector_counter = self.detector_counter.next();
            let f = self.detector_frame(s, t, plan, self.detector_counter);
            remember(&mut self.detectors, f);
            out.push(f);
        }
        out
    }
}

/// Why a run stopped before its end.
#[derive(Debug, thiserror::Error)]
#[error("tick {tick}: {source}")]
pub struct PlayError {
    /// The tick.
    pub tick: u32,
    /// What the device did.
    pub source: DeviceError,
    /// What was recorded until then.
    pub partial: Box<Recording>,
}

fn record(rec: &mut Recording, tick: u32, frame: CanFrame) -> Option<Message> {
    let message = Message::parse(&frame);
    let ok = message.as_ref().ok().copied();
    rec.frames.push(Received { tick, frame, message });
    ok
}

/// Plays `s` against `device`.
///
/// # Errors
/// [`PlayError`] when the device link fails (with the partial recording); a node that merely
/// does not answer is recorded ([`Recording::unanswered`]), not an error.
pub fn play(s: &Scenario, device: &mut dyn Device) -> Result<Recording, PlayError> {
    let mut rec =
        Recording { ticks: s.run.ticks, lamps: vec![None; s.run.ticks as usize], ..Recording::default() };
    let mut master = Master {
        sync_counter: AliveCounter::ZERO,
        detector_counter: AliveCounter::ZERO,
        syncs: VecDeque::new(),
        detectors: VecDeque::new(),
    };
    // The tick whose detector frame was lost to an early sync, until its lamp state comes.
    let mut early: Option<u32> = None;
    let tick_len = Duration::from_millis(u64::from(s.run.tick_ms));
    let reply_timeout = Duration::from_millis(u64::from(s.run.reply_timeout_ms));
    for (t, plan) in (0..s.run.ticks).zip(&s.plan) {
        let fail = |rec: &mut Recording, source| PlayError {
            tick: t,
            source,
            partial: Box::new(std::mem::take(rec)),
        };
        if plan.silent {
            rec.silent.push(t);
            let end = device.now() + tick_len;
            loop {
                let left = end.saturating_sub(device.now());
                if left.is_zero() {
                    break;
                }
                match device.recv(left) {
                    Ok(Some(f)) => {
                        record(&mut rec, t, f);
                    }
                    Ok(None) => {}
                    Err(e) => return Err(fail(&mut rec, e)),
                }
            }
            continue;
        }
        for f in master.frames(s, t, plan) {
            if let Err(e) = device.send(&f) {
                return Err(fail(&mut rec, e));
            }
        }
        if plan.early_sync {
            // The next sync follows at once; this tick's lamp state comes when the node steps it.
            early = Some(t);
            continue;
        }
        let deadline = device.now() + reply_timeout;
        let answered = loop {
            let left = deadline.saturating_sub(device.now());
            if left.is_zero() {
                break false;
            }
            match device.recv(left) {
                Ok(Some(f)) => {
                    if let Some(Message::LampState(l)) = record(&mut rec, t, f)
                        && l.node == s.node.id
                    {
                        if l.tick.matches(t) {
                            if let Some(slot) = rec.lamps.get_mut(t as usize) {
                                *slot = Some(Lamps::of(&l));
                            }
                            break true;
                        }
                        if let Some(slot) =
                            early.filter(|&e| l.tick.matches(e)).and_then(|e| rec.lamps.get_mut(e as usize))
                        {
                            *slot = Some(Lamps::of(&l));
                        }
                    }
                }
                Ok(None) => break false,
                Err(e) => return Err(fail(&mut rec, e)),
            }
        };
        if let Some(e) = early.take()
            && rec.lamps.get(e as usize).is_some_and(Option::is_none)
        {
            rec.unanswered.push(e);
        }
        if !answered {
            rec.unanswered.push(t);
        }
    }
    Ok(rec)
}
