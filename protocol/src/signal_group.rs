//! Signal groups and lamp aspects as the wire carries them.
//!
//! The codes are those of `sotl_firmware::Aspect::code()` and the group order that of
//! `sotl_firmware::Group` (`A` horizontal road, `B` vertical road); `C`, `D` leave room for
//! intersections with more signal groups (e.g. protected turns). The protocol does not depend on
//! the firmware crate (the firmware may depend on the protocol); a test checks the codes agree.

/// A signal group slot in a frame, `A..=D` (index `0..=3`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Group {
    /// Group A: the horizontal road's approach (east-west), `sotl_firmware::Group::A`.
    A = 0,
    /// Group B: the vertical road's approach (north-south), `sotl_firmware::Group::B`.
    B = 1,
    /// Group C (spare).
    C = 2,
    /// Group D (spare).
    D = 3,
}

impl Group {
    /// All four slots, in index order.
    pub const ALL: [Group; 4] = [Group::A, Group::B, Group::C, Group::D];

    /// The slot index, `0..=3`.
    #[must_use]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The group with slot index `index`, `None` when `index > 3`.
    #[must_use]
    pub const fn from_index(index: usize) -> Option<Group> {
        match index {
            0 => Some(Group::A),
            1 => Some(Group::B),
            2 => Some(Group::C),
            3 => Some(Group::D),
            _ => None,
        }
    }
}

/// The aspect a signal group shows, a 2-bit code on the wire.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Aspect {
    /// Stop (code 0; also what unused group slots carry).
    #[default]
    Red = 0,
    /// Clear the intersection: red follows (code 1).
    Yellow = 1,
    /// Go (code 2).
    Green = 2,
    /// Fail-safe: all heads flash red (code 3).
    FlashingRed = 3,
}

impl Aspect {
    /// The wire code, `0..=3` (as `sotl_firmware::Aspect::code()`).
    #[must_use]
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The aspect of the low two bits of `bits` (total: every 2-bit value is an aspect).
    #[must_use]
    pub const fn from_bits(bits: u8) -> Aspect {
        match bits & 0b11 {
            0 => Aspect::Red,
            1 => Aspect::Yellow,
            2 => Aspect::Green,
            _ => Aspect::FlashingRed,
        }
    }

    /// The aspect with code `code`, `None` when `code > 3`.
    #[must_use]
    pub const fn from_code(code: u8) -> Option<Aspect> {
        if code <= 3 { Some(Aspect::from_bits(code)) } else { None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn test_codes_match_firmware() {
        use sotl_firmware::Aspect as Fw;
        for (fw, ours) in [
            (Fw::Red, Aspect::Red),
            (Fw::Yellow, Aspect::Yellow),
            (Fw::Green, Aspect::Green),
            (Fw::FlashingRed, Aspect::FlashingRed),
        ] {
            assert_eq!(fw.code(), ours.code());
            assert_eq!(Aspect::from_code(fw.code()), Some(ours));
        }
        assert_eq!(Aspect::from_code(4), None);
        assert_eq!(sotl_firmware::Group::ALL.len(), 2);
        assert_eq!(Group::from_index(4), None);
        assert_eq!(Group::from_index(Group::D.index()), Some(Group::D));
    }
}
