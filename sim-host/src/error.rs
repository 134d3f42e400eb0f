//! The simulator's typed errors: one enum per concern, each variant keeping its cause or the
//! facts (flag, value, bound) its message names.

use std::path::PathBuf;

use thiserror::Error;

/// Why a simulation could not be set up or run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A grid, run or bus option is out of range; the variant names it.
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
    /// The firmware refused the controller parameters.
    #[error("controller parameters: {0}")]
    Params(#[from] sotl_firmware::ParamsError),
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
    /// The DBC handed to the candump decoder is refused.
    #[error("{}: {source}", path.display())]
    Dbc {
        /// The DBC file (`protocol/sotl.dbc` for the built-in one).
        path: PathBuf,
        /// What is wrong with it.
        #[source]
        source: crate::candump_decode::DbcError,
    },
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

/// A bad option or configuration value, named with the flag or field and the bound it breaks.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A value outside its range.
    #[error("{field} = {value}: must be {bound}")]
    OutOfRange {
        /// The field or flag.
        field: &'static str,
        /// The value given.
        value: String,
        /// The range it must be in.
        bound: &'static str,
    },
    /// Two values that do not fit together.
    #[error("{0}")]
    Conflict(&'static str),
    /// A run of no ticks would average over nothing.
    #[error("--ticks 0: a run needs at least one tick")]
    NoTicks,
    /// A warm-up that leaves no tick to measure.
    #[error("--warmup {warmup} must be below --ticks {ticks} (no tick would be measured)")]
    WarmupCoversRun {
        /// Warm-up ticks.
        warmup: u32,
        /// Ticks of the run.
        ticks: u32,
    },
    /// An experiment name that is neither `a` nor `b`.
    #[error("unknown experiment {0:?} (a or b)")]
    UnknownExperiment(String),
    /// A method name the firmware does not know.
    #[error("{source}: {name:?}")]
    UnknownMethod {
        /// The name given.
        name: String,
        /// The firmware's refusal.
        #[source]
        source: sotl_firmware::UnknownMethod,
    },
    /// A text that is not of the form its flag takes.
    #[error("{flag} {text:?}: expected {form}")]
    Syntax {
        /// The flag.
        flag: &'static str,
        /// The text given.
        text: String,
        /// The form expected, with an example.
        form: &'static str,
    },
    /// The first seed plus the number of seeds does not fit a u64.
    #[error("--seed {seed} --seeds {seeds}: the last seed would pass {}", u64::MAX)]
    SeedOverflow {
        /// First seed.
        seed: u64,
        /// Seeds asked for.
        seeds: u32,
    },
    /// A range with more values than a sweep may hold.
    #[error("{flag} {text:?} gives {count} values; at most {max}")]
    TooManyValues {
        /// The flag.
        flag: &'static str,
        /// The range given.
        text: String,
        /// Values it gives.
        count: u64,
        /// The bound.
        max: u64,
    },
    /// More runs than a sweep may hold (methods × cars × faulty fractions × seeds).
    #[error("the sweep has {runs} runs; at most {max}")]
    TooManyRuns {
        /// Runs asked for.
        runs: u64,
        /// The bound.
        max: u64,
    },
    /// A node address that is no intersection of the grid.
    #[error("node {node} is no intersection of this grid ({intersections} intersections)")]
    NoSuchNode {
        /// The address.
        node: u8,
        /// Intersections of the grid.
        intersections: usize,
    },
    /// More intersections than one bus addresses.
    #[error("{intersections} intersections: one bus addresses at most {max} nodes")]
    TooManyNodes {
        /// Intersections of the grid.
        intersections: usize,
        /// The bus's bound.
        max: usize,
    },
    /// Zone counts that the DetectorCounts frame cannot carry exactly.
    #[error(
        "zone counts over the bus: blocks of up to {longest} patches (near zone {near}) exceed the \
         DetectorCounts frame's {max_approaching} approaching / {max_near} near vehicles; use \
         --detectors loop, shorter blocks, or --bus direct"
    )]
    CountsDoNotFit {
        /// The longest block, patches.
        longest: usize,
        /// Its near zone, patches.
        near: usize,
        /// The frame's bound on approaching vehicles.
        max_approaching: u16,
        /// The frame's bound on near vehicles.
        max_near: u16,
    },
    /// A grid with more road cells than the simulator holds.
    #[error("{cells} road cells; at most {max}")]
    TooManyCells {
        /// Road cells of the grid.
        cells: usize,
        /// The bound.
        max: usize,
    },
    /// Two intersections with no approach patch between them.
    #[error("roads too dense: intersections at ({x}, {y}) and the one before it touch")]
    RoadsTooDense {
        /// The intersection's x.
        x: i32,
        /// The intersection's y.
        y: i32,
    },
    /// The node refused its configuration.
    #[error("node {node}: {source}")]
    Node {
        /// The node address.
        node: u8,
        /// The node's refusal.
        #[source]
        source: sotl_board_node::control::CoreError,
    },
    /// The worker thread pool could not be built.
    #[error("thread pool: {0}")]
    ThreadPool(#[from] rayon::ThreadPoolBuildError),
    /// An output path that cannot be written; checked before any work starts.
    #[error("{flag} {}: cannot be written: {source}", path.display())]
    Unwritable {
        /// The flag.
        flag: &'static str,
        /// The path.
        path: PathBuf,
        /// What the OS said.
        #[source]
        source: std::io::Error,
    },
    /// A car placement that does not fit the grid (test and story set-up).
    #[error("car placement: {0}")]
    Placement(&'static str),
    /// A car id that does not exist.
    #[error("no car {0}")]
    NoCar(usize),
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
    /// The implementation's own error ([`crate::SignalControl::Error`], generic, hence boxed).
    #[error(transparent)]
    Backend(Box<dyn std::error::Error + Send + Sync>),
    /// The bus master failed.
    #[error(transparent)]
    Bus(#[from] crate::bus_control::BusControlError),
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
