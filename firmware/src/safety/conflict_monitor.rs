//! The conflict monitor: lamp readings against the conflict rules, tripping into a latched fault.
//!
//! Rules (for the two conflicting groups of an intersection):
//! - **conflict**: both groups permissive (green or yellow lit) for `conflict_trip` consecutive
//!   ticks (NEMA TS2: within 450 ms);
//! - **short yellow**: a group goes from green or yellow to red after less than `min_yellow` ticks
//!   of yellow (a green straight to red is a yellow of 0; NEMA TS2: 2.7 s);
//! - **missing red**: a group dark (no lamp lit) for `dark_trip` consecutive ticks;
//! - **multiple lamps**: a group with more than one lamp lit for `conflict_trip` ticks.
//!
//! Once tripped the monitor stays tripped, whatever it reads, until [`ConflictMonitor::manual_reset`].

use core::fmt;

use crate::group::{Group, PerGroup};
use crate::safety::lamp_reading::{LampReading, Reading};
use crate::signal::Aspect;
use crate::time::Ticks;

/// The monitor's thresholds, in control ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MonitorConfig {
    /// Consecutive ticks of conflict (or multiple lamps) that trip the monitor (≥ 1).
    pub conflict_trip: Ticks,
    /// The shortest yellow accepted before red.
    pub min_yellow: Ticks,
    /// Consecutive ticks of a dark head that trip the monitor (≥ 1).
    pub dark_trip: Ticks,
}

impl MonitorConfig {
    /// The paper profile: trip on the first tick of conflict or darkness, yellow of one tick.
    pub const PAPER: MonitorConfig =
        MonitorConfig { conflict_trip: Ticks(1), min_yellow: Ticks(1), dark_trip: Ticks(1) };
}

/// Why the monitor tripped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum MonitorFault {
    /// Both groups permissive at once.
    Conflict,
    /// `group` turned red after a yellow of `yellow` ticks, shorter than the minimum.
    ShortYellow {
        /// The group.
        group: Group,
        /// The yellow it showed.
        yellow: Ticks,
    },
    /// `group` showed no lamp (missing red).
    MissingRed {
        /// The group.
        group: Group,
    },
    /// `group` lit more than one lamp at once.
    MultipleLamps {
        /// The group.
        group: Group,
    },
}

impl MonitorFault {
    /// Wire code of the fault class: conflict 1, short yellow 2, missing red 3, multiple lamps 4.
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            MonitorFault::Conflict => 1,
            MonitorFault::ShortYellow { .. } => 2,
            MonitorFault::MissingRed { .. } => 3,
            MonitorFault::MultipleLamps { .. } => 4,
        }
    }
}

impl fmt::Display for MonitorFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MonitorFault::Conflict => f.write_str("conflicting greens"),
            MonitorFault::ShortYellow { group, yellow } => {
                write!(f, "group {group:?} yellow of {} ticks is too short", yellow.get())
            }
            MonitorFault::MissingRed { group } => write!(f, "group {group:?} is dark (missing red)"),
            MonitorFault::MultipleLamps { group } => write!(f, "group {group:?} lights several lamps"),
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct HeadTrack {
    /// Ticks of yellow in the current run (0 when not yellow).
    yellow_run: Ticks,
    /// The last clear aspect seen (green, yellow or red).
    last: Option<Aspect>,
    dark_run: Ticks,
    multiple_run: Ticks,
}

/// The conflict monitor of one two-group intersection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ConflictMonitor {
    config: MonitorConfig,
    heads: PerGroup<HeadTrack>,
    conflict_run: Ticks,
    tripped: Option<MonitorFault>,
}

impl ConflictMonitor {
    /// A monitor that has seen nothing yet.
    #[must_use]
    pub const fn new(config: MonitorConfig) -> ConflictMonitor {
        let head = HeadTrack {
            yellow_run: Ticks::ZERO,
            last: None,
            dark_run: Ticks::ZERO,
            multiple_run: Ticks::ZERO,
        };
        ConflictMonitor { config, heads: PerGroup::new(head, head), conflict_run: Ticks::ZERO, tripped: None }
    }

    /// The thresholds.
    #[must_use]
    pub const fn config(&self) -> &MonitorConfig {
        &self.config
    }

    /// Checks this tick's readings; returns the latched fault, if the monitor has tripped.
    pub fn observe(&mut self, readings: PerGroup<LampReading>) -> Option<MonitorFault> {
        if self.tripped.is_some() {
            return self.tripped;
        }
        let conflict = readings.a.is_permissive() && readings.b.is_permissive();
        self.conflict_run = if conflict { self.conflict_run.saturating_inc() } else { Ticks::ZERO };
        if self.conflict_run >= at_least_one(self.config.conflict_trip) {
            return self.trip(MonitorFault::Conflict);
        }
        for group in Group::ALL {
            if let Some(fault) = self.observe_head(group, *readings.get(group)) {
                return self.trip(fault);
            }
        }
        None
    }

    fn observe_head(&mut self, group: Group, reading: LampReading) -> Option<MonitorFault> {
        let config = self.config;
        let head = self.heads.get_mut(group);
        let classified = reading.classify();
        head.dark_run =
            if classified == Reading::Dark { head.dark_run.saturating_inc() } else { Ticks::ZERO };
        head.multiple_run =
            if classified == Reading::Multiple { head.multiple_run.saturating_inc() } else { Ticks::ZERO };
        if head.dark_run >= at_least_one(config.dark_trip) {
            return Some(MonitorFault::MissingRed { group });
        }
        if head.multiple_run >= at_least_one(config.conflict_trip) {
            return Some(MonitorFault::MultipleLamps { group });
        }
        let Reading::Shows(aspect) = classified else { return None };
        let fault = match (head.last, aspect) {
            (Some(Aspect::Green | Aspect::Yellow), Aspect::Red) if head.yellow_run < config.min_yellow => {
                Some(MonitorFault::ShortYellow { group, yellow: head.yellow_run })
            }
            _ => None,
        };
        head.yellow_run =
            if aspect == Aspect::Yellow { head.yellow_run.saturating_inc() } else { Ticks::ZERO };
        head.last = Some(aspect);
        fault
    }

