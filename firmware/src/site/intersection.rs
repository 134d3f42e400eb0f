//! [`Intersection`]: one site's signal groups, conflict and intergreen matrices, phases and
//! detectors, in fixed memory.

use heapless::Vec;

use crate::site::conflict::{Conflict, ConflictMatrix};
use crate::site::detector::Detector;
use crate::site::error::{Capacity, SiteError, TimeItem};
use crate::site::group_set::GroupSet;
use crate::site::ids::{GroupId, LoopId, PhaseId};
use crate::site::intergreen::IntergreenMatrix;
use crate::site::phase::{Phase, PhaseOrder};
use crate::site::signal_group::SignalGroup;
use crate::site::time_base::{Millis, TickLength};

/// A real intersection: up to `G` signal groups (at most 64), `P` phases and `L` detectors.
///
/// The defaults (32 groups, 16 phases, 64 loops) cover a board-level controller: NEMA's eight
/// phases with overlaps and pedestrian groups, or a European crossing with a group per lane.
/// Build it with the `add_*` and `set_*` methods (each refuses what it cannot store), then
/// [`Intersection::validate`] it; nothing is checked for consistency before that, so a whole
/// site file can be read first and its first inconsistency reported.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Intersection<const G: usize = 32, const P: usize = 16, const L: usize = 64> {
    tick: TickLength,
    min_intergreen: Millis,
    order: PhaseOrder,
    groups: Vec<SignalGroup, G>,
    conflicts: ConflictMatrix<G>,
    intergreens: IntergreenMatrix<G>,
    phases: Vec<Phase, P>,
    detectors: Vec<Detector, L>,
}

impl<const G: usize, const P: usize, const L: usize> Intersection<G, P, L> {
    /// An empty site whose times must fit `tick`: no groups, no minimum intergreen, cyclic order.
    ///
    /// The capacities are checked when this is compiled: `G` at most 64 (a phase is a 64-bit
    /// set), `P` and `L` at most 256 (indices are bytes).
    #[must_use]
    pub const fn new(tick: TickLength) -> Intersection<G, P, L> {
        const {
            assert!(G <= GroupSet::CAPACITY, "a site holds at most 64 signal groups");
            assert!(P <= 256 && L <= 256, "a site holds at most 256 phases and 256 detectors");
        }
        Intersection {
            tick,
            min_intergreen: Millis::ZERO,
            order: PhaseOrder::CyclicSkipping,
            groups: Vec::new(),
            conflicts: ConflictMatrix::new(),
            intergreens: IntergreenMatrix::new(),
            phases: Vec::new(),
            detectors: Vec::new(),
        }
    }

    /// The tick length every time must fit.
    #[must_use]
    pub const fn tick(&self) -> TickLength {
        self.tick
    }

    /// Sets the tick length (a site can be checked against another profile's tick).
    pub const fn set_tick(&mut self, tick: TickLength) {
        self.tick = tick;
    }

    /// The shortest intergreen the site accepts for any forbidden pair.
    #[must_use]
    pub const fn min_intergreen(&self) -> Millis {
        self.min_intergreen
    }

    /// Sets the shortest intergreen accepted for any forbidden pair.
    pub const fn set_min_intergreen(&mut self, min: Millis) {
        self.min_intergreen = min;
    }

    /// How the next phase is chosen.
    #[must_use]
    pub const fn order(&self) -> PhaseOrder {
        self.order
    }

    /// Sets how the next phase is chosen.
    pub const fn set_order(&mut self, order: PhaseOrder) {
        self.order = order;
    }

    /// Adds a signal group; its id is its index.
    ///
    /// # Errors
    /// [`SiteError::CapacityExceeded`] when `G` groups are there already.
    pub fn add_group(&mut self, group: SignalGroup) -> Result<GroupId, SiteError> {
        let id = id_of(self.groups.len(), Capacity::Groups).map(GroupId)?;
        self.groups.push(group).map_err(|_| SiteError::CapacityExceeded(Capacity::Groups))?;
        Ok(id)
    }

    /// Sets the conflict matrix's row `a`, column `b` only: a site file lists each group's
    /// conflicts under that group, and validation checks that both sides agree.
    ///
    /// # Errors
    /// [`SiteError::UnknownGroup`] when `a` or `b` is not a group of the site.
    pub fn set_conflict(&mut self, a: GroupId, b: GroupId, conflict: Conflict) -> Result<(), SiteError> {
        self.known(a)?;
        self.known(b)?;
        self.conflicts.set(a, b, conflict);
        Ok(())
    }

