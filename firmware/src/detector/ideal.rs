//! Ideal zone input: exact counts, as the paper's model has them.

use crate::demand::ApproachDemand;
use crate::detector::ApproachSensor;

/// Exact zone counts set by the caller each tick (a simulator that knows every vehicle).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct IdealApproach {
    counts: ApproachDemand,
}

impl IdealApproach {
    /// Sets this tick's exact counts.
    pub const fn set(&mut self, counts: ApproachDemand) {
        self.counts = counts;
    }
}

impl ApproachSensor for IdealApproach {
    fn demand(&self) -> ApproachDemand {
        self.counts
    }
}
