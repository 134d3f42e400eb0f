//! # sotl-grid: the grid model shared by the simulator and the node host
//!
//! The world of Gershenson's *Self-Organizing Traffic Lights* without the cars: what both
//! `sotl-sim` (which moves cars on it) and `sotl-node` (which runs the controllers of its
//! intersections) must agree on. Pure model: no plotting, no sweep, no thread pool.
//!
//! ## Modules
//! - [`config`]: [`GridConfig`], [`RunConfig`], the paper's [`Experiment`]s A and B.
//! - [`heading`]: [`Heading`], a road's travel direction and the signal group serving it.
//! - [`layout`]: NetLogo Traffic Grid road placement, cells, intersections, approach zones.
//! - [`cell_info`]: what a road cell is (approach zone, intersection patch), packed in 32 bits.
//! - [`controllers`]: [`build_controllers`], the controllers every implementation must start
//!   from (faulty ones and optim's offsets drawn from the run's seed); [`seed`], its streams.
//! - [`paper_params`](mod@paper_params): the parameters the paper runs each method with;
//!   [`param_flags`]: the command-line overrides of them.
//! - [`control`]: [`SignalControl`], the pluggable controller side, and [`Readings`], the only
//!   thing it sees.
//! - [`GridError`], in [`error`].
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod cell_info;
pub mod config;
pub mod control;
pub mod controllers;
pub mod error;
pub mod heading;
pub mod layout;
pub mod paper_params;
pub mod param_flags;
pub mod seed;

pub use config::{Boundary, Detectors, Directions, Experiment, GridConfig, RunConfig, SCALE, Shares};
pub use control::{Readings, SignalControl};
pub use controllers::build_controllers;
pub use error::{ConfigError, GridError};
pub use heading::Heading;
pub use layout::Layout;
pub use paper_params::paper_params;