    /// Sets the conflict of `a` with `b` on both sides of the matrix.
    ///
    /// # Errors
    /// [`SiteError::UnknownGroup`] when `a` or `b` is not a group of the site.
    pub fn set_conflict_pair(&mut self, a: GroupId, b: GroupId, conflict: Conflict) -> Result<(), SiteError> {
        self.set_conflict(a, b, conflict)?;
        self.set_conflict(b, a, conflict)
    }

    /// Sets the intergreen from the end of `from`'s green to the start of `to`'s.
    ///
    /// # Errors
    /// [`SiteError::UnknownGroup`] for a group not in the site, [`SiteError::TimeOutOfRange`]
    /// above 65.534 s.
    pub fn set_intergreen(&mut self, from: GroupId, to: GroupId, time: Millis) -> Result<(), SiteError> {
        self.known(from)?;
        self.known(to)?;
        if self.intergreens.set(from, to, time) {
            Ok(())
        } else {
            Err(SiteError::TimeOutOfRange(TimeItem::Intergreen(from, to)))
        }
    }

    /// The NEMA special case of the intergreen matrix: every forbidden pair (i, j) whose
    /// intergreen is not set yet gets i's clearance (yellow, or flashing don't-walk) plus i's
    /// red clearance. Intergreens set before are kept, so explicit values win.
    ///
    /// # Errors
    /// [`SiteError::TimeOutOfRange`] when a sum is above 65.534 s.
    pub fn fill_intergreens_from_clearances(&mut self) -> Result<(), SiteError> {
        for (i, from) in self.groups.iter().enumerate() {
            let clearance = from.clearance().saturating_add(from.red_clearance());
            for j in 0..self.groups.len() {
                let (a, b) = (group_id(i), group_id(j));
                if self.conflicts.get(a, b) == Some(Conflict::Forbidden)
                    && self.intergreens.get(a, b).is_none()
                    && !self.intergreens.set(a, b, clearance)
                {
                    return Err(SiteError::TimeOutOfRange(TimeItem::Intergreen(a, b)));
                }
            }
        }
        Ok(())
    }

    /// Adds a phase; its id is its index and its place in the cycle.
    ///
    /// # Errors
    /// [`SiteError::CapacityExceeded`] when `P` phases are there already.
    pub fn add_phase(&mut self, phase: Phase) -> Result<PhaseId, SiteError> {
        let id = id_of(self.phases.len(), Capacity::Phases).map(PhaseId)?;
        self.phases.push(phase).map_err(|_| SiteError::CapacityExceeded(Capacity::Phases))?;
        Ok(id)
    }

    /// Adds a detector; its id is its index.
    ///
    /// # Errors
    /// [`SiteError::CapacityExceeded`] when `L` detectors are there already.
    pub fn add_detector(&mut self, detector: Detector) -> Result<LoopId, SiteError> {
        let id = id_of(self.detectors.len(), Capacity::Loops).map(LoopId)?;
        self.detectors.push(detector).map_err(|_| SiteError::CapacityExceeded(Capacity::Loops))?;
        Ok(id)
    }

    /// The signal groups, in id order.
    #[must_use]
    pub fn groups(&self) -> &[SignalGroup] {
        &self.groups
    }

    /// One signal group.
    #[must_use]
    pub fn group(&self, id: GroupId) -> Option<&SignalGroup> {
        self.groups.get(id.index())
    }

    /// The relation of `a` to `b` in the conflict matrix (row `a`); `None` for an unknown group.
    #[must_use]
    pub fn conflict(&self, a: GroupId, b: GroupId) -> Option<Conflict> {
        self.known(a).and(self.known(b)).ok().and(self.conflicts.get(a, b))
    }

    /// The intergreen from `from` to `to`, if one is set.
    #[must_use]
    pub fn intergreen(&self, from: GroupId, to: GroupId) -> Option<Millis> {
        self.intergreens.get(from, to)
    }

    /// The phases, in cycle order.
    #[must_use]
    pub fn phases(&self) -> &[Phase] {
        &self.phases
    }

    /// The detectors, in id order.
    #[must_use]
    pub fn detectors(&self) -> &[Detector] {
        &self.detectors
    }

    /// The full conflict matrix (rows beyond the groups are all [`Conflict::None`]).
    #[must_use]
    pub const fn conflict_matrix(&self) -> &ConflictMatrix<G> {
        &self.conflicts
    }

    #[cfg(test)]
    pub(crate) fn groups_mut_for_tests(&mut self) -> &mut [SignalGroup] {
        &mut self.groups
    }

