//! `sotl-hil serve`: the native node on a CAN link, on the wall clock, the way a board runs it
//! (frames in as they arrive, timeouts polled every millisecond, the local tick every
//! [`LOCAL_TICK_MS`]). A stand-in for the SIL engineer's `sotl-node` process, so the SocketCAN
//! adapter can be run end to end on vcan0 (`tools/hil-vcan.sh`); it stops after the master's
//! end sync.

use std::time::Duration;

use sotl_firmware::PerGroup;
use sotl_firmware_node::node::{Node, NodeConfig};

use crate::device::DeviceError;
use crate::device::inproc::LOCAL_TICK_MS;
use crate::device::socketcan::CanLink;

/// What a served run did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Served {
    /// Frames received from the bus.
    pub received: u32,
    /// Frames sent.
    pub sent: u32,
}

/// Runs a node with `config` on `link` until the master's end sync has been stepped, or until
/// no frame came for `idle` (an error).
///
/// # Errors
/// [`DeviceError`] when the link fails, the node refuses the configuration, or the bus stays
/// idle for `idle`.
pub fn serve(link: &mut dyn CanLink, config: &NodeConfig, idle: Duration) -> Result<Served, DeviceError> {
    let mut node = Node::new(config)?;
    let mut served = Served { received: 0, sent: 0 };
    let ms = |d: Duration| u32::try_from(d.as_millis()).unwrap_or(u32::MAX);
    let mut last_frame = link.now();
    let mut next_local = ms(link.now()).saturating_add(LOCAL_TICK_MS);
    loop {
        if let Some(f) = link.receive_timeout(Duration::from_millis(1))? {
            served.received += 1;
            last_frame = link.now();
            node.receive(ms(link.now()), &f, PerGroup::default);
        }
        let now = ms(link.now());
        node.poll(now);
        if now >= next_local {
            next_local = next_local.saturating_add(LOCAL_TICK_MS);
            node.local_tick(PerGroup::default);
        }
        // The served node has no lamp outputs: its lamp-state frames are what the harness
        // reads. Its lamp queue is emptied, or a full one would stop it stepping.
        while node.poll_lamps().is_some() {}
        while let Some(f) = node.poll_transmit() {
            link.transmit(&f)?;
            served.sent += 1;
        }
        if node.ended() {
            return Ok(served);
        }
        if link.now().saturating_sub(last_frame) > idle {
            return Err(DeviceError::Io(std::io::Error::new(
                std::io::ErrorKind::TimedOut,
                format!("no frame for {} s", idle.as_secs()),
            )));
        }
    }
}
