//! The simulator's typed errors: one enum per concern, each variant keeping its cause or the
//! facts (flag, value, bound) its message names. The grid's and the node side's errors pass
//! through unchanged (`Grid`, `Host`: same message, same causes).

use std::path::PathBuf;

use sotl_grid::{ConfigError, GridError};
use sotl_node::{ControlError, HostError};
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
    /// A simulator or sweep option is out of range; the variant names it.
    #[error("invalid configuration: {0}")]
    Config(#[from] ConfigError),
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
    /// Writing the CSV failed.
    #[error("csv: {0}")]
    Csv(#[from] csv::Error),
    /// A `results.csv` read back for plotting is refused.
    #[error(transparent)]
    Results(#[from] ResultsError),
    /// The sweep's worker threads could not be started.
    #[error("invalid configuration: {0}")]
    ThreadPool(#[from] ThreadPoolError),
    /// Drawing a plot failed.
    #[error("plot {}: {source}", path.display())]
    Plot {
        /// The figure being drawn.
        path: PathBuf,
        /// The plotting backend's error (generic over the backend, hence boxed).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl SimError {
    /// A closure for `map_err` that names `path` in an I/O error.
    pub fn file(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> SimError {
        let path = path.into();
        move |source| SimError::File { path, source }
    }
}

/// A row of a `results.csv` that cannot be plotted; rows are counted as in a text editor (the
/// header is row 1).
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ResultsError {
    /// A column `write_csv` writes is missing.
    #[error("CSV has no column {0:?}")]
    MissingColumn(&'static str),
    /// A field that does not parse, or is out of its range.
    #[error("CSV row {row}: {column} {value:?} is not {expected}")]
    BadField {
        /// The row.
        row: usize,
        /// The column.
        column: &'static str,
        /// The text of the field.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
    /// No rows to plot.
    #[error("the CSV has no rows")]
    Empty,
    /// Rows of both experiments (their figures differ).
    #[error("CSV row {row}: experiment {found} after rows of experiment {first}")]
    MixedExperiments {
        /// The row.
        row: usize,
        /// The first row's experiment.
        first: &'static str,
        /// This row's.
        found: &'static str,
    },
}

/// The worker thread pool of a sweep could not be built.
#[derive(Debug, Error)]
#[error("thread pool: {0}")]
pub struct ThreadPoolError(#[from] pub rayon::ThreadPoolBuildError);
