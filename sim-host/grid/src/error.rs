//! The grid model's typed errors.

use thiserror::Error;

/// Why a grid, a run configuration or its controllers could not be built.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GridError {
    /// A grid or run parameter is out of range; the message names it.
    #[error("invalid configuration: {0}")]
    Config(String),
    /// The firmware refused the controller parameters.
    #[error("controller parameters: {0}")]
    Params(#[from] sotl_firmware::ParamsError),
}
