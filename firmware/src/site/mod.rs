//! Sites: a real intersection's signal groups, conflict and intergreen matrices, phases and
//! detectors, in fixed memory.
//!
//! The main type is [`Intersection`] (named so because [`crate::Site`] already names an
//! intersection's position in the grid, which the optim method reads). The paper's crossing of
//! two one-way groups is one site among many. This module describes and checks sites;
//! [`crate::phase_control`] runs them.
//!
//! - [`SignalGroup`]: vehicle or pedestrian lamps with the times of their sequence
//!   ([`aspect_sequence`]: red → (red-yellow) → green → yellow → red; walk → flashing
//!   don't-walk → don't-walk; flashing modes) and their [`FlashMode`];
//! - [`ConflictMatrix`]: symmetric, [`Conflict::Forbidden`] or [`Conflict::Permissive`] (a
//!   yielding movement: permissive left, flashing yellow arrow, SUMO's `g`) per pair;
//! - [`IntergreenMatrix`]: per pair, the shortest time from the end of one green to the start of
//!   a conflicting green (EN 12675); NEMA's yellow + red clearance per phase is
//!   [`Intersection::fill_intergreens_from_clearances`];
//! - [`Phase`]: groups green together, minimum and maximum green, and the [`PhaseOrder`];
//! - [`Detector`]: loops per lane (stop line, advance, exit) and push buttons, each for a group;
//! - [`time_base`]: every time in [`Millis`]; a [`TickLength`] turns them into ticks and refuses
//!   a time that does not fit;
//! - [`Intersection::validate`]: one [`SiteError`] per inconsistency;
//! - [`SafetyProgram`]: a validated site's conflict relation and intergreens in ticks, for a
//!   lamp-sequence rule set or a conflict monitor.
//!
//! With the default capacities (32 groups, 16 phases, 64 loops) an [`Intersection`] takes
//! 4 640 bytes on `thumbv7em-none-eabihf` (4 648 on a 64-bit host; the unit test
//! `default_capacities_fit_a_board` prints it and checks a 5 KiB bound), and a
//! [`SafetyProgram`] 3 720 bytes: the 2 KiB intergreen and 1 KiB conflict matrices dominate. Host tools read sites from TOML files
//! with the `sotl-site-file` package (`firmware/site-file/`).

//!
//! ## Example
//! ```
//! use sotl_firmware::site::*;
//! let mut site: Intersection = Intersection::new(TickLength::FIELD);
//! let main = site.add_group(SignalGroup::vehicle(Millis(4000), Millis(1500)))?;
//! let side = site.add_group(SignalGroup::vehicle(Millis(3500), Millis(2000)))?;
//! site.set_conflict_pair(main, side, Conflict::Forbidden)?;
//! site.fill_intergreens_from_clearances()?; // NEMA: yellow + red clearance
//! for group in [main, side] {
//!     let groups = GroupSet::EMPTY.with(group).ok_or(SiteError::UnknownGroup(group))?;
//!     site.add_phase(Phase { groups, min_green: Millis(7000), max_green: Some(Millis(40_000)) })?;
//! }
//! let program = site.safety_program()?; // validates first
//! assert_eq!(program.intergreen(main, side), Some(sotl_firmware::Ticks(55)));
//! // A phase holding both groups is refused, naming them.
//! let both = GroupSet::from_bits(0b11);
//! site.add_phase(Phase { groups: both, min_green: Millis(7000), max_green: None })?;
//! assert_eq!(site.validate(), Err(SiteError::PhaseHoldsForbiddenPair { phase: PhaseId(2), a: main, b: side }));
//! # Ok::<(), SiteError>(())
//! ```

pub mod aspect_sequence;
pub mod conflict;
pub mod detector;
pub mod error;
pub mod group_set;
pub mod ids;
pub mod indication;
pub mod intergreen;
pub mod intersection;
pub mod length;
pub mod phase;
pub mod safety_program;
pub mod signal_group;
pub mod time_base;
pub mod validation;

#[cfg(test)]
mod validation_tests;

pub use conflict::{Conflict, ConflictMatrix};
pub use detector::{Detector, DetectorKind};
pub use error::{Capacity, SiteError, TimeItem};
pub use group_set::GroupSet;
pub use ids::{GroupId, LoopId, PhaseId};
pub use indication::Indication;
pub use intergreen::IntergreenMatrix;
pub use intersection::Intersection;
pub use length::Centimetres;
pub use phase::{Phase, PhaseOrder};
pub use safety_program::{GroupTicks, SafetyProgram};
pub use signal_group::{
    FlashMode, GroupKind, PedestrianTiming, PermissiveDisplay, SignalGroup, VehicleTiming,
};
pub use time_base::{Millis, TickLength};
