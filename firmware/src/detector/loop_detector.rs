//! One inductive loop: presence samples in, debounced presence, vehicle counts and diagnostics out.
//!
//! A loop reports presence while a vehicle is over it. Counting uses rising edges of the debounced
//! presence, so vehicles with no gap between them merge into one count (as on a real loop).
//! Diagnostics follow NTCIP 1202's names: *no activity* (no vehicle for too long), *max presence*
//! (occupied for too long: stuck on), *erratic counts* (too many raw transitions in a window:
//! chatter). Each diagnostic clears on its own once the loop behaves again.

use crate::time::Ticks;

/// Timing of one loop's debouncing and diagnostics, in control ticks (one sample per tick).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LoopConfig {
    /// Consecutive samples that must agree before the debounced presence changes (≥ 1;
    /// 1 is no debouncing, right for the paper's one-sample-per-car-length model).
    pub debounce: u8,
    /// *No activity* after this long without a vehicle; `None` disables the check.
    pub no_activity: Option<Ticks>,
    /// *Max presence* (stuck on) after this long occupied without a break; `None` disables it.
    pub max_presence: Option<Ticks>,
    /// Length of the window in which raw transitions are counted for *erratic counts*.
    pub chatter_window: Ticks,
    /// *Erratic counts* when a window holds more raw transitions than this; 0 disables it.
    pub chatter_limit: u16,
}

impl LoopConfig {
    /// The simulator profile: no debouncing, max presence after 1000 ticks, chatter above
    /// 20 transitions in 20 ticks (a real car flips presence at most twice per patch it
    /// crosses, so 20 in 20 ticks cannot be traffic), no-activity check off (an empty road
    /// is normal in the model).
    pub const SIMULATION: LoopConfig = LoopConfig {
        debounce: 1,
        no_activity: None,
        max_presence: Some(Ticks(1000)),
        chatter_window: Ticks(20),
        chatter_limit: 20,
    };
}

impl Default for LoopConfig {
    fn default() -> LoopConfig {
        LoopConfig::SIMULATION
    }
}

/// Which diagnostics a loop reports now.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LoopDiagnostics {
    /// No vehicle for longer than [`LoopConfig::no_activity`].
    pub no_activity: bool,
    /// Occupied for longer than [`LoopConfig::max_presence`] (stuck on, or a shorted loop).
    pub max_presence: bool,
    /// More raw transitions than [`LoopConfig::chatter_limit`] in the last full window.
    pub erratic: bool,
}

impl LoopDiagnostics {
    /// True when any diagnostic is raised: the loop's counts cannot be trusted.
    #[must_use]
    pub const fn any(&self) -> bool {
        self.no_activity || self.max_presence || self.erratic
    }
}

/// What one sample changed in the debounced presence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Edge {
    /// No change.
    None,
    /// A vehicle arrived (counted).
    Rising,
    /// The vehicle left.
    Falling,
}

/// One inductive loop's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LoopDetector {
    config: LoopConfig,
    occupied: bool,
    last_raw: bool,
    disagree: u8,
    arrivals: u32,
    departures: u32,
    presence_run: Ticks,
    idle_run: Ticks,
    occupied_samples: u32,
    samples: u32,
    window_age: Ticks,
    window_transitions: u16,
    diagnostics: LoopDiagnostics,
}

impl LoopDetector {
    /// An unoccupied loop with no counts.
    #[must_use]
    pub const fn new(config: LoopConfig) -> LoopDetector {
        LoopDetector {
            config,
            occupied: false,
            last_raw: false,
            disagree: 0,
            arrivals: 0,
            departures: 0,
            presence_run: Ticks::ZERO,
            idle_run: Ticks::ZERO,
            occupied_samples: 0,
            samples: 0,
            window_age: Ticks::ZERO,
            window_transitions: 0,
            diagnostics: LoopDiagnostics { no_activity: false, max_presence: false, erratic: false },
        }
    }

    /// Feeds this tick's raw presence; returns the debounced edge it caused.
    pub fn sample(&mut self, present: bool) -> Edge {
        self.track_chatter(present);
        let edge = self.debounce(present);
        if self.occupied {
            self.presence_run = self.presence_run.saturating_inc();
            self.idle_run = Ticks::ZERO;
            self.occupied_samples = self.occupied_samples.saturating_add(1);
        } else {
            self.presence_run = Ticks::ZERO;
            self.idle_run = self.idle_run.saturating_inc();
        }
        self.samples = self.samples.saturating_add(1);
        self.diagnostics.max_presence = exceeds(self.presence_run, self.config.max_presence);
        self.diagnostics.no_activity = exceeds(self.idle_run, self.config.no_activity);
        edge
    }

    fn debounce(&mut self, present: bool) -> Edge {
        if present == self.occupied {
            self.disagree = 0;
            return Edge::None;
        }
        self.disagree = self.disagree.saturating_add(1);
        if self.disagree < self.config.debounce.max(1) {
            return Edge::None;
        }
        self.disagree = 0;
        self.occupied = present;
        if present {
            self.arrivals = self.arrivals.wrapping_add(1);
            Edge::Rising
        } else {
            self.departures = self.departures.wrapping_add(1);
            Edge::Falling
        }
    }

