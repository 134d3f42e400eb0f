//! Safety: an independent conflict monitor, the cabinet start-up sequence, and the supervisor
//! that puts a controller behind both.
//!
//! The monitor is separate from the control logic on purpose (as a NEMA TS2 MMU is separate from
//! the controller): it sees only lamp readings — the commanded states, or on a board the states
//! read back from the lamp drivers — and the intersection's conflict rules. A fault trips it into
//! the fail-safe state (every head flashing red) and latches until a manual reset. A reset order
//! ([`Supervisor::reset`]) restarts the controller behind its clearance and never touches the
//! monitor; see [`supervisor`] for flash orders and what survives a power cycle.

pub mod conflict_monitor;
pub mod fault_integrator;
pub mod lamp_reading;
pub mod monitor_program;
pub mod monitor_timing;
pub mod program_check;
pub mod site_monitor;
pub mod startup;
pub mod supervisor;

#[cfg(test)]
mod site_monitor_tests;

pub use conflict_monitor::{ConflictMonitor, MonitorConfig, MonitorFault};
pub use fault_integrator::FaultIntegrator;
pub use lamp_reading::{LampReading, Reading};
pub use monitor_program::MonitorProgram;
pub use monitor_timing::{MonitorProfile, MonitorTiming, TickTooLongForTs2};
pub use program_check::{ProgramMismatch, check_program};
pub use site_monitor::{SiteMonitor, SiteMonitorFault};
pub use startup::StartupSequence;
pub use supervisor::{Supervisor, SupervisorError, SupervisorMode};
