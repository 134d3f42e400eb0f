//! The node-side host code's typed errors.

use sotl_grid::GridError;
use thiserror::Error;

/// Why the node host, the master or a link could not be set up or run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum HostError {
    /// The run's grid, configuration or controller parameters are unusable.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// A node, bus or log option is out of range; the message names it.
    #[error("invalid configuration: {0}")]
    Config(String),
    /// The bus side failed (an interface that cannot be opened, a node process that never got
    /// ready).
    #[error("signal control: {0}")]
    Control(String),
    /// Reading or writing a log file failed.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
}
