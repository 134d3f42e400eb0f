//! The emulated node's settings, read from its semihosting command line.
//!
//! `tools/qemu-run.sh ELF ARG...` passes `ARG`s through QEMU's `-semihosting-config arg=`:
//!
//! | argument | default | meaning |
//! |---|---|---|
//! | `node=N` | 1 | node address, 1..=127 |
//! | `method=NAME` | sotl-platoon | control method |
//! | `detectors=presence\|counts` | presence | LoopPresence or DetectorCounts frames |
//! | `heartbeat=N` | 10 | a status frame every N steps |
//! | `sync-timeout-ms=N` | 2000 | master lost after this long without sync (untimed syncs) |
//! | `detector-timeout-ms=N` | 500 | step without a detector frame this long after the sync |

use sotl_board_node::control::CoreConfig;
use sotl_board_node::node::{DetectorSource, LocalStart, NodeConfig};
use sotl_firmware::detector::LoopApproachConfig;
use sotl_firmware::safety::supervisor::MonitorSource;
use sotl_firmware::safety::{MonitorConfig, StartupSequence};
use sotl_firmware::{Method, Params, Site};
use sotl_protocol::Node;

/// A bad argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, defmt::Format)]
pub enum ArgError {
    /// The command line could not be read over semihosting.
    Unreadable,
    /// An argument that is no `key=value` of the table above.
    Unknown,
    /// A value out of range or unparsable.
    BadValue,
}

/// The paper's configuration of one simulated intersection, as the simulator's nodes run it.
#[must_use]
pub fn paper_node(node: Node, method: Method) -> NodeConfig {
    NodeConfig {
        node,
        core: CoreConfig {
            method,
            params: Params::PAPER,
            site: Site::default(),
            monitor: MonitorConfig::PAPER,
            source: MonitorSource::Commanded,
            startup: StartupSequence::NONE,
            loops: LoopApproachConfig::simulation(Params::PAPER.lambda),
            seed: u64::from(node.get()),
        },
        detectors: DetectorSource::LoopPresence,
        local_start: LocalStart::AfterSyncLoss,
        sync_timeout_ms: 2000,
        detector_timeout_ms: 500,
        heartbeat_ticks: 10,
    }
}

/// Reads the command line into a node configuration.
///
/// # Errors
/// [`ArgError`] for the first bad argument.
pub fn read() -> Result<NodeConfig, ArgError> {
    let args = semihosting::experimental::env::args::<256>().map_err(|_| ArgError::Unreadable)?;
    let mut config = paper_node(Node::new(1).ok_or(ArgError::BadValue)?, Method::SotlPlatoon);
    for arg in (&args).skip(1) {
        let arg = arg.map_err(|_| ArgError::BadValue)?;
        let (key, value) = arg.split_once('=').ok_or(ArgError::Unknown)?;
        let number = || value.parse::<u32>().map_err(|_| ArgError::BadValue);
        match key {
            "node" => {
                let n = u8::try_from(number()?).map_err(|_| ArgError::BadValue)?;
                config.node = Node::new(n).filter(|n| !n.is_master()).ok_or(ArgError::BadValue)?;
                config.core.seed = u64::from(n);
            }
            "method" => config.core.method = value.parse().map_err(|_| ArgError::BadValue)?,
            "detectors" => {
                config.detectors = match value {
                    "presence" => DetectorSource::LoopPresence,
                    "counts" => DetectorSource::DetectorCounts,
                    _ => return Err(ArgError::BadValue),
                }
            }
            "heartbeat" => config.heartbeat_ticks = number()?.max(1),
            "sync-timeout-ms" => config.sync_timeout_ms = number()?,
            "detector-timeout-ms" => config.detector_timeout_ms = number()?,
            _ => return Err(ArgError::Unknown),
        }
    }
    Ok(config)
}
