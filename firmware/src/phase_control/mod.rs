//! The phase controller: every method over the phases of any validated site, with signal
//! timing safe by construction.
//!
//! - [`PhaseProgram`]: a validated [`crate::site::Intersection`] in ticks (groups' times,
//!   intergreens, forbidden pairs, phases);
//! - [`PhaseTiming`]: the only code that changes a site's lamps. A method names the next phase,
//!   nothing else; the timing drives each group through its sequence and holds every
//!   intergreen, minimum green, walk and clearance (see its module docs); a reset's
//!   [`PhaseTiming::clear`] cuts a green or walk short but still holds every clearance and
//!   intergreen;
//! - [`SiteDemand`]: one tick of detector input, zone counts per group and push buttons;
//! - [`WaitingDemand`]: what the demand methods read of it, per waiting phase;
//! - [`PhaseCycle`]: the fixed-time methods' cycle over the phases, with splits and an offset;
//! - [`PhaseSotl`]: `κ` per waiting phase for the sotl family;
//! - [`next_phase()`]: the choice of the next phase by the site's [`crate::site::PhaseOrder`];
//! - [`PhaseController`]: one site, one method.
//!
//! On the paper's two-phase site (`firmware/sites/paper.toml`) the phase controller shows
//! exactly the lamps of the two-group [`crate::Controller`], tick for tick, for every method;
//! `firmware/tests/phase_paper_equivalence.rs` checks it.

//!
//! ## Example
//! ```
//! use sotl_firmware::site::*;
//! use sotl_firmware::{ApproachDemand, FixedRng, Instant, Method, Params, PhaseController, SiteDemand};
//! // Two conflicting groups, a 3 s yellow and a 2 s red clearance: intergreens of 5 ticks.
//! let mut site: Intersection = Intersection::new(TickLength::PAPER);
//! let main = site.add_group(SignalGroup::vehicle(Millis(3000), Millis(2000)))?;
//! let side = site.add_group(SignalGroup::vehicle(Millis(3000), Millis(2000)))?;
//! site.set_conflict_pair(main, side, Conflict::Forbidden)?;
//! site.fill_intergreens_from_clearances()?;
//! for group in [main, side] {
//!     let groups = GroupSet::EMPTY.with(group).ok_or(SiteError::UnknownGroup(group))?;
//!     site.add_phase(Phase { groups, min_green: Millis(10_000), max_green: None })?;
//! }
//! let mut c: PhaseController =
//!     PhaseController::new(Method::SotlRequest, Params::PAPER, &site, Default::default(), Instant(0), &mut FixedRng(0))
//!         .map_err(|_| SiteError::NoGroups)?;
//! // Ten cars wait at the side street: κ reaches θ = 41 on tick 4, the minimum green holds
//! // the main street's green to tick 10, then 3 ticks of yellow and 2 of red clearance.
//! let cars = SiteDemand::NONE.with_group(side, ApproachDemand { approaching: 10, ..Default::default() });
//! let lamps: Vec<_> = (0..16).map(|t| c.step(Instant(t), &cars)).collect();
//! assert_eq!(lamps[9].get(main), Some(Indication::Green));
//! assert_eq!(lamps[10].get(main), Some(Indication::Yellow));
//! assert_eq!(lamps[13].get(main), Some(Indication::Red));
//! assert_eq!(lamps[14].get(side), Some(Indication::Red));
//! assert_eq!(lamps[15].get(side), Some(Indication::Green));
//! # Ok::<(), SiteError>(())
//! ```

pub mod group_signal;
pub mod next_phase;
pub mod phase_controller;
pub mod phase_cycle;
pub mod phase_sotl;
pub mod phase_timing;
pub mod program;
pub mod site_demand;
pub mod waiting_demand;

#[cfg(test)]
mod tests;

pub use group_signal::{GroupSignal, Stage};
pub use next_phase::next_phase;
pub use phase_controller::{PhaseController, PhaseControllerError};
pub use phase_cycle::{CycleError, CyclePosition, PhaseCycle};
pub use phase_sotl::PhaseSotl;
pub use phase_timing::{PhaseLamps, PhaseState, PhaseTiming};
pub use program::{GroupTimes, PhaseProgram, PhaseTimes};
pub use site_demand::SiteDemand;
pub use waiting_demand::WaitingDemand;
