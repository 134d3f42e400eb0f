//! An exit loop: one inductive loop on the `e`-th patch past the intersection on an outgoing
//! road (the simulator's `sim-host/src/sim/beyond_loops.rs`; SUMO's `7.5 e − 5` m past the
//! junction, `sim-host/sumo/src/exit_layout.rs`), from which spillback (sotl-2012's rules 5
//! and 6: a vehicle stopped within `e` beyond the intersection) is read.
//!
//! The loop's presence, held for [`ExitLoopConfig::standing`] ticks without a break, means a
//! vehicle stands over it: [`ExitLoop::exit_stopped`] is then 1, else 0. That is one bit, a
//! lower bound on the vehicles stopped within `e`, and all rules 5 and 6 ask (they test
//! `exit_stopped > 0`).
//!
//! **What it sees:** a vehicle standing on the loop's patch, the last within `e`: a queue
//! spilling back from downstream stands there before it stands on any nearer patch (a vehicle
//! on an exit road stops only behind another), so the loop reports the spillback while the
//! patches between it and the intersection can still take the vehicles already crossing.
//! (On the first patch past the intersection, as it first was, it saw the queue only once it
//! reached the intersection: in the simulator's experiment A sotl-2012 then locked up from
//! about 1 100 vehicles, and with the loop on the `e`-th patch it matches the ideal count of
//! the `e` patches at every density, `sim-host/README.md`.) **What it cannot see:** how many
//! vehicles stand (one bit); a vehicle stopped nearer the intersection while the loop's patch
//! is free (the tail of a queue that is moving off); and a vehicle crawling over the loop
//! slower than one patch in `standing` ticks, which it takes for a stopped one. A vehicle that
//! stops only briefly (fewer than `standing` ticks) is not reported.
//!
//! **Fallback:** while the loop reports a diagnostic (stuck on past *max presence*, chatter),
//! it reports no spillback, so a failed exit loop can never hold a direction red: sotl-2012
//! then runs on its rules 1–4.

use crate::detector::loop_detector::{LoopConfig, LoopDetector, LoopDiagnostics};
use crate::time::Ticks;

/// What the detection beyond an approach's intersection reads on one tick, for the methods that
/// read spillback or downstream queues (sotl-2012, max-pressure).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BeyondSample {
    /// The exit loop's presence (a vehicle over it).
    pub exit: bool,
    /// The queue on the downstream links this approach feeds, as the downstream intersections'
    /// own loops estimate it (their approach zones' counts), weighted by the turn ratios.
    pub downstream: u16,
}

/// Configuration of an exit loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ExitLoopConfig {
    /// Debouncing and diagnostics of the loop.
    pub loops: LoopConfig,
    /// Continuous presence that means a vehicle stands on the loop.
    pub standing: Ticks,
}

impl ExitLoopConfig {
    /// The simulator profile: [`LoopConfig::SIMULATION`], and a vehicle stands after 3 ticks
    /// on the loop's patch (as on the approach's queue loop: a moving car crosses a patch in
    /// one tick at full speed, and the model's acceleration of 0.099 keeps a starting car on
    /// its patch for a few ticks).
    pub const SIMULATION: ExitLoopConfig =
        ExitLoopConfig { loops: LoopConfig::SIMULATION, standing: Ticks(3) };
}

impl Default for ExitLoopConfig {
    fn default() -> ExitLoopConfig {
        ExitLoopConfig::SIMULATION
    }
}

/// One exit loop and the spillback read from it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ExitLoop {
    standing: Ticks,
    detector: LoopDetector,
}

impl ExitLoop {
    /// A loop that has seen nothing.
    #[must_use]
    pub const fn new(config: ExitLoopConfig) -> ExitLoop {
        ExitLoop { standing: config.standing, detector: LoopDetector::new(config.loops) }
    }

    /// Feeds this tick's presence.
    pub fn sample(&mut self, present: bool) {
        self.detector.sample(present);
    }

    /// Vehicles known to stand within `e` beyond the intersection: 1 while a vehicle has stood
    /// over the loop for the standing time, else 0 (also while the loop reports a diagnostic).
    #[must_use]
    pub const fn exit_stopped(&self) -> u16 {
        let standing = self.detector.occupied() && self.detector.presence_run().get() >= self.standing.get();
        if standing && !self.detector.diagnostics().any() { 1 } else { 0 }
    }

    /// The loop's diagnostics.
    #[must_use]
    pub const fn diagnostics(&self) -> LoopDiagnostics {
        self.detector.diagnostics()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(l: &mut ExitLoop, presence: &[u8]) -> Vec<u16> {
        presence
            .iter()
            .map(|&p| {
                l.sample(p == 1);
                l.exit_stopped()
            })
            .collect()
    }

    #[test]
    fn a_vehicle_standing_three_ticks_on_the_exit_loop_is_spillback() {
        let mut l = ExitLoop::new(ExitLoopConfig::SIMULATION);
        assert_eq!(feed(&mut l, &[1, 1, 1, 1, 0]), [0, 0, 1, 1, 0]);
    }

    #[test]
    fn vehicles_passing_at_speed_are_not_spillback() {
        let mut l = ExitLoop::new(ExitLoopConfig::SIMULATION);
        // A platoon at full speed: each car over the loop for one tick, gaps between.
        assert_eq!(feed(&mut l, &[1, 0, 1, 0, 1, 1, 0, 1]), [0; 8]);
    }

    #[test]
    fn a_crawling_vehicle_reads_as_stopped() {
        // A car at a quarter patch per tick stays four ticks on the loop's patch: the loop
        // cannot tell it from a stopped one.
        let mut l = ExitLoop::new(ExitLoopConfig::SIMULATION);
        assert_eq!(feed(&mut l, &[1, 1, 1, 1, 0, 0]), [0, 0, 1, 1, 0, 0]);
    }

    #[test]
    fn a_stuck_exit_loop_reports_no_spillback_once_max_presence_trips() {
        let cfg = ExitLoopConfig {
            loops: LoopConfig { max_presence: Some(Ticks(5)), ..LoopConfig::SIMULATION },
            ..ExitLoopConfig::SIMULATION
        };
        let mut l = ExitLoop::new(cfg);
        assert_eq!(feed(&mut l, &[1, 1, 1, 1, 1, 1, 1]), [0, 0, 1, 1, 1, 0, 0]);
        assert!(l.diagnostics().max_presence);
    }
}
