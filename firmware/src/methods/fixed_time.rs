//! A fixed-time plan: the clock alone decides, shared by marching, optim and no-corr.
//!
//! Each group is served for a half cycle of `p` ticks (green, then yellow, then all-red), a full
//! cycle is `2p`. An intersection's plan is shifted by its `offset` in `[0, 2p)`: at
//! `now = epoch + offset (mod 2p)` group A's green begins.

use crate::group::Group;
use crate::params::Params;
use crate::signal::SignalState;
use crate::time::{Instant, Ticks};

/// Where a fixed-time plan stands at an instant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PlanPosition {
    /// The group whose half cycle it is.
    pub serving: Group,
    /// Ticks since that half cycle began, in `[0, p)`.
    pub phase: Ticks,
}

/// A fixed-time plan of half cycle `p`, shifted by an offset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FixedTimePlan {
    period: u32,
    green: u32,
    offset: u32,
    epoch: Instant,
}

impl FixedTimePlan {
    /// A plan for `params` whose group-A green begins `offset` ticks after `epoch`
    /// (the offset is taken modulo `2p`).
    #[must_use]
    pub fn new(params: &Params, offset: Ticks, epoch: Instant) -> FixedTimePlan {
        let period = params.period.get().max(1);
        let cycle = u64::from(period) * 2;
        // `cycle` ≤ 2·u32::MAX, so the remainder fits a u32 whenever it is below `period`·2.
        let offset = u32::try_from(u64::from(offset.get()) % cycle).unwrap_or(0);
        FixedTimePlan { period, green: params.fixed_green().get().max(1), offset, epoch }
    }

    /// The same plan restarted at `epoch` (the reset experiment).
    #[must_use]
    pub const fn restarted(self, epoch: Instant) -> FixedTimePlan {
        FixedTimePlan { epoch, ..self }
    }

    /// The offset in `[0, 2p)`.
    #[must_use]
    pub const fn offset(&self) -> Ticks {
        Ticks(self.offset)
    }

    /// The serving group and phase at `now`.
    #[must_use]
    pub fn position(&self, now: Instant) -> PlanPosition {
        let period = u64::from(self.period);
        // Adding 2p keeps the value positive and the half-cycle parity unchanged.
        let shifted = u64::from(now.wrapping_since(self.epoch).get()) + 2 * period - u64::from(self.offset);
        let serving = if (shifted / period) % 2 == 0 { Group::A } else { Group::B };
        let phase = u32::try_from(shifted % period).unwrap_or(0);
        PlanPosition { serving, phase: Ticks(phase) }
    }

    /// The signal state the plan prescribes at `now` (before this tick's decision).
    #[must_use]
    pub fn state_at(&self, now: Instant, params: &Params) -> SignalState {
        let PlanPosition { serving, phase } = self.position(now);
        let yellow_end = self.green.saturating_add(params.yellow.get().max(1));
        if phase.get() <= self.green {
            SignalState::Green { group: serving, elapsed: phase }
        } else if phase.get() < yellow_end {
            SignalState::Yellow { group: serving, left: Ticks(yellow_end - phase.get()) }
        } else {
            SignalState::AllRed {
                next: serving.other(),
                left: Ticks(self.period.saturating_sub(phase.get())),
            }
        }
    }

    /// True when the green of `green` must end at `now`: its half cycle's green time is over,
    /// or the plan serves the other group (a missed tick is caught up, never skipped).
    #[must_use]
    pub fn green_ends(&self, now: Instant, green: Group) -> bool {
        let PlanPosition { serving, phase } = self.position(now);
        serving != green || phase.get() >= self.green
    }
}
