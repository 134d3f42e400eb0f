//! What a controller reads of one approach each tick: vehicle counts of its detection zones.
//!
//! Both detector front ends produce it: [`crate::detector::IdealApproach`] (exact counts, as the
//! paper's model has them) and [`crate::detector::LoopApproach`] (counts derived from inductive
//! loops). The controller cannot tell which one fed it.

use crate::group::PerGroup;

/// Vehicle counts of one approach's detection zones on one tick.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ApproachDemand {
    /// Vehicles in the approach zone, moving or stopped; summed into `κ` every tick the
    /// approach is red.
    pub approaching: u16,
    /// Vehicles within `ω` patches of the stop line, moving or stopped: `n_ω` of the platoon rule.
    pub near: u16,
    /// Vehicles standing in the queue (a lower bound when derived from queue loops); cut-off
    /// switches when the red approach's count reaches `λ`.
    pub stopped: u16,
}

/// The demand of both signal groups' approaches.
pub type Demand = PerGroup<ApproachDemand>;
