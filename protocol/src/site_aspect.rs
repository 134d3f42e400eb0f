//! [`SiteAspect`]: what one signal group of a site shows, a 4-bit code on the wire.
//!
//! The variants are those of `sotl_firmware::site::Indication` (a test checks they agree). Codes
//! `0..=3` are the two-group [`crate::Aspect`] codes (red, yellow, green, flashing red), so a
//! paper-crossing aspect keeps its number; codes `10..=15` are undefined and rejected.

/// One signal indication of a site's vehicle or pedestrian head.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SiteAspect {
    /// Vehicle: stop (code 0).
    #[default]
    Red = 0,
    /// Vehicle: the green is ending, red follows (code 1).
    Yellow = 1,
    /// Vehicle: go (code 2).
    Green = 2,
    /// Vehicle, flash mode or fail-safe: stop, then proceed with caution (code 3).
    FlashingRed = 3,
    /// Vehicle, European sites: red and yellow together, green follows (code 4).
    RedYellow = 4,
    /// Vehicle: flashing-yellow-arrow left turn, turn after yielding (code 5).
    FlashingYellow = 5,
    /// No lamp lit (pedestrian heads in flash mode; slots past the site's last group) (code 6).
    Dark = 6,
    /// Pedestrian: walk (code 7).
    Walk = 7,
    /// Pedestrian: finish crossing, do not start (code 8).
    FlashingDontWalk = 8,
    /// Pedestrian: do not walk (code 9).
    DontWalk = 9,
}

impl SiteAspect {
    /// Every aspect, in code order.
    pub const ALL: [SiteAspect; 10] = [
        SiteAspect::Red,
        SiteAspect::Yellow,
        SiteAspect::Green,
        SiteAspect::FlashingRed,
        SiteAspect::RedYellow,
        SiteAspect::FlashingYellow,
        SiteAspect::Dark,
        SiteAspect::Walk,
        SiteAspect::FlashingDontWalk,
        SiteAspect::DontWalk,
    ];

    /// The wire code, `0..=9`.
    #[must_use]
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The aspect with code `code`, `None` for an undefined code (`10..=15` and above).
    #[must_use]
    pub const fn from_code(code: u8) -> Option<SiteAspect> {
        match code {
            0 => Some(SiteAspect::Red),
            1 => Some(SiteAspect::Yellow),
            2 => Some(SiteAspect::Green),
            3 => Some(SiteAspect::FlashingRed),
            4 => Some(SiteAspect::RedYellow),
            5 => Some(SiteAspect::FlashingYellow),
            6 => Some(SiteAspect::Dark),
            7 => Some(SiteAspect::Walk),
            8 => Some(SiteAspect::FlashingDontWalk),
            9 => Some(SiteAspect::DontWalk),
            _ => None,
        }
    }

    /// The name in `sotl.dbc`'s value table.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            SiteAspect::Red => "red",
            SiteAspect::Yellow => "yellow",
            SiteAspect::Green => "green",
            SiteAspect::FlashingRed => "flashing-red",
            SiteAspect::RedYellow => "red-yellow",
            SiteAspect::FlashingYellow => "flashing-yellow",
            SiteAspect::Dark => "dark",
            SiteAspect::Walk => "walk",
            SiteAspect::FlashingDontWalk => "flashing-dont-walk",
            SiteAspect::DontWalk => "dont-walk",
        }
    }
}

impl From<crate::Aspect> for SiteAspect {
    fn from(aspect: crate::Aspect) -> SiteAspect {
        match aspect {
            crate::Aspect::Red => SiteAspect::Red,
            crate::Aspect::Yellow => SiteAspect::Yellow,
            crate::Aspect::Green => SiteAspect::Green,
            crate::Aspect::FlashingRed => SiteAspect::FlashingRed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_firmware_indication_has_a_wire_aspect_of_the_same_name() {
        use sotl_firmware::site::Indication as I;
        let all = [
            I::Red,
            I::RedYellow,
            I::Green,
            I::Yellow,
            I::FlashingYellow,
            I::FlashingRed,
            I::Walk,
            I::FlashingDontWalk,
            I::DontWalk,
            I::Dark,
        ];
        assert_eq!(all.len(), SiteAspect::ALL.len());
        for indication in all {
            let name = format!("{indication:?}");
            assert!(SiteAspect::ALL.iter().any(|a| format!("{a:?}") == name), "{name} has no wire code");
        }
    }

    #[test]
    fn codes_round_trip_and_the_two_group_codes_keep_their_numbers() {
        for (i, a) in (0u8..).zip(SiteAspect::ALL) {
            assert_eq!((a.code(), SiteAspect::from_code(i)), (i, Some(a)));
        }
        for code in 10..=255 {
            assert_eq!(SiteAspect::from_code(code), None);
        }
        for two in
            [crate::Aspect::Red, crate::Aspect::Yellow, crate::Aspect::Green, crate::Aspect::FlashingRed]
        {
            assert_eq!(SiteAspect::from(two).code(), two.code());
        }
    }
}
