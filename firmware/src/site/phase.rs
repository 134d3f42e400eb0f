//! Phases (stages): sets of groups shown green together, and the order they are served in.

use crate::site::group_set::GroupSet;
use crate::site::time_base::Millis;

/// One phase: groups with no forbidden pair among them (permissive pairs are allowed), shown
/// green together for at least `min_green` and, once another phase has demand, at most
/// `max_green`.
///
/// A group in several phases is an *overlap* (NEMA's overlap with those parent phases): it
/// stays green across a change between two phases that both hold it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Phase {
    /// The groups that are green in this phase.
    pub groups: GroupSet,
    /// Minimum green (at least one tick).
    pub min_green: Millis,
    /// Maximum green once another phase has demand; `None` is unbounded (the paper's methods).
    pub max_green: Option<Millis>,
}

/// How the next phase is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PhaseOrder {
    /// The phases in the order they are listed, round and round, skipping a phase without
    /// demand.
    #[default]
    CyclicSkipping,
    /// The next phase is the one with the most demand, whatever the list order.
    DemandDriven,
}
