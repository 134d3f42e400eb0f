//! What one signal group's head shows: every aspect a vehicle or pedestrian head of a site can
//! display, wider than the two-group [`crate::Aspect`] (which stays the paper crossing's).

/// One signal indication (MUTCD's word for what a head shows).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Indication {
    /// Vehicle: stop.
    Red,
    /// Vehicle, European sites: red and yellow together, green follows.
    RedYellow,
    /// Vehicle: go (protected, or permissive when the group yields to a permissive partner).
    Green,
    /// Vehicle: the green is ending, red follows.
    Yellow,
    /// Vehicle: a flashing-yellow-arrow left turn, allowed to turn after yielding.
    FlashingYellow,
    /// Vehicle, flash mode: stop, then proceed with caution.
    FlashingRed,
    /// Pedestrian: walk.
    Walk,
    /// Pedestrian: finish crossing, do not start (the pedestrian clearance).
    FlashingDontWalk,
    /// Pedestrian: do not walk.
    DontWalk,
    /// No lamp lit (pedestrian heads in flash mode).
    Dark,
}

impl Indication {
    /// True for the indications that let traffic enter the conflict area: green, yellow,
    /// flashing yellow, walk and flashing don't-walk (pedestrians already crossing).
    #[must_use]
    pub const fn lets_traffic_in(self) -> bool {
        matches!(
            self,
            Indication::Green
                | Indication::Yellow
                | Indication::FlashingYellow
                | Indication::Walk
                | Indication::FlashingDontWalk
        )
    }
}
