//! The supervisor: a controller behind the start-up sequence and an independent conflict monitor.
//!
//! Modes: start-up flashing red → start-up all-red (after a flash at least the controller's
//! all-red, and one tick) → running → (on a monitor trip) fail-safe,
//! every head flashing red, latched until [`Supervisor::manual_reset`], after which the start-up
//! sequence runs again. The monitor watches either the commanded lamps (simulation) or the lamps
//! read back from the drivers (a board calls [`Supervisor::observe_readback`] every tick).

use core::fmt;

use crate::controller::Controller;
use crate::demand::Demand;
use crate::group::PerGroup;
use crate::safety::conflict_monitor::{ConflictMonitor, MonitorConfig, MonitorFault};
use crate::safety::lamp_reading::LampReading;
use crate::safety::startup::StartupSequence;
use crate::signal::{Aspect, Lamps};
use crate::time::{Instant, Ticks};

/// What the monitor watches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum MonitorSource {
    /// The lamps the controller commands (no read-back hardware).
    Commanded,
    /// The lamps read back from the drivers, passed to [`Supervisor::observe_readback`].
    ReadBack,
}

/// The supervisor's mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SupervisorMode {
    /// Start-up: every head flashes red for `left` more ticks.
    StartupFlash {
        /// Ticks left, this one included.
        left: Ticks,
    },
    /// Start-up: every head is red for `left` more ticks.
    StartupAllRed {
        /// Ticks left, this one included.
        left: Ticks,
    },
    /// The controller runs.
    Running,
    /// The monitor tripped: every head flashes red until a manual reset.
    FailSafe(MonitorFault),
}

impl SupervisorMode {
    /// Wire code: start-up flash 0, start-up all-red 1, running 2, fail-safe 3.
    #[must_use]
    pub const fn code(self) -> u8 {
        match self {
            SupervisorMode::StartupFlash { .. } => 0,
            SupervisorMode::StartupAllRed { .. } => 1,
            SupervisorMode::Running => 2,
            SupervisorMode::FailSafe(_) => 3,
        }
    }
}

/// Why a supervisor configuration was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SupervisorError {
    /// The controller's yellow is shorter than the monitor's minimum: every change would trip.
    YellowBelowMonitorMinimum,
}

impl fmt::Display for SupervisorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            SupervisorError::YellowBelowMonitorMinimum => {
                "the controller's yellow is shorter than the conflict monitor's minimum yellow"
            }
        })
    }
}

impl core::error::Error for SupervisorError {}

/// A controller, its start-up sequence and its conflict monitor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Supervisor {
    controller: Controller,
    monitor: ConflictMonitor,
    startup: StartupSequence,
    source: MonitorSource,
    mode: SupervisorMode,
    /// The controller rejoins (fresh state at the step's tick) on the next running step.
    rejoin: bool,
}

impl Supervisor {
    /// Puts `controller` behind `startup` and a monitor with `monitor` thresholds.
    ///
    /// # Errors
    /// [`SupervisorError`] when the controller's timing would trip the monitor.
    pub const fn new(
        controller: Controller,
        monitor: MonitorConfig,
        startup: StartupSequence,
        source: MonitorSource,
    ) -> Result<Supervisor, SupervisorError> {
        if controller.params().yellow.get() < monitor.min_yellow.get() {
            return Err(SupervisorError::YellowBelowMonitorMinimum);
        }
        let startup = clearing(startup, controller.params().all_red);
        Ok(Supervisor {
            controller,
            monitor: ConflictMonitor::new(monitor),
            startup,
            source,
            mode: first_mode(&startup),
            rejoin: false,
        })
    }

    /// One control tick: returns the lamps to drive.
    pub fn step(&mut self, now: Instant, demand: &Demand) -> Lamps {
        match self.mode {
            SupervisorMode::StartupFlash { left } => {
                self.mode = if left.get() > 1 {
                    SupervisorMode::StartupFlash { left: Ticks(left.get() - 1) }
                } else {
                    after_flash(&self.startup)
                };
                self.rejoin = true;
                PerGroup::splat(Aspect::FlashingRed)
            }
            SupervisorMode::StartupAllRed { left } => {
                self.mode = if left.get() > 1 {
                    SupervisorMode::StartupAllRed { left: Ticks(left.get() - 1) }
                } else {
                    SupervisorMode::Running
                };
                self.rejoin = true;
                PerGroup::splat(Aspect::Red)
            }
            SupervisorMode::Running => {
                if self.rejoin {
                    self.rejoin = false;
                    self.controller.rejoin(now);
                }
                let lamps = self.controller.step(now, demand);
                if self.source == MonitorSource::Commanded
                    && let Some(fault) = self.monitor.observe(lamps.map(LampReading::of))
                {
                    self.mode = SupervisorMode::FailSafe(fault);
                    return PerGroup::splat(Aspect::FlashingRed);
                }
                lamps
            }
            SupervisorMode::FailSafe(_) => PerGroup::splat(Aspect::FlashingRed),
        }
    }

    /// Feeds the lamps read back from the drivers this tick (with [`MonitorSource::ReadBack`]);
    /// returns the fault when this reading tripped the monitor: drive flashing red at once.
    pub fn observe_readback(&mut self, readings: PerGroup<LampReading>) -> Option<MonitorFault> {
        if self.source != MonitorSource::ReadBack || self.mode != SupervisorMode::Running {
            return None;
        }
        let fault = self.monitor.observe(readings)?;
        self.mode = SupervisorMode::FailSafe(fault);
        Some(fault)
    }

    /// Clears a latched fault and runs the start-up sequence again (the technician's reset).
    pub fn manual_reset(&mut self) {
        self.monitor.manual_reset();
        self.mode = first_mode(&self.startup);
        self.rejoin = true;
    }

    /// The mode.
    #[must_use]
    pub const fn mode(&self) -> SupervisorMode {
        self.mode
    }

    /// The latched fault, if the monitor tripped.
    #[must_use]
    pub const fn fault(&self) -> Option<MonitorFault> {
        self.monitor.tripped()
    }

    /// The supervised controller.
    #[must_use]
    pub const fn controller(&self) -> &Controller {
        &self.controller
    }
}

/// `startup` with its all-red raised, after a flash, to the controller's all-red `clearance`
/// and at least one tick: vehicles may be inside the intersection when the flash ends, so a
/// flash is never left straight to green.
const fn clearing(startup: StartupSequence, clearance: Ticks) -> StartupSequence {
    if startup.flash.get() == 0 {
        return startup;
    }
    let mut all_red = if clearance.get() > startup.all_red.get() { clearance } else { startup.all_red };
    if all_red.get() == 0 {
        all_red = Ticks(1);
    }
    StartupSequence { flash: startup.flash, all_red }
}

const fn first_mode(startup: &StartupSequence) -> SupervisorMode {
    if startup.flash.get() > 0 {
        SupervisorMode::StartupFlash { left: startup.flash }
    } else {
        after_flash(startup)
    }
}

const fn after_flash(startup: &StartupSequence) -> SupervisorMode {
    if startup.all_red.get() > 0 {
        SupervisorMode::StartupAllRed { left: startup.all_red }
    } else {
        SupervisorMode::Running
    }
}
