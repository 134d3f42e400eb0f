//! Why a site was refused: one variant per inconsistency, naming the groups, phases or loops.

use core::fmt;

use crate::site::ids::{GroupId, LoopId, PhaseId};

/// A site inconsistency, found while building a site or by
/// [`crate::site::Intersection::validate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SiteError {
    /// More groups, phases or loops than the site's capacity.
    CapacityExceeded(Capacity),
    /// A group index beyond the site's groups.
    UnknownGroup(GroupId),
    /// The site has no signal group.
    NoGroups,
    /// A time is not a whole number of ticks.
    TimeNotOnTick(TimeItem),
    /// A time is longer than its storage holds (an intergreen above 65.534 s).
    TimeOutOfRange(TimeItem),
    /// A vehicle group's yellow is zero: green would turn red directly.
    ZeroYellow(GroupId),
    /// A pedestrian walk is shorter than 7 s.
    WalkTooShort(GroupId),
    /// A pedestrian flashing don't-walk is zero or shorter than the crossing at 1.07 m/s.
    PedestrianClearanceTooShort(GroupId),
    /// A flash mode that does not suit the group: a pedestrian group not dark, a vehicle group
    /// dark.
    FlashModeUnsuited(GroupId),
    /// A group is marked in conflict with itself.
    SelfConflict(GroupId),
    /// The conflict matrix says `a` to `b` differs from `b` to `a`.
    AsymmetricConflict {
        /// The row that says more.
        a: GroupId,
        /// The column.
        b: GroupId,
    },
    /// A forbidden pair has no intergreen from `from` to `to`.
    IntergreenMissing {
        /// The group whose green ends.
        from: GroupId,
        /// The conflicting group whose green starts.
        to: GroupId,
    },
    /// An intergreen is below the site's configured minimum intergreen.
    IntergreenBelowMinimum {
        /// The group whose green ends.
        from: GroupId,
        /// The conflicting group whose green starts.
        to: GroupId,
    },
    /// An intergreen is shorter than the clearance (yellow, flashing don't-walk) of `from`:
    /// `to` would turn green while `from` still lets traffic in.
    IntergreenBelowClearance {
        /// The group whose green ends.
        from: GroupId,
        /// The conflicting group whose green starts.
        to: GroupId,
    },
    /// An intergreen is given for a pair that does not conflict.
    IntergreenWithoutConflict {
        /// The group whose green ends.
        from: GroupId,
        /// The group whose green starts.
        to: GroupId,
    },
    /// A phase holds no group.
    EmptyPhase(PhaseId),
    /// A phase holds a group index beyond the site's groups.
    PhaseHasUnknownGroup {
        /// The phase.
        phase: PhaseId,
        /// The unknown group.
        group: GroupId,
    },
    /// A phase holds two groups that may never be green together.
    PhaseHoldsForbiddenPair {
        /// The phase.
        phase: PhaseId,
        /// One group of the pair (the lower index).
        a: GroupId,
        /// The other group.
        b: GroupId,
    },
    /// A phase's minimum green is zero.
    ZeroMinGreen(PhaseId),
    /// A phase's maximum green is below its minimum green.
    MaxGreenBelowMinGreen(PhaseId),
    /// A group belongs to no phase, so it would never be served.
    GroupInNoPhase(GroupId),
    /// A loop is assigned to a group index beyond the site's groups.
    LoopWithoutGroup(LoopId),
    /// A push button is assigned to a vehicle group.
    PushButtonOnVehicleGroup(LoopId),
    /// A vehicle loop is assigned to a pedestrian group.
    VehicleLoopOnPedestrianGroup(LoopId),
}

/// What ran out of room.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Capacity {
    /// Signal groups (the site's `G`, at most 64).
    Groups,
    /// Phases (the site's `P`).
    Phases,
    /// Detectors (the site's `L`).
    Loops,
}

/// Which time of a site is meant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum TimeItem {
    /// The site's minimum intergreen.
    MinIntergreen,
    /// A vehicle group's yellow.
    Yellow(GroupId),
    /// A group's red clearance.
    RedClearance(GroupId),
    /// A vehicle group's red-yellow.
    RedYellow(GroupId),
    /// A pedestrian group's walk.
    Walk(GroupId),
    /// A pedestrian group's flashing don't-walk.
    FlashingDontWalk(GroupId),
    /// A phase's minimum green.
    MinGreen(PhaseId),
    /// A phase's maximum green.
    MaxGreen(PhaseId),
    /// The intergreen from the first group to the second.
    Intergreen(GroupId, GroupId),
}

