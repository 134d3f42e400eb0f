//! # sotl-sumo: SUMO co-simulation
//!
//! Runs a SUMO network whose every signal is driven by this project's controllers over TraCI,
//! and compares them with SUMO's own controllers on the same seeds.
//!
//! ## Layers
//! - [`traci`]: a TraCI client written here (sans-IO codec, TCP transport);
//! - [`sumo_home`], [`sumo_process`]: SUMO from the project's virtual environment, started on a
//!   free loopback port and killed by a guard;
//! - [`network`]: lane geometry from a `.net.xml`;
//! - [`site_from_program`], [`site_toml`]: a light's controlled links and static program turned
//!   into the firmware's site model, written as a site file and validated by `sotl-site-file`;
//! - [`two_group`], [`loop_layout`]: how a two-group light maps to the firmware's groups A/B,
//!   and the E1 loops placed like the firmware's loop zones;
//! - [`one_way_grid`], [`actuated_program`]: generated networks and demand, and the programs
//!   SUMO's actuated controller needs;
//! - [`cosim`]: one run; [`outputs`], [`results`]: SUMO's outputs turned into the comparison's
//!   rows.

pub mod actuated_program;
pub mod cosim;
pub mod error;
pub mod loop_layout;
pub mod network;
pub mod one_way_grid;
pub mod outputs;
pub mod results;
pub mod site_from_program;
pub mod site_toml;
pub mod sumo_home;
pub mod sumo_process;
pub mod traci;
pub mod two_group;
