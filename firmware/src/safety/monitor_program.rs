//! What a site monitor is programmed with, as a cabinet's monitor card: which pairs of signal
//! groups may never let traffic in together, each group's shortest yellow, each conflicting
//! pair's shortest clearance, and which groups show red-yellow before green.
//!
//! The program is its own data, not a view of the controller's: a board may load it from a
//! separate source, and [`crate::safety::check_program`] compares it with the site before the
//! monitor starts. [`MonitorProgram::from_site`] programs it from a site's [`SafetyProgram`].

use crate::safety::program_check::ProgramMismatch;
use crate::site::{Conflict, GroupId, GroupSet, SafetyProgram, TickLength};
use crate::time::Ticks;

/// A monitor program for up to `G` signal groups (at most 64); fixed memory.
///
/// Pedestrian groups are read like vehicle ones: walk is the channel's green, flashing
/// don't-walk its yellow (the clearance), don't-walk its red.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MonitorProgram<const G: usize = 32> {
    tick: TickLength,
    groups: u8,
    /// Row `i`: the groups `i` may never be green or yellow with.
    forbidden: [GroupSet; G],
    /// Each group's shortest yellow (or flashing don't-walk), in ticks.
    min_yellow: [u16; G],
    /// Row `from`, column `to`: the fewest ticks from the end of `from`'s green to the start of
    /// `to`'s (0: not checked).
    min_clearance: [[u16; G]; G],
    /// The groups whose red and yellow may be lit together (red-yellow before green).
    red_yellow: GroupSet,
}

impl<const G: usize> MonitorProgram<G> {
    /// A program of `groups` groups on `tick` with no conflict, no minimum yellow and no
    /// clearance; `None` when `groups` is above `G`.
    #[must_use]
    pub const fn new(tick: TickLength, groups: u8) -> Option<MonitorProgram<G>> {
        const { assert!(G <= GroupSet::CAPACITY, "a monitor program holds at most 64 signal groups") }
        if groups as usize > G {
            return None;
        }
        Some(MonitorProgram {
            tick,
            groups,
            forbidden: [GroupSet::EMPTY; G],
            min_yellow: [0; G],
            min_clearance: [[0; G]; G],
            red_yellow: GroupSet::EMPTY,
        })
    }

    /// No group on the paper's tick: storage for a monitor built in place.
    pub const EMPTY: MonitorProgram<G> = MonitorProgram {
        tick: TickLength::PAPER,
        groups: 0,
        forbidden: [GroupSet::EMPTY; G],
        min_yellow: [0; G],
        min_clearance: [[0; G]; G],
        red_yellow: GroupSet::EMPTY,
    };

    /// The program that matches `site`: its forbidden pairs (permissive pairs allowed), each
    /// group's yellow or flashing don't-walk as the minimum yellow, its intergreens as the
    /// minimum clearances, and its red-yellow groups.
    ///
    /// # Errors
    /// [`ProgramMismatch::TooManyGroups`] when the site has more than 255 groups,
    /// [`ProgramMismatch::TimeOutOfRange`] for a yellow or intergreen above 65 535 ticks.
    pub fn from_site(site: &SafetyProgram<G>) -> Result<MonitorProgram<G>, ProgramMismatch> {
        let count = u8::try_from(site.groups.len()).map_err(|_| ProgramMismatch::TooManyGroups)?;
        let mut program = MonitorProgram::new(site.tick, count).ok_or(ProgramMismatch::TooManyGroups)?;
        for (i, times) in site.groups.iter().enumerate() {
            let from = group(i);
            if !program.set_min_yellow(from, times.clearance) {
                return Err(ProgramMismatch::TimeOutOfRange { group: from });
            }
            if times.red_yellow.get() > 0 {
                program.allow_red_yellow(from);
            }
            for j in 0..site.groups.len() {
                let to = group(j);
                if site.conflict(from, to) == Some(Conflict::Forbidden) {
                    program.forbid(from, to);
                }
                if !program.set_min_clearance(from, to, site.intergreen(from, to).unwrap_or(Ticks::ZERO)) {
                    return Err(ProgramMismatch::TimeOutOfRange { group: from });
                }
            }
        }
        Ok(program)
    }

    /// The tick length the program counts in.
    #[must_use]
    pub const fn tick(&self) -> TickLength {
        self.tick
    }

    /// The number of groups monitored.
    #[must_use]
    pub const fn groups(&self) -> u8 {
        self.groups
    }

    /// Forbids `a` and `b` together, both ways; `false` (changing nothing) for a group outside
    /// the program or `a == b`.
    pub fn forbid(&mut self, a: GroupId, b: GroupId) -> bool {
        self.set_pair(a, b, true)
    }

    /// Allows `a` and `b` together, both ways (a permissive jumper); `false` (changing nothing)
    /// for a group outside the program or `a == b`.
    pub fn permit(&mut self, a: GroupId, b: GroupId) -> bool {
        self.set_pair(a, b, false)
    }

