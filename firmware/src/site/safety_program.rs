//! [`SafetyProgram`]: a validated site reduced to what a lamp-sequence rule set and a conflict
//! monitor need, in ticks: the conflict relation, the intergreen per pair, and each group's
//! clearance times. Plain arrays, so a monitor written apart from the controller can read them
//! without the site model.

use heapless::Vec;

use crate::site::conflict::Conflict;
use crate::site::error::{SiteError, TimeItem};
use crate::site::ids::GroupId;
use crate::site::intersection::{Intersection, group_id};
use crate::site::signal_group::{FlashMode, GroupKind, PermissiveDisplay};
use crate::site::time_base::{Millis, TickLength};
use crate::time::Ticks;

/// The conflict and timing tables of a validated site, in ticks of the site's tick length.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SafetyProgram<const G: usize = 32> {
    /// The tick length the tables are counted in.
    pub tick: TickLength,
    /// Conflict of row `i` with column `j`; symmetric, [`Conflict::None`] beyond the groups.
    pub conflict: [[Conflict; G]; G],
    /// Shortest ticks from the end of `i`'s green to the start of `j`'s; 0 where the pair does
    /// not conflict (and where a permissive pair has no intergreen). Nonzero for every
    /// forbidden pair.
    pub intergreen: [[u16; G]; G],
    /// Each group's sequence times, in group order.
    pub groups: Vec<GroupTicks, G>,
}

/// One group's sequence times in ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GroupTicks {
    /// True for a pedestrian group (walk, flashing don't-walk, don't-walk).
    pub pedestrian: bool,
    /// The shortest clearance after a go: the yellow, or the flashing don't-walk.
    pub clearance: Ticks,
    /// Red clearance after the clearance.
    pub red_clearance: Ticks,
    /// Red-yellow before green (0: none, or a pedestrian group).
    pub red_yellow: Ticks,
    /// The walk of a pedestrian group (0 for a vehicle group).
    pub walk: Ticks,
    /// True for a vehicle group whose permissive go is a flashing yellow arrow.
    pub flashing_yellow_arrow: bool,
    /// What the group shows in flash mode.
    pub flash: FlashMode,
}

impl<const G: usize> SafetyProgram<G> {
    /// The conflict of `a` with `b`; `None` outside the matrix.
    #[must_use]
    pub fn conflict(&self, a: GroupId, b: GroupId) -> Option<Conflict> {
        self.conflict.get(a.index()).and_then(|row| row.get(b.index())).copied()
    }

    /// The intergreen from `from` to `to` in ticks (0: none required); `None` outside the matrix.
    #[must_use]
    pub fn intergreen(&self, from: GroupId, to: GroupId) -> Option<Ticks> {
        self.intergreen.get(from.index()).and_then(|row| row.get(to.index())).map(|t| Ticks(u32::from(*t)))
    }
}

impl<const G: usize, const P: usize, const L: usize> Intersection<G, P, L> {
    /// Validates the site and returns its [`SafetyProgram`].
    ///
    /// # Errors
    /// The first [`SiteError`] of [`Intersection::validate`].
    pub fn safety_program(&self) -> Result<SafetyProgram<G>, SiteError> {
        self.validate()?;
        let mut program = SafetyProgram {
            tick: self.tick(),
            conflict: [[Conflict::None; G]; G],
            intergreen: [[0; G]; G],
            groups: Vec::new(),
        };
        for (i, group) in self.groups().iter().enumerate() {
            let id = group_id(i);
            let ticks =
                |time: Millis, item: TimeItem| self.tick().ticks(time).ok_or(SiteError::TimeNotOnTick(item));
            let times = match group.kind {
                GroupKind::Vehicle(v) => GroupTicks {
                    pedestrian: false,
                    clearance: ticks(v.yellow, TimeItem::Yellow(id))?,
                    red_clearance: ticks(v.red_clearance, TimeItem::RedClearance(id))?,
                    red_yellow: ticks(v.red_yellow.unwrap_or(Millis::ZERO), TimeItem::RedYellow(id))?,
                    walk: Ticks::ZERO,
                    flashing_yellow_arrow: v.permissive_display == PermissiveDisplay::FlashingYellowArrow,
                    flash: group.flash,
                },
                GroupKind::Pedestrian(p) => GroupTicks {
                    pedestrian: true,
                    clearance: ticks(p.flashing_dont_walk, TimeItem::FlashingDontWalk(id))?,
                    red_clearance: ticks(p.red_clearance, TimeItem::RedClearance(id))?,
                    red_yellow: Ticks::ZERO,
                    walk: ticks(p.walk, TimeItem::Walk(id))?,
                    flashing_yellow_arrow: false,
                    flash: group.flash,
                },
            };
            program.groups.push(times).map_err(|_| SiteError::UnknownGroup(id))?;
            let conflicts = program.conflict.get_mut(i).ok_or(SiteError::UnknownGroup(id))?;
            let intergreens = program.intergreen.get_mut(i).ok_or(SiteError::UnknownGroup(id))?;
            for (j, (conflict, intergreen)) in conflicts.iter_mut().zip(intergreens.iter_mut()).enumerate() {
                let to = group_id(j);
                *conflict = self.conflict(id, to).unwrap_or(Conflict::None);
                if let Some(time) = self.intergreen(id, to) {
                    let t = ticks(time, TimeItem::Intergreen(id, to))?;
                    // At most 65 534 ms, so at most 65 534 ticks of at least 1 ms.
                    *intergreen = u16::try_from(t.0)
                        .map_err(|_| SiteError::TimeOutOfRange(TimeItem::Intergreen(id, to)))?;
                }
            }
        }
        Ok(program)
    }
}
