//! The lamp-sequence rules every tick of a run must keep, checked from the lamps alone.
//!
//! A [`LampRules`] watches the lamps a controller shows, one [`Lamps`] per tick, and reports the
//! first broken rule: two groups permissive at once, a green that turns red without yellow, a
//! yellow that is not exactly the configured length, a red that turns yellow or a yellow that turns
//! back to green, an all-red shorter than configured, a green shorter than the minimum. The
//! on-target selftest runs it on every tick of every scenario; it is a test oracle, not the
//! safety monitor (that one lives in `sotl-firmware` and acts on the lamps).

use core::fmt;

use sotl_firmware::{Aspect, Group, Lamps, Ticks};

/// A rule the lamps broke, with the tick it was seen on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Violation {
    /// Both groups green or yellow on `tick`.
    Conflict {
        /// The tick.
        tick: u32,
    },
    /// `group` went from green straight to red on `tick`.
    GreenToRed {
        /// The tick of the red.
        tick: u32,
        /// The group.
        group: Group,
    },
    /// `group` went from red to yellow, or from yellow back to green, on `tick`.
    WrongOrder {
        /// The tick.
        tick: u32,
        /// The group.
        group: Group,
    },
    /// `group`'s yellow that ended on `tick` lasted `lasted` ticks instead of the configured one.
    YellowLength {
        /// The first tick after the yellow.
        tick: u32,
        /// The group.
        group: Group,
        /// How long the yellow lasted.
        lasted: u32,
    },
    /// The all-red before `tick`'s green lasted `lasted` ticks, less than configured.
    ShortAllRed {
        /// The tick of the green.
        tick: u32,
        /// How long every group was red.
        lasted: u32,
    },
    /// `group`'s green that ended on `tick` lasted `lasted` ticks, less than the minimum.
    ShortGreen {
        /// The tick of the yellow.
        tick: u32,
        /// The group.
        group: Group,
        /// How long the green lasted.
        lasted: u32,
    },
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Violation::Conflict { tick } => write!(f, "tick {tick}: both groups permissive"),
            Violation::GreenToRed { tick, group } => {
                write!(f, "tick {tick}: group {group:?} green to red without yellow")
            }
            Violation::WrongOrder { tick, group } => {
                write!(f, "tick {tick}: group {group:?} out of green-yellow-red order")
            }
            Violation::YellowLength { tick, group, lasted } => {
                write!(f, "tick {tick}: group {group:?} yellow lasted {lasted} ticks")
            }
            Violation::ShortAllRed { tick, lasted } => {
                write!(f, "tick {tick}: all-red lasted only {lasted} ticks")
            }
            Violation::ShortGreen { tick, group, lasted } => {
                write!(f, "tick {tick}: group {group:?} green lasted only {lasted} ticks")
            }
        }
    }
}

impl core::error::Error for Violation {}

/// The timing the lamps must keep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LampTiming {
    /// Exact yellow length.
    pub yellow: Ticks,
    /// Minimum all-red between one group's yellow and the other's green.
    pub all_red: Ticks,
    /// Minimum green, checked on every green but the first (which may join a plan mid-cycle).
    pub min_green: Ticks,
}

/// Per-group run of one aspect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Run {
    aspect: Aspect,
    len: u32,
    /// True for the run the monitor started in (its true length is unknown).
    first: bool,
}

/// Watches one intersection's lamps, tick by tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LampRules {
    timing: LampTiming,
    runs: Option<[Run; 2]>,
    all_red_run: u32,
    tick: u32,
}

impl LampRules {
    /// A monitor for `timing`, before its first tick.
    #[must_use]
    pub const fn new(timing: LampTiming) -> LampRules {
        LampRules { timing, runs: None, all_red_run: 0, tick: 0 }
    }

    /// Checks the lamps of the next tick.
    ///
    /// # Errors
    /// The first [`Violation`] these lamps show, given the ticks before.
    pub fn observe(&mut self, lamps: Lamps) -> Result<(), Violation> {
        let tick = self.tick;
        self.tick = self.tick.wrapping_add(1);
        if lamps.a.is_permissive() && lamps.b.is_permissive() {
            return Err(Violation::Conflict { tick });
        }
        let now = [lamps.a, lamps.b];
        let Some(mut runs) = self.runs else {
            self.runs = Some(now.map(|aspect| Run { aspect, len: 1, first: true }));
            self.all_red_run = u32::from(lamps.a == Aspect::Red && lamps.b == Aspect::Red);
            return Ok(());
        };
        for (run, (aspect, group)) in runs.iter_mut().zip(now.into_iter().zip(Group::ALL)) {
            if run.aspect == aspect {
                run.len = run.len.saturating_add(1);
                continue;
            }
            self.check_change(tick, group, *run, aspect)?;
            *run = Run { aspect, len: 1, first: false };
        }
        self.runs = Some(runs);
        self.all_red_run = if lamps.a == Aspect::Red && lamps.b == Aspect::Red {
            self.all_red_run.saturating_add(1)
        } else {
            0
        };
        Ok(())
    }

