//! The simulator's typed errors.

use sotl_grid::GridError;
use sotl_node::HostError;
use thiserror::Error;

/// Why a simulation could not be set up or run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// The grid, the run configuration or the controller parameters are unusable.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// The node side of a bus run could not be set up or failed.
    #[error(transparent)]
    Host(#[from] HostError),
    /// A simulator parameter is out of range; the message names it.
    #[error("invalid configuration: {0}")]
    Config(String),
    /// More cars were asked for than there are road patches.
    #[error("{cars} cars do not fit on {patches} road patches")]
    TooManyCars {
        /// Cars asked for.
        cars: u32,
        /// Road patches of the grid.
        patches: u32,
    },
    /// The signal-control side failed (e.g. a bus backend lost its nodes).
    #[error("signal control: {0}")]
    Control(String),
    /// Writing an output file failed.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
    /// Writing the CSV failed.
    #[error("csv: {0}")]
    Csv(#[from] csv::Error),
    /// Drawing a plot failed.
    #[error("plot: {0}")]
    Plot(String),
}
