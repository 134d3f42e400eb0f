//! A broken lamp-sequence rule, naming the groups and aspects at fault.

use core::fmt;

use crate::lamp_sequence::aspect_table::{AspectId, Role};

/// An aspect as a violation names it: its id and its table's name for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Shown {
    /// The aspect's id in its group's table.
    pub id: AspectId,
    /// Its name (`"green"`).
    pub name: &'static str,
    /// What it means.
    pub role: Role,
}

/// The first rule a tick's lamps broke; group numbers index the rule set's groups (today's
/// `Group::A` is 0, `Group::B` is 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Violation {
    /// `group` shows an aspect its table does not have.
    UnknownAspect {
        /// The group.
        group: u8,
        /// The aspect shown.
        aspect: AspectId,
    },
    /// Two conflicting groups are permissive at once.
    Conflict {
        /// The lower-numbered group.
        first: u8,
        /// The other one.
        second: u8,
    },
    /// `group` changed from `from` to an aspect its table does not allow after it (green
    /// straight to red, red to yellow, yellow back to green, flash straight to green).
    WrongOrder {
        /// The group.
        group: u8,
        /// The aspect before.
        from: Shown,
        /// The aspect now.
        to: Shown,
    },
    /// `group`'s run of `aspect` ended after `lasted` ticks, shorter than its `min`.
    TooShort {
        /// The group.
        group: u8,
        /// The aspect whose run ended.
        aspect: Shown,
        /// The aspect that followed.
        to: Shown,
        /// How long it lasted.
        lasted: u32,
        /// Its minimum.
        min: u32,
    },
    /// `group`'s run of `aspect` reached `lasted` ticks, longer than its `max`.
    TooLong {
        /// The group.
        group: u8,
        /// The aspect.
        aspect: Shown,
        /// How long it has lasted.
        lasted: u32,
        /// Its maximum.
        max: u32,
    },
    /// Group `to` turned permissive when conflicting group `from` had been non-permissive for
    /// only `lasted` ticks, less than their clearance `min` (a short all-red or intergreen).
    ShortClearance {
        /// The group that ended.
        from: u8,
        /// The group that turned permissive.
        to: u8,
        /// Ticks `from` had been non-permissive.
        lasted: u32,
        /// The clearance.
        min: u32,
    },
    /// `group` turned permissive `lasted` ticks after a flash ended, less than the after-flash
    /// clearance `min`.
    ShortAfterFlash {
        /// The group that turned permissive.
        group: u8,
        /// Ticks since the last flashing tick.
        lasted: u32,
        /// The after-flash clearance.
        min: u32,
    },
}

impl Violation {
    /// True for the rules the conflict monitor also checks: two conflicting groups permissive
    /// at once, and a permissive aspect that ends in a stop aspect too early or out of order
    /// (green straight to red, a short yellow).
    #[must_use]
    pub const fn is_monitored(&self) -> bool {
        match self {
            Violation::Conflict { .. } => true,
            Violation::TooShort { aspect: from, to, .. } | Violation::WrongOrder { from, to, .. } => {
                matches!((from.role, to.role), (Role::Permissive, Role::Stop))
            }
            _ => false,
        }
    }
}

/// A group number as letters for today's groups (`A`, `B`, ... up to `Z`), else as a number.
struct GroupName(u8);

impl fmt::Display for GroupName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            n @ 0..26 => write!(f, "{}", char::from(b'A' + n)),
            n => write!(f, "{n}"),
        }
    }
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Violation::UnknownAspect { group, aspect } => {
                write!(f, "group {} shows aspect {}, which it does not have", GroupName(group), aspect.0)
            }
            Violation::Conflict { first, second } => {
                write!(f, "groups {} and {} permissive at once", GroupName(first), GroupName(second))
            }
            Violation::WrongOrder { group, from, to } => {
                write!(f, "group {} {} straight to {}", GroupName(group), from.name, to.name)
            }
            Violation::TooShort { group, aspect, lasted, min, .. } => {
                write!(
                    f,
                    "group {} {} lasted only {lasted} ticks, minimum {min}",
                    GroupName(group),
                    aspect.name
                )
            }
            Violation::TooLong { group, aspect, lasted, max } => {
                write!(f, "group {} {} lasted {lasted} ticks, maximum {max}", GroupName(group), aspect.name)
            }
            Violation::ShortClearance { from, to, lasted, min } => write!(
                f,
                "group {} turned permissive {lasted} ticks after group {} ended, clearance {min}",
                GroupName(to),
                GroupName(from)
            ),
            Violation::ShortAfterFlash { group, lasted, min } => write!(
                f,
                "group {} turned permissive {lasted} ticks after the flash, clearance {min}",
                GroupName(group)
            ),
        }
    }
}

impl core::error::Error for Violation {}
