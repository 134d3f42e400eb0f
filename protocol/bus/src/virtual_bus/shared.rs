//! Owned endpoint handles for a single-threaded shared bus (`Rc<RefCell<VirtualBus>>`).

use super::{BusConfig, BusError, EndpointConfig, EndpointId, VirtualBus};
use crate::BusTime;
use core::cell::RefCell;
use embedded_can::Frame;
use std::rc::Rc;

/// A [`VirtualBus`] that several owners hold at once, for nodes that keep their CAN handle in a
/// struct. Single-threaded (`Rc`, `RefCell`: no locks); one `RefCell` borrow per call.
#[derive(Debug)]
pub struct SharedBus<F> {
    bus: Rc<RefCell<VirtualBus<F>>>,
}

impl<F> Clone for SharedBus<F> {
    fn clone(&self) -> Self {
        SharedBus { bus: Rc::clone(&self.bus) }
    }
}

impl<F: Frame + Clone> SharedBus<F> {
    /// A new shared bus.
    pub fn new(config: BusConfig) -> Self {
        SharedBus { bus: Rc::new(RefCell::new(VirtualBus::new(config))) }
    }

    /// Adds an endpoint and returns an owned handle to it.
    pub fn add_endpoint(&self, config: EndpointConfig) -> Result<SharedEndpoint<F>, BusError> {
        let ep = self
            .bus
            .try_borrow_mut()
            .map_err(|_| BusError::Busy)?
            .add_endpoint(config)
            .ok_or(BusError::TooManyEndpoints)?;
        Ok(SharedEndpoint { bus: Rc::clone(&self.bus), ep })
    }

    /// Runs `f` on the bus (deliver, advance the clock, read stats, ...).
    pub fn with<R>(&self, f: impl FnOnce(&mut VirtualBus<F>) -> R) -> Result<R, BusError> {
        Ok(f(&mut *self.bus.try_borrow_mut().map_err(|_| BusError::Busy)?))
    }

    /// Runs one delivery round; see [`VirtualBus::deliver`].
    pub fn deliver(&self) -> Result<usize, BusError> {
        self.with(|b| b.deliver())
    }
}

/// An owned endpoint of a [`SharedBus`], implementing `embedded_can::nb::Can`.
#[derive(Debug)]
pub struct SharedEndpoint<F> {
    bus: Rc<RefCell<VirtualBus<F>>>,
    ep: EndpointId,
}

impl<F: Frame + Clone> SharedEndpoint<F> {
    /// The endpoint this handle speaks for.
    pub fn endpoint(&self) -> EndpointId {
        self.ep
    }

    /// The bus this endpoint is on.
    pub fn bus(&self) -> SharedBus<F> {
        SharedBus { bus: Rc::clone(&self.bus) }
    }

    /// Next received frame with the time its transmission ended.
    pub fn receive_timestamped(&mut self) -> nb::Result<(F, BusTime), BusError> {
        self.bus.try_borrow_mut().map_err(|_| nb::Error::Other(BusError::Busy))?.receive_timestamped(self.ep)
    }
}

impl<F: Frame + Clone> embedded_can::nb::Can for SharedEndpoint<F> {
    type Frame = F;
    type Error = BusError;

    fn transmit(&mut self, frame: &F) -> nb::Result<Option<F>, BusError> {
        self.bus
            .try_borrow_mut()
            .map_err(|_| nb::Error::Other(BusError::Busy))?
            .transmit(self.ep, frame)
            .map(|()| None)
    }

    fn receive(&mut self) -> nb::Result<F, BusError> {
        self.bus.try_borrow_mut().map_err(|_| nb::Error::Other(BusError::Busy))?.receive(self.ep)
    }
}
