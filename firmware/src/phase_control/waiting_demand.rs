//! What the demand methods read of a site's detectors: per waiting phase, the counts of its
//! groups that are not green now, with pending push-button calls counted in.
//!
//! A pending call (a push button pressed, its group's walk not begun yet) counts as one vehicle
//! approaching and one stopped on its pedestrian group, every tick until the walk begins. So a
//! call adds 1 to its phase's `κ` each tick it waits, makes the phase's queue at least 1 for
//! cut-off, and is demand for the maximum green and for the choice of the next phase.

use crate::demand::ApproachDemand;
use crate::phase_control::program::{PhaseProgram, minus};
use crate::phase_control::site_demand::SiteDemand;
use crate::site::{GroupId, GroupSet, PhaseId};

/// One tick's detector counts as the demand methods read them.
#[derive(Clone, Copy, Debug)]
pub struct WaitingDemand<'a, const G: usize, const P: usize> {
    program: &'a PhaseProgram<G, P>,
    demand: &'a SiteDemand<G>,
    calls: GroupSet,
    green: GroupSet,
}

impl<'a, const G: usize, const P: usize> WaitingDemand<'a, G, P> {
    /// The demand of this tick while `green` rests green, with the pending `calls`.
    #[must_use]
    pub fn new(
        program: &'a PhaseProgram<G, P>,
        demand: &'a SiteDemand<G>,
        calls: GroupSet,
        green: PhaseId,
    ) -> WaitingDemand<'a, G, P> {
        let green = program.phase(green).map_or(GroupSet::EMPTY, |p| p.groups);
        WaitingDemand { program, demand, calls, green }
    }

    /// Group `g`'s counts with its pending call added.
    #[must_use]
    pub fn group(&self, g: GroupId) -> ApproachDemand {
        let mut counts = self.demand.group(g);
        if self.calls.contains(g) {
            counts.approaching = counts.approaching.saturating_add(1);
            counts.stopped = counts.stopped.saturating_add(1);
        }
        counts
    }

    /// The groups of phase `k` that are not green now (those that wait for it).
    #[must_use]
    pub fn waiting_groups(&self, k: PhaseId) -> GroupSet {
        self.program.phase(k).map_or(GroupSet::EMPTY, |p| minus(p.groups, self.green))
    }

    /// What `κ` of phase `k` adds this tick: the vehicles approaching its waiting groups.
    #[must_use]
    pub fn approaching(&self, k: PhaseId) -> u32 {
        self.waiting_groups(k).iter().map(|g| u32::from(self.group(g).approaching)).sum()
    }

    /// The longest queue on one of phase `k`'s waiting groups, in stopped vehicles.
    #[must_use]
    pub fn queue(&self, k: PhaseId) -> u16 {
        self.waiting_groups(k).iter().map(|g| self.group(g).stopped).max().unwrap_or(0)
    }

    /// True when a waiting group of phase `k` has a vehicle approaching or stopped, or a call.
    #[must_use]
    pub fn has_demand(&self, k: PhaseId) -> bool {
        self.waiting_groups(k).iter().any(|g| {
            let c = self.group(g);
            c.approaching > 0 || c.stopped > 0
        })
    }

    /// True when some phase other than the green one has demand.
    #[must_use]
    pub fn any_waiting(&self, green: PhaseId) -> bool {
        (0..self.program.phase_count()).map(phase).any(|k| k != green && self.has_demand(k))
    }

    /// `n_ω` of the platoon rule: the vehicles within `ω` of the stop line on the green phase's
    /// approaches, summed (the cars a change would cut).
    #[must_use]
    pub fn near_green(&self) -> u32 {
        self.green.iter().map(|g| u32::from(self.demand.group(g).near)).sum()
    }
}

pub(crate) fn phase(k: usize) -> PhaseId {
    PhaseId(u8::try_from(k).unwrap_or(u8::MAX))
}
