//! The site supervisor: a [`PhaseController`] behind the cabinet start-up sequence and a
//! [`SiteMonitor`] programmed apart from it, as the two-group [`crate::safety::Supervisor`]
//! does for the paper's crossing.
//!
//! Modes: start-up flash → start-up all-red → running → (on a monitor trip) fail-safe flash,
//! latched until [`SiteSupervisor::manual_reset`], after which the start-up sequence runs
//! again. In flash every group shows its site flash mode (a vehicle group flashing red or, on
//! the main street, yellow; a pedestrian group dark). Every way out of flash goes through the
//! all-red: every vehicle group red and every pedestrian group don't-walk for at least the
//! start-up's all-red, every group's red clearance and one tick, and for a group flashing
//! yellow (it let traffic in, as a green does) its longest intergreen. Then the controller
//! takes over from red ([`PhaseController::rejoin`]: a red-yellow group shows its red-yellow
//! first).
//!
//! **The monitor card is checked against the controller at start:** [`SiteSupervisor::new`]
//! refuses a card that does not match the site the controller runs ([`check_program`]), and a
//! site that is not the controller's, as a cabinet with the wrong monitor card refuses to run.
//! The monitor reads each group's lamps ([`LampReading::of_indication`], or the lamps read
//! back from the drivers with [`MonitorSource::ReadBack`]) only while the controller runs; a
//! reset order ([`SiteSupervisor::reset`]) never touches it.

use core::fmt;

use crate::method::Method;
use crate::methods::optim::Site;
use crate::params::Params;
use crate::phase_control::{PhaseController, PhaseControllerError, PhaseLamps, PhaseProgram, SiteDemand};
use crate::safety::lamp_reading::LampReading;
use crate::safety::monitor_program::MonitorProgram;
use crate::safety::monitor_timing::MonitorProfile;
use crate::safety::program_check::{ProgramMismatch, check_program};
use crate::safety::site_monitor::{SiteMonitor, SiteMonitorFault};
use crate::safety::startup::StartupSequence;
use crate::safety::supervisor::MonitorSource;
use crate::site::{GroupKind, Indication, Intersection, SiteError};
use crate::time::{Instant, Ticks};

/// The site supervisor's mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SiteSupervisorMode {
    /// Start-up: every group shows its flash mode for `left` more ticks.
    StartupFlash {
        /// Ticks left, this one included.
        left: Ticks,
    },
    /// Start-up: every group stopped for `left` more ticks.
    StartupAllRed {
        /// Ticks left, this one included.
        left: Ticks,
    },
    /// The controller runs.
    Running,
    /// The monitor tripped: flash until a manual reset.
    FailSafe(SiteMonitorFault),
}

/// Why a site supervisor refused to start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SiteSupervisorError {
    /// The site does not validate.
    Site(SiteError),
    /// The site is not the one the controller runs.
    NotTheControllersSite,
    /// The monitor card does not match the controller's site.
    MonitorCard(ProgramMismatch),
    /// The controller built in place ([`SiteSupervisor::init`]) refused the site or the
    /// parameters.
    Controller(PhaseControllerError),
}

impl fmt::Display for SiteSupervisorError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SiteSupervisorError::Site(e) => write!(f, "site: {e}"),
            SiteSupervisorError::NotTheControllersSite => {
                f.write_str("the site given to the supervisor is not the one the controller runs")
            }
            SiteSupervisorError::MonitorCard(e) => {
                write!(f, "monitor card does not match the controller: {e}")
            }
            SiteSupervisorError::Controller(e) => write!(f, "controller: {e}"),
        }
    }
}

impl core::error::Error for SiteSupervisorError {}

/// What the supervisor needs to know of each group besides the controller: its flash and stop
/// indications.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
struct Heads<const G: usize> {
    flash: [Indication; G],
    stop: [Indication; G],
    len: u8,
}

