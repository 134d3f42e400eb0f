//! [`PhaseProgram`]: a validated site reduced to what the phase signal timing runs, in ticks:
//! each group's sequence times, the intergreen matrix, the forbidden pairs and the phases.

use heapless::Vec;

use crate::site::{
    Capacity, Conflict, GroupId, GroupKind, GroupSet, Intersection, Millis, PermissiveDisplay, PhaseId,
    PhaseOrder, SiteError, TimeItem,
};
use crate::time::Ticks;

/// One group's sequence times in ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GroupTimes {
    /// True for a pedestrian group (walk, flashing don't-walk, don't-walk).
    pub pedestrian: bool,
    /// The clearance after every go: the yellow, or the flashing don't-walk (at least 1).
    pub clearance: Ticks,
    /// Red-yellow before every green (0: none; always 0 for a pedestrian group).
    pub red_yellow: Ticks,
    /// The shortest walk of a pedestrian group (0 for a vehicle group).
    pub walk: Ticks,
    /// A vehicle group whose go shows a flashing yellow arrow while a permissive partner's
    /// go or clearance is lit (a steady green arrow otherwise).
    pub flashing_yellow_arrow: bool,
}

/// One phase in ticks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PhaseTimes {
    /// The groups green in this phase.
    pub groups: GroupSet,
    /// Minimum green (at least 1 tick).
    pub min_green: Ticks,
    /// Maximum green once another phase has demand; `None`: the controller's
    /// [`crate::Params::max_green`], if any.
    pub max_green: Option<Ticks>,
}

/// The tables the phase signal timing keeps, for up to `G` groups and `P` phases.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PhaseProgram<const G: usize = 32, const P: usize = 16> {
    groups: Vec<GroupTimes, G>,
    /// Ticks from the end of row `i`'s go to the start of column `j`'s (0: none required).
    intergreen: [[u16; G]; G],
    /// The groups each group may never show a go or clearance together with.
    forbidden: [GroupSet; G],
    /// The groups each group may show its go with only by yielding to them (permissive pairs).
    permissive: [GroupSet; G],
    /// Per column `j`: the groups `i` that may hold `j`'s start, those with an intergreen to
    /// `j` or forbidden with it (the intergreen matrix's nonzero column, as a mask).
    holding: [GroupSet; G],
    /// Per row `i`: the longest intergreen from `i` to any group.
    longest_intergreen: [u16; G],
    /// The pedestrian groups.
    pedestrians: GroupSet,
    /// The vehicle groups with a flashing yellow arrow.
    flashing_arrows: GroupSet,
    phases: Vec<PhaseTimes, P>,
    order: PhaseOrder,
}

impl<const G: usize, const P: usize> PhaseProgram<G, P> {
    /// Validates `site` and converts its times to ticks of its tick length.
    ///
    /// # Errors
    /// The first [`SiteError`] of [`Intersection::validate`], or a phase time off the tick.
    pub fn from_site<const L: usize>(site: &Intersection<G, P, L>) -> Result<PhaseProgram<G, P>, SiteError> {
        let mut program = PhaseProgram::EMPTY;
        program.fill_from_site(site)?;
        Ok(program)
    }

    /// No group and no phase: storage for [`fill_from_site`](Self::fill_from_site).
    pub const EMPTY: PhaseProgram<G, P> = PhaseProgram {
        groups: Vec::new(),
        intergreen: [[0; G]; G],
        forbidden: [GroupSet::EMPTY; G],
        permissive: [GroupSet::EMPTY; G],
        holding: [GroupSet::EMPTY; G],
        longest_intergreen: [0; G],
        pedestrians: GroupSet::EMPTY,
        flashing_arrows: GroupSet::EMPTY,
        phases: Vec::new(),
        order: PhaseOrder::CyclicSkipping,
    };

    /// [`from_site`](Self::from_site) written in place (a board builds its controller in a
    /// static: no program crosses the stack).
    ///
    /// # Errors
    /// As [`from_site`](Self::from_site); the site is validated before anything is written,
    /// and on a later error (a time off the tick) the program is left [`EMPTY`](Self::EMPTY).
    pub fn fill_from_site<const L: usize>(&mut self, site: &Intersection<G, P, L>) -> Result<(), SiteError> {
        site.validate()?;
        let filled = self.fill_validated(site);
        if filled.is_err() {
            self.clear();
        }
        filled
    }

    /// Back to [`EMPTY`](Self::EMPTY), in place.
    fn clear(&mut self) {
        self.groups.clear();
        self.intergreen = [[0; G]; G];
        self.forbidden = [GroupSet::EMPTY; G];
        self.permissive = [GroupSet::EMPTY; G];
        self.holding = [GroupSet::EMPTY; G];
        self.longest_intergreen = [0; G];
        self.pedestrians = GroupSet::EMPTY;
        self.flashing_arrows = GroupSet::EMPTY;
        self.phases.clear();
        self.order = PhaseOrder::CyclicSkipping;
    }

