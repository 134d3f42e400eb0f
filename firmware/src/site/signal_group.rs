//! Signal groups: the lamps of one movement, a vehicle group or a pedestrian group, with the
//! times of its aspect sequence and what it shows in flash mode.

use crate::site::indication::Indication;
use crate::site::length::Centimetres;
use crate::site::time_base::Millis;

/// One signal group of a site.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SignalGroup {
    /// Vehicle or pedestrian, with the times of its sequence.
    pub kind: GroupKind,
    /// What the group shows while the intersection is in flash mode.
    pub flash: FlashMode,
}

/// A vehicle or a pedestrian group.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum GroupKind {
    /// Vehicle heads: red → (red-yellow) → green → yellow → red.
    Vehicle(VehicleTiming),
    /// Pedestrian heads: don't-walk → walk → flashing don't-walk → don't-walk.
    Pedestrian(PedestrianTiming),
}

/// The times of a vehicle group's sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct VehicleTiming {
    /// Yellow after every green (at least one tick).
    pub yellow: Millis,
    /// Red clearance (all-red) after the yellow: with the yellow, the NEMA per-phase clearance
    /// from which [`crate::site::Intersection::fill_intergreens_from_clearances`] derives intergreens.
    pub red_clearance: Millis,
    /// Red-yellow before every green on European sites; `None` goes red → green directly.
    pub red_yellow: Option<Millis>,
    /// How the group shows a green while a permissive partner is green too.
    pub permissive_display: PermissiveDisplay,
}

/// How a vehicle group shows its go while it yields to a permissive partner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PermissiveDisplay {
    /// A green ball: the yielding movement shares the group's green (SUMO's lower-case `g`).
    Green,
    /// A flashing yellow arrow (a left-turn group): green arrow when protected, flashing yellow
    /// arrow when permissive; protected → permissive passes through a steady yellow.
    FlashingYellowArrow,
}

/// The times of a pedestrian group's sequence, and the crossing they must clear.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PedestrianTiming {
    /// Walk: at least [`PedestrianTiming::MIN_WALK`].
    pub walk: Millis,
    /// Flashing don't-walk (the pedestrian clearance): at least the crossing length at
    /// [`PedestrianTiming::WALKING_SPEED_CM_S`].
    pub flashing_dont_walk: Millis,
    /// Buffer after the flashing don't-walk before a conflicting green (the pedestrian's red
    /// clearance).
    pub red_clearance: Millis,
    /// Length of the crosswalk, curb to curb.
    pub crossing_length: Centimetres,
}

impl PedestrianTiming {
    /// The shortest walk: 7 s (MUTCD 4E.06).
    pub const MIN_WALK: Millis = Millis(7000);

    /// The walking speed that sizes the clearance: 3.5 ft/s = 1.07 m/s (MUTCD 4E.06).
    pub const WALKING_SPEED_CM_S: u32 = 107;

    /// True when the walk is at least [`PedestrianTiming::MIN_WALK`].
    #[must_use]
    pub const fn walk_is_long_enough(&self) -> bool {
        self.walk.0 >= PedestrianTiming::MIN_WALK.0
    }

    /// True when the flashing don't-walk is not zero and lets a pedestrian who left at the end
    /// of the walk cross the whole length at 1.07 m/s.
    #[must_use]
    pub const fn clearance_is_long_enough(&self) -> bool {
        // fdw_ms / 1000 ≥ length_cm / 107, in integers.
        self.flashing_dont_walk.0 > 0
            && self.flashing_dont_walk.0 as u64 * PedestrianTiming::WALKING_SPEED_CM_S as u64
                >= self.crossing_length.0 as u64 * 1000
    }
}

/// What a group shows in flash mode (start-up, a monitor trip, a night program).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FlashMode {
    /// Flashing red (vehicle groups: the side street, or every group).
    Red,
    /// Flashing yellow (vehicle groups: the main street).
    Yellow,
    /// Dark: the only flash mode of a pedestrian group.
    Dark,
}