/// A site's controller, its start-up sequence and its monitor, for up to `G` groups and `P`
/// phases.
#[derive(Clone, Debug)]
pub struct SiteSupervisor<const G: usize = 32, const P: usize = 16> {
    controller: PhaseController<G, P>,
    monitor: SiteMonitor<G>,
    startup: StartupSequence,
    source: MonitorSource,
    mode: SiteSupervisorMode,
    heads: Heads<G>,
    /// The all-red after any flash (at least one tick).
    after_flash: Ticks,
    /// The controller takes over on the next running step.
    rejoin: bool,
}

impl<const G: usize, const P: usize> SiteSupervisor<G, P> {
    /// Puts `controller`, built for `site`, behind `startup` and a monitor programmed with
    /// `card` and timed by `profile`.
    ///
    /// # Errors
    /// [`SiteSupervisorError::NotTheControllersSite`] when `site` is not the controller's,
    /// [`SiteSupervisorError::MonitorCard`] when the card does not match it (a typed
    /// [`ProgramMismatch`] naming the pair or group), [`SiteSupervisorError::Site`] when the
    /// site does not validate.
    pub fn new<const L: usize>(
        controller: PhaseController<G, P>,
        site: &Intersection<G, P, L>,
        card: MonitorProgram<G>,
        profile: MonitorProfile,
        startup: StartupSequence,
        source: MonitorSource,
    ) -> Result<SiteSupervisor<G, P>, SiteSupervisorError> {
        let program = PhaseProgram::from_site(site).map_err(SiteSupervisorError::Site)?;
        if &program != controller.timing().program() {
            return Err(SiteSupervisorError::NotTheControllersSite);
        }
        let mut supervisor = SiteSupervisor { controller, ..SiteSupervisor::EMPTY };
        supervisor.arm(site, &card, profile, startup, source)?;
        Ok(supervisor)
    }

    /// A supervisor of [`PhaseController::EMPTY`] and [`SiteMonitor::EMPTY`], running: storage
    /// for [`init`](Self::init), never stepped before it.
    pub const EMPTY: SiteSupervisor<G, P> = SiteSupervisor {
        controller: PhaseController::EMPTY,
        monitor: SiteMonitor::EMPTY,
        startup: StartupSequence { flash: Ticks(0), all_red: Ticks(0) },
        source: MonitorSource::Commanded,
        mode: SiteSupervisorMode::Running,
        heads: Heads { flash: [Indication::Dark; G], stop: [Indication::Red; G], len: 0 },
        after_flash: Ticks(1),
        rejoin: false,
    };

    /// [`new`](Self::new) of the controller [`PhaseController::new`] builds for `site` with
    /// `method`, `params` and `position` (first step at 0, the no-corr offset drawn from
    /// `rng`), written in place: no controller, monitor or supervisor crosses the stack or a
    /// `Result` (a board builds its supervisor in a static). The controller is `site`'s by
    /// construction, so it is not compared again.
    ///
    /// # Errors
    /// [`SiteSupervisorError::Controller`] when the controller refuses the site or the
    /// parameters, else as [`new`](Self::new). On an error `self` is left partly built: build
    /// it again before stepping it.
    #[allow(clippy::too_many_arguments)] // new's arguments and the controller's, none derivable
    pub fn init<const L: usize>(
        &mut self,
        method: Method,
        params: Params,
        position: Site,
        rng: &mut impl rand_core::Rng,
        site: &Intersection<G, P, L>,
        card: &MonitorProgram<G>,
        profile: MonitorProfile,
        startup: StartupSequence,
        source: MonitorSource,
    ) -> Result<(), SiteSupervisorError> {
        self.controller
            .init(method, params, site, position, Instant(0), rng)
            .map_err(SiteSupervisorError::Controller)?;
        self.arm(site, card, profile, startup, source)
    }

