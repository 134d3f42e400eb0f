//! The grid model's typed errors, and the vocabulary of bad options every host crate shares.

use std::path::PathBuf;

use thiserror::Error;

/// Why a grid, a run configuration or its controllers could not be built.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GridError {
    /// A grid or run option is out of range; the variant names it.
    #[error("invalid configuration: {0}")]
    Config(#[from] ConfigError),
    /// The firmware refused the controller parameters.
    #[error("controller parameters: {0}")]
    Params(#[from] sotl_firmware::ParamsError),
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
