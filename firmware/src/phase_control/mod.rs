//! The phase controller: every method over the phases of any validated site, with signal
//! timing safe by construction.
//!
//! - [`PhaseProgram`]: a validated [`crate::site::Intersection`] in ticks (groups' times,
//!   intergreens, forbidden pairs, phases);
//! - [`PhaseTiming`]: the only code that changes a site's lamps. A method names the next phase,
//!   nothing else; the timing drives each group through its sequence and holds every
//!   intergreen, minimum green, walk and clearance (see its module docs);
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
