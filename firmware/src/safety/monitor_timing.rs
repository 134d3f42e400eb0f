//! How long a lamp fault must last before the site monitor trips: NEMA TS2 timing in field
//! profiles, one tick in the paper profile.
//!
//! NEMA TS2 asks a malfunction management unit not to trip on a fault of 200 ms or less (a
//! relay's bounce, a load switch's turn-on) and to trip on one of about 500 ms. The monitor
//! counts fault ticks and forgets them only after a fault-free stretch of 500 ms, so a chattering
//! fault (100 ms on, 100 ms off) adds up and trips like a steady one.

use core::fmt;

use crate::site::{Millis, TickLength};
use crate::time::Ticks;

/// Which timing the site monitor applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum MonitorProfile {
    /// The paper's abstract tick: every fault trips on its first tick.
    Paper,
    /// A field profile: NEMA TS2 timing from the site's tick length ([`MonitorTiming::ts2`]).
    Field,
}

/// Fault ticks that trip the monitor, and fault-free ticks after which they are forgotten.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MonitorTiming {
    /// Fault ticks, added up across short gaps, that trip the monitor (at least 1).
    pub trip: Ticks,
    /// Consecutive fault-free ticks that clear the count (at least 1).
    pub forget: Ticks,
}

/// The tick is too long for NEMA TS2 timing: no whole number of ticks is above 200 ms and at
/// most 500 ms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TickTooLongForTs2 {
    /// The tick length in milliseconds.
    pub tick_ms: u32,
}

impl fmt::Display for TickTooLongForTs2 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a tick of {} ms cannot time NEMA TS2 faults (no trip at 200 ms, a trip by 500 ms)",
            self.tick_ms
        )
    }
}

impl core::error::Error for TickTooLongForTs2 {}

impl MonitorTiming {
    /// The paper profile: trip on the first fault tick.
    pub const PAPER: MonitorTiming = MonitorTiming { trip: Ticks(1), forget: Ticks(1) };

    /// The longest fault NEMA TS2 tolerates: 200 ms.
    pub const TS2_TOLERATED: Millis = Millis(200);

    /// The time by which NEMA TS2 trips on a fault, and the fault-free time that forgets one:
    /// 500 ms.
    pub const TS2_TRIP_BY: Millis = Millis(500);

    /// NEMA TS2 timing in ticks of `tick`: the trip is the fewest ticks above 200 ms (3 at
    /// 100 ms), the forgetting 500 ms rounded up (5 at 100 ms).
    ///
    /// # Errors
    /// [`TickTooLongForTs2`] when that trip would be later than 500 ms (a tick above 500 ms).
    pub const fn ts2(tick: TickLength) -> Result<MonitorTiming, TickTooLongForTs2> {
        let ms = tick.millis();
        let trip = MonitorTiming::TS2_TOLERATED.0 / ms + 1;
        if trip.saturating_mul(ms) > MonitorTiming::TS2_TRIP_BY.0 {
            return Err(TickTooLongForTs2 { tick_ms: ms });
        }
        Ok(MonitorTiming { trip: Ticks(trip), forget: Ticks(MonitorTiming::TS2_TRIP_BY.0.div_ceil(ms)) })
    }

    /// The timing of `profile` for a site ticking every `tick`.
    ///
    /// # Errors
    /// [`TickTooLongForTs2`] for a field profile whose tick cannot time TS2 faults.
    pub const fn of(profile: MonitorProfile, tick: TickLength) -> Result<MonitorTiming, TickTooLongForTs2> {
        match profile {
            MonitorProfile::Paper => Ok(MonitorTiming::PAPER),
            MonitorProfile::Field => MonitorTiming::ts2(tick),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_100_ms_tick_trips_on_the_third_fault_tick_and_forgets_after_five_clear_ones() {
        assert_eq!(
            MonitorTiming::ts2(TickLength::FIELD),
            Ok(MonitorTiming { trip: Ticks(3), forget: Ticks(5) })
        );
    }

    #[test]
    fn every_tick_that_can_time_ts2_trips_above_200_ms_and_by_500_ms() {
        for ms in 1..=500 {
            let tick = TickLength::from_millis(ms).unwrap();
            let timing = MonitorTiming::ts2(tick).unwrap();
            assert!(timing.trip.get() * ms > 200, "{ms} ms");
            assert!(timing.trip.get() * ms <= 500, "{ms} ms");
            assert!(timing.forget.get() * ms >= 500, "{ms} ms");
        }
    }

    #[test]
    fn a_tick_above_500_ms_is_refused_for_ts2_but_runs_the_paper_profile() {
        let second = TickLength::PAPER;
        assert_eq!(MonitorTiming::ts2(second), Err(TickTooLongForTs2 { tick_ms: 1000 }));
        assert_eq!(MonitorTiming::of(MonitorProfile::Paper, second), Ok(MonitorTiming::PAPER));
        assert!(MonitorTiming::ts2(TickLength::from_millis(501).unwrap()).is_err());
    }
}
