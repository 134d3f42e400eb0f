//! A device on a CAN bus: a SocketCAN interface through `sotl-bus` (a real board behind a USB-CAN
//! adapter on `can0`, a `sotl-node` process on `vcan0`), or any other [`CanLink`].
//!
//! The harness is the bus master: it sends sync and detector frames and keeps every frame it
//! receives; the scenario's node filter is applied by the player, so other traffic on a shared
//! bus is recorded but does not disturb the run. The link is a trait so the adapter's logic is
//! tested without a kernel CAN module (see the tests: the node on the in-process virtual bus).

use std::time::{Duration, Instant};

use sotl_bus::SocketCan;
use sotl_protocol::CanFrame;

use super::{Device, DeviceError};

/// A CAN link: send a frame, wait for one.
pub trait CanLink {
    /// A short description.
    fn describe(&self) -> String;
    /// Sends a frame.
    ///
    /// # Errors
    /// [`DeviceError`] when the link fails.
    fn transmit(&mut self, frame: &CanFrame) -> Result<(), DeviceError>;
    /// Waits up to `timeout` for a frame.
    ///
    /// # Errors
    /// [`DeviceError`] when the link fails.
    fn receive_timeout(&mut self, timeout: Duration) -> Result<Option<CanFrame>, DeviceError>;
    /// The link's clock.
    fn now(&self) -> Duration;
}

/// A SocketCAN interface as a [`CanLink`].
#[derive(Debug)]
pub struct SocketCanLink {
    socket: SocketCan<CanFrame>,
    epoch: Instant,
}

impl SocketCanLink {
    /// Opens `interface` (e.g. `vcan0`, `can0`); only frames of others are received.
    ///
    /// # Errors
    /// [`DeviceError::SocketCan`] when the interface cannot be opened.
    pub fn open(interface: &str) -> Result<SocketCanLink, DeviceError> {
        let mut socket = SocketCan::open(interface)?;
        socket.set_write_timeout(Duration::from_millis(500));
        Ok(SocketCanLink { socket, epoch: Instant::now() })
    }
}

impl CanLink for SocketCanLink {
    fn describe(&self) -> String {
        format!("SocketCAN {}", self.socket.interface())
    }

    fn transmit(&mut self, frame: &CanFrame) -> Result<(), DeviceError> {
        Ok(embedded_can::blocking::Can::transmit(&mut self.socket, frame)?)
    }

    fn receive_timeout(&mut self, timeout: Duration) -> Result<Option<CanFrame>, DeviceError> {
        Ok(self.socket.receive_timeout(timeout)?)
    }

    fn now(&self) -> Duration {
        self.epoch.elapsed()
    }
}

/// A device reached over a [`CanLink`].
#[derive(Debug)]
pub struct SocketCanDevice<L = SocketCanLink> {
    link: L,
}

impl SocketCanDevice<SocketCanLink> {
    /// The device on SocketCAN interface `interface`.
    ///
    /// # Errors
    /// [`DeviceError::SocketCan`] when the interface cannot be opened.
    pub fn open(interface: &str) -> Result<SocketCanDevice, DeviceError> {
        Ok(SocketCanDevice { link: SocketCanLink::open(interface)? })
    }
}

impl<L: CanLink> SocketCanDevice<L> {
    /// The device on `link`.
    pub const fn new(link: L) -> SocketCanDevice<L> {
        SocketCanDevice { link }
    }
}

impl<L: CanLink> Device for SocketCanDevice<L> {
    fn describe(&self) -> String {
        self.link.describe()
    }

    fn send(&mut self, frame: &CanFrame) -> Result<(), DeviceError> {
        self.link.transmit(frame)
    }

    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>, DeviceError> {
        self.link.receive_timeout(timeout)
    }

