//! The choice of the next phase once a demand method ends a green.
//!
//! - [`PhaseOrder::CyclicSkipping`] (`order = "cyclic"`): the first phase after the green one in
//!   list order, round and round, that has demand; phases without demand are skipped.
//! - [`PhaseOrder::DemandDriven`] (`order = "demand"`): the waiting phase with the largest
//!   pressure (the sotl family: its `κ`; cut-off: its queue), ties to the one that comes first
//!   after the green phase in list order; a phase without demand is never chosen.
//!
//! When no phase has demand (a threshold `θ = 0` ends greens with nothing waiting), the next
//! phase in list order follows.

use crate::site::{PhaseId, PhaseOrder};

/// The next phase after `green` among `count` phases, by `order`; `demand(k)` says whether
/// phase `k` has demand, `pressure(k)` how much. `None` when the site has a single phase.
#[must_use]
pub fn next_phase(
    order: PhaseOrder,
    green: PhaseId,
    count: usize,
    demand: impl Fn(PhaseId) -> bool,
    pressure: impl Fn(PhaseId) -> u32,
) -> Option<PhaseId> {
    if count < 2 {
        return None;
    }
    let after = |step: usize| PhaseId(u8::try_from((green.index() + step) % count).unwrap_or(0));
    let chosen = match order {
        PhaseOrder::CyclicSkipping => (1..count).map(after).find(|k| demand(*k)),
        // `max_by_key` keeps the last of equal keys, so walk the cycle backwards.
        PhaseOrder::DemandDriven => {
            (1..count).rev().map(after).filter(|k| demand(*k)).max_by_key(|k| pressure(*k))
        }
    };
    Some(chosen.unwrap_or(after(1)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cyclic_order_skips_phases_without_demand() {
        let demand = |k: PhaseId| k.0 == 0 || k.0 == 3;
        assert_eq!(next_phase(PhaseOrder::CyclicSkipping, PhaseId(0), 4, demand, |_| 0), Some(PhaseId(3)));
        assert_eq!(next_phase(PhaseOrder::CyclicSkipping, PhaseId(3), 4, demand, |_| 0), Some(PhaseId(0)));
        assert_eq!(next_phase(PhaseOrder::CyclicSkipping, PhaseId(1), 4, |_| false, |_| 0), Some(PhaseId(2)));
    }

    #[test]
    fn demand_order_takes_the_largest_pressure_ties_to_the_next_in_order() {
        let pressure = |k: PhaseId| [5, 9, 2, 9][k.index()];
        assert_eq!(next_phase(PhaseOrder::DemandDriven, PhaseId(0), 4, |_| true, pressure), Some(PhaseId(1)));
        assert_eq!(next_phase(PhaseOrder::DemandDriven, PhaseId(2), 4, |_| true, pressure), Some(PhaseId(3)));
        assert_eq!(next_phase(PhaseOrder::DemandDriven, PhaseId(3), 4, |_| true, pressure), Some(PhaseId(1)));
        let only_two = |k: PhaseId| k.0 == 2;
        assert_eq!(next_phase(PhaseOrder::DemandDriven, PhaseId(3), 4, only_two, pressure), Some(PhaseId(2)));
    }

    #[test]
    fn a_single_phase_site_has_no_next_phase() {
        assert_eq!(next_phase(PhaseOrder::CyclicSkipping, PhaseId(0), 1, |_| true, |_| 1), None);
    }
}
