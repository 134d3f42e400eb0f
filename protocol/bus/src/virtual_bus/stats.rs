//! Counters of a virtual bus.

use crate::BusTime;

/// Running totals of a [`VirtualBus`](crate::VirtualBus) since it was made.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BusStats {
    /// Frames handed to `transmit` and accepted.
    pub transmitted: u64,
    /// Frames dropped by loss injection (never on the wire).
    pub lost: u64,
    /// Frames sent on the wire (each once, whatever the number of receivers).
    pub on_wire: u64,
    /// Frames put into receive queues (one per receiving endpoint).
    pub received: u64,
    /// Frames dropped at full receive queues.
    pub overruns: u64,
    /// Delivery rounds run.
    pub rounds: u64,
    /// Total time the wire was busy, ns (worst-case bit stuffing).
    pub busy_ns: u64,
}

impl BusStats {
    /// Bus load over `elapsed` (busy time / elapsed time), 0.0 if no time elapsed.
    pub fn load(&self, elapsed: BusTime) -> f64 {
        if elapsed.as_nanos() == 0 { 0.0 } else { self.busy_ns as f64 / elapsed.as_nanos() as f64 }
    }
}
