//! The independent watchdog (IWDG, clocked by the 32 kHz LSI): fed only by a healthy control loop.
//!
//! "Healthy" means: a control tick completed, on time (no tick was skipped since the last one),
//! with its lamps written. A loop that hangs, starves (ticks pile up) or stops ticking lets the
//! IWDG reset the chip after [`HealthWatchdog::timeout_ms`]; after the reset the start-up sequence
//! (flashing red, all-red) runs again. The IWDG is frozen while a debugger halts the core.

use stm32f4xx_hal::pac::{DBGMCU, IWDG};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::watchdog::IndependentWatchdog;

/// The IWDG behind the health rule.
pub struct HealthWatchdog {
    iwdg: IndependentWatchdog,
    timeout_ms: u32,
}

impl HealthWatchdog {
    /// Starts the IWDG with a timeout of `ticks` control periods of `tick_ms` (at most 32 s).
    pub fn start(iwdg: IWDG, dbgmcu: &DBGMCU, tick_ms: u32, ticks: u32) -> HealthWatchdog {
        let timeout_ms = tick_ms.saturating_mul(ticks).clamp(1, 32_000);
        let mut iwdg = IndependentWatchdog::new(iwdg);
        iwdg.stop_on_debug(dbgmcu, true);
        iwdg.start(timeout_ms.millis());
        HealthWatchdog { iwdg, timeout_ms }
    }

    /// Reports one completed control tick; feeds the IWDG only when it was on time.
    pub fn tick_completed(&mut self, on_time: bool) {
        if on_time {
            self.iwdg.feed();
        }
    }

    /// The reset timeout, ms.
    #[must_use]
    pub const fn timeout_ms(&self) -> u32 {
        self.timeout_ms
    }
}
