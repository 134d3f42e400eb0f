//! Site times in milliseconds, and the tick length that turns them into control ticks.
//!
//! A site file gives every time in seconds; the site keeps them in milliseconds and converts
//! them to [`Ticks`] with the profile's [`TickLength`]: the paper profile's abstract tick is read
//! as one second, field profiles tick every 100 ms. A time that is not a whole number of ticks is
//! refused rather than rounded, so the same site runs unchanged at a simulator step of 1 s or
//! 0.1 s only when all its times fit both.

use core::fmt;

use crate::time::Ticks;

/// A duration in milliseconds, `0 ..= u32::MAX`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Millis(pub u32);

impl Millis {
    /// No time at all.
    pub const ZERO: Millis = Millis(0);

    /// `s` whole seconds.
    #[must_use]
    pub const fn from_secs(s: u32) -> Millis {
        Millis(s.saturating_mul(1000))
    }

    /// `self + other`, saturating.
    #[must_use]
    pub const fn saturating_add(self, other: Millis) -> Millis {
        Millis(self.0.saturating_add(other.0))
    }
}

impl fmt::Display for Millis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{:03} s", self.0 / 1000, self.0 % 1000)
    }
}

/// The length of one control tick, in milliseconds (at least 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TickLength(u32);

impl TickLength {
    /// The paper profile: its tick is abstract, and a site file writes it as one second.
    pub const PAPER: TickLength = TickLength(1000);

    /// Field profiles: 100 ms, the NEMA TS2 10 Hz rate of load-switch drive and detector calls.
    pub const FIELD: TickLength = TickLength(100);

    /// A tick of `ms` milliseconds, or `None` for zero.
    #[must_use]
    pub const fn from_millis(ms: u32) -> Option<TickLength> {
        if ms == 0 { None } else { Some(TickLength(ms)) }
    }

    /// The tick in milliseconds.
    #[must_use]
    pub const fn millis(self) -> u32 {
        self.0
    }

    /// `time` in whole ticks, or `None` when it is not a whole number of ticks.
    #[must_use]
    pub const fn ticks(self, time: Millis) -> Option<Ticks> {
        if time.0.is_multiple_of(self.0) { Some(Ticks(time.0 / self.0)) } else { None }
    }

    /// True when `time` is a whole number of ticks.
    #[must_use]
    pub const fn fits(self, time: Millis) -> bool {
        time.0.is_multiple_of(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_time_converts_only_when_it_is_whole_ticks() {
        assert_eq!(TickLength::FIELD.ticks(Millis(3500)), Some(Ticks(35)));
        assert_eq!(TickLength::FIELD.ticks(Millis(3550)), None);
        assert_eq!(TickLength::PAPER.ticks(Millis(1000)), Some(Ticks(1)));
        assert_eq!(TickLength::PAPER.ticks(Millis(1500)), None);
        assert_eq!(TickLength::from_millis(0), None);
    }

    #[test]
    fn millis_print_as_seconds() {
        assert_eq!(format!("{}", Millis(3500)), "3.500 s");
    }
}