impl fmt::Display for TimeItem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TimeItem::MinIntergreen => f.write_str("the minimum intergreen"),
            TimeItem::Yellow(g) => write!(f, "the yellow of {g}"),
            TimeItem::RedClearance(g) => write!(f, "the red clearance of {g}"),
            TimeItem::RedYellow(g) => write!(f, "the red-yellow of {g}"),
            TimeItem::Walk(g) => write!(f, "the walk of {g}"),
            TimeItem::FlashingDontWalk(g) => write!(f, "the flashing don't-walk of {g}"),
            TimeItem::MinGreen(p) => write!(f, "the minimum green of {p}"),
            TimeItem::MaxGreen(p) => write!(f, "the maximum green of {p}"),
            TimeItem::Intergreen(a, b) => write!(f, "the intergreen from {a} to {b}"),
        }
    }
}

impl fmt::Display for Capacity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Capacity::Groups => "signal groups",
            Capacity::Phases => "phases",
            Capacity::Loops => "loops",
        })
    }
}

impl fmt::Display for SiteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            SiteError::CapacityExceeded(c) => write!(f, "more {c} than the site's capacity"),
            SiteError::UnknownGroup(g) => write!(f, "{g} does not exist"),
            SiteError::NoGroups => f.write_str("the site has no signal group"),
            SiteError::TimeNotOnTick(t) => write!(f, "{t} is not a whole number of ticks"),
            SiteError::TimeOutOfRange(t) => write!(f, "{t} is too long (at most 65.534 s)"),
            SiteError::ZeroYellow(g) => write!(f, "the yellow of {g} is zero"),
            SiteError::WalkTooShort(g) => write!(f, "the walk of {g} is shorter than 7 s"),
            SiteError::PedestrianClearanceTooShort(g) => {
                write!(f, "the flashing don't-walk of {g} is shorter than its crossing at 1.07 m/s")
            }
            SiteError::FlashModeUnsuited(g) => write!(
                f,
                "the flash mode of {g} does not suit it (pedestrian heads go dark, vehicle heads flash)"
            ),
            SiteError::SelfConflict(g) => write!(f, "{g} is marked in conflict with itself"),
            SiteError::AsymmetricConflict { a, b } => {
                write!(f, "the conflict matrix is not symmetric: {a} to {b} differs from {b} to {a}")
            }
            SiteError::IntergreenMissing { from, to } => {
                write!(
                    f,
                    "{from} and {to} may never be green together, but no intergreen from {from} to {to} is given"
                )
            }
            SiteError::IntergreenBelowMinimum { from, to } => {
                write!(f, "the intergreen from {from} to {to} is below the site's minimum intergreen")
            }
            SiteError::IntergreenBelowClearance { from, to } => write!(
                f,
                "the intergreen from {from} to {to} is shorter than the clearance (yellow or flashing don't-walk) of {from}"
            ),
            SiteError::IntergreenWithoutConflict { from, to } => {
                write!(f, "an intergreen from {from} to {to} is given, but they do not conflict")
            }
            SiteError::EmptyPhase(p) => write!(f, "{p} holds no group"),
            SiteError::PhaseHasUnknownGroup { phase, group } => {
                write!(f, "{phase} holds {group}, which does not exist")
            }
            SiteError::PhaseHoldsForbiddenPair { phase, a, b } => {
                write!(f, "{phase} holds {a} and {b}, which may never be green together")
            }
            SiteError::ZeroMinGreen(p) => write!(f, "the minimum green of {p} is zero"),
            SiteError::MaxGreenBelowMinGreen(p) => {
                write!(f, "the maximum green of {p} is below its minimum green")
            }
            SiteError::GroupInNoPhase(g) => write!(f, "{g} is in no phase, so it would never be served"),
            SiteError::LoopWithoutGroup(l) => write!(f, "{l} is assigned to a group that does not exist"),
            SiteError::PushButtonOnVehicleGroup(l) => {
                write!(f, "{l} is a push button assigned to a vehicle group")
            }
            SiteError::VehicleLoopOnPedestrianGroup(l) => {
                write!(f, "{l} is a vehicle loop assigned to a pedestrian group")
            }
        }
    }
}

impl core::error::Error for SiteError {}