    fn check_change(&self, tick: u32, group: Group, was: Run, now: Aspect) -> Result<(), Violation> {
        match (was.aspect, now) {
            // A fault transition to or from flashing red is the safety monitor's business.
            (Aspect::FlashingRed, _) | (_, Aspect::FlashingRed) => Ok(()),
            (Aspect::Green, Aspect::Red) => Err(Violation::GreenToRed { tick, group }),
            (Aspect::Red, Aspect::Yellow) | (Aspect::Yellow, Aspect::Green) => {
                Err(Violation::WrongOrder { tick, group })
            }
            (Aspect::Green, Aspect::Yellow) => {
                if !was.first && was.len < self.timing.min_green.get() {
                    Err(Violation::ShortGreen { tick, group, lasted: was.len })
                } else {
                    Ok(())
                }
            }
            (Aspect::Yellow, Aspect::Red) => {
                if !was.first && was.len != self.timing.yellow.get() {
                    Err(Violation::YellowLength { tick, group, lasted: was.len })
                } else {
                    Ok(())
                }
            }
            (Aspect::Red, Aspect::Green) => {
                // `all_red_run` counts the ticks before this one on which every group was red.
                if self.all_red_run < self.timing.all_red.get() {
                    Err(Violation::ShortAllRed { tick, lasted: self.all_red_run })
                } else {
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Aspect::{Green as G, Red as R, Yellow as Y};
    use sotl_firmware::PerGroup;

    const PAPER: LampTiming = LampTiming { yellow: Ticks(1), all_red: Ticks(0), min_green: Ticks(2) };

    fn feed(timing: LampTiming, seq: &[(Aspect, Aspect)]) -> Result<(), Violation> {
        let mut m = LampRules::new(timing);
        seq.iter().try_for_each(|&(a, b)| m.observe(PerGroup::new(a, b)))
    }

    #[test]
    fn a_paper_cycle_passes() {
        let seq = [(G, R), (G, R), (Y, R), (R, G), (R, G), (R, Y), (G, R)];
        assert_eq!(feed(PAPER, &seq), Ok(()));
    }

    #[test]
    fn each_broken_rule_is_named_with_its_tick() {
        assert_eq!(feed(PAPER, &[(G, R), (G, Y)]), Err(Violation::Conflict { tick: 1 }));
        assert_eq!(feed(PAPER, &[(G, R), (R, R)]), Err(Violation::GreenToRed { tick: 1, group: Group::A }));
        assert_eq!(feed(PAPER, &[(R, R), (R, Y)]), Err(Violation::WrongOrder { tick: 1, group: Group::B }));
        let long_yellow = [(G, R), (Y, R), (Y, R), (R, G)];
        assert_eq!(
            feed(PAPER, &long_yellow),
            Err(Violation::YellowLength { tick: 3, group: Group::A, lasted: 2 })
        );
        let short_green = [(G, R), (Y, R), (R, G), (R, Y)];
        assert_eq!(
            feed(PAPER, &short_green),
            Err(Violation::ShortGreen { tick: 3, group: Group::B, lasted: 1 })
        );
        let all_red = LampTiming { all_red: Ticks(2), ..PAPER };
        let short_all_red = [(G, R), (Y, R), (R, R), (R, G)];
        assert_eq!(feed(all_red, &short_all_red), Err(Violation::ShortAllRed { tick: 3, lasted: 1 }));
        let ok_all_red = [(G, R), (Y, R), (R, R), (R, R), (R, G)];
        assert_eq!(feed(all_red, &ok_all_red), Ok(()));
    }

    #[test]
    fn the_first_run_may_be_short_and_flashing_red_is_not_judged() {
        assert_eq!(feed(PAPER, &[(Y, R), (R, G), (R, G), (R, Y)]), Ok(()));
        let flash = Aspect::FlashingRed;
        assert_eq!(feed(PAPER, &[(G, R), (flash, flash), (G, R)]), Ok(()));
    }
}
