//! Sensing: inductive loops, detection zones, and ideal zone counts behind one interface.
//!
//! A controller never sees vehicle positions, only an [`ApproachDemand`](crate::ApproachDemand)
//! per approach. [`ApproachSensor`] is the interface both front ends implement.

pub mod ideal;

pub use ideal::IdealApproach;

use crate::demand::ApproachDemand;

/// A source of one approach's demand, read once per control tick.
pub trait ApproachSensor {
    /// This tick's vehicle counts.
    fn demand(&self) -> ApproachDemand;
}
