//! Time in control ticks: the controller never reads a clock, the caller passes [`Instant`]s in.
//!
//! One tick is one control period: one simulation step in the paper's model, a configured number
//! of milliseconds on a board (see [`crate::params`]).

use core::ops::{Add, Sub};

/// A duration counted in control ticks; `Ticks(0)` ..= `Ticks(u32::MAX)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Ticks(pub u32);

impl Ticks {
    /// No time at all.
    pub const ZERO: Ticks = Ticks(0);

    /// The number of ticks.
    #[must_use]
    pub const fn get(self) -> u32 {
        self.0
    }

    /// `self + 1`, saturating at `u32::MAX` so a long-running counter never wraps.
    #[must_use]
    pub const fn saturating_inc(self) -> Ticks {
        Ticks(self.0.saturating_add(1))
    }
}

/// A point in time, as a tick number since the caller's epoch; wraps after `u32::MAX` ticks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Instant(pub u32);

impl Instant {
    /// The epoch, tick 0.
    pub const ZERO: Instant = Instant(0);

    /// The tick number.
    #[must_use]
    pub const fn ticks(self) -> u32 {
        self.0
    }

    /// Ticks from `earlier` to `self`, modulo 2³² (correct across one wrap of the counter).
    #[must_use]
    pub const fn wrapping_since(self, earlier: Instant) -> Ticks {
        Ticks(self.0.wrapping_sub(earlier.0))
    }
}

impl Add<Ticks> for Instant {
    type Output = Instant;
    fn add(self, rhs: Ticks) -> Instant {
        Instant(self.0.wrapping_add(rhs.0))
    }
}

impl Sub<Instant> for Instant {
    type Output = Ticks;
    fn sub(self, rhs: Instant) -> Ticks {
        self.wrapping_since(rhs)
    }
}
