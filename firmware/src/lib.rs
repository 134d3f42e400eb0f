//! # sotl-firmware: self-organizing traffic-light controllers
//!
//! Every control method of C. Gershenson, *Self-Organizing Traffic Lights* (Complex Systems 16,
//! 2005) as a `no_std`, fixed-memory, sans-IO state machine: the caller passes time and detector
//! readings in and gets lamp states out. No clock, no heap, no global state.
//!
//! ## Layers
//! - [`time`]: [`Instant`] and [`Ticks`], passed in by the caller.
//! - [`detector`]: inductive loops ([`detector::LoopDetector`]) and detection zones, or ideal
//!   zone counts, producing an [`ApproachDemand`] per approach.
//! - [`methods`]: the seven rules (`marching optim sotl-request sotl-phase sotl-platoon
//!   cut-off no-corr`), which only decide *when* a green ends.
//! - [`params`]: [`Params`] (the paper's profile, `Params::PAPER`) and [`field_timing`]: the
//!   real-world profile in seconds ([`FieldTiming`]: ITE yellow, all-red, min/max green).
//! - [`signal`]: [`SignalTiming`], the only thing that changes lamps: green → yellow →
//!   all-red → other green, never two groups permissive.
//! - [`Controller`]: one intersection, a method and its timing.
//! - [`site`]: a real intersection ([`site::Intersection`]): signal groups, conflict and
//!   intergreen matrices, phases and detectors, validated.
//! - [`phase_control`]: [`PhaseController`], every method over the phases of any validated
//!   site. Its [`phase_control::PhaseTiming`] is the only code that changes a site's lamps: a
//!   method names the next phase, the timing holds every intergreen, minimum green, walk and
//!   clearance. On the paper's two-phase site it shows the [`Controller`]'s lamps tick for tick.
//! - [`lamp_sequence`]: the lamp-sequence rule set every test, the on-target selftest, the
//!   node fuzz target and the HIL evaluator check lamps against (a test oracle, data-driven).
//! - [`event_log`]: the high-resolution event log in the Indiana enumerations ATSPM tools read
//!   (lamp changes, detector edges, each green's termination and the project's reason for it),
//!   into a fixed-capacity ring.
//! - [`safety`]: an independent conflict monitor, the start-up sequence, and the
//!   [`safety::Supervisor`] that puts a controller behind both (fail-safe: flashing red, latched).
//!
//! ## Reset and flash
//! [`Controller::reset`] (the paper's reset experiment) restarts the rule at once but never jumps
//! the lamps: whatever is green or yellow runs its configured yellow, every head is red for the
//! configured all-red (at least one tick, [`SignalTiming::clear`]), then the controller takes over
//! as after start-up; [`PhaseController::reset`] does the same on any site, each group through its
//! own clearance and every intergreen held. The simulator's direct path and a node's reset sync
//! both call it, so their results stay identical. [`safety::Supervisor::reset`] resets only the controller, never the
//! monitor (a latched fault stays until [`safety::Supervisor::manual_reset`]); leaving flashing
//! red, after start-up or a flash order ([`safety::Supervisor::order_flash`]), always goes
//! through all-red. A latched fault lives in RAM and does not survive a power cycle unless the
//! board stores it and calls [`safety::Supervisor::restore_fault`].
//!
//! ## Cargo features
//! | feature | default | what it does |
//! |---|---|---|
//! | `defmt` | no | derives `defmt::Format` on the public types, for logging on a board |
//!
//! ## Example
//! ```
//! use sotl_firmware::{ApproachDemand, Controller, Demand, FixedRng, Instant, Method, Params, Site, Aspect};
//! let mut c = Controller::new(Method::SotlRequest, Params::PAPER, Site::default(), Instant(0), &mut FixedRng(0))?;
//! // Ten cars wait at B's red: κ grows by 10 a tick and reaches θ = 41 on the fifth tick.
//! let demand = Demand::new(ApproachDemand::default(), ApproachDemand { approaching: 10, ..Default::default() });
//! for t in 0..4 { assert_eq!(c.step(Instant(t), &demand).a, Aspect::Green); }
//! assert_eq!(c.step(Instant(4), &demand).a, Aspect::Yellow);
//! assert_eq!(c.step(Instant(5), &demand).b, Aspect::Green);
//! # Ok::<(), sotl_firmware::ParamsError>(())
//! ```
#![cfg_attr(not(test), no_std)]
#![deny(unsafe_code)]
#![warn(missing_docs)]
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)
)]

pub mod controller;
pub mod demand;
pub mod detector;
pub mod event_log;
pub mod field_timing;
pub mod fixed_rng;
pub mod group;
pub mod lamp_sequence;
pub mod method;
pub mod methods;
pub mod params;
pub mod phase_control;
pub mod safety;
pub mod signal;
pub mod site;
pub mod time;

pub use controller::Controller;
pub use demand::{ApproachDemand, Demand};
pub use field_timing::{FieldTiming, FieldTimingError};
pub use fixed_rng::FixedRng;
pub use group::{Group, PerGroup};
pub use method::{Method, UnknownMethod};
pub use methods::fixed_time::FixedTimePlan;
pub use methods::optim::Site;
pub use params::{Params, ParamsError};
pub use phase_control::{PhaseController, PhaseControllerError, SiteDemand};
pub use signal::{Aspect, Lamps, SignalState, SignalTiming};
pub use time::{Instant, Ticks};
