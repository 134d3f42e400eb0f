//! [`LibsumoStepping`]: a run's SUMO in this process, stepped through libsumo with what the
//! TCP backend sends as messages: the changed lights' states, one step, the watched lanes'
//! vehicle numbers, then the loops not known free (`src/traci/quiet_lanes.rs`), each bit
//! read from the same SUMO variable as over TraCI ([`LoopRead`]), so the runs are the same.

use std::path::Path;
use std::time::Duration;

use crate::cpu_time;
use crate::error::SumoError;
use crate::libsumo::session::{Reads, Session, Variable};
use crate::libsumo_error::LibsumoError;
use crate::stepping::{LoopsRead, Stepping};
use crate::sumo_home::SumoHome;
use crate::traci::quiet_lanes::QuietLanes;
use crate::traci::step_presence::LoopRead;

/// The open simulation and its registered reads.
#[derive(Debug)]
pub struct LibsumoStepping {
    session: Session,
    /// Every loop's one variable, in the flat presence buffer's order.
    loops: Reads,
    loop_ids: Vec<String>,
    loop_reads: Vec<LoopRead>,
    /// The watched lanes' vehicle numbers.
    lanes: Reads,
    lane_ids: Vec<String>,
    /// The last values read, reused every step.
    loop_values: Vec<f64>,
    lane_values: Vec<f64>,
}

impl LibsumoStepping {
    /// Writes `values` of the wanted loops as their bits into `presence`, "no vehicle" for the
    /// others.
    fn loop_bits(&self, wanted: Option<&[bool]>, presence: &mut [bool]) -> Result<(), LibsumoError> {
        for (k, cell) in presence.iter_mut().enumerate() {
            if wanted.is_some_and(|w| !w.get(k).copied().unwrap_or(true)) {
                *cell = false;
                continue;
            }
            let value = self.loop_values.get(k).copied().unwrap_or(0.0);
            let read = self.loop_reads.get(k).copied().unwrap_or(LoopRead::Presence);
            *cell = read.bit_of(value).ok_or_else(|| LibsumoError::Value {
                what: read.what(),
                id: self.loop_ids.get(k).cloned().unwrap_or_default(),
                value,
            })?;
        }
        Ok(())
    }
}

fn variable(read: LoopRead) -> Variable {
    match read {
        LoopRead::Presence => Variable::LoopVehicleNumber,
        LoopRead::Standing => Variable::LoopMeanSpeed,
    }
}

impl Stepping for LibsumoStepping {
    fn start(sumo: &SumoHome, args: &[String], log: &Path, loops: LoopsRead<'_>) -> Result<Self, SumoError> {
        if loops.ids.len() != loops.reads.len() {
            return Err(LibsumoError::Table(format!(
                "{} loops with {} readings",
                loops.ids.len(),
                loops.reads.len()
            ))
            .into());
        }
        if let Some(dir) = log.parent() {
            std::fs::create_dir_all(dir).map_err(SumoError::io(dir))?;
        }
        let mut session = Session::start(&sumo.home, args, log)?;
        let variables: Vec<Variable> = loops.reads.iter().map(|&r| variable(r)).collect();
        let loop_reads = session.define_reads(loops.ids, &variables)?;
        let lane_ids: Vec<String> = loops.quiet.lanes().iter().map(|l| l.lane.clone()).collect();
        let lanes = session.define_reads(&lane_ids, &vec![Variable::LaneVehicleNumber; lane_ids.len()])?;
        Ok(LibsumoStepping {
            session,
            loop_values: vec![0.0; loops.ids.len()],
            lane_values: vec![0.0; lane_ids.len()],
            loops: loop_reads,
            loop_ids: loops.ids.to_vec(),
            loop_reads: loops.reads.to_vec(),
            lanes,
            lane_ids,
        })
    }

    fn set_states_and_step<'a>(
        &mut self,
        states: impl Iterator<Item = (&'a str, &'a [u8])>,
        quiet: &mut QuietLanes,
        presence: &mut [bool],
    ) -> Result<(), SumoError> {
        for (light, state) in states {
            self.session.set_state(light, state)?;
        }
        self.session.step(0.0)?;
        if quiet.is_empty() {
            self.session.read(&self.loops, None, &mut self.loop_values)?;
            return Ok(self.loop_bits(None, presence)?);
        }
        self.session.read(&self.lanes, None, &mut self.lane_values)?;
        for (k, (cell, &value)) in quiet.occupied_mut().iter_mut().zip(&self.lane_values).enumerate() {
            *cell = LoopRead::Presence.bit_of(value).ok_or_else(|| LibsumoError::Value {
                what: "lane vehicle number",
                id: self.lane_ids.get(k).cloned().unwrap_or_default(),
                value,
            })?;
        }
        let wanted = quiet.plan(presence);
        self.session.read(&self.loops, Some(wanted), &mut self.loop_values)?;
        Ok(self.loop_bits(Some(wanted), presence)?)
    }

    fn step_to(&mut self, target: f64) -> Result<(), SumoError> {
        Ok(self.session.step(target)?)
    }

    fn cpu(&self) -> Duration {
        cpu_time::of_process(None, false)
    }

    fn close(self) -> Result<(), SumoError> {
        Ok(self.session.close()?)
    }
}
