//! The supervisor: a controller behind the start-up sequence and an independent conflict monitor.
//!
//! Modes: start-up flashing red → start-up all-red (after a flash at least the controller's
//! all-red, and one tick) → running → (on a monitor trip) fail-safe,
//! every head flashing red, latched until [`Supervisor::manual_reset`], after which the start-up
//! sequence runs again. The monitor watches either the commanded lamps (simulation) or the lamps
//! read back from the drivers (a board calls [`Supervisor::observe_readback`] every tick).
//!
//! Every way out of flashing red goes through all-red: the start-up's all-red, never shorter
//! than the controller's configured all-red nor than one tick, whether the flash was the
//! start-up's or a master's flash order ([`Supervisor::order_flash`]).
//!
//! A reset order ([`Supervisor::reset`], the paper's reset experiment) restarts only the
//! controller's rule, behind the clearance of whatever was lit ([`Controller::reset`]). The
//! monitor is never rebuilt or reset by it: its lamp history and a latched fault stay, and only
//! [`Supervisor::manual_reset`] clears a fault (as the reset button of a NEMA TS2 MMU). The
//! supervisor lives in RAM: a power cycle builds a new one, so a latched fault survives a power
//! cycle only where the board stores [`Supervisor::fault`] in non-volatile memory and restores
//! it with [`Supervisor::restore_fault`] before the first step.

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
        let mut supervisor = Supervisor {
            controller,
            monitor: ConflictMonitor::new(monitor),
            startup,
            source,
            mode: SupervisorMode::Running,
            rejoin: false,
        };
        supervisor.mode = supervisor.first_mode();
        Ok(supervisor)
    }

    /// One control tick: returns the lamps to drive.
    pub fn step(&mut self, now: Instant, demand: &Demand) -> Lamps {
        match self.mode {
            SupervisorMode::StartupFlash { left } => {
                self.mode = if left.get() > 1 {
                    SupervisorMode::StartupFlash { left: Ticks(left.get() - 1) }
                } else {
                    self.after_flash()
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

    /// The paper's reset experiment at `now`, before the step of `now`: the controller's rule
    /// restarts once the lamps have cleared ([`Controller::reset`]); the monitor keeps its lamp
    /// history and any fault. Refused (returns `false`) unless running: a reset never cuts the
    /// start-up or a flash short, and never leaves the fail-safe.
    pub fn reset(&mut self, now: Instant) -> bool {
        if self.mode != SupervisorMode::Running {
            return false;
        }
        self.controller.reset(now);
        true
    }

    /// Orders flashing red on every head for the next step (a master's flash order). The
    /// controller pauses; when the orders stop, the start-up's all-red runs (at least the
    /// configured all-red, at least one tick) and the controller rejoins as after start-up.
    /// In the fail-safe this changes nothing: it flashes red anyway and stays latched.
    pub fn order_flash(&mut self) {
        match self.mode {
            SupervisorMode::FailSafe(_) | SupervisorMode::StartupFlash { .. } => {}
            SupervisorMode::Running | SupervisorMode::StartupAllRed { .. } => {
                // The heads go to flashing red, a stop indication: a green or yellow ending in
                // it is no short yellow, so the lamp history starts again (a fault stays).
                self.monitor.forget_lamp_history();
                self.mode = SupervisorMode::StartupFlash { left: Ticks(1) };
                self.rejoin = true;
            }
        }
    }

    /// Latches `fault` as if the monitor had just tripped on it: for a board that keeps the
    /// fault of [`fault`](Self::fault) in non-volatile memory across a power cycle. Only
    /// [`manual_reset`](Self::manual_reset) clears it.
    pub fn restore_fault(&mut self, fault: MonitorFault) {
        self.monitor.latch(fault);
        self.mode = SupervisorMode::FailSafe(fault);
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
    /// The heads were flashing red, so without a start-up flash the start-up's all-red still
    /// runs (at least one tick) before any green.
    pub fn manual_reset(&mut self) {
        self.monitor.manual_reset();
        self.mode = if self.startup.flash.get() > 0 {
            SupervisorMode::StartupFlash { left: self.startup.flash }
        } else {
            self.after_flash()
        };
        self.rejoin = true;
    }

    const fn first_mode(&self) -> SupervisorMode {
        if self.startup.flash.get() > 0 {
            SupervisorMode::StartupFlash { left: self.startup.flash }
        } else if self.startup.all_red.get() > 0 {
            SupervisorMode::StartupAllRed { left: self.startup.all_red }
        } else {
            SupervisorMode::Running
        }
    }

    /// The all-red after a flash: the start-up's, at least the controller's all-red and at
    /// least one tick (no head goes from flashing red straight to green).
    fn after_flash(&self) -> SupervisorMode {
        let all_red = self.startup.all_red.get().max(self.controller.params().all_red.get()).max(1);
        SupervisorMode::StartupAllRed { left: Ticks(all_red) }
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
