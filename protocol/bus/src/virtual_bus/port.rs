//! A borrowed endpoint handle implementing `embedded_can::nb::Can`.

use super::{BusError, EndpointId, VirtualBus};
use crate::BusTime;
use embedded_can::Frame;

/// One endpoint of a [`VirtualBus`], borrowed for as long as a node uses it
/// (`bus.port(ep)`). Zero-cost: a reference and an index.
#[derive(Debug)]
pub struct Port<'a, F> {
    bus: &'a mut VirtualBus<F>,
    ep: EndpointId,
}

impl<'a, F: Frame + Clone> Port<'a, F> {
    pub(super) fn new(bus: &'a mut VirtualBus<F>, ep: EndpointId) -> Self {
        Port { bus, ep }
    }

    /// The endpoint this port speaks for.
    pub fn endpoint(&self) -> EndpointId {
        self.ep
    }

    /// Next received frame with the time its transmission ended.
    pub fn receive_timestamped(&mut self) -> nb::Result<(F, BusTime), BusError> {
        self.bus.receive_timestamped(self.ep)
    }
}

impl<F: Frame + Clone> embedded_can::nb::Can for Port<'_, F> {
    type Frame = F;
    type Error = BusError;

    /// Queues the frame for the next delivery round; never displaces a queued frame (`Ok(None)`).
    fn transmit(&mut self, frame: &F) -> nb::Result<Option<F>, BusError> {
        self.bus.transmit(self.ep, frame).map(|()| None)
    }

    fn receive(&mut self) -> nb::Result<F, BusError> {
        self.bus.receive(self.ep)
    }
}