    fn fill_validated<const L: usize>(&mut self, site: &Intersection<G, P, L>) -> Result<(), SiteError> {
        self.clear();
        let tick = site.tick();
        let ticks = |time: Millis, item: TimeItem| tick.ticks(time).ok_or(SiteError::TimeNotOnTick(item));
        let PhaseProgram {
            groups,
            intergreen,
            forbidden,
            permissive,
            holding,
            longest_intergreen,
            pedestrians,
            flashing_arrows,
            phases,
            order,
        } = self;
        for (i, ((g, (row, forbidden)), permissive)) in site
            .groups()
            .iter()
            .zip(intergreen.iter_mut().zip(forbidden.iter_mut()))
            .zip(permissive.iter_mut())
            .enumerate()
        {
            let id = group(i);
            let times = match g.kind {
                GroupKind::Vehicle(v) => GroupTimes {
                    pedestrian: false,
                    clearance: ticks(v.yellow, TimeItem::Yellow(id))?,
                    red_yellow: ticks(v.red_yellow.unwrap_or(Millis::ZERO), TimeItem::RedYellow(id))?,
                    walk: Ticks::ZERO,
                    flashing_yellow_arrow: v.permissive_display == PermissiveDisplay::FlashingYellowArrow,
                },
                GroupKind::Pedestrian(p) => GroupTimes {
                    pedestrian: true,
                    clearance: ticks(p.flashing_dont_walk, TimeItem::FlashingDontWalk(id))?,
                    red_yellow: Ticks::ZERO,
                    walk: ticks(p.walk, TimeItem::Walk(id))?,
                    flashing_yellow_arrow: false,
                },
            };
            let times = GroupTimes { clearance: Ticks(times.clearance.get().max(1)), ..times };
            groups.push(times).map_err(|_| SiteError::CapacityExceeded(Capacity::Groups))?;
            for (j, cell) in row.iter_mut().enumerate().take(site.groups().len()) {
                let to = group(j);
                match site.conflict(id, to) {
                    Some(Conflict::Forbidden) => {
                        *forbidden = forbidden.with(to).ok_or(SiteError::UnknownGroup(to))?;
                    }
                    Some(Conflict::Permissive) => {
                        *permissive = permissive.with(to).ok_or(SiteError::UnknownGroup(to))?;
                    }
                    _ => {}
                }
                if let Some(time) = site.intergreen(id, to) {
                    let t = ticks(time, TimeItem::Intergreen(id, to))?;
                    // At most 65 534 ms, so at most 65 534 ticks of at least 1 ms.
                    *cell = u16::try_from(t.get())
                        .map_err(|_| SiteError::TimeOutOfRange(TimeItem::Intergreen(id, to)))?;
                }
            }
        }
        for (p, phase) in site.phases().iter().enumerate() {
            let id = PhaseId(u8::try_from(p).unwrap_or(u8::MAX));
            let min_green =
                tick.ticks(phase.min_green).ok_or(SiteError::TimeNotOnTick(TimeItem::MinGreen(id)))?;
            let max_green = match phase.max_green {
                Some(max) => Some(tick.ticks(max).ok_or(SiteError::TimeNotOnTick(TimeItem::MaxGreen(id)))?),
                None => None,
            };
            let times =
                PhaseTimes { groups: phase.groups, min_green: Ticks(min_green.get().max(1)), max_green };
            phases.push(times).map_err(|_| SiteError::CapacityExceeded(Capacity::Phases))?;
        }
        *holding = *forbidden;
        for (i, ((row, times), longest)) in
            intergreen.iter().zip(groups.iter()).zip(longest_intergreen.iter_mut()).enumerate()
        {
            *longest = row.iter().copied().max().unwrap_or(0);
            if times.pedestrian {
                *pedestrians = pedestrians.with(group(i)).unwrap_or(*pedestrians);
            }
            if times.flashing_yellow_arrow {
                *flashing_arrows = flashing_arrows.with(group(i)).unwrap_or(*flashing_arrows);
            }
            for (cell, column) in row.iter().zip(holding.iter_mut()) {
                if *cell > 0 {
                    *column = column.with(group(i)).unwrap_or(*column);
                }
            }
        }
        *order = site.order();
        Ok(())
    }

    /// The groups' times, in group order.
    #[must_use]
    pub fn groups(&self) -> &[GroupTimes] {
        &self.groups
    }

    /// The phases, in list order.
    #[must_use]
    pub fn phases(&self) -> &[PhaseTimes] {
        &self.phases
    }

    /// One phase, `None` beyond the list.
    #[must_use]
    pub fn phase(&self, id: PhaseId) -> Option<&PhaseTimes> {
        self.phases.get(id.index())
    }

    /// The number of phases (at least 1 for a validated site).
    #[must_use]
    pub fn phase_count(&self) -> usize {
        self.phases.len()
    }