    #[cfg(test)]
    pub(crate) fn phases_mut_for_tests(&mut self) -> &mut [Phase] {
        &mut self.phases
    }

    #[cfg(test)]
    pub(crate) fn detectors_mut_for_tests(&mut self) -> &mut [Detector] {
        &mut self.detectors
    }

    #[cfg(test)]
    pub(crate) fn clear_intergreen_for_tests(&mut self, from: GroupId, to: GroupId) {
        self.intergreens.clear(from, to);
    }

    fn known(&self, id: GroupId) -> Result<(), SiteError> {
        if id.index() < self.groups.len() { Ok(()) } else { Err(SiteError::UnknownGroup(id)) }
    }
}

/// The id for the next item at `len`: refused when it does not fit a byte.
fn id_of(len: usize, capacity: Capacity) -> Result<u8, SiteError> {
    u8::try_from(len).map_err(|_| SiteError::CapacityExceeded(capacity))
}

/// The id of group index `i` (below 64 for any site, see [`Intersection::new`]).
pub(crate) fn group_id(i: usize) -> GroupId {
    GroupId(u8::try_from(i).unwrap_or(u8::MAX))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::site::detector::DetectorKind;

    #[test]
    fn each_capacity_is_refused_with_its_name_once_full() {
        let mut site = Intersection::<2, 1, 1>::new(TickLength::FIELD);
        let car = SignalGroup::vehicle(Millis(3000), Millis(1000));
        assert_eq!(site.add_group(car), Ok(GroupId(0)));
        assert_eq!(site.add_group(car), Ok(GroupId(1)));
        assert_eq!(site.add_group(car), Err(SiteError::CapacityExceeded(Capacity::Groups)));
        let phase = Phase { groups: GroupSet::EMPTY, min_green: Millis(5000), max_green: None };
        assert_eq!(site.add_phase(phase), Ok(PhaseId(0)));
        assert_eq!(site.add_phase(phase), Err(SiteError::CapacityExceeded(Capacity::Phases)));
        let stop = Detector { kind: DetectorKind::StopLine, group: GroupId(0), lane: 1 };
        assert_eq!(site.add_detector(stop), Ok(LoopId(0)));
        assert_eq!(site.add_detector(stop), Err(SiteError::CapacityExceeded(Capacity::Loops)));
    }

    #[test]
    fn conflicts_and_intergreens_refuse_groups_the_site_does_not_have() {
        let mut site = Intersection::<4, 1, 1>::new(TickLength::FIELD);
        let a = site.add_group(SignalGroup::vehicle(Millis(3000), Millis(1000))).unwrap();
        let ghost = GroupId(2);
        assert_eq!(site.set_conflict(a, ghost, Conflict::Forbidden), Err(SiteError::UnknownGroup(ghost)));
        assert_eq!(site.set_intergreen(ghost, a, Millis(4000)), Err(SiteError::UnknownGroup(ghost)));
        assert_eq!(site.conflict(a, ghost), None);
        let b = site.add_group(SignalGroup::vehicle(Millis(3000), Millis(1000))).unwrap();
        assert_eq!(
            site.set_intergreen(a, b, Millis(65_535)),
            Err(SiteError::TimeOutOfRange(TimeItem::Intergreen(a, b)))
        );
        assert_eq!(site.intergreen(a, b), None, "a refused intergreen leaves the cell unset");
    }

    #[test]
    fn clearance_intergreens_are_yellow_plus_red_clearance_and_keep_explicit_ones() {
        let mut site = Intersection::<3, 1, 1>::new(TickLength::FIELD);
        let a = site.add_group(SignalGroup::vehicle(Millis(4000), Millis(1500))).unwrap();
        let b = site.add_group(SignalGroup::vehicle(Millis(3000), Millis(1000))).unwrap();
        let c = site.add_group(SignalGroup::vehicle(Millis(3000), Millis(2000))).unwrap();
        site.set_conflict_pair(a, b, Conflict::Forbidden).unwrap();
        site.set_conflict_pair(a, c, Conflict::Permissive).unwrap();
        site.set_intergreen(b, a, Millis(6000)).unwrap();
        site.fill_intergreens_from_clearances().unwrap();
        assert_eq!(site.intergreen(a, b), Some(Millis(5500)));
        assert_eq!(site.intergreen(b, a), Some(Millis(6000)));
        assert_eq!(site.intergreen(a, c), None, "a permissive pair needs no intergreen");
    }
}
