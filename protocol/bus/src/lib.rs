//! CAN bus backends for sotl behind the [`embedded_can`] traits.
//!
//! Layers, bottom up:
//!
//! | module | what |
//! |---|---|
//! | [`arbitration`] | arbitration order of identifiers, frame length on the wire |
//! | [`Filter`] | acceptance filters with SocketCAN's `can_filter` meaning |
//! | [`VirtualBus`] | in-process bus: many endpoints, broadcast, arbitration order, seeded loss/latency, bus time |
//! | [`SocketCan`] | a raw SocketCAN socket (`vcan0`, `can0`), feature `socketcan` |
//! | [`candump`] | `candump -L` log lines: writer, bus tap, parser |
//!
//! Both buses are generic over the frame type (`F: embedded_can::Frame + Clone`): the simulator
//! and the tests use the protocol crate's [`CanFrame`] (re-exported here), plain `Copy` data.
//!
//! ```
//! use embedded_can::{nb::Can, Frame, StandardId};
//! use sotl_bus::{BusConfig, CanFrame, EndpointConfig, VirtualBus};
//!
//! let mut bus = VirtualBus::<CanFrame>::new(BusConfig::DEFAULT);
//! let a = bus.add_endpoint(EndpointConfig::new()).unwrap();
//! let b = bus.add_endpoint(EndpointConfig::new()).unwrap();
//! let hi = CanFrame::new(StandardId::new(0x200).unwrap(), &[2]).unwrap();
//! let lo = CanFrame::new(StandardId::new(0x100).unwrap(), &[1]).unwrap();
//! bus.port(a).transmit(&hi).unwrap();
//! bus.port(a).transmit(&lo).unwrap();
//! bus.deliver(); // one round: both frames were pending at the same time
//! assert_eq!(bus.port(b).receive().unwrap(), lo); // lower id won arbitration
//! assert_eq!(bus.port(b).receive().unwrap(), hi);
//! assert!(bus.port(b).receive().is_err()); // WouldBlock
//! ```
//!
//! # Cargo features
//!
//! | feature | default | what |
//! |---|---|---|
//! | `socketcan` | yes | [`SocketCan`] backend (pure Rust, no system libraries; Linux) |
//! | `_vcan-check` | no | private: the static binary `tools/test-vcan.sh` runs inside the test VM |
#![deny(unsafe_code)]

pub mod arbitration;
mod bus_time;
pub mod candump;
mod filter;
#[cfg(feature = "socketcan")]
mod socketcan_bus;
mod tap;
pub mod virtual_bus;

pub use bus_time::BusTime;
pub use filter::Filter;
#[cfg(feature = "socketcan")]
pub use socketcan_bus::{SocketCan, SocketCanError};
pub use sotl_protocol::CanFrame;
pub use tap::Tap;
pub use virtual_bus::{
    BusConfig, BusError, BusStats, EndpointConfig, EndpointId, Latency, Port, Probability, SharedBus,
    SharedEndpoint, VirtualBus,
};