    fn set_pair(&mut self, a: GroupId, b: GroupId, forbidden: bool) -> bool {
        if a == b || !self.holds(a) || !self.holds(b) {
            return false;
        }
        for (row, other) in [(a, b), (b, a)] {
            if let Some(set) = self.forbidden.get_mut(row.index()) {
                *set = if forbidden {
                    set.with(other).unwrap_or(*set)
                } else {
                    GroupSet::from_bits(set.bits() & !(1u64 << other.0))
                };
            }
        }
        true
    }

    /// True when `a` and `b` may never be green or yellow together.
    #[must_use]
    pub fn forbids(&self, a: GroupId, b: GroupId) -> bool {
        self.forbidden.get(a.index()).is_some_and(|set| set.contains(b))
    }

    /// The groups `group` may never be green or yellow together with (empty outside the
    /// program).
    #[must_use]
    pub fn forbidden_with(&self, group: GroupId) -> GroupSet {
        self.forbidden.get(group.index()).copied().unwrap_or(GroupSet::EMPTY)
    }

    /// Sets `group`'s shortest yellow; `false` (changing nothing) outside the program or above
    /// 65 535 ticks.
    pub fn set_min_yellow(&mut self, group: GroupId, min: Ticks) -> bool {
        let Ok(value) = u16::try_from(min.get()) else { return false };
        match self.min_yellow.get_mut(group.index()) {
            Some(cell) if self.groups as usize > group.index() => {
                *cell = value;
                true
            }
            _ => false,
        }
    }

    /// `group`'s shortest yellow (0 outside the program).
    #[must_use]
    pub fn min_yellow(&self, group: GroupId) -> Ticks {
        self.min_yellow.get(group.index()).map_or(Ticks::ZERO, |t| Ticks(u32::from(*t)))
    }

    /// Sets the shortest clearance from the end of `from`'s green to the start of `to`'s;
    /// `false` (changing nothing) outside the program or above 65 535 ticks.
    pub fn set_min_clearance(&mut self, from: GroupId, to: GroupId, min: Ticks) -> bool {
        let Ok(value) = u16::try_from(min.get()) else { return false };
        if !self.holds(from) || !self.holds(to) {
            return false;
        }
        match self.min_clearance.get_mut(from.index()).and_then(|row| row.get_mut(to.index())) {
            Some(cell) => {
                *cell = value;
                true
            }
            None => false,
        }
    }

    /// The shortest clearance from `from`'s green to `to`'s (0: not checked).
    #[must_use]
    pub fn min_clearance(&self, from: GroupId, to: GroupId) -> Ticks {
        self.min_clearance
            .get(from.index())
            .and_then(|row| row.get(to.index()))
            .map_or(Ticks::ZERO, |t| Ticks(u32::from(*t)))
    }

    /// Lets `group` light red and yellow together (red-yellow before green); `false` outside
    /// the program.
    pub fn allow_red_yellow(&mut self, group: GroupId) -> bool {
        if !self.holds(group) {
            return false;
        }
        self.red_yellow = self.red_yellow.with(group).unwrap_or(self.red_yellow);
        true
    }

    /// The groups that may light red and yellow together.
    #[must_use]
    pub const fn red_yellow(&self) -> GroupSet {
        self.red_yellow
    }

    /// True when `group` may light red and yellow together.
    #[must_use]
    pub const fn allows_red_yellow(&self, group: GroupId) -> bool {
        self.red_yellow.contains(group)
    }

    const fn holds(&self, group: GroupId) -> bool {
        group.index() < self.groups as usize
    }
}

#[cfg(feature = "defmt")]
impl<const G: usize> defmt::Format for MonitorProgram<G> {
    fn format(&self, f: defmt::Formatter<'_>) {
        defmt::write!(f, "MonitorProgram<{=usize}> of {=u8} groups", G, self.groups);
    }
}

/// Group index `i` (saturating: a program has at most 64 groups).
pub(crate) fn group(i: usize) -> GroupId {
    GroupId(u8::try_from(i).unwrap_or(u8::MAX))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pair_is_forbidden_and_permitted_both_ways_and_only_inside_the_program() {
        let mut p = MonitorProgram::<4>::new(TickLength::FIELD, 3).unwrap();
        assert!(p.forbid(GroupId(0), GroupId(2)));
        assert!(p.forbids(GroupId(2), GroupId(0)) && p.forbids(GroupId(0), GroupId(2)));
        assert!(!p.forbids(GroupId(0), GroupId(1)));
        assert!(p.permit(GroupId(2), GroupId(0)));
        assert!(!p.forbids(GroupId(0), GroupId(2)));
        assert!(!p.forbid(GroupId(0), GroupId(3)), "group 3 is beyond the three monitored");
        assert!(!p.forbid(GroupId(1), GroupId(1)));
        assert!(!p.set_min_yellow(GroupId(3), Ticks(30)));
        assert!(!p.set_min_clearance(GroupId(0), GroupId(1), Ticks(70_000)));
        assert_eq!(MonitorProgram::<4>::new(TickLength::FIELD, 5), None);
    }
}
