//! The conflict matrix: which pairs of groups may never show green together, and which may be
//! green together permissively, one of them yielding.
//!
//! This is what a cabinet's conflict monitor is programmed with: in NEMA TS2 the program card's
//! permissive jumpers mark the compatible pairs. The matrix is stored in full (row `a`,
//! column `b`), not as a triangle, so that a one-sided entry (an asymmetric matrix, a site file
//! that lists a conflict under one group only) is caught by validation instead of being
//! silently mirrored.

use crate::site::ids::GroupId;

/// How two signal groups relate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Conflict {
    /// The paths never meet: any aspects together.
    #[default]
    None,
    /// The paths meet, but the two may be green together because one yields: a permissive left
    /// against the opposing through, a right turn against a parallel crosswalk, a flashing
    /// yellow arrow, SUMO's lower-case `g`.
    Permissive,
    /// The two may never let traffic in together; a conflict monitor trips on it.
    Forbidden,
}

/// A full `G × G` conflict matrix, every cell [`Conflict::None`] at first.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ConflictMatrix<const G: usize> {
    cells: [[Conflict; G]; G],
}

impl<const G: usize> ConflictMatrix<G> {
    /// A matrix with no conflicts.
    #[must_use]
    pub const fn new() -> ConflictMatrix<G> {
        ConflictMatrix { cells: [[Conflict::None; G]; G] }
    }

    /// The relation of `a` to `b` (row `a`, column `b`); `None` outside the matrix.
    #[must_use]
    pub fn get(&self, a: GroupId, b: GroupId) -> Option<Conflict> {
        self.cells.get(a.index()).and_then(|row| row.get(b.index())).copied()
    }

    /// Sets row `a`, column `b` only; returns `false` (and changes nothing) outside the matrix.
    pub fn set(&mut self, a: GroupId, b: GroupId, conflict: Conflict) -> bool {
        match self.cells.get_mut(a.index()).and_then(|row| row.get_mut(b.index())) {
            Some(cell) => {
                *cell = conflict;
                true
            }
            None => false,
        }
    }

    /// The rows, for a monitor that scans them.
    #[must_use]
    pub const fn rows(&self) -> &[[Conflict; G]; G] {
        &self.cells
    }
}

impl<const G: usize> Default for ConflictMatrix<G> {
    fn default() -> ConflictMatrix<G> {
        ConflictMatrix::new()
    }
}

#[cfg(feature = "defmt")]
impl<const G: usize> defmt::Format for ConflictMatrix<G> {
    fn format(&self, f: defmt::Formatter<'_>) {
        defmt::write!(f, "ConflictMatrix<{=usize}>", G);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn setting_one_cell_leaves_its_mirror_alone() {
        let mut m = ConflictMatrix::<4>::new();
        assert!(m.set(GroupId(0), GroupId(1), Conflict::Forbidden));
        assert_eq!(m.get(GroupId(0), GroupId(1)), Some(Conflict::Forbidden));
        assert_eq!(m.get(GroupId(1), GroupId(0)), Some(Conflict::None));
        assert!(!m.set(GroupId(4), GroupId(0), Conflict::Forbidden));
        assert_eq!(m.get(GroupId(0), GroupId(4)), None);
    }
}
