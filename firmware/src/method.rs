//! The seven control methods of the paper and the names users type and read.

use core::fmt;
use core::str::FromStr;

/// A control method of Gershenson (2005).
///
/// The names (`marching`, `optim`, `sotl-request`, `sotl-phase`, `sotl-platoon`, `cut-off`,
/// `no-corr`) are the only spelling used in the CLI, CSV files and plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Method {
    /// All intersections in step on a global fixed-time plan of period `p`.
    Marching,
    /// Fixed-time green wave to the south-east: offsets `round((2r + x - y) / 4)`.
    Optim,
    /// Switch when `κ ≥ θ`; no clock, no minimum green.
    SotlRequest,
    /// sotl-request, but no change while `φ < φ_min`.
    SotlPhase,
    /// sotl-phase, and hold the green while `0 < n_ω ≤ μ` (do not cut a short platoon).
    SotlPlatoon,
    /// Switch when `λ` cars stand on the red approach (after a configurable minimum green).
    CutOff,
    /// Fixed-time with a random offset per intersection: no correlation between intersections.
    NoCorr,
}

impl Method {
    /// Every method, in the paper's order.
    pub const ALL: [Method; 7] = [
        Method::Marching,
        Method::Optim,
        Method::SotlRequest,
        Method::SotlPhase,
        Method::SotlPlatoon,
        Method::CutOff,
        Method::NoCorr,
    ];

    /// The method's name as users type and read it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Method::Marching => "marching",
            Method::Optim => "optim",
            Method::SotlRequest => "sotl-request",
            Method::SotlPhase => "sotl-phase",
            Method::SotlPlatoon => "sotl-platoon",
            Method::CutOff => "cut-off",
            Method::NoCorr => "no-corr",
        }
    }

    /// The method's code on the wire (0..=6, the index in [`Method::ALL`]).
    #[must_use]
    pub const fn code(self) -> u8 {
        self as u8
    }

    /// The method with wire code `code`, or `None` when `code > 6`.
    #[must_use]
    pub const fn from_code(code: u8) -> Option<Method> {
        match code {
            0 => Some(Method::Marching),
            1 => Some(Method::Optim),
            2 => Some(Method::SotlRequest),
            3 => Some(Method::SotlPhase),
            4 => Some(Method::SotlPlatoon),
            5 => Some(Method::CutOff),
            6 => Some(Method::NoCorr),
            _ => None,
        }
    }

    /// True for the methods that follow a fixed-time plan rather than detector demand.
    #[must_use]
    pub const fn is_fixed_time(self) -> bool {
        matches!(self, Method::Marching | Method::Optim | Method::NoCorr)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A method name that is not one of the seven.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct UnknownMethod;

impl fmt::Display for UnknownMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(
            "unknown method; expected one of marching, optim, sotl-request, sotl-phase, \
             sotl-platoon, cut-off, no-corr",
        )
    }
}

impl core::error::Error for UnknownMethod {}

impl FromStr for Method {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Method, UnknownMethod> {
        Method::ALL.into_iter().find(|m| m.name() == s).ok_or(UnknownMethod)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_codes_are_indices() {
        for (i, m) in Method::ALL.into_iter().enumerate() {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
            assert_eq!(usize::from(m.code()), i);
            assert_eq!(Method::from_code(m.code()), Some(m));
        }
        assert_eq!(Method::from_code(7), None);
        assert_eq!("sotl_platoon".parse::<Method>(), Err(UnknownMethod));
        assert_eq!("".parse::<Method>(), Err(UnknownMethod));
    }
}
