//! Errors of the virtual bus.

use core::fmt;

/// What can go wrong on a virtual bus endpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum BusError {
    /// The receive queue was full and at least one frame was dropped for this endpoint since the
    /// last receive (reported once; the frames still queued are intact).
    Overrun,
    /// The endpoint id was not made by this bus.
    UnknownEndpoint,
    /// A shared handle was used while the bus was already borrowed (for instance from a tap).
    Busy,
    /// The bus already has the most endpoints it can address (65 535).
    TooManyEndpoints,
}

impl fmt::Display for BusError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BusError::Overrun => "receive queue overrun: frames were dropped",
            BusError::UnknownEndpoint => "unknown endpoint",
            BusError::Busy => "virtual bus already borrowed",
            BusError::TooManyEndpoints => "too many endpoints on one virtual bus",
        })
    }
}

impl core::error::Error for BusError {}

impl embedded_can::Error for BusError {
    fn kind(&self) -> embedded_can::ErrorKind {
        match self {
            BusError::Overrun => embedded_can::ErrorKind::Overrun,
            BusError::UnknownEndpoint | BusError::Busy | BusError::TooManyEndpoints => {
                embedded_can::ErrorKind::Other
            }
        }
    }
}
