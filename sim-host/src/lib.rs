//! # sotl-sim: the grid of Gershenson's *Self-Organizing Traffic Lights*, driving firmware
//!
//! The NetLogo model of the paper (DESIGN.md section 2) rebuilt for speed and exactness, with
//! one `sotl_firmware::Controller` per intersection fed only through detector readings.
//!
//! ## Layers
//! - [`config`]: [`GridConfig`], [`RunConfig`], the paper's [`Experiment`]s A and B.
//! - [`layout`]: NetLogo Traffic Grid road placement, cells, intersections, approach zones.
//! - [`sim`]: [`Sim`], the car procedure and incremental zone counts, one tick at a time.
//! - [`control`]: [`SignalControl`], the pluggable controller side, and [`Readings`], the only
//!   thing it sees; [`LocalControl`] runs the firmware in-process; [`build_controllers`]
//!   draws the controllers every implementation must start from.
//! - [`site_sim`]: one intersection of any site file, without a grid (`run --site`): lanes as
//!   cell queues, Poisson arrivals, the firmware's phase controller, the lamp-sequence rules.
//! - [`metrics`]: per-tick [`TickMetrics`] and per-run [`RunSummary`].
//! - [`run`](mod@run), [`sweep`], [`plot`]: one run, the paper's sweeps (parallel,
//!   deterministic), their CSV and figures.
//! - Over the bus: [`bus_control`] (the [`SignalControl`] that plays detector cards and lamp
//!   drivers on CAN), [`bus_link`] (the in-process virtual bus, SocketCAN), [`node_host`] (the
//!   boards' controller node for many intersections, what `sotl-node` runs), [`node_spec`]
//!   (what a node must know of a run), [`node_restart`], [`bus_run`] (`--bus` and friends, the
//!   throughput bench), [`candump_decode`] (candump logs decoded with the DBC).
//!
//! ## Example
//! ```
//! use sotl_sim::{run, Experiment, RunConfig};
//! use sotl_firmware::Method;
//! let cfg = RunConfig::paper(Experiment::A, Method::SotlPlatoon, 200, 300, 1);
//! let out = run(&cfg, false)?;
//! assert!(out.summary.avg_speed > 0.0 && out.summary.avg_speed <= 1.0);
//! assert_eq!(out.summary.avg_cars, 200.0);
//! # Ok::<(), sotl_sim::SimError>(())
//! ```
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod bus_control;
pub mod bus_link;
pub mod bus_run;
pub mod candump_decode;
pub mod cell_info;
pub mod config;
pub mod control;
pub mod controllers;
pub mod error;
pub mod layout;
pub mod local_control;
pub mod metrics;
pub mod node_host;
pub mod node_restart;
pub mod node_spec;
pub mod output;
pub mod param_flags;
pub mod plot;
pub mod run;
pub mod seed;
pub mod sim;
pub mod site_sim;
pub mod sweep;

pub use config::{Boundary, Detectors, Directions, Experiment, GridConfig, RunConfig, SCALE, Shares};
pub use control::{Readings, SignalControl};
pub use controllers::build_controllers;
pub use error::{ConfigError, ControlError, ResultsError, SimError};
pub use layout::{Heading, Layout};
pub use local_control::LocalControl;
pub use metrics::{RunSummary, TickMetrics};
pub use run::{RunOutput, local_control, run, run_with, write_series};
pub use sim::{Car, Sim};
