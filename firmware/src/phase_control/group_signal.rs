//! One signal group's place in its aspect sequence: what it shows, for how long, and how long
//! ago its last go ended (what the intergreens are counted from).
//!
//! Vehicle: red → (red-yellow) → green → yellow → red; pedestrian: don't-walk → walk →
//! flashing don't-walk → don't-walk. A group only moves along its sequence; when it may start
//! a go is decided by [`crate::phase_control::PhaseTiming`].

use crate::phase_control::program::GroupTimes;
use crate::site::Indication;
use crate::time::Ticks;

/// A group's indication and its counters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GroupSignal {
    shown: Indication,
    /// Ticks the indication has been shown before this one (0 on its first tick).
    run: u32,
    /// Ticks since the last go ended (0 on the first tick of its clearance); `u32::MAX` when the
    /// group has not had a go since the lamps were dark or red.
    since_go: u32,
}

/// Where a group stands in its sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Stage {
    /// Red or don't-walk: not served.
    Stop,
    /// Red-yellow: green follows.
    Preparing,
    /// Green or walk.
    Go,
    /// Yellow or flashing don't-walk.
    Clearing,
}

impl GroupSignal {
    /// A group resting at its stop indication, its last go long ago.
    #[must_use]
    pub const fn stopped(times: &GroupTimes) -> GroupSignal {
        GroupSignal { shown: stop(times), run: 0, since_go: u32::MAX }
    }

    /// A group showing its go for `elapsed` ticks already (a controller joining a green).
    #[must_use]
    pub const fn going(times: &GroupTimes, elapsed: Ticks) -> GroupSignal {
        GroupSignal { shown: go(times), run: elapsed.0, since_go: u32::MAX }
    }

    /// The indication shown.
    #[must_use]
    pub const fn shown(&self) -> Indication {
        self.shown
    }

    /// Ticks the indication has been shown before this tick.
    #[must_use]
    pub const fn run(&self) -> Ticks {
        Ticks(self.run)
    }

    /// Ticks since the group's last go ended (`u32::MAX`: not since the lamps were red).
    #[must_use]
    pub const fn since_go(&self) -> Ticks {
        Ticks(self.since_go)
    }

    /// Where the group stands.
    #[must_use]
    pub const fn stage(&self) -> Stage {
        match self.shown {
            Indication::Green | Indication::Walk | Indication::FlashingYellow => Stage::Go,
            Indication::Yellow | Indication::FlashingDontWalk => Stage::Clearing,
            Indication::RedYellow => Stage::Preparing,
            _ => Stage::Stop,
        }
    }

    /// One tick on: a clearance ends into the stop indication after its time, a red-yellow into
    /// green after its time; everything else stays.
    #[inline]
    pub const fn advance(&mut self, times: &GroupTimes) {
        let run = self.run.saturating_add(1);
        let stage = self.stage();
        if !matches!(stage, Stage::Go) {
            self.since_go = self.since_go.saturating_add(1);
        }
        match stage {
            Stage::Clearing if run >= times.clearance.0 => self.show(stop(times)),
            Stage::Preparing if run >= times.red_yellow.0 => self.show(Indication::Green),
            _ => self.run = run,
        }
    }

    /// Ends a go: the clearance begins on this tick. Does nothing unless the group shows its go.
    pub const fn end_go(&mut self, times: &GroupTimes) {
        if matches!(self.stage(), Stage::Go) {
            self.show(clearance(times));
            self.since_go = 0;
        }
    }

    /// Starts a go from the stop indication on this tick: red-yellow first when the group has
    /// one, else green or walk. Does nothing unless the group is stopped.
    pub const fn start_go(&mut self, times: &GroupTimes) {
        if matches!(self.stage(), Stage::Stop) {
            if times.red_yellow.0 > 0 { self.show(Indication::RedYellow) } else { self.show(go(times)) }
        }
    }

    const fn show(&mut self, shown: Indication) {
        self.shown = shown;
        self.run = 0;
    }
}

const fn stop(times: &GroupTimes) -> Indication {
    if times.pedestrian { Indication::DontWalk } else { Indication::Red }
}

const fn go(times: &GroupTimes) -> Indication {
    if times.pedestrian { Indication::Walk } else { Indication::Green }
}

const fn clearance(times: &GroupTimes) -> Indication {
    if times.pedestrian { Indication::FlashingDontWalk } else { Indication::Yellow }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAR: GroupTimes = GroupTimes {
        pedestrian: false,
        clearance: Ticks(3),
        red_yellow: Ticks(0),
        walk: Ticks(0),
        flashing_yellow_arrow: false,
    };

    #[test]
    fn a_yellow_lasts_exactly_its_clearance_then_red() {
        let mut g = GroupSignal::going(&CAR, Ticks(5));
        g.end_go(&CAR);
        let mut shown = [Indication::Dark; 5];
        for s in &mut shown {
            *s = g.shown();
            g.advance(&CAR);
        }
        assert_eq!(
            shown,
            [Indication::Yellow, Indication::Yellow, Indication::Yellow, Indication::Red, Indication::Red]
        );
        assert_eq!(g.since_go(), Ticks(5));
    }

    #[test]
    fn red_yellow_precedes_green_for_its_time() {
        let euro = GroupTimes { red_yellow: Ticks(2), ..CAR };
        let mut g = GroupSignal::stopped(&euro);
        g.start_go(&euro);
        assert_eq!(g.shown(), Indication::RedYellow);
        g.advance(&euro);
        assert_eq!(g.shown(), Indication::RedYellow);
        g.advance(&euro);
        assert_eq!(g.shown(), Indication::Green);
    }

    #[test]
    fn a_go_is_never_restarted_and_a_stop_never_cleared() {
        let mut g = GroupSignal::stopped(&CAR);
        g.end_go(&CAR);
        assert_eq!(g.shown(), Indication::Red);
        g.start_go(&CAR);
        g.advance(&CAR);
        g.start_go(&CAR);
        assert_eq!((g.shown(), g.run()), (Indication::Green, Ticks(1)));
    }
}
