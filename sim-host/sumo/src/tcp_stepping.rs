//! [`TcpStepping`]: a run's SUMO as a `sumo` process on a free loopback port, stepped over
//! TraCI ([`crate::traci::Client`]): the changed states and the step in one message, the loop
//! reads after it (`src/traci/step_presence.rs`, `src/traci/quiet_lanes.rs`).

use std::path::Path;
use std::time::Duration;

use crate::cpu_time;
use crate::error::SumoError;
use crate::stepping::{LoopsRead, Stepping};
use crate::sumo_home::SumoHome;
use crate::sumo_process::SumoProcess;
use crate::traci::Client;
use crate::traci::quiet_lanes::QuietLanes;
use crate::traci::step_presence::LoopGets;

/// A `sumo` process and the TraCI client connected to it.
#[derive(Debug)]
pub struct TcpStepping {
    process: SumoProcess,
    client: Client,
    /// Every loop's get, encoded once.
    gets: LoopGets,
}

impl Stepping for TcpStepping {
    fn start(sumo: &SumoHome, args: &[String], log: &Path, loops: LoopsRead<'_>) -> Result<Self, SumoError> {
        let mut process = SumoProcess::start(sumo, args, log)?;
        let client = process.connect().map_err(|e| process.explain(e))?;
        let gets = LoopGets::new(loops.ids, loops.reads)?;
        Ok(TcpStepping { process, client, gets })
    }

    fn set_states_and_step<'a>(
        &mut self,
        states: impl Iterator<Item = (&'a str, &'a [u8])>,
        quiet: &mut QuietLanes,
        presence: &mut [bool],
    ) -> Result<(), SumoError> {
        self.client
            .set_states_and_step_quiet(states, &self.gets, quiet, presence)
            .map_err(|e| self.process.explain(e.into()))
    }

    fn step_to(&mut self, target: f64) -> Result<(), SumoError> {
        self.client.step_to(target).map_err(|e| self.process.explain(e.into()))
    }

    fn cpu(&self) -> Duration {
        cpu_time::of_process(None, false) + self.process.cpu()
    }

    fn close(self) -> Result<(), SumoError> {
        let TcpStepping { mut process, client, .. } = self;
        client.close().map_err(|e| process.explain(e.into()))?;
        process.wait()
    }
}
