//! The lamp-sequence rule set: `N` signal groups, each with its [`AspectTable`], a conflict
//! relation with per-pair clearances, and an after-flash clearance, checked tick by tick.

use crate::lamp_sequence::aspect_table::{AspectId, AspectRule, AspectTable, Role};
use crate::lamp_sequence::conflicts::Conflicts;
use crate::lamp_sequence::violation::{Shown, Violation};
use crate::time::Ticks;

/// One group's history: its aspect, how long it has shown it, and since when it is not
/// permissive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct Track {
    aspect: AspectId,
    run: u32,
    /// False for a run whose start was not seen (the first one, or the first after a gap).
    whole: bool,
    /// Ticks since the group was last permissive, up to this one (`u32::MAX`: unknown, taken
    /// as cleared long ago).
    since_permissive: u32,
}

/// What the rule set remembers of the ticks before.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct History<const N: usize> {
    groups: [Track; N],
    /// Ticks since the last tick on which some group flashed, `None` when none did.
    since_flash: Option<u32>,
}

/// The lamp-sequence rules of one intersection of `N` signal groups, fed one tick of aspects at
/// a time; fixed memory, never panics.
///
/// Rules: each group's changes follow its [`AspectTable`] (today's vehicle head: green →
/// yellow → red → green, never green → red, red → yellow or yellow → green); every whole run
/// keeps its aspect's minimum and maximum (an exact yellow, a minimum green); two conflicting
/// groups are never permissive at once, and a group turns permissive only after each
/// conflicting group's clearance ([`Conflicts`]); a flash may cut any aspect, is left only to the
/// aspects its table allows, and no group turns permissive within the after-flash clearance.
/// A run whose start was not seen (at the first tick, or after [`LampRules::forget`]) is not
/// held to its minimum or maximum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LampRules<const N: usize> {
    heads: [AspectTable; N],
    conflicts: Conflicts<N>,
    after_flash: Ticks,
    history: Option<History<N>>,
}

impl<const N: usize> LampRules<N> {
    /// The rules of `N` groups: `heads[g]` is group `g`'s aspect table; no group turns
    /// permissive within `after_flash` ticks of a flash.
    #[must_use]
    pub const fn new(heads: [AspectTable; N], conflicts: Conflicts<N>, after_flash: Ticks) -> LampRules<N> {
        LampRules { heads, conflicts, after_flash, history: None }
    }

    /// Forgets the ticks seen so far (a gap in the recording: the next tick starts anew, its
    /// runs not held to their durations).
    pub const fn forget(&mut self) {
        self.history = None;
    }

    /// Checks the next tick, `shown[g]` being group `g`'s aspect.
    ///
    /// The history moves on whatever the verdict, so the ticks after a violation are checked
    /// against what was really shown.
    ///
    /// # Errors
    /// The first [`Violation`] of this tick (conflicts first, then by group).
    pub fn observe(&mut self, shown: [AspectId; N]) -> Result<(), Violation> {
        let mut first = None;
        self.observe_each(shown, |v| {
            first.get_or_insert(v);
        });
        first.map_or(Ok(()), Err)
    }

    /// [`observe`](Self::observe), reporting every violation of this tick: each conflicting
    /// pair, and each group's first broken rule.
    pub fn observe_each(&mut self, shown: [AspectId; N], mut report: impl FnMut(Violation)) {
        let mut rules = [None::<&AspectRule>; N];
        let mut unknown = false;
        for (g, (rule, (head, id))) in rules.iter_mut().zip(self.heads.iter().zip(shown)).enumerate() {
            *rule = head.rule(id);
            if rule.is_none() {
                unknown = true;
                report(Violation::UnknownAspect { group: group_number(g), aspect: id });
            }
        }
        if unknown {
            return;
        }
        let roles = rules.map(|r| r.map_or(Role::Stop, |r| r.role));
        self.conflicts_among(&roles, &mut report);
        let flashing = roles.contains(&Role::Flash);
        let Some(before) = self.history else {
            self.history =
                Some(History { groups: first_tracks(shown, roles), since_flash: flashing.then_some(0) });
            return;
        };
        for (g, (id, role)) in shown.into_iter().zip(roles).enumerate() {
            if let Err(v) = self.change(&before, g, id, role) {
                report(v);
            }
        }
        let mut after = before;
        for ((track, id), role) in after.groups.iter_mut().zip(shown).zip(roles) {
            *track = Track {
                aspect: id,
                run: if track.aspect == id { track.run.saturating_add(1) } else { 1 },
                whole: track.whole || track.aspect != id,
                since_permissive: if role == Role::Permissive {
                    0
                } else {
                    track.since_permissive.saturating_add(1)
                },
            };
        }
        after.since_flash = if flashing { Some(0) } else { before.since_flash.map(|s| s.saturating_add(1)) };
        self.history = Some(after);
    }

