//! A set of signal groups as a bit mask: the groups of a phase.

use crate::site::ids::GroupId;

/// A set of up to [`GroupSet::CAPACITY`] signal groups; bit `i` stands for `GroupId(i)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct GroupSet(u64);

impl GroupSet {
    /// The most groups a set can hold, and so the most groups a site can have: 64.
    pub const CAPACITY: usize = 64;

    /// The empty set.
    pub const EMPTY: GroupSet = GroupSet(0);

    /// The set whose bit `i` is set for every `GroupId(i)` it holds.
    #[must_use]
    pub const fn from_bits(bits: u64) -> GroupSet {
        GroupSet(bits)
    }

    /// The bit mask.
    #[must_use]
    pub const fn bits(self) -> u64 {
        self.0
    }

    /// The set with `group` added; a group at or beyond [`GroupSet::CAPACITY`] is `None`.
    #[must_use]
    pub const fn with(self, group: GroupId) -> Option<GroupSet> {
        if group.index() < GroupSet::CAPACITY { Some(GroupSet(self.0 | bit(group.0))) } else { None }
    }

    /// True when `group` is in the set.
    #[must_use]
    pub const fn contains(self, group: GroupId) -> bool {
        if group.0 < 32 {
            (self.0 as u32) >> group.0 & 1 != 0
        } else {
            group.index() < GroupSet::CAPACITY && ((self.0 >> 32) as u32) >> (group.0 - 32) & 1 != 0
        }
    }

    /// True when the set holds no group.
    #[must_use]
    pub const fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The number of groups in the set.
    #[must_use]
    pub const fn len(self) -> u32 {
        self.0.count_ones()
    }

    /// The groups in the set, lowest index first (one step per group held, not per bit).
    #[must_use]
    pub const fn iter(self) -> Groups {
        Groups(self.0)
    }
}

/// Bit `i` (below 64) as a mask, shifted within the 32-bit word that holds it: a 64-bit shift
/// by a variable amount costs a branchy sequence on a 32-bit core, a 32-bit one a single
/// instruction.
const fn bit(i: u8) -> u64 {
    if i < 32 { (1u32 << i) as u64 } else { ((1u32 << (i & 31)) as u64) << 32 }
}

/// The groups of a [`GroupSet`], lowest index first: [`GroupSet::iter`].
#[derive(Clone, Copy, Debug)]
pub struct Groups(u64);

impl Iterator for Groups {
    type Item = GroupId;

    fn next(&mut self) -> Option<GroupId> {
        if self.0 == 0 {
            return None;
        }
        // At most 63: the set is not empty. The low word first, as a 32-bit core counts it.
        let low = self.0 as u32;
        let lowest =
            if low != 0 { low.trailing_zeros() } else { 32 + ((self.0 >> 32) as u32).trailing_zeros() };
        self.0 &= self.0 - 1;
        Some(GroupId(lowest as u8))
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.0.count_ones() as usize;
        (n, Some(n))
    }
}

impl ExactSizeIterator for Groups {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_holds_exactly_the_groups_added() {
        let set = GroupSet::EMPTY.with(GroupId(0)).and_then(|s| s.with(GroupId(63))).unwrap();
        assert!(set.contains(GroupId(0)) && set.contains(GroupId(63)));
        assert!(!set.contains(GroupId(1)));
        assert_eq!(set.len(), 2);
        assert_eq!(set.iter().collect::<Vec<_>>(), [GroupId(0), GroupId(63)]);
    }

    #[test]
    fn a_group_beyond_the_capacity_is_refused_not_wrapped() {
        assert_eq!(GroupSet::EMPTY.with(GroupId(64)), None);
        assert!(!GroupSet::from_bits(u64::MAX).contains(GroupId(64)));
    }
}
