//! [`SiteFile`]: a validated site and the names its file gave to groups, phases and loops.

use sotl_firmware::site::{GroupId, Intersection, LoopId, PhaseId};

/// A site read from a file and validated: the firmware's [`Intersection`] and the file's names,
/// indexed like the intersection's groups, phases and detectors.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SiteFile<const G: usize = 32, const P: usize = 16, const L: usize = 64> {
    /// `[site] name`.
    pub name: String,
    /// The site, validated.
    pub intersection: Intersection<G, P, L>,
    /// Group names, by [`GroupId`].
    pub group_names: Vec<String>,
    /// Phase names, by [`PhaseId`].
    pub phase_names: Vec<String>,
    /// Loop names, by [`LoopId`].
    pub loop_names: Vec<String>,
}

impl<const G: usize, const P: usize, const L: usize> SiteFile<G, P, L> {
    /// The group called `name`.
    #[must_use]
    pub fn group(&self, name: &str) -> Option<GroupId> {
        index_of(&self.group_names, name).map(GroupId)
    }

    /// The phase called `name`.
    #[must_use]
    pub fn phase(&self, name: &str) -> Option<PhaseId> {
        index_of(&self.phase_names, name).map(PhaseId)
    }

    /// The loop called `name`.
    #[must_use]
    pub fn detector(&self, name: &str) -> Option<LoopId> {
        index_of(&self.loop_names, name).map(LoopId)
    }

    /// The name of group `id`.
    #[must_use]
    pub fn group_name(&self, id: GroupId) -> Option<&str> {
        self.group_names.get(id.index()).map(String::as_str)
    }
}

fn index_of(names: &[String], name: &str) -> Option<u8> {
    names.iter().position(|n| n == name).and_then(|i| u8::try_from(i).ok())
}
