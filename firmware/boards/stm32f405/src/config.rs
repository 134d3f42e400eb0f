//! Build-time settings and the field timing profile of this board.
//!
//! `build.rs` turns `SOTL_NODE`, `SOTL_METHOD`, `SOTL_TICK_MS` and `SOTL_HSE_HZ` into the
//! constants below (see the board README). The paper's parameters count ticks of a simulated
//! patch; on a street a tick is [`TICK_MS`] of wall time, so yellow, all-red and the monitor's
//! minimum yellow are converted from seconds here, while `θ`, `ω`, `μ`, `λ` keep the paper's
//! values and `φ_min` stays 20 ticks (10 s at the default 500 ms tick).

use sotl_firmware::detector::{LoopApproachConfig, LoopConfig};
use sotl_firmware::safety::supervisor::MonitorSource;
use sotl_firmware::safety::{MonitorConfig, StartupSequence};
use sotl_firmware::{Params, Site, Ticks};
use sotl_firmware_node::control::CoreConfig;
use sotl_firmware_node::node::{LocalStart, NodeConfig};
use sotl_protocol::NodeId;

include!(concat!(env!("OUT_DIR"), "/config.rs"));

/// Ticks in `ms` milliseconds, rounded up (a safety time is never shortened).
#[must_use]
pub const fn ticks(ms: u32) -> Ticks {
    Ticks(ms.div_ceil(TICK_MS))
}

/// Yellow: 4 s (ITE for about 50 km/h; the safety profile of `sotl-firmware` will supersede it).
pub const YELLOW_MS: u32 = 4000;
/// All-red clearance: 2 s.
pub const ALL_RED_MS: u32 = 2000;
/// The conflict monitor's shortest accepted yellow: 3 s (NEMA TS2 trips below 2.7 s).
pub const MIN_YELLOW_MS: u32 = 3000;
/// Start-up: 10 s flashing red, then 4 s all-red.
pub const STARTUP_FLASH_MS: u32 = 10_000;
/// Start-up all-red.
pub const STARTUP_ALL_RED_MS: u32 = 4000;
/// Loop outputs must agree for this long before a change counts (contact bounce, adjacent-lane
/// splash-over): 100 ms, at least one tick.
pub const DEBOUNCE_MS: u32 = 100;
/// A loop occupied longer than this is stuck on (NTCIP max presence): 5 minutes.
pub const MAX_PRESENCE_MS: u32 = 300_000;

/// The controller parameters of the field profile, over the method's own profile
/// (`Params::for_method`: sotl-2012's Table 1 values, max-pressure's and actuated's maximum red).
pub const PARAMS: Params = Params {
    yellow: ticks(YELLOW_MS),
    all_red: ticks(ALL_RED_MS),
    max_green: Some(ticks(120_000)),
    ..Params::for_method(METHOD)
};

/// The whole control-core configuration of this board.
#[must_use]
pub const fn core_config() -> CoreConfig {
    let debounce = ticks(DEBOUNCE_MS).get();
    CoreConfig {
        method: METHOD,
        params: PARAMS,
        site: Site { x: 0, y: 0, r: 80 },
        monitor: MonitorConfig {
            conflict_trip: Ticks(1),
            min_yellow: ticks(MIN_YELLOW_MS),
            dark_trip: Ticks(2),
        },
        source: if cfg!(feature = "lamp-readback") {
            MonitorSource::ReadBack
        } else {
            MonitorSource::Commanded
        },
        startup: StartupSequence { flash: ticks(STARTUP_FLASH_MS), all_red: ticks(STARTUP_ALL_RED_MS) },
        loops: LoopApproachConfig {
            loops: LoopConfig {
                debounce: if debounce > 255 { 255 } else { debounce as u8 },
                max_presence: Some(ticks(MAX_PRESENCE_MS)),
                ..LoopConfig::SIMULATION
            },
            ..LoopApproachConfig::simulation(Params::PAPER.lambda)
        },
        seed: NODE as u64,
    }
}

/// Without a sync for this long (untimed syncs) the node runs on its own tick: 3 periods.
pub const SYNC_TIMEOUT_MS: u32 = 3 * TICK_MS;

/// The node configuration: stand-alone from power-on on TIM2, joining a master's lock-step when
/// sync frames arrive (then each sync is a tick), back to local on sync loss.
#[must_use]
pub const fn node_config() -> NodeConfig {
    NodeConfig {
        node: match NodeId::new(NODE) {
            Some(n) => n,
            None => NodeId::MAX,
        },
        core: core_config(),
        detectors: DETECTORS,
        local_start: LocalStart::AtBoot,
        sync_timeout_ms: SYNC_TIMEOUT_MS,
        detector_timeout_ms: TICK_MS / 2,
        heartbeat_ticks: sotl_protocol::frames::status::HEARTBEAT_PERIOD_TICKS,
        // The acceptance filter passes the sync and this node's detector and beyond frames;
        // a method that reads spillback or downstream queues (sotl-2012, max-pressure) steps
        // once both the detector and the beyond frame of the tick came, the others on the
        // detector frame alone.
        reads_beyond: METHOD.reads_beyond(),
    }
}
