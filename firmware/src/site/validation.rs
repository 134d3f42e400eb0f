//! [`Intersection::validate`]: every rule a site must keep before a controller may run it.
//!
//! The checks run in this order and the first broken rule is returned: groups (times on the
//! tick, yellow, pedestrian times, flash modes), the conflict matrix (no self-conflict,
//! symmetric), intergreens (on the tick; present for every forbidden pair, never below the
//! leaving group's clearance nor the site's minimum; absent for pairs that do not conflict),
//! phases (non-empty, known groups, minimum and maximum green, no forbidden pair), every group in
//! some phase, and detectors (a known group of the right kind).

use crate::site::conflict::Conflict;
use crate::site::detector::Detector;
use crate::site::error::{SiteError, TimeItem};
use crate::site::group_set::GroupSet;
use crate::site::ids::{GroupId, LoopId, PhaseId};
use crate::site::intersection::{Intersection, group_id};
use crate::site::phase::Phase;
use crate::site::signal_group::{GroupKind, SignalGroup};
use crate::site::time_base::Millis;

impl<const G: usize, const P: usize, const L: usize> Intersection<G, P, L> {
    /// Checks the site; `Ok` means a controller and a conflict monitor can run it.
    ///
    /// # Errors
    /// The first [`SiteError`] found, naming the groups, phases or loops involved.
    pub fn validate(&self) -> Result<(), SiteError> {
        if self.groups().is_empty() {
            return Err(SiteError::NoGroups);
        }
        for (i, group) in self.groups().iter().enumerate() {
            self.check_group(group_id(i), group)?;
        }
        self.check_conflicts()?;
        self.on_tick(self.min_intergreen(), TimeItem::MinIntergreen)?;
        self.check_intergreens()?;
        for (p, phase) in self.phases().iter().enumerate() {
            self.check_phase(PhaseId(u8::try_from(p).unwrap_or(u8::MAX)), phase)?;
        }
        self.check_every_group_served()?;
        for (l, detector) in self.detectors().iter().enumerate() {
            self.check_detector(LoopId(u8::try_from(l).unwrap_or(u8::MAX)), detector)?;
        }
        Ok(())
    }

    fn on_tick(&self, time: Millis, item: TimeItem) -> Result<(), SiteError> {
        if self.tick().fits(time) { Ok(()) } else { Err(SiteError::TimeNotOnTick(item)) }
    }

    fn check_group(&self, id: GroupId, group: &SignalGroup) -> Result<(), SiteError> {
        match group.kind {
            GroupKind::Vehicle(v) => {
                self.on_tick(v.yellow, TimeItem::Yellow(id))?;
                self.on_tick(v.red_clearance, TimeItem::RedClearance(id))?;
                if let Some(red_yellow) = v.red_yellow {
                    self.on_tick(red_yellow, TimeItem::RedYellow(id))?;
                }
                if v.yellow == Millis::ZERO {
                    return Err(SiteError::ZeroYellow(id));
                }
            }
            GroupKind::Pedestrian(p) => {
                self.on_tick(p.walk, TimeItem::Walk(id))?;
                self.on_tick(p.flashing_dont_walk, TimeItem::FlashingDontWalk(id))?;
                self.on_tick(p.red_clearance, TimeItem::RedClearance(id))?;
                if !p.walk_is_long_enough() {
                    return Err(SiteError::WalkTooShort(id));
                }
                if !p.clearance_is_long_enough() {
                    return Err(SiteError::PedestrianClearanceTooShort(id));
                }
            }
        }
        if group.flash_mode_suits_kind() { Ok(()) } else { Err(SiteError::FlashModeUnsuited(id)) }
    }