impl FlashMode {
    /// The indication shown in this flash mode.
    #[must_use]
    pub const fn indication(self) -> Indication {
        match self {
            FlashMode::Red => Indication::FlashingRed,
            FlashMode::Yellow => Indication::FlashingYellow,
            FlashMode::Dark => Indication::Dark,
        }
    }
}

impl SignalGroup {
    /// A vehicle group with `yellow` and `red_clearance`, no red-yellow, a green-ball permissive
    /// display and flashing red.
    #[must_use]
    pub const fn vehicle(yellow: Millis, red_clearance: Millis) -> SignalGroup {
        SignalGroup {
            kind: GroupKind::Vehicle(VehicleTiming {
                yellow,
                red_clearance,
                red_yellow: None,
                permissive_display: PermissiveDisplay::Green,
            }),
            flash: FlashMode::Red,
        }
    }

    /// A pedestrian group, dark in flash mode.
    #[must_use]
    pub const fn pedestrian(timing: PedestrianTiming) -> SignalGroup {
        SignalGroup { kind: GroupKind::Pedestrian(timing), flash: FlashMode::Dark }
    }

    /// True for a pedestrian group.
    #[must_use]
    pub const fn is_pedestrian(&self) -> bool {
        matches!(self.kind, GroupKind::Pedestrian(_))
    }

    /// The clearance that ends every go: the yellow of a vehicle group, the flashing
    /// don't-walk of a pedestrian group. No conflicting green may start before it is over.
    #[must_use]
    pub const fn clearance(&self) -> Millis {
        match self.kind {
            GroupKind::Vehicle(v) => v.yellow,
            GroupKind::Pedestrian(p) => p.flashing_dont_walk,
        }
    }

    /// The red clearance after [`SignalGroup::clearance`].
    #[must_use]
    pub const fn red_clearance(&self) -> Millis {
        match self.kind {
            GroupKind::Vehicle(v) => v.red_clearance,
            GroupKind::Pedestrian(p) => p.red_clearance,
        }
    }

    /// True when the flash mode suits the kind: dark for pedestrians, flashing red or yellow for
    /// vehicles (a dark vehicle head reads as a failed one).
    #[must_use]
    pub const fn flash_mode_suits_kind(&self) -> bool {
        matches!(
            (self.kind, self.flash),
            (GroupKind::Pedestrian(_), FlashMode::Dark)
                | (GroupKind::Vehicle(_), FlashMode::Red | FlashMode::Yellow)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crossing(walk: u32, fdw: u32, length_cm: u16) -> PedestrianTiming {
        PedestrianTiming {
            walk: Millis(walk),
            flashing_dont_walk: Millis(fdw),
            red_clearance: Millis(3000),
            crossing_length: Centimetres(length_cm),
        }
    }

    #[test]
    fn pedestrian_clearance_is_the_crossing_at_one_point_zero_seven_metres_a_second() {
        // 16 m at 1.07 m/s is 14.95 s.
        assert!(crossing(7000, 15_000, 1600).clearance_is_long_enough());
        assert!(!crossing(7000, 14_900, 1600).clearance_is_long_enough());
        assert!(crossing(7000, 14_954, 1600).clearance_is_long_enough());
        assert!(!crossing(7000, 14_953, 1600).clearance_is_long_enough());
        assert!(!crossing(7000, 0, 0).clearance_is_long_enough(), "a clearance is never zero");
    }

    #[test]
    fn walk_is_at_least_seven_seconds() {
        assert!(crossing(7000, 15_000, 1600).walk_is_long_enough());
        assert!(!crossing(6900, 15_000, 1600).walk_is_long_enough());
    }

    #[test]
    fn flash_modes_suit_their_kind() {
        let mut car = SignalGroup::vehicle(Millis(3000), Millis(1000));
        assert!(car.flash_mode_suits_kind());
        car.flash = FlashMode::Dark;
        assert!(!car.flash_mode_suits_kind());
        let mut walker = SignalGroup::pedestrian(crossing(7000, 15_000, 1600));
        assert!(walker.flash_mode_suits_kind());
        walker.flash = FlashMode::Red;
        assert!(!walker.flash_mode_suits_kind());
    }
}