    fn trip(&mut self, fault: MonitorFault) -> Option<MonitorFault> {
        self.tripped = Some(fault);
        self.tripped
    }

    /// The latched fault, if tripped.
    #[must_use]
    pub const fn tripped(&self) -> Option<MonitorFault> {
        self.tripped
    }

    /// Forgets the lamp history (runs of yellow, conflict, darkness) but keeps a latched fault:
    /// for a supervisor that put every head on flashing red, after which a green's or yellow's
    /// end is not a short yellow.
    pub const fn forget_lamp_history(&mut self) {
        let tripped = self.tripped;
        *self = ConflictMonitor::new(self.config);
        self.tripped = tripped;
    }

    /// Latches `fault` (restored from non-volatile memory after a power cycle) unless a fault
    /// is latched already.
    pub const fn latch(&mut self, fault: MonitorFault) {
        if self.tripped.is_none() {
            self.tripped = Some(fault);
        }
    }

    /// Clears a latched fault (the technician's reset button) and forgets the lamp history.
    pub const fn manual_reset(&mut self) {
        *self = ConflictMonitor::new(self.config);
    }
}

const fn at_least_one(t: Ticks) -> Ticks {
    if t.0 == 0 { Ticks(1) } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::Aspect::{Green as G, Red as R, Yellow as Y};

    fn rd(a: Aspect, b: Aspect) -> PerGroup<LampReading> {
        PerGroup::new(LampReading::of(a), LampReading::of(b))
    }

    /// Feeds readings; returns the tick index at which the monitor tripped, with the fault.
    fn trip_tick(m: &mut ConflictMonitor, seq: &[PerGroup<LampReading>]) -> Option<(usize, MonitorFault)> {
        seq.iter().enumerate().find_map(|(t, r)| m.observe(*r).map(|f| (t, f)))
    }

    #[test]
    fn a_safe_sequence_never_trips() {
        let mut m = ConflictMonitor::new(MonitorConfig { min_yellow: Ticks(2), ..MonitorConfig::PAPER });
        let seq = [rd(G, R), rd(G, R), rd(Y, R), rd(Y, R), rd(R, R), rd(R, G), rd(R, Y), rd(R, Y), rd(G, R)];
        assert_eq!(trip_tick(&mut m, &seq), None);
    }

    #[test]
    fn conflicting_greens_trip_after_the_configured_ticks_and_latch() {
        let mut m = ConflictMonitor::new(MonitorConfig { conflict_trip: Ticks(4), ..MonitorConfig::PAPER });
        let seq = [rd(G, R), rd(G, G), rd(G, Y), rd(G, G), rd(Y, G), rd(R, G)];
        assert_eq!(trip_tick(&mut m, &seq), Some((4, MonitorFault::Conflict)));
        assert_eq!(m.observe(rd(R, R)), Some(MonitorFault::Conflict), "latched");
        m.manual_reset();
        assert_eq!(m.observe(rd(R, R)), None);
    }

    #[test]
    fn a_short_conflict_below_the_trip_time_is_tolerated() {
        let mut m = ConflictMonitor::new(MonitorConfig { conflict_trip: Ticks(3), ..MonitorConfig::PAPER });
        let seq = [rd(G, R), rd(G, Y), rd(G, Y), rd(Y, R), rd(R, R)];
        assert_eq!(trip_tick(&mut m, &seq), None);
    }

    #[test]
    fn short_yellow_and_green_to_red_trip() {
        let cfg = MonitorConfig { min_yellow: Ticks(3), ..MonitorConfig::PAPER };
        let mut m = ConflictMonitor::new(cfg);
        let seq = [rd(G, R), rd(Y, R), rd(Y, R), rd(R, R)];
        assert_eq!(
            trip_tick(&mut m, &seq),
            Some((3, MonitorFault::ShortYellow { group: Group::A, yellow: Ticks(2) }))
        );
        let mut m = ConflictMonitor::new(cfg);
        let seq = [rd(R, G), rd(R, R)];
        assert_eq!(
            trip_tick(&mut m, &seq),
            Some((1, MonitorFault::ShortYellow { group: Group::B, yellow: Ticks(0) }))
        );
    }

    #[test]
    fn a_dark_head_is_a_missing_red() {
        let mut m = ConflictMonitor::new(MonitorConfig { dark_trip: Ticks(2), ..MonitorConfig::PAPER });
        let dark = LampReading::default();
        let seq =
            [rd(G, R), PerGroup::new(LampReading::of(G), dark), PerGroup::new(LampReading::of(G), dark)];
        assert_eq!(trip_tick(&mut m, &seq), Some((2, MonitorFault::MissingRed { group: Group::B })));
    }

    #[test]
    fn several_lamps_at_once_trip() {
        let mut m = ConflictMonitor::new(MonitorConfig::PAPER);
        let both = LampReading { red: true, green: true, yellow: false };
        let seq = [rd(R, R), PerGroup::new(LampReading::of(R), both)];
        // Green lit on B while A is red: permissive but no conflict; the double lamp trips.
        assert_eq!(trip_tick(&mut m, &seq), Some((1, MonitorFault::MultipleLamps { group: Group::B })));
    }
}