    fn check_conflicts(&self) -> Result<(), SiteError> {
        let n = self.groups().len();
        for i in 0..n {
            let a = group_id(i);
            if self.conflict(a, a) != Some(Conflict::None) {
                return Err(SiteError::SelfConflict(a));
            }
            for j in i + 1..n {
                let b = group_id(j);
                let (ab, ba) = (self.conflict(a, b), self.conflict(b, a));
                if ab != ba {
                    // Name first the side that lists the stronger relation: that is the line a
                    // site file's author wrote, and its mirror is what is missing.
                    let (more, less) = if strength(ab) >= strength(ba) { (a, b) } else { (b, a) };
                    return Err(SiteError::AsymmetricConflict { a: more, b: less });
                }
            }
        }
        Ok(())
    }

    fn check_intergreens(&self) -> Result<(), SiteError> {
        let n = self.groups().len();
        for (i, leaving) in self.groups().iter().enumerate() {
            for j in 0..n {
                let (from, to) = (group_id(i), group_id(j));
                let conflict = self.conflict(from, to).unwrap_or(Conflict::None);
                match (conflict, self.intergreen(from, to)) {
                    (Conflict::Forbidden, None) => return Err(SiteError::IntergreenMissing { from, to }),
                    (Conflict::None, Some(_)) => {
                        return Err(SiteError::IntergreenWithoutConflict { from, to });
                    }
                    (Conflict::Forbidden, Some(time)) => {
                        self.on_tick(time, TimeItem::Intergreen(from, to))?;
                        if time < leaving.clearance() {
                            return Err(SiteError::IntergreenBelowClearance { from, to });
                        }
                        if time < self.min_intergreen() {
                            return Err(SiteError::IntergreenBelowMinimum { from, to });
                        }
                    }
                    (Conflict::Permissive, Some(time)) => {
                        self.on_tick(time, TimeItem::Intergreen(from, to))?
                    }
                    (Conflict::Permissive | Conflict::None, None) => {}
                }
            }
        }
        Ok(())
    }

    fn check_phase(&self, id: PhaseId, phase: &Phase) -> Result<(), SiteError> {
        if phase.groups.is_empty() {
            return Err(SiteError::EmptyPhase(id));
        }
        if let Some(group) = phase.groups.iter().find(|g| self.group(*g).is_none()) {
            return Err(SiteError::PhaseHasUnknownGroup { phase: id, group });
        }
        self.on_tick(phase.min_green, TimeItem::MinGreen(id))?;
        if phase.min_green == Millis::ZERO {
            return Err(SiteError::ZeroMinGreen(id));
        }
        if let Some(max) = phase.max_green {
            self.on_tick(max, TimeItem::MaxGreen(id))?;
            if max < phase.min_green {
                return Err(SiteError::MaxGreenBelowMinGreen(id));
            }
        }
        for a in phase.groups.iter() {
            for b in phase.groups.iter().filter(|b| *b > a) {
                if self.conflict(a, b) == Some(Conflict::Forbidden) {
                    return Err(SiteError::PhaseHoldsForbiddenPair { phase: id, a, b });
                }
            }
        }
        Ok(())
    }

    fn check_every_group_served(&self) -> Result<(), SiteError> {
        let served = self.phases().iter().fold(0u64, |bits, p| bits | p.groups.bits());
        let served = GroupSet::from_bits(served);
        match (0..self.groups().len()).map(group_id).find(|g| !served.contains(*g)) {
            Some(group) => Err(SiteError::GroupInNoPhase(group)),
            None => Ok(()),
        }
    }

    fn check_detector(&self, id: LoopId, detector: &Detector) -> Result<(), SiteError> {
        let group = self.group(detector.group).ok_or(SiteError::LoopWithoutGroup(id))?;
        match (detector.kind.senses_vehicles(), group.is_pedestrian()) {
            (true, true) => Err(SiteError::VehicleLoopOnPedestrianGroup(id)),
            (false, false) => Err(SiteError::PushButtonOnVehicleGroup(id)),
            _ => Ok(()),
        }
    }
}

/// Orders relations for naming the side of an asymmetric pair that says more.
fn strength(conflict: Option<Conflict>) -> u8 {
    match conflict {
        Some(Conflict::Forbidden) => 2,
        Some(Conflict::Permissive) => 1,
        Some(Conflict::None) | None => 0,
    }
}
