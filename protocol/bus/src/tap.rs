//! Bus taps: observers that see every frame the virtual bus puts on the wire.

use crate::{BusTime, EndpointId};

/// Sees every frame a [`VirtualBus`](crate::VirtualBus) sends on the wire, in wire order, with
/// the time its transmission ended and the endpoint that sent it. Lost frames (loss injection)
/// never reach the wire and are not seen. [`CandumpTap`](crate::candump::CandumpTap) writes
/// `candump -L` lines; a closure `FnMut(BusTime, EndpointId, &F)` is a tap too.
pub trait Tap<F> {
    /// One frame finished transmission at `at`.
    fn frame(&mut self, at: BusTime, source: EndpointId, frame: &F);

    /// Flush buffered output and report the first error met while tapping.
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl<F, T: FnMut(BusTime, EndpointId, &F)> Tap<F> for T {
    fn frame(&mut self, at: BusTime, source: EndpointId, frame: &F) {
        self(at, source, frame)
    }
}