    /// The site's order policy (read by the sotl family and cut-off).
    #[must_use]
    pub const fn order(&self) -> PhaseOrder {
        self.order
    }

    /// The intergreen from the end of `from`'s go to the start of `to`'s (0: none required).
    #[must_use]
    pub fn intergreen(&self, from: GroupId, to: GroupId) -> Ticks {
        Ticks(u32::from(
            self.intergreen.get(from.index()).and_then(|r| r.get(to.index())).copied().unwrap_or(0),
        ))
    }

    /// The longest intergreen from `group` to any group (0 beyond the site's groups).
    #[must_use]
    pub fn longest_intergreen_from(&self, group: GroupId) -> Ticks {
        Ticks(u32::from(self.longest_intergreen.get(group.index()).copied().unwrap_or(0)))
    }

    /// The groups `group` may never show a go or clearance together with.
    #[must_use]
    pub fn forbidden_with(&self, group: GroupId) -> GroupSet {
        self.forbidden.get(group.index()).copied().unwrap_or(GroupSet::EMPTY)
    }

    /// The groups that may hold `group`'s start: those with an intergreen to it and those it
    /// may never show a go or clearance together with.
    #[must_use]
    pub fn holding(&self, group: GroupId) -> GroupSet {
        self.holding.get(group.index()).copied().unwrap_or(GroupSet::EMPTY)
    }

    /// The pedestrian groups.
    #[must_use]
    pub const fn pedestrians(&self) -> GroupSet {
        self.pedestrians
    }

    /// The vehicle groups with a flashing yellow arrow (the only groups whose go may show it).
    #[must_use]
    pub const fn flashing_arrows(&self) -> GroupSet {
        self.flashing_arrows
    }

    /// The groups `group` may show its go with only by yielding to them.
    #[must_use]
    pub fn permissive_with(&self, group: GroupId) -> GroupSet {
        self.permissive.get(group.index()).copied().unwrap_or(GroupSet::EMPTY)
    }

    /// True when `group` has a flashing yellow arrow and a permissive partner in `groups`: its
    /// go there is the permissive flashing yellow arrow.
    #[must_use]
    pub fn yields_in(&self, group: GroupId, groups: GroupSet) -> bool {
        self.groups.get(group.index()).is_some_and(|t| t.flashing_yellow_arrow)
            && self.permissive_with(group).bits() & groups.bits() != 0
    }

    /// The phase after `phase` in list order, round and round.
    #[must_use]
    pub fn following(&self, phase: PhaseId) -> PhaseId {
        let n = self.phases.len().max(1);
        PhaseId(u8::try_from((phase.index() + 1) % n).unwrap_or(0))
    }

    /// The ticks from a change request out of `from` to the first tick `to` is fully green when
    /// nothing but this change's own intergreens holds it: for each entering group, the longest
    /// intergreen from a leaving group, a forbidden leaving group's clearance plus its own
    /// red-yellow, or one tick plus its red-yellow, whichever is longest.
    #[must_use]
    pub fn transition(&self, from: PhaseId, to: PhaseId) -> Ticks {
        let (Some(a), Some(b)) = (self.phase(from), self.phase(to)) else { return Ticks(1) };
        let leaving = minus(a.groups, b.groups);
        let entering = minus(b.groups, a.groups);
        let mut longest = 1;
        for j in entering.iter() {
            let ry = self.groups.get(j.index()).map_or(0, |g| g.red_yellow.get());
            let mut need = ry.saturating_add(1);
            for i in leaving.iter() {
                need = need.max(self.intergreen(i, j).get());
                if self.forbidden_with(j).contains(i) {
                    // A red-yellow waits for a forbidden group's clearance to end.
                    let clearance = self.groups.get(i.index()).map_or(0, |g| g.clearance.get());
                    need = need.max(clearance.saturating_add(ry));
                }
            }
            longest = longest.max(need);
        }
        Ticks(longest)
    }

    /// The shortest time phase `phase` must rest green before a change to `next`: its minimum
    /// green, and the walk of each pedestrian group that leaves.
    #[must_use]
    pub fn shortest_green(&self, phase: PhaseId, next: PhaseId) -> Ticks {
        let (Some(a), Some(b)) = (self.phase(phase), self.phase(next)) else { return Ticks(1) };
        let mut shortest = a.min_green.get();
        for g in minus(a.groups, b.groups).iter() {
            shortest = shortest.max(self.groups.get(g.index()).map_or(0, |t| t.walk.get()));
        }
        Ticks(shortest)
    }
}

/// The groups of `a` that are not in `b`.
#[must_use]
pub const fn minus(a: GroupSet, b: GroupSet) -> GroupSet {
    GroupSet::from_bits(a.bits() & !b.bits())
}

fn group(i: usize) -> GroupId {
    GroupId(u8::try_from(i).unwrap_or(u8::MAX))
}
