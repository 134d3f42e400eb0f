//! A fault timer in the manner of a NEMA TS2 monitor: fault ticks add up across short gaps and
//! trip at [`MonitorTiming::trip`]; a fault-free stretch of [`MonitorTiming::forget`] ticks
//! clears them.

use crate::safety::monitor_timing::MonitorTiming;

/// Fault ticks counted so far, and the fault-free ticks since the last one.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct FaultIntegrator {
    fault_ticks: u32,
    clear_run: u32,
}

impl FaultIntegrator {
    /// No fault seen.
    pub const NEW: FaultIntegrator = FaultIntegrator { fault_ticks: 0, clear_run: 0 };

    /// Counts this tick (`fault` or not); true when the fault ticks reach the trip.
    pub const fn observe(&mut self, fault: bool, timing: MonitorTiming) -> bool {
        if fault {
            self.fault_ticks = self.fault_ticks.saturating_add(1);
            self.clear_run = 0;
        } else if self.fault_ticks == 0 {
            // Nothing to forget: the clear run only counts while fault ticks stand (a fault
            // restarts it), so a clean channel costs a compare per tick.
            return false;
        } else {
            self.clear_run = self.clear_run.saturating_add(1);
            if self.clear_run >= at_least_one(timing.forget.get()) {
                self.fault_ticks = 0;
            }
        }
        self.fault_ticks >= at_least_one(timing.trip.get())
    }
}

const fn at_least_one(n: u32) -> u32 {
    if n == 0 { 1 } else { n }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time::Ticks;

    const TS2_100_MS: MonitorTiming = MonitorTiming { trip: Ticks(3), forget: Ticks(5) };

    fn first_trip(pattern: &[bool]) -> Option<usize> {
        let mut timer = FaultIntegrator::NEW;
        pattern.iter().position(|fault| timer.observe(*fault, TS2_100_MS))
    }

    #[test]
    fn two_fault_ticks_are_tolerated_and_a_third_trips() {
        assert_eq!(first_trip(&[true, true, false, false, false, false, false]), None);
        assert_eq!(first_trip(&[true, true, true]), Some(2));
    }

    #[test]
    fn a_chattering_fault_adds_up_across_one_tick_gaps() {
        assert_eq!(first_trip(&[true, false, true, false, true]), Some(4));
    }

    #[test]
    fn a_fault_free_stretch_of_the_forget_time_clears_the_count() {
        let mut pattern = vec![true, true];
        pattern.extend([false; 5]);
        pattern.extend([true, true]);
        assert_eq!(first_trip(&pattern), None);
        pattern.truncate(2);
        pattern.extend([false; 4]);
        pattern.push(true);
        assert_eq!(first_trip(&pattern), Some(6), "four clear ticks do not forget");
    }
}
