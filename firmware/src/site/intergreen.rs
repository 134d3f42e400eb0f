//! The intergreen matrix (EN 12675, RiLSA): for a pair (i, j), the shortest time from the end of
//! i's green to the start of j's green, in milliseconds.
//!
//! EN 12675 computes it as clearance time − entering time + yellow; NEMA states the same
//! per phase as a yellow change plus a red clearance, which
//! [`crate::site::Intersection::fill_intergreens_from_clearances`] turns into this matrix.
//! Each cell is a `u16` of milliseconds (up to 65.534 s), so the default 32-group matrix
//! takes 2 KiB.

use crate::site::ids::GroupId;
use crate::site::time_base::Millis;

/// A full `G × G` intergreen matrix; a cell is either unset or a time of 0 ..= 65 534 ms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntergreenMatrix<const G: usize> {
    cells: [[u16; G]; G],
}

/// The cell value of an unset intergreen.
const UNSET: u16 = u16::MAX;

impl<const G: usize> IntergreenMatrix<G> {
    /// The longest intergreen a cell holds: 65.534 s.
    pub const MAX: Millis = Millis(UNSET as u32 - 1);

    /// A matrix with every intergreen unset.
    #[must_use]
    pub const fn new() -> IntergreenMatrix<G> {
        IntergreenMatrix { cells: [[UNSET; G]; G] }
    }

    /// The intergreen from the end of `from`'s green to the start of `to`'s, if set.
    #[must_use]
    pub fn get(&self, from: GroupId, to: GroupId) -> Option<Millis> {
        let cell = *self.cells.get(from.index())?.get(to.index())?;
        if cell == UNSET { None } else { Some(Millis(u32::from(cell))) }
    }

    /// Sets one intergreen; returns `false` (changing nothing) outside the matrix or above
    /// [`IntergreenMatrix::MAX`].
    pub fn set(&mut self, from: GroupId, to: GroupId, time: Millis) -> bool {
        let Ok(value) = u16::try_from(time.0) else { return false };
        if value == UNSET {
            return false;
        }
        match self.cells.get_mut(from.index()).and_then(|row| row.get_mut(to.index())) {
            Some(cell) => {
                *cell = value;
                true
            }
            None => false,
        }
    }

    /// Unsets one intergreen (nothing happens outside the matrix).
    pub fn clear(&mut self, from: GroupId, to: GroupId) {
        if let Some(cell) = self.cells.get_mut(from.index()).and_then(|row| row.get_mut(to.index())) {
            *cell = UNSET;
        }
    }
}

impl<const G: usize> Default for IntergreenMatrix<G> {
    fn default() -> IntergreenMatrix<G> {
        IntergreenMatrix::new()
    }
}

#[cfg(feature = "defmt")]
impl<const G: usize> defmt::Format for IntergreenMatrix<G> {
    fn format(&self, f: defmt::Formatter<'_>) {
        defmt::write!(f, "IntergreenMatrix<{=usize}>", G);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_intergreen_is_unset_until_set_and_zero_is_a_value() {
        let mut m = IntergreenMatrix::<3>::new();
        assert_eq!(m.get(GroupId(0), GroupId(1)), None);
        assert!(m.set(GroupId(0), GroupId(1), Millis(0)));
        assert_eq!(m.get(GroupId(0), GroupId(1)), Some(Millis(0)));
        assert_eq!(m.get(GroupId(1), GroupId(0)), None);
        m.clear(GroupId(0), GroupId(1));
        assert_eq!(m.get(GroupId(0), GroupId(1)), None);
    }

    #[test]
    fn a_time_too_long_for_a_cell_is_refused_not_truncated() {
        let mut m = IntergreenMatrix::<2>::new();
        assert!(m.set(GroupId(0), GroupId(1), IntergreenMatrix::<2>::MAX));
        assert!(!m.set(GroupId(0), GroupId(1), Millis(65_535)));
        assert!(!m.set(GroupId(0), GroupId(1), Millis(70_000)));
        assert_eq!(m.get(GroupId(0), GroupId(1)), Some(IntergreenMatrix::<2>::MAX));
        assert!(!m.set(GroupId(2), GroupId(0), Millis(1)));
    }
}