    fn now(&self) -> Duration {
        self.link.now()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    //! The node on the in-process virtual bus of `sotl-bus`, as a [`CanLink`] test double.

    use super::*;
    use sotl_bus::{BusConfig, EndpointConfig, SharedBus, SharedEndpoint};
    use sotl_firmware::PerGroup;
    use sotl_firmware_node::node::{Node, NodeConfig};

    /// The harness's endpoint of a virtual bus whose other endpoint is a native node, stepped
    /// whenever the harness waits; virtual time in milliseconds as in the in-process device.
    pub struct VirtualBusLink {
        bus: SharedBus<CanFrame>,
        harness: SharedEndpoint<CanFrame>,
        node_port: SharedEndpoint<CanFrame>,
        node: Box<Node>,
        now_ms: u32,
    }

    impl VirtualBusLink {
        pub fn new(config: &NodeConfig) -> VirtualBusLink {
            let bus = SharedBus::new(BusConfig::DEFAULT);
            let harness = bus.add_endpoint(EndpointConfig::new()).unwrap();
            let node_port = bus.add_endpoint(EndpointConfig::new()).unwrap();
            VirtualBusLink { bus, harness, node_port, node: Box::new(Node::new(config).unwrap()), now_ms: 0 }
        }

        /// A delivery round, the node's frames received and answered.
        fn settle(&mut self) {
            use embedded_can::nb::Can;
            self.bus.deliver().unwrap();
            while let Ok(f) = self.node_port.receive() {
                self.node.receive(self.now_ms, &f, PerGroup::default);
                while self.node.poll_lamps().is_some() {}
            }
            self.node.poll(self.now_ms);
            while self.node.poll_lamps().is_some() {}
            // One round per frame: the node's frames keep their transmit order (a board sends
            // them one at a time from its queue), rather than contending in one round, where
            // arbitration would put the lamp state (0x100 + node) before the status (0x280 +
            // node).
            while let Some(f) = self.node.poll_transmit() {
                self.node_port.transmit(&f).unwrap();
                self.bus.deliver().unwrap();
            }
        }
    }

    impl CanLink for VirtualBusLink {
        fn describe(&self) -> String {
            "virtual bus (test)".to_owned()
        }

        fn transmit(&mut self, frame: &CanFrame) -> Result<(), DeviceError> {
            use embedded_can::nb::Can;
            self.harness
                .transmit(frame)
                .map_err(|e| DeviceError::Io(std::io::Error::other(format!("virtual bus: {e:?}"))))?;
            Ok(())
        }

        fn receive_timeout(&mut self, timeout: Duration) -> Result<Option<CanFrame>, DeviceError> {
            use embedded_can::nb::Can;
            let budget = u32::try_from(timeout.as_millis()).unwrap_or(u32::MAX);
            for _ in 0..=budget {
                self.settle();
                if let Ok(f) = self.harness.receive() {
                    return Ok(Some(f));
                }
                self.now_ms += 1;
            }
            Ok(None)
        }

        fn now(&self) -> Duration {
            Duration::from_millis(u64::from(self.now_ms))
        }
    }

    /// The lock-step scenarios of the suite over the CAN adapter on the virtual bus: the same
    /// recording as the in-process device, frame for frame.
    #[test]
    fn the_can_adapter_plays_the_suite_like_the_in_process_device() {
        use crate::device::inproc::InProcess;
        use crate::player::play;
        use crate::scenario::Scenario;
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
        let mut played = 0;
        for name in
            ["sotl-request", "sotl-platoon-cuts", "counts-sotl-request", "fault-bad-frames", "fault-card"]
        {
            let s = Scenario::load(&dir.join(format!("{name}.toml"))).unwrap();
            let mut bus = SocketCanDevice::new(VirtualBusLink::new(&s.node.config));
            let over_bus = play(&s, &mut bus).unwrap();
            let direct = play(&s, &mut InProcess::new(&s.node.config).unwrap()).unwrap();
            assert_eq!(over_bus.lamps, direct.lamps, "{name}");
            let frames = |r: &crate::recording::Recording| {
                r.frames.iter().map(|f| (f.tick, f.frame)).collect::<Vec<_>>()
            };
            let (a, b) = (frames(&over_bus), frames(&direct));
            if let Some(i) = (0..a.len().min(b.len())).find(|&i| a[i] != b[i]) {
                panic!("{name}: frame {i}: bus {:?} direct {:?}", a.get(i), b.get(i));
            }
            assert_eq!(over_bus, direct, "{name}");
            played += 1;
        }
        assert_eq!(played, 5);
    }

    #[test]
    fn opening_a_missing_interface_is_a_typed_error() {
        assert!(matches!(SocketCanDevice::open("sotlnosuch0"), Err(DeviceError::SocketCan(_))));
    }
}
