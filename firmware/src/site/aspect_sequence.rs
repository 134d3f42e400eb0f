//! The order in which a signal group's indications may follow one another.
//!
//! - vehicle: red → green → yellow → red; with red-yellow, red → red-yellow → green;
//! - flashing-yellow-arrow vehicle group: also red → flashing yellow (permissive go),
//!   flashing yellow → green (permissive to protected), yellow → flashing yellow (protected to
//!   permissive) and flashing yellow → yellow;
//! - pedestrian: don't-walk → walk → flashing don't-walk → don't-walk;
//! - flash mode: any indication may drop into the group's flash indication (a fault must never
//!   wait); flash is left only to the sequence's stop (red, don't-walk), and a flashing yellow
//!   group goes there through a steady yellow.
//!
//! Staying on the same indication is always allowed. Durations are not checked here: the site's
//! times say how long each indication lasts.

use crate::site::indication::Indication;
use crate::site::signal_group::{FlashMode, GroupKind, PermissiveDisplay, SignalGroup};

impl SignalGroup {
    /// The indication the group rests in when it is not served: red or don't-walk.
    #[must_use]
    pub const fn stop_indication(&self) -> Indication {
        match self.kind {
            GroupKind::Vehicle(_) => Indication::Red,
            GroupKind::Pedestrian(_) => Indication::DontWalk,
        }
    }

    /// The protected go: green or walk.
    #[must_use]
    pub const fn go_indication(&self) -> Indication {
        match self.kind {
            GroupKind::Vehicle(_) => Indication::Green,
            GroupKind::Pedestrian(_) => Indication::Walk,
        }
    }

    /// The indication that ends a go: yellow or flashing don't-walk.
    #[must_use]
    pub const fn clearance_indication(&self) -> Indication {
        match self.kind {
            GroupKind::Vehicle(_) => Indication::Yellow,
            GroupKind::Pedestrian(_) => Indication::FlashingDontWalk,
        }
    }

    /// True when this group may show `to` on the tick after `from`.
    #[must_use]
    pub const fn may_follow(&self, from: Indication, to: Indication) -> bool {
        let flash = self.flash.indication() as u8;
        from as u8 == to as u8
            || to as u8 == flash
            || (from as u8 == flash && leaves_flash(self.flash, self.stop_indication(), to))
            || self.in_sequence(from, to)
    }

    /// True when `to` is the next step after `from` in the group's stop-and-go sequence.
    const fn in_sequence(&self, from: Indication, to: Indication) -> bool {
        match self.kind {
            GroupKind::Pedestrian(_) => matches!(
                (from, to),
                (Indication::DontWalk, Indication::Walk)
                    | (Indication::Walk, Indication::FlashingDontWalk)
                    | (Indication::FlashingDontWalk, Indication::DontWalk)
            ),
            GroupKind::Vehicle(v) => {
                let steady = match v.red_yellow {
                    Some(_) => matches!(
                        (from, to),
                        (Indication::Red, Indication::RedYellow) | (Indication::RedYellow, Indication::Green)
                    ),
                    None => matches!((from, to), (Indication::Red, Indication::Green)),
                };
                let common = matches!(
                    (from, to),
                    (Indication::Green, Indication::Yellow) | (Indication::Yellow, Indication::Red)
                );
                let arrow = matches!(v.permissive_display, PermissiveDisplay::FlashingYellowArrow)
                    && matches!(
                        (from, to),
                        (Indication::Red, Indication::FlashingYellow)
                            | (Indication::FlashingYellow, Indication::Green)
                            | (Indication::Yellow, Indication::FlashingYellow)
                            | (Indication::FlashingYellow, Indication::Yellow)
                    );
                steady || common || arrow
            }
        }
    }
}

/// Leaving flash: straight to the stop indication, except that a flashing yellow is first
/// followed by a steady yellow (a change from flashing yellow to red goes through steady yellow).
const fn leaves_flash(flash: FlashMode, stop: Indication, to: Indication) -> bool {
    match flash {
        FlashMode::Yellow => matches!(to, Indication::Yellow),
        FlashMode::Red | FlashMode::Dark => to as u8 == stop as u8,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::site::length::Centimetres;
    use crate::site::signal_group::{PedestrianTiming, VehicleTiming};
    use crate::site::time_base::Millis;
    use Indication::*;

    fn vehicle(red_yellow: bool, display: PermissiveDisplay) -> SignalGroup {
        SignalGroup {
            kind: GroupKind::Vehicle(VehicleTiming {
                yellow: Millis(3000),
                red_clearance: Millis(1000),
                red_yellow: if red_yellow { Some(Millis(1000)) } else { None },
                permissive_display: display,
            }),
            flash: FlashMode::Red,
        }
    }

    #[test]
    fn a_vehicle_group_goes_red_green_yellow_red_and_never_green_to_red() {
        let g = vehicle(false, PermissiveDisplay::Green);
        assert!(g.may_follow(Red, Green) && g.may_follow(Green, Yellow) && g.may_follow(Yellow, Red));
        assert!(!g.may_follow(Green, Red));
        assert!(!g.may_follow(Red, Yellow));
        assert!(!g.may_follow(Red, RedYellow));
        assert!(!g.may_follow(Red, Walk));
    }

    #[test]
    fn a_european_group_shows_red_yellow_before_every_green() {
        let g = vehicle(true, PermissiveDisplay::Green);
        assert!(g.may_follow(Red, RedYellow) && g.may_follow(RedYellow, Green));
        assert!(!g.may_follow(Red, Green));
        assert!(!g.may_follow(RedYellow, Yellow));
    }

    #[test]
    fn a_flashing_yellow_arrow_goes_protected_to_permissive_through_a_steady_yellow() {
        let g = vehicle(false, PermissiveDisplay::FlashingYellowArrow);
        assert!(g.may_follow(Red, FlashingYellow));
        assert!(g.may_follow(FlashingYellow, Green));
        assert!(g.may_follow(Yellow, FlashingYellow));
        assert!(!g.may_follow(Green, FlashingYellow));
        assert!(!vehicle(false, PermissiveDisplay::Green).may_follow(Red, FlashingYellow));
    }

    #[test]
    fn a_pedestrian_group_goes_walk_flashing_dont_walk_dont_walk() {
        let g = SignalGroup::pedestrian(PedestrianTiming {
            walk: Millis(7000),
            flashing_dont_walk: Millis(10_000),
            red_clearance: Millis(3000),
            crossing_length: Centimetres(1000),
        });
        assert!(g.may_follow(DontWalk, Walk) && g.may_follow(Walk, FlashingDontWalk));
        assert!(g.may_follow(FlashingDontWalk, DontWalk));
        assert!(!g.may_follow(Walk, DontWalk));
        assert!(!g.may_follow(DontWalk, FlashingDontWalk));
        assert!(g.may_follow(Walk, Dark) && g.may_follow(Dark, DontWalk) && !g.may_follow(Dark, Walk));
    }

    #[test]
    fn flash_is_entered_from_anywhere_and_left_only_to_the_stop() {
        let red = vehicle(false, PermissiveDisplay::Green);
        assert!(red.may_follow(Green, FlashingRed));
        assert!(red.may_follow(FlashingRed, Red));
        assert!(!red.may_follow(FlashingRed, Green));
        let yellow = SignalGroup { flash: FlashMode::Yellow, ..red };
        assert!(yellow.may_follow(Green, FlashingYellow));
        assert!(yellow.may_follow(FlashingYellow, Yellow));
        assert!(!yellow.may_follow(FlashingYellow, Red));
    }
}