    /// Everything but the controller: the card checked against `site` and the monitor started
    /// with it, the heads, the start-up; the mode is the start-up's first.
    fn arm<const L: usize>(
        &mut self,
        site: &Intersection<G, P, L>,
        card: &MonitorProgram<G>,
        profile: MonitorProfile,
        startup: StartupSequence,
        source: MonitorSource,
    ) -> Result<(), SiteSupervisorError> {
        let safety = site.safety_program().map_err(SiteSupervisorError::Site)?;
        check_program(card, &safety).map_err(SiteSupervisorError::MonitorCard)?;
        self.monitor.restart(card, profile, &safety).map_err(SiteSupervisorError::MonitorCard)?;
        let heads = &mut self.heads;
        *heads = Heads { flash: [Indication::Dark; G], stop: [Indication::Red; G], len: 0 };
        for ((flash, stop), group) in heads.flash.iter_mut().zip(heads.stop.iter_mut()).zip(site.groups()) {
            *flash = group.flash.indication();
            *stop = match group.kind {
                GroupKind::Vehicle(_) => Indication::Red,
                GroupKind::Pedestrian(_) => Indication::DontWalk,
            };
            heads.len = heads.len.saturating_add(1);
        }
        // A group flashing yellow let traffic in: its whole intergreen to every other group runs
        // before any green, as after a green; a group flashing red (a stop) or dark clears
        // with its red clearance.
        let n = safety.groups.len();
        let clearing = safety.groups.iter().enumerate().map(|(i, g)| {
            let from = crate::site::GroupId(u8::try_from(i).unwrap_or(u8::MAX));
            if g.flash == crate::site::FlashMode::Yellow {
                (0..n)
                    .filter_map(|j| {
                        safety.intergreen(from, crate::site::GroupId(u8::try_from(j).unwrap_or(u8::MAX)))
                    })
                    .map(Ticks::get)
                    .max()
                    .unwrap_or(0)
                    .max(g.red_clearance.get())
            } else {
                g.red_clearance.get()
            }
        });
        let after_flash = Ticks(startup.all_red.get().max(clearing.max().unwrap_or(0)).max(1));
        self.startup = startup;
        self.source = source;
        self.after_flash = after_flash;
        self.rejoin = false;
        self.mode = self.first_mode();
        Ok(())
    }

    /// One control tick at `now` with this tick's `demand`: the lamps to drive.
    pub fn step(&mut self, now: Instant, demand: &SiteDemand<G>) -> PhaseLamps<G> {
        let mut lamps = PhaseLamps::NONE;
        self.step_into(now, demand, &mut lamps);
        lamps
    }

    /// [`step`](Self::step) with the lamps to drive written into `lamps` in place (a board's
    /// lamp queue slot), not returned; the monitor reads them there.
    pub fn step_into(&mut self, now: Instant, demand: &SiteDemand<G>, lamps: &mut PhaseLamps<G>) {
        match self.mode {
            SiteSupervisorMode::StartupFlash { left } => {
                self.mode = if left.get() > 1 {
                    SiteSupervisorMode::StartupFlash { left: Ticks(left.get() - 1) }
                } else {
                    SiteSupervisorMode::StartupAllRed { left: self.after_flash }
                };
                self.rejoin = true;
                self.flash_lamps_into(lamps);
            }
            SiteSupervisorMode::StartupAllRed { left } => {
                self.mode = if left.get() > 1 {
                    SiteSupervisorMode::StartupAllRed { left: Ticks(left.get() - 1) }
                } else {
                    SiteSupervisorMode::Running
                };
                self.rejoin = true;
                self.stop_lamps_into(lamps);
            }
            SiteSupervisorMode::Running => {
                if self.rejoin {
                    self.rejoin = false;
                    self.controller.rejoin(now);
                }
                self.controller.step_into(now, demand, lamps);
                // The monitor reads the commanded lamps where they are (no readings table).
                if self.source == MonitorSource::Commanded
                    && self.monitor.observe_indications(lamps.as_slice())
                    && let Some(fault) = self.monitor.tripped()
                {
                    self.mode = SiteSupervisorMode::FailSafe(fault);
                    self.flash_lamps_into(lamps);
                }
            }
            SiteSupervisorMode::FailSafe(_) => self.flash_lamps_into(lamps),
        }
    }

    /// The paper's reset experiment at `now`, before the step of `now`: the controller's rule
    /// restarts behind the clearance of whatever is lit ([`PhaseController::reset`]); the
    /// monitor keeps its history and any fault. Refused (`false`) unless running.
    pub fn reset(&mut self, now: Instant) -> bool {
        if self.mode != SiteSupervisorMode::Running {
            return false;
        }
        self.controller.reset(now);
        true
    }

