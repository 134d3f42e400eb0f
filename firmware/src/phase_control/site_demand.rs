//! What a phase controller reads each tick: the zone counts of every signal group's approach
//! and the pedestrian push buttons pressed.

use core::num::NonZeroU32;

use crate::demand::ApproachDemand;
use crate::site::{GroupId, GroupSet};

/// One tick of detector input for a site of up to `G` groups.
///
/// `groups[g]` holds group `g`'s zone counts, exactly as a two-group [`crate::Controller`] reads
/// one approach: `approaching` (the `κ` zone), `near` (the `ω` zone, `n_ω`) and `stopped` (the
/// queue, compared with `λ`). A site's loops per lane are summed into their group by the
/// detector front end. `calls` holds the pedestrian groups whose push button was pressed on
/// this tick; the controller keeps a call until the group's walk begins.
///
/// Two demands are equal when their counts and calls are ([`revision`](Self::revision) aside).
#[derive(Clone, Copy, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SiteDemand<const G: usize = 32> {
    /// Zone counts per group, in group order (groups beyond the site's are ignored).
    pub groups: [ApproachDemand; G],
    /// Pedestrian groups whose push button was pressed on this tick.
    pub calls: GroupSet,
    /// The number a detector front end ([`crate::detector::SiteLoops`]) gave these counts: it
    /// numbers anew only when its counts change, so a controller fed by that one front end
    /// knows an unchanged demand by its number, without comparing every group. `None`: not
    /// numbered (built by hand); whoever changes a numbered demand's counts clears it (as
    /// [`with_group`](Self::with_group) and [`with_call`](Self::with_call) do).
    pub revision: Option<NonZeroU32>,
}

impl<const G: usize> SiteDemand<G> {
    /// No vehicle anywhere, no button pressed.
    pub const NONE: SiteDemand<G> = SiteDemand {
        groups: [ApproachDemand { approaching: 0, near: 0, stopped: 0, exit_stopped: 0, downstream: 0 }; G],
        calls: GroupSet::EMPTY,
        revision: None,
    };

    /// Group `group`'s zone counts (zero beyond `G`).
    #[must_use]
    pub fn group(&self, group: GroupId) -> ApproachDemand {
        self.groups.get(group.index()).copied().unwrap_or_default()
    }

    /// This demand with group `group`'s counts set (unchanged beyond `G`).
    #[must_use]
    pub fn with_group(mut self, group: GroupId, counts: ApproachDemand) -> SiteDemand<G> {
        if let Some(cell) = self.groups.get_mut(group.index()) {
            *cell = counts;
            self.revision = None;
        }
        self
    }

    /// This demand with `group`'s push button pressed.
    #[must_use]
    pub fn with_call(mut self, group: GroupId) -> SiteDemand<G> {
        self.calls = self.calls.with(group).unwrap_or(self.calls);
        self.revision = None;
        self
    }
}

impl<const G: usize> PartialEq for SiteDemand<G> {
    fn eq(&self, other: &SiteDemand<G>) -> bool {
        self.groups == other.groups && self.calls == other.calls
    }
}

impl<const G: usize> Eq for SiteDemand<G> {}

impl<const G: usize> Default for SiteDemand<G> {
    fn default() -> SiteDemand<G> {
        SiteDemand::NONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changing_a_numbered_demand_clears_its_revision_and_equality_ignores_it() {
        let numbered = SiteDemand::<4> { revision: NonZeroU32::new(7), ..SiteDemand::NONE };
        assert_eq!(numbered, SiteDemand::NONE, "the same counts and calls");
        let busy = ApproachDemand { approaching: 2, ..ApproachDemand::NONE };
        assert_eq!(numbered.with_group(GroupId(1), busy).revision, None);
        assert_eq!(numbered.with_call(GroupId(2)).revision, None);
        assert_eq!(numbered.with_group(GroupId(9), busy).revision, numbered.revision, "beyond G: unchanged");
    }
}
