//! Detectors of a site: inductive loops per lane and pedestrian push buttons, each assigned to
//! the signal group whose demand it reports.

use crate::site::ids::GroupId;
use crate::site::length::Centimetres;

/// One detector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Detector {
    /// Where it sits and what it reports.
    pub kind: DetectorKind,
    /// The group it reports for: a vehicle group for loops, a pedestrian group for push buttons.
    pub group: GroupId,
    /// The lane, counted from the curb (1 is the curb lane); 0 for a push button.
    pub lane: u8,
}

/// Where a detector sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DetectorKind {
    /// A presence loop at the stop line (vehicles out of the approach zone, the queue's head).
    StopLine,
    /// A counting loop `distance` upstream of the stop line (vehicles into a zone, a queue
    /// reaching back to it).
    Advance {
        /// Distance upstream of the stop line.
        distance: Centimetres,
    },
    /// A counting loop `distance` downstream of the intersection on the group's exit (spillback,
    /// exit counts).
    Exit {
        /// Distance downstream of the intersection.
        distance: Centimetres,
    },
    /// A pedestrian push button: a call for its pedestrian group.
    PushButton,
}

impl DetectorKind {
    /// True for the kinds that sense vehicles (every kind but [`DetectorKind::PushButton`]).
    #[must_use]
    pub const fn senses_vehicles(self) -> bool {
        !matches!(self, DetectorKind::PushButton)
    }
}