    /// Orders flash for the next step (a master's flash order); when the orders stop, the
    /// all-red after flash runs and the controller takes over from red. Changes nothing in the
    /// fail-safe or a start-up flash.
    pub fn order_flash(&mut self) {
        match self.mode {
            SiteSupervisorMode::FailSafe(_) | SiteSupervisorMode::StartupFlash { .. } => {}
            SiteSupervisorMode::Running | SiteSupervisorMode::StartupAllRed { .. } => {
                self.monitor.forget_lamp_history();
                self.mode = SiteSupervisorMode::StartupFlash { left: Ticks(1) };
                self.rejoin = true;
            }
        }
    }

    /// Feeds the lamps read back from the drivers this tick (with [`MonitorSource::ReadBack`]),
    /// `readings[g]` for group `g`; returns the fault when this reading tripped the monitor:
    /// drive the flash at once.
    pub fn observe_readback(&mut self, readings: &[LampReading]) -> Option<SiteMonitorFault> {
        if self.source != MonitorSource::ReadBack || self.mode != SiteSupervisorMode::Running {
            return None;
        }
        let fault = self.monitor.observe(readings)?;
        self.mode = SiteSupervisorMode::FailSafe(fault);
        Some(fault)
    }

    /// Latches `fault` as if the monitor had just tripped on it (a fault a board kept across
    /// a power cycle).
    pub fn restore_fault(&mut self, fault: SiteMonitorFault) {
        self.monitor.latch(fault);
        self.mode = SiteSupervisorMode::FailSafe(fault);
    }

    /// Clears a latched fault and runs the start-up sequence again (the technician's reset).
    pub fn manual_reset(&mut self) {
        self.monitor.manual_reset();
        self.mode = if self.startup.flash.get() > 0 {
            SiteSupervisorMode::StartupFlash { left: self.startup.flash }
        } else {
            SiteSupervisorMode::StartupAllRed { left: self.after_flash }
        };
        self.rejoin = true;
    }

    const fn first_mode(&self) -> SiteSupervisorMode {
        if self.startup.flash.get() > 0 {
            SiteSupervisorMode::StartupFlash { left: self.startup.flash }
        } else if self.startup.all_red.get() > 0 {
            SiteSupervisorMode::StartupAllRed { left: self.startup.all_red }
        } else {
            SiteSupervisorMode::Running
        }
    }

    /// Every group in its flash mode.
    pub fn flash_lamps(&self) -> PhaseLamps<G> {
        PhaseLamps::of(self.heads.flash, self.heads.len)
    }

    /// Every group at its stop indication (the all-red).
    pub fn stop_lamps(&self) -> PhaseLamps<G> {
        PhaseLamps::of(self.heads.stop, self.heads.len)
    }

    /// [`flash_lamps`](Self::flash_lamps) written into `lamps` in place.
    pub fn flash_lamps_into(&self, lamps: &mut PhaseLamps<G>) {
        *lamps = self.flash_lamps();
    }

    /// [`stop_lamps`](Self::stop_lamps) written into `lamps` in place.
    pub fn stop_lamps_into(&self, lamps: &mut PhaseLamps<G>) {
        *lamps = self.stop_lamps();
    }

    /// The mode.
    #[must_use]
    pub const fn mode(&self) -> SiteSupervisorMode {
        self.mode
    }

    /// The latched fault, if the monitor tripped.
    #[must_use]
    pub const fn fault(&self) -> Option<SiteMonitorFault> {
        self.monitor.tripped()
    }

    /// The supervised controller.
    #[must_use]
    pub const fn controller(&self) -> &PhaseController<G, P> {
        &self.controller
    }

    /// The monitor.
    #[must_use]
    pub const fn monitor(&self) -> &SiteMonitor<G> {
        &self.monitor
    }

    /// The all-red after any flash.
    #[must_use]
    pub const fn after_flash(&self) -> Ticks {
        self.after_flash
    }
}
