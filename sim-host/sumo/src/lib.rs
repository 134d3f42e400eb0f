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
//! - [`program_error`]: why a light's program cannot run as a site;
//! - [`loop_layout`], [`exit_layout`]: the E1 loops placed like the firmware's loop zones, and
//!   the exit loops and downstream queues of the methods that read beyond the junction;
//! - [`light_sites`]: every light of a network read over TraCI and built as a site file;
//! - [`site_node`], [`controller_link`], [`link_error`]: one light's controller (the firmware's phase
//!   controller over its site, fed by its loops), reached directly or over the virtual CAN bus,
//!   and why that bus failed;
//! - [`light_signals`], [`optim_position`]: a light's groups as SUMO signal indices, both
//!   ways, and optim's grid position of a junction;
//! - [`one_way_grid`], [`two_way_grid`], [`own_program`]: generated networks and demand, and the programs
//!   SUMO's own controllers (actuated, delay_based, sotl_*) need;
//! - [`node_event_log`], [`run_event_log`]: each light's hi-resolution event log, kept by its
//!   node, and the ATSPM CSV files of a run;
//! - [`stepping`], [`tcp_stepping`], `libsumo` (with the `libsumo` feature), [`libsumo_error`]:
//!   how a run steps SUMO: a `sumo` process over TraCI, or SUMO in this process through
//!   libsumo, behind one trait;
//! - [`cosim`]: one run, [`cpu_time`] its processes' CPU time for the benchmark; [`outputs`], [`results`], [`figures`]: SUMO's outputs turned into the
//!   comparison's rows, tables and figures.

pub mod controller_link;
pub mod cosim;
pub mod cpu_time;
pub mod error;
pub mod exit_layout;
pub mod figures;
#[cfg(feature = "libsumo")]
pub mod libsumo;
pub mod libsumo_error;
pub mod light_signals;
pub mod light_sites;
pub mod link_error;
pub mod loop_layout;
pub mod network;
pub mod node_event_log;
pub mod one_way_grid;
pub mod optim_position;
pub mod outputs;
pub mod own_program;
pub mod program_error;
pub mod results;
pub mod run_event_log;
pub mod site_from_program;
pub mod site_node;
pub mod site_toml;
pub mod stepping;
pub mod sumo_home;
pub mod sumo_process;
pub mod tcp_stepping;
#[cfg(test)]
mod test_programs;
pub mod traci;
pub mod two_way_grid;