    /// Every pair of conflicting groups permissive on this tick.
    fn conflicts_among(&self, roles: &[Role; N], report: &mut impl FnMut(Violation)) {
        for (i, a) in roles.iter().enumerate() {
            for (j, b) in roles.iter().enumerate().skip(i + 1) {
                if *a == Role::Permissive && *b == Role::Permissive && self.conflicts.conflict(i, j) {
                    report(Violation::Conflict { first: group_number(i), second: group_number(j) });
                }
            }
        }
    }

    /// Group `g` showing `id` (of `role`) on this tick, after `before`.
    fn change(&self, before: &History<N>, g: usize, id: AspectId, role: Role) -> Result<(), Violation> {
        let group = group_number(g);
        let (Some(track), Some(head)) = (before.groups.get(g), self.heads.get(g)) else { return Ok(()) };
        let Some(was) = head.rule(track.aspect) else { return Ok(()) };
        if track.aspect == id {
            return match was.max {
                Some(max) if track.whole && track.run == max.get() => Err(Violation::TooLong {
                    group,
                    aspect: shown(track.aspect, was),
                    lasted: track.run.saturating_add(1),
                    max: max.get(),
                }),
                _ => Ok(()),
            };
        }
        if role == Role::Flash {
            // The fail-safe (or a flash order) cuts whatever shows.
            return Ok(());
        }
        let Some(now) = head.rule(id) else { return Ok(()) };
        if !was.next.contains(id) {
            return Err(Violation::WrongOrder { group, from: shown(track.aspect, was), to: shown(id, now) });
        }
        if track.whole && track.run < was.min.get() {
            return Err(Violation::TooShort {
                group,
                aspect: shown(track.aspect, was),
                to: shown(id, now),
                lasted: track.run,
                min: was.min.get(),
            });
        }
        if role == Role::Permissive && was.role != Role::Permissive {
            self.entry(before, g)?;
        }
        Ok(())
    }

    /// Group `g` turns permissive: every conflicting group's clearance, and the after-flash one.
    fn entry(&self, before: &History<N>, g: usize) -> Result<(), Violation> {
        for (i, other) in before.groups.iter().enumerate() {
            if let Some(min) = self.conflicts.clearance(i, g)
                && i != g
                && other.since_permissive < min.get()
            {
                return Err(Violation::ShortClearance {
                    from: group_number(i),
                    to: group_number(g),
                    lasted: other.since_permissive,
                    min: min.get(),
                });
            }
        }
        match before.since_flash {
            Some(lasted) if lasted < self.after_flash.get() => Err(Violation::ShortAfterFlash {
                group: group_number(g),
                lasted,
                min: self.after_flash.get(),
            }),
            _ => Ok(()),
        }
    }
}

fn first_tracks<const N: usize>(shown: [AspectId; N], roles: [Role; N]) -> [Track; N] {
    let mut tracks = [Track { aspect: AspectId(0), run: 1, whole: false, since_permissive: u32::MAX }; N];
    for ((track, id), role) in tracks.iter_mut().zip(shown).zip(roles) {
        track.aspect = id;
        if role == Role::Permissive {
            track.since_permissive = 0;
        }
    }
    tracks
}

const fn shown(id: AspectId, rule: &AspectRule) -> Shown {
    Shown { id, name: rule.name, role: rule.role }
}

/// Group index `g` as a violation names it (saturating: a rule set has far fewer than 256).
fn group_number(g: usize) -> u8 {
    u8::try_from(g).unwrap_or(u8::MAX)
}
