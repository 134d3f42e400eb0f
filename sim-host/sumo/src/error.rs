//! [`SumoError`]: what can go wrong around a co-simulation, each variant naming the file, light
//! or command at fault and keeping its cause.

use std::path::PathBuf;

use crate::traci::TraciError;

/// An error of `sotl-sumo`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SumoError {
    /// The project's virtual environment has no SUMO.
    #[error("no SUMO in the project's virtual environment ({python}): run tools/python-env.sh ({detail})")]
    NoSumo {
        /// The interpreter asked.
        python: PathBuf,
        /// What failed.
        detail: String,
    },
    /// The project's virtual environment's interpreter could not be started.
    #[error("no SUMO in the project's virtual environment ({python}): run tools/python-env.sh ({source})")]
    NoPython {
        /// The interpreter asked.
        python: PathBuf,
        /// Why it did not start.
        #[source]
        source: std::io::Error,
    },
    /// A SUMO tool could not be started or failed.
    #[error("`{command}` failed: {detail}")]
    Tool {
        /// The command line.
        command: String,
        /// Its exit status and the end of its error output.
        detail: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A SUMO output file that is not XML (the parser's error, with its position).
    #[error("{path}: {source}")]
    XmlSyntax {
        /// The file.
        path: PathBuf,
        /// The parser's error.
        #[source]
        source: roxmltree::Error,
    },
    /// A SUMO output file that is XML but not what SUMO writes.
    #[error("{path}: {source}")]
    Xml {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: crate::outputs::OutputError,
    },
    /// A `.net.xml` that is not a SUMO network.
    #[error("{path}: {source}")]
    Network {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: crate::network::NetworkError,
    },
    /// A light's lane that the network does not have (loops cannot be placed on it).
    #[error("light `{light}`: {source}")]
    Lane {
        /// The light.
        light: String,
        /// The network's refusal.
        #[source]
        source: crate::network::NetworkError,
    },
    /// A TraCI exchange failed.
    #[error("TraCI: {0}")]
    Traci(#[from] TraciError),
    /// The libsumo backend failed, or is not available.
    #[error("{0}")]
    Libsumo(#[from] crate::libsumo_error::LibsumoError),
    /// A light's program cannot be turned into a site.
    #[error("light `{light}`: {source}")]
    Program {
        /// The light.
        light: String,
        /// What is wrong.
        #[source]
        source: crate::program_error::ProgramError,
    },
    /// The site built from a light's program failed validation.
    #[error("light `{light}`: the site built from its program is invalid: {source}")]
    Site {
        /// The light.
        light: String,
        /// The validation error, naming the line of the written site file.
        #[source]
        source: sotl_site_file::SiteFileError,
    },
    /// The firmware refused to build a light's controller.
    #[error("light `{light}`: the phase controller refused its site: {source}")]
    Controller {
        /// The light.
        light: String,
        /// The firmware's reason.
        #[source]
        source: sotl_firmware::PhaseControllerError,
    },
    /// The site monitor could not be programmed from a light's site.
    #[error("light `{light}`: the site monitor refused its program: {source}")]
    Monitor {
        /// The light.
        light: String,
        /// The firmware's reason.
        #[source]
        source: sotl_firmware::safety::ProgramMismatch,
    },
    /// The virtual CAN bus between the co-simulation and the controllers failed.
    #[error("virtual CAN bus: {0}")]
    Bus(#[from] crate::link_error::LinkError),
    /// Controller parameters refused by the firmware.
    #[error("controller parameters: {0}")]
    Params(#[from] sotl_firmware::ParamsError),
    /// Field timing refused by the firmware.
    #[error("field timing: {0}")]
    FieldTiming(#[from] sotl_firmware::FieldTimingError),
    /// The site monitor tripped on a state about to be pushed: a hard error.
    #[error("site monitor tripped at light `{light}`, t = {time} s, state `{state}`: {fault}")]
    Conflict {
        /// The light.
        light: String,
        /// Simulated time.
        time: f64,
        /// The state string pushed.
        state: String,
        /// The monitor's fault.
        fault: sotl_firmware::safety::SiteMonitorFault,
    },
    /// A figure could not be drawn.
    #[error("{path}: drawing failed: {source}")]
    Plot {
        /// The figure.
        path: PathBuf,
        /// The plotting backend's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The font embedded for the figures does not parse (plotters' `InvalidFont` carries no
    /// detail and is no `Error`).
    #[error("{path}: the embedded font does not parse")]
    BadFont {
        /// The font file the binary embeds.
        path: PathBuf,
    },
    /// `--controller` names no controller.
    #[error("unknown controller `{name}`: one of {known}")]
    UnknownController {
        /// The name given.
        name: String,
        /// The project's method names and SUMO's types.
        known: String,
        /// The method parser's refusal.
        #[source]
        source: sotl_firmware::UnknownMethod,
    },
    /// The event log's files could not be named or written.
    #[error("--event-log: {0}")]
    EventLog(#[from] sotl_atspm_csv::AtspmCsvError),
    /// `--event-log` with one of SUMO's own controllers, which keep no project log.
    #[error("--event-log needs one of the project's methods: SUMO's own controller `{0}` keeps no event log")]
    EventLogOfSumo(String),
    /// `--bus` names no link.
    #[error("--bus {0}: direct or virtual")]
    UnknownBus(String),
    /// `--backend` names no backend.
    #[error("--backend {0}: tcp or libsumo")]
    UnknownBackend(String),
    /// A grid size outside `2..=26`.
    #[error("grid size {0} is outside 2..=26")]
    GridSize(u8),
    /// A simulation step other than 1000 or 100 ms.
    #[error("step of {0} ms: 1000 or 100")]
    Step(u32),
    /// `--end` not after `--begin`.
    #[error("--end {end} must be after --begin {begin}")]
    EndBeforeBegin {
        /// `--begin`, s.
        begin: u32,
        /// `--end`, s.
        end: u32,
    },
}

impl SumoError {
    /// An [`SumoError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> SumoError {
        let path = path.into();
        move |source| SumoError::Io { path, source }
    }
}
