//! The node-side host code's typed errors, every one of the crate's here (the modules that
//! return them import this file, never the other way round).

use std::path::PathBuf;

use sotl_grid::{ConfigError, GridError};
use thiserror::Error;

/// Why the node host, the master or a link could not be set up or run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum HostError {
    /// The run's grid, configuration or controller parameters are unusable.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// A node, bus or log option is out of range; the variant names it.
    #[error("invalid configuration: {0}")]
    Config(#[from] ConfigError),
    /// A node refused its configuration.
    #[error("invalid configuration: {0}")]
    NodeConfig(#[from] NodeRefused),
    /// The bus side failed.
    #[error("signal control: {0}")]
    Control(#[from] ControlError),
    /// Reading or writing a named file failed.
    #[error("{}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// Writing to a stream handed in by the caller failed (the caller knows its name).
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    /// The DBC handed to the candump decoder is refused.
    #[error("{}: {source}", path.display())]
    Dbc {
        /// The DBC file (`protocol/sotl.dbc` for the built-in one).
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: DbcError,
    },
}

impl HostError {
    /// A closure for `map_err` that names `path` in an I/O error.
    pub fn file(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> HostError {
        let path = path.into();
        move |source| HostError::File { path, source }
    }
}

/// A node (`sotl-firmware-node`) that refused the configuration it was given.
#[derive(Debug, Error)]
#[error("node {node}: {source}")]
pub struct NodeRefused {
    /// The node address.
    pub node: u8,
    /// The node's refusal.
    #[source]
    pub source: sotl_firmware_node::control::CoreError,
}

/// Why the controller side failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ControlError {
    /// The controller side serves a different number of intersections than the grid has.
    #[error("controller side serves {served} intersections, the grid has {grid}")]
    Intersections {
        /// Intersections served.
        served: usize,
        /// Intersections of the grid.
        grid: usize,
    },
    /// A step returned lamps for a different number of intersections.
    #[error("{returned} lamps returned for {intersections} intersections")]
    LampCount {
        /// Lamps returned.
        returned: usize,
        /// Intersections of the grid.
        intersections: usize,
    },
    /// The implementation's own error ([`sotl_grid::SignalControl::Error`], generic, hence boxed).
    #[error(transparent)]
    Backend(Box<dyn std::error::Error + Send + Sync>),
    /// The bus master failed.
    #[error(transparent)]
    Bus(#[from] BusControlError),
    /// A SocketCAN interface could not be opened.
    #[error("socketcan {interface}: {source}")]
    Open {
        /// The interface.
        interface: String,
        /// Why.
        #[source]
        source: sotl_bus::SocketCanError,
    },
    /// A node process could not be started.
    #[error("starting {}: {source}", bin.display())]
    Spawn {
        /// The binary.
        bin: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// A node process exited or stayed silent before it was ready.
    #[error("node process for nodes {nodes} did not get ready")]
    NotReady {
        /// Its node list.
        nodes: String,
    },
    /// A bus run whose results differ from the direct path's.
    #[error("{path}: results differ from the direct path")]
    Differs {
        /// The controller path (`virtual`, `socketcan`).
        path: String,
    },
}

/// Why the bus side failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BusControlError {
    /// The interface failed (the link's own `Link::Error`, generic over the link, hence boxed).
    #[error("CAN link: {0}")]
    Link(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// In a strict run, a controller did not answer a tick.
    #[error("node {node} sent no lamp state for tick {tick}")]
    Silent {
        /// The node address.
        node: u8,
        /// The tick.
        tick: u32,
    },
    /// The lamps showed conflicting permissive aspects.
    #[error("conflicting greens at intersection {intersection} on tick {tick}")]
    Conflict {
        /// The intersection index.
        intersection: usize,
        /// The tick.
        tick: u32,
    },
}

/// A DBC this decoder cannot read; each variant names the message or signal at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DbcError {
    /// The text is no DBC (the `can-dbc` parser's error).
    #[error("DBC: {0}")]
    Parse(#[from] can_dbc::DbcError),
    /// A message with a 29-bit id (the protocol has none).
    #[error("DBC: message {message} has the extended id {id:#x}")]
    ExtendedId {
        /// The message.
        message: String,
        /// Its 29-bit id.
        id: u32,
    },
    /// A signal in Motorola byte order (the catalogue is Intel only).
    #[error("DBC: signal {signal} of message {message} is Motorola order")]
    Motorola {
        /// The message.
        message: String,
        /// The signal.
        signal: String,
    },
    /// A signal that is empty or does not lie within the 64 bits of a classic frame.
    #[error(
        "DBC: signal {signal} of message {message} (start bit {start_bit}, {size} bits) lies outside 64 bits"
    )]
    OutsideFrame {
        /// The message.
        message: String,
        /// The signal.
        signal: String,
        /// Its start bit.
        start_bit: u64,
        /// Its width.
        size: u64,
    },
    /// A signal that is both multiplexed and a multiplexor.
    #[error("DBC: signal {signal} of message {message} uses extended multiplexing")]
    ExtendedMultiplexing {
        /// The message.
        message: String,
        /// The signal.
        signal: String,
    },
}
