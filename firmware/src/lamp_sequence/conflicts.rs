//! Which signal groups conflict, and the clearance (intergreen) each conflicting pair needs.

use crate::time::Ticks;

/// The conflict relation of `N` signal groups with a clearance per ordered pair.
///
/// `clearance(i, j) = Some(c)`: groups `i` and `j` conflict (never permissive at once), and `j`
/// may turn permissive only after `i` has been non-permissive for at least `c` ticks (the
/// intergreen from `i` to `j`, here counted as the ticks between `i`'s last permissive tick and
/// `j`'s first one). `None`: the pair may be permissive together.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Conflicts<const N: usize> {
    clearance: [[Option<Ticks>; N]; N],
}

impl<const N: usize> Conflicts<N> {
    /// No pair conflicts.
    #[must_use]
    pub const fn none() -> Conflicts<N> {
        Conflicts { clearance: [[None; N]; N] }
    }

    /// Every pair of distinct groups conflicts, with the same clearance both ways (today's
    /// two-group intersection: the all-red).
    #[must_use]
    pub fn all_pairs(clearance: Ticks) -> Conflicts<N> {
        let mut c = Conflicts::none();
        for (i, row) in c.clearance.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                if i != j {
                    *cell = Some(clearance);
                }
            }
        }
        c
    }

    /// These conflicts with `i` and `j` conflicting: `i_to_j` ticks from `i`'s end to `j`'s
    /// start, `j_to_i` the other way; `None` when `i` or `j` is not below `N`, or they are the
    /// same group.
    #[must_use]
    pub fn with_pair(mut self, i: usize, j: usize, i_to_j: Ticks, j_to_i: Ticks) -> Option<Conflicts<N>> {
        if i == j {
            return None;
        }
        *self.clearance.get_mut(i)?.get_mut(j)? = Some(i_to_j);
        *self.clearance.get_mut(j)?.get_mut(i)? = Some(j_to_i);
        Some(self)
    }

    /// The clearance from `from`'s end to `to`'s start when they conflict, else `None`.
    #[must_use]
    pub fn clearance(&self, from: usize, to: usize) -> Option<Ticks> {
        self.clearance.get(from).and_then(|row| row.get(to)).copied().flatten()
    }

    /// True when `i` and `j` may not be permissive at once.
    #[must_use]
    pub fn conflict(&self, i: usize, j: usize) -> bool {
        self.clearance(i, j).is_some() || self.clearance(j, i).is_some()
    }
}
