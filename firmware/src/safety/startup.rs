//! The cabinet start-up sequence: flashing red, then all-red, then normal operation.

use crate::time::Ticks;

/// How long a cabinet flashes red and then shows all-red before the controller takes over.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StartupSequence {
    /// Ticks of flashing red on every head.
    pub flash: Ticks,
    /// Ticks of steady red on every head after the flash.
    pub all_red: Ticks,
}

impl StartupSequence {
    /// No start-up sequence: the controller runs from the first tick (the paper's simulation).
    pub const NONE: StartupSequence = StartupSequence { flash: Ticks(0), all_red: Ticks(0) };
}
