//! Why a single-intersection run was refused or stopped.

use std::path::PathBuf;

use sotl_firmware::lamp_sequence::Violation;
use sotl_firmware::{ParamsError, PhaseControllerError};

/// A single-intersection run that cannot start, or whose lamps broke the rule set.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SiteSimError {
    /// The site file cannot be read or does not validate (the message names the file and line).
    #[error(transparent)]
    SiteFile(#[from] sotl_site_file::ReadError),
    /// `--method` names no method.
    #[error("--method {name:?}: {source}")]
    UnknownMethod {
        /// The name given.
        name: String,
        /// The firmware's refusal.
        #[source]
        source: sotl_firmware::UnknownMethod,
    },
    /// A rate that is not a number.
    #[error("{flag} {text:?}: not a number")]
    RateNotANumber {
        /// `--arrivals` or `--ped-arrivals`.
        flag: &'static str,
        /// The offending entry.
        text: String,
        /// The parser's refusal.
        #[source]
        source: std::num::ParseFloatError,
    },
    /// A rate flag that is negative or not finite, is not of the form it must have, or names no
    /// group of the right kind.
    #[error("{flag} {text:?}: {reason}")]
    BadRate {
        /// `--arrivals` or `--ped-arrivals`.
        flag: &'static str,
        /// The offending text (the whole flag or one entry).
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// `--ticks 0`.
    #[error("--ticks 0: a run needs at least one tick")]
    NoTicks,
    /// A site tick that does not divide one second, so the car model's one-second step falls
    /// between controller ticks.
    #[error("{}: a tick of {tick_ms} ms does not divide the car model's 1000 ms step", path.display())]
    TickNotDividingSecond {
        /// The site file.
        path: PathBuf,
        /// Its tick length.
        tick_ms: u32,
    },
    /// The parameters scaled to the site's tick are refused.
    #[error("controller parameters at the site's tick: {0}")]
    Params(#[source] ParamsError),
    /// The phase controller refuses the site or the parameters.
    #[error("phase controller: {0}")]
    Controller(#[source] PhaseControllerError),
    /// `--bus virtual` with `--detection ideal`: the bus carries loop presence, not zone counts.
    #[error(
        "--bus virtual needs --detection loops: the bus carries the site's loop presence, not zone counts"
    )]
    BusNeedsLoops,
    /// `--event-log` with `--detection loops` or `--bus virtual`: the site run's log is the
    /// phase controller's own, which only the ideal direct run steps in process.
    #[error(
        "--event-log needs --detection ideal and --bus direct: the site run logs the phase controller it steps itself"
    )]
    EventLogNeedsIdealDetection,
    /// `--detection` names no detection.
    #[error("--detection {0:?}: expected ideal or loops")]
    UnknownDetection(String),
    /// `--bus` names no controller side a site run has.
    #[error("--bus {0:?}: a site run takes direct or virtual")]
    UnknownBus(String),
    /// A bus option a site run does not take.
    #[error("{0}: not available with --site (a site run's bus is the lossless virtual bus)")]
    BusOptionNotForSites(&'static str),
    /// `--candump` without `--bus virtual`: a direct run puts nothing on a bus.
    #[error("--candump needs --bus virtual: a direct site run puts no frame on a bus")]
    CandumpNeedsBus,
    /// The monitor card built from the site does not match it.
    #[error("monitor card: {0}")]
    MonitorCard(#[source] sotl_firmware::safety::ProgramMismatch),
    /// The site node refused to start.
    #[error("site node: {0}")]
    Node(#[source] sotl_firmware_node::site_node::SiteNodeError),
    /// The run over the virtual bus failed.
    #[error("site bus: {0}")]
    Bus(#[source] sotl_node::site_bus::SiteBusError),
    /// A tick's lamps broke the lamp-sequence rule set: a hard error, the run stops.
    #[error("tick {tick}: lamps broke the lamp-sequence rules: {violation}")]
    Violation {
        /// The controller tick.
        tick: u64,
        /// The first rule broken.
        #[source]
        violation: Violation,
    },
    /// The CSV output could not be written.
    #[error("{}: {source}", path.display())]
    Output {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: csv::Error,
    },
}
