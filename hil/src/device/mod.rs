//! Devices under test behind one trait: frames in, frames out, and the device's clock.
//!
//! | adapter | `--device` | what it talks to |
//! |---|---|---|
//! | [`inproc::InProcess`] | `inproc` | the native node (`sotl-firmware-node`) called directly, on virtual time |
//! | [`slcan::Slcan`] | `slcan:PATH` | SLCAN over a unix socket (the emulated board under QEMU) or a serial device (a real board through a USB-SLCAN adapter) |
//! | [`socketcan::SocketCanDevice`] | `socketcan:IFACE` | a SocketCAN interface (a real board through a USB-CAN adapter, a `sotl-node` on vcan0) |

pub mod inproc;
pub mod slcan;
pub mod socketcan;

use std::time::Duration;

use sotl_protocol::CanFrame;

/// Why talking to a device failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DeviceError {
    /// The link could not be opened.
    #[error("cannot open {what}: {source}")]
    Open {
        /// The device.
        what: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// Reading or writing the link failed.
    #[error("link I/O: {0}")]
    Io(#[from] std::io::Error),
    /// The device closed the link.
    #[error("the device closed the link")]
    Closed,
    /// The adapter did not acknowledge a command.
    #[error("adapter did not acknowledge {command:?} ({})", if *refused { "BEL" } else { "no answer in 5 s" })]
    Handshake {
        /// The command.
        command: sotl_protocol::slcan::Command,
        /// True when it answered BEL, false when it did not answer.
        refused: bool,
    },
    /// A SocketCAN error.
    #[error("SocketCAN: {0}")]
    SocketCan(#[from] sotl_bus::SocketCanError),
    /// The node refused its configuration (in-process).
    #[error("node configuration refused: {0}")]
    Config(#[from] sotl_firmware_node::control::CoreError),
}

/// A device under test, seen from the master's side of the bus.
pub trait Device {
    /// A short description for reports.
    fn describe(&self) -> String;

    /// Sends one frame to the device.
    ///
    /// # Errors
    /// [`DeviceError`] when the link fails.
    fn send(&mut self, frame: &CanFrame) -> Result<(), DeviceError>;

    /// The next frame from the device, waiting at most `timeout` of device time; `Ok(None)`
    /// when none came.
    ///
    /// # Errors
    /// [`DeviceError`] when the link fails or closes.
    fn recv(&mut self, timeout: Duration) -> Result<Option<CanFrame>, DeviceError>;

    /// The device's clock: wall time for a real link, virtual time for the in-process node.
    fn now(&self) -> Duration;
}