    fn track_chatter(&mut self, present: bool) {
        if present != self.last_raw {
            self.window_transitions = self.window_transitions.saturating_add(1);
            self.last_raw = present;
        }
        self.window_age = self.window_age.saturating_inc();
        let limit = self.config.chatter_limit;
        if limit > 0 && self.window_transitions > limit {
            // Raised as soon as the limit is passed, not only at the window's end.
            self.diagnostics.erratic = true;
        }
        if self.window_age >= self.config.chatter_window {
            self.diagnostics.erratic = limit > 0 && self.window_transitions > limit;
            self.window_age = Ticks::ZERO;
            self.window_transitions = 0;
        }
    }

    /// The debounced presence.
    #[must_use]
    pub const fn occupied(&self) -> bool {
        self.occupied
    }

    /// Vehicles counted in (rising edges) since start, modulo 2³²; take differences with
    /// `wrapping_sub`.
    #[must_use]
    pub const fn arrivals(&self) -> u32 {
        self.arrivals
    }

    /// Vehicles counted out (falling edges) since start, modulo 2³².
    #[must_use]
    pub const fn departures(&self) -> u32 {
        self.departures
    }

    /// How long the loop has been occupied without a break (0 when unoccupied).
    #[must_use]
    pub const fn presence_run(&self) -> Ticks {
        self.presence_run
    }

    /// How long the loop has been free without a break (0 when occupied).
    #[must_use]
    pub const fn idle_run(&self) -> Ticks {
        self.idle_run
    }

    /// The diagnostics raised now.
    #[must_use]
    pub const fn diagnostics(&self) -> LoopDiagnostics {
        self.diagnostics
    }

    /// Occupancy since the last call, as (occupied samples, samples), then restarts the count.
    pub const fn take_occupancy(&mut self) -> (u32, u32) {
        let o = (self.occupied_samples, self.samples);
        self.occupied_samples = 0;
        self.samples = 0;
        o
    }
}

const fn exceeds(run: Ticks, limit: Option<Ticks>) -> bool {
    match limit {
        Some(l) => run.0 > l.0,
        None => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(l: &mut LoopDetector, samples: &[u8]) -> u32 {
        let before = l.arrivals();
        for &s in samples {
            l.sample(s != 0);
        }
        l.arrivals().wrapping_sub(before)
    }

    #[test]
    fn counts_one_vehicle_per_rising_edge() {
        let mut l = LoopDetector::new(LoopConfig::SIMULATION);
        assert_eq!(feed(&mut l, &[0, 1, 1, 0, 0, 1, 0, 1, 1, 1, 0]), 3);
        assert_eq!(l.departures(), 3);
        assert!(!l.occupied());
    }

    #[test]
    fn gapless_vehicles_merge_into_one_count() {
        let mut l = LoopDetector::new(LoopConfig::SIMULATION);
        // Three cars bumper to bumper: presence never drops between them.
        assert_eq!(feed(&mut l, &[1, 1, 1, 0]), 1);
    }

    #[test]
    fn debouncing_ignores_short_glitches() {
        let cfg = LoopConfig { debounce: 2, ..LoopConfig::SIMULATION };
        let mut l = LoopDetector::new(cfg);
        assert_eq!(feed(&mut l, &[1, 0, 1, 0, 0]), 0, "single-sample blips are not vehicles");
        assert_eq!(feed(&mut l, &[1, 1, 1, 0, 1, 1, 0, 0]), 1, "a one-sample dropout does not split a car");
        assert!(!l.occupied());
    }

    #[test]
    fn stuck_on_is_detected_after_max_presence_and_clears() {
        let cfg = LoopConfig { max_presence: Some(Ticks(5)), ..LoopConfig::SIMULATION };
        let mut l = LoopDetector::new(cfg);
        for tick in 1..=5 {
            l.sample(true);
            assert!(!l.diagnostics().max_presence, "raised early at {tick}");
        }
        l.sample(true);
        assert!(l.diagnostics().max_presence, "raised on the 6th occupied tick");
        l.sample(false);
        assert!(!l.diagnostics().max_presence);
    }

    #[test]
    fn no_activity_is_detected_and_clears_on_a_vehicle() {
        let cfg = LoopConfig { no_activity: Some(Ticks(3)), ..LoopConfig::SIMULATION };
        let mut l = LoopDetector::new(cfg);
        feed(&mut l, &[0, 0, 0]);
        assert!(!l.diagnostics().no_activity);
        feed(&mut l, &[0]);
        assert!(l.diagnostics().no_activity);
        feed(&mut l, &[1]);
        assert!(!l.diagnostics().no_activity);
    }

    #[test]
    fn chatter_is_erratic_and_clears_after_a_quiet_window() {
        let cfg = LoopConfig { chatter_window: Ticks(10), chatter_limit: 4, ..LoopConfig::SIMULATION };
        let mut l = LoopDetector::new(cfg);
        feed(&mut l, &[1, 0, 1, 0]);
        assert!(!l.diagnostics().erratic, "4 transitions are within the limit");
        feed(&mut l, &[1]);
        assert!(l.diagnostics().erratic, "the 5th transition in the window trips it");
        feed(&mut l, &[1, 1, 1, 1, 1]); // end of the first window (10 samples)
        assert!(l.diagnostics().erratic, "the window that chattered keeps it raised");
        feed(&mut l, &[1; 10]);
        assert!(!l.diagnostics().erratic, "a quiet window clears it");
        assert!(!l.diagnostics().max_presence);
    }

    #[test]
    fn occupancy_counts_occupied_samples() {
        let mut l = LoopDetector::new(LoopConfig::SIMULATION);
        feed(&mut l, &[1, 1, 0, 0, 1, 0, 0, 0]);
        assert_eq!(l.take_occupancy(), (3, 8));
        assert_eq!(l.take_occupancy(), (0, 0));
    }
}
