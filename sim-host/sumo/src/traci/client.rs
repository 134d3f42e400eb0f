//! [`Client`]: the commands `sotl-sumo` needs, each one message and one reply over a
//! [`Transport`].

use std::net::SocketAddr;
use std::time::Duration;

use crate::traci::control;
use crate::traci::error::TraciError;
use crate::traci::framing::Request;
use crate::traci::induction_loop::{self, LoopReading};
use crate::traci::quiet_lanes::QuietLanes;
use crate::traci::reader::Reader;
use crate::traci::step_presence::{self, LoopGets};
use crate::traci::subscription::{self, SubscriptionResult};
use crate::traci::traffic_light::{self, Link, Program};
use crate::traci::transport::Transport;
use crate::traci::value::Value;
use crate::traci::variable;

/// A TraCI client.
#[derive(Debug)]
pub struct Client {
    transport: Transport,
    /// The step loop's request and command content, reused every step.
    step: Request,
    /// A step's loop gets when only some loops are read, reused every step.
    loops: Request,
    scratch: Vec<u8>,
}

impl Client {
    /// Connects to SUMO at `addr`, waiting up to `wait` for it to listen.
    ///
    /// # Errors
    /// [`TraciError::Io`].
    pub fn connect(addr: SocketAddr, wait: Duration) -> Result<Client, TraciError> {
        Ok(Client {
            transport: Transport::connect(addr, wait)?,
            step: Request::new(),
            loops: Request::new(),
            scratch: Vec::new(),
        })
    }

    fn exchange<T>(
        &mut self,
        req: &Request,
        read: impl FnOnce(&mut Reader<'_>) -> Result<T, TraciError>,
    ) -> Result<T, TraciError> {
        read_whole(self.transport.exchange(req)?, read)
    }

    /// SUMO's API level and version.
    ///
    /// # Errors
    /// A refusal or a malformed reply.
    pub fn version(&mut self) -> Result<control::Version, TraciError> {
        let mut req = Request::new();
        control::push_get_version(&mut req)?;
        self.exchange(&req, control::read_version)
    }

    fn get_tls(&mut self, var: u8, id: &str) -> Result<Value, TraciError> {
        let mut req = Request::new();
        variable::push_get(&mut req, traffic_light::CMD_GET, var, id)?;
        self.exchange(&req, |r| variable::read_get(r, traffic_light::CMD_GET, var, id))
    }

    /// The ids of every traffic light.
    ///
    /// # Errors
    /// A refusal or a malformed reply.
    pub fn traffic_light_ids(&mut self) -> Result<Vec<String>, TraciError> {
        Ok(self.get_tls(traffic_light::VAR_ID_LIST, "")?.as_string_list("traffic light ids")?.to_vec())
    }

    /// The links of light `id`, per signal index.
    ///
    /// # Errors
    /// A refusal (unknown light) or a malformed reply.
    pub fn controlled_links(&mut self, id: &str) -> Result<Vec<Vec<Link>>, TraciError> {
        traffic_light::controlled_links(&self.get_tls(traffic_light::VAR_CONTROLLED_LINKS, id)?)
    }

    /// Every program of light `id`.
    ///
    /// # Errors
    /// A refusal or a malformed reply.
    pub fn programs(&mut self, id: &str) -> Result<Vec<Program>, TraciError> {
        traffic_light::programs(&self.get_tls(traffic_light::VAR_COMPLETE_DEFINITION, id)?)
    }

    /// The id of the program light `id` runs.
    ///
    /// # Errors
    /// A refusal or a malformed reply.
    pub fn current_program(&mut self, id: &str) -> Result<String, TraciError> {
        Ok(self.get_tls(traffic_light::VAR_CURRENT_PROGRAM, id)?.as_str("current program")?.to_owned())
    }

    /// The red-yellow-green state light `id` shows.
    ///
    /// # Errors
    /// A refusal or a malformed reply.
    pub fn state(&mut self, id: &str) -> Result<String, TraciError> {
        Ok(self.get_tls(traffic_light::VAR_STATE, id)?.as_str("traffic light state")?.to_owned())
    }

    /// One loop's reading of the last step, polled (tests and diagnostics).
    ///
    /// # Errors
    /// A refusal or a malformed reply.
    pub fn loop_reading(&mut self, id: &str) -> Result<LoopReading, TraciError> {
        let mut req = Request::new();
        let (n, occ) =
            (induction_loop::VAR_LAST_STEP_VEHICLE_NUMBER, induction_loop::VAR_LAST_STEP_OCCUPANCY);
        variable::push_get(&mut req, induction_loop::CMD_GET, n, id)?;
        variable::push_get(&mut req, induction_loop::CMD_GET, occ, id)?;
        let (vehicles, occupancy) = self.exchange(&req, |r| {
            let v = variable::read_get(r, induction_loop::CMD_GET, n, id)?;
            let o = variable::read_get(r, induction_loop::CMD_GET, occ, id)?;
            Ok((v, o))
        })?;
        let vehicles = vehicles.as_int("loop vehicle number")?;
        Ok(LoopReading {
            vehicles: u32::try_from(vehicles)
                .map_err(|_| TraciError::NegativeLength { what: "loop vehicle number", value: vehicles })?,
            occupancy: occupancy.as_double("loop occupancy")?,
        })
    }

    /// Subscribes to `vars` (induction-loop variables) of every loop in `ids`, 256 loops a
    /// message; from then on every [`set_states_and_step`](Self::set_states_and_step) returns
    /// their values.
    ///
    /// # Errors
    /// A refusal (an unknown loop) or a malformed reply.
    pub fn subscribe_loops(&mut self, ids: &[String], vars: &[u8]) -> Result<(), TraciError> {
        for chunk in ids.chunks(256) {
            let mut req = Request::new();
            for id in chunk {
                subscription::push_subscribe(&mut req, subscription::CMD_SUBSCRIBE_INDUCTION_LOOP, id, vars)?;
            }
            self.exchange(&req, |r| {
                for id in chunk {
                    subscription::read_subscribe(r, subscription::CMD_SUBSCRIBE_INDUCTION_LOOP, id)?;
                }
                Ok(())
            })?;
        }
        Ok(())
    }

    /// Sets each `(light, state)` of `states`, then runs one simulation step, in one message;
    /// returns the step's subscription results.
    ///
    /// # Errors
    /// A refused state (wrong length, unknown light) or a malformed reply.
    pub fn set_states_and_step(
        &mut self,
        states: &[(&str, &str)],
    ) -> Result<Vec<SubscriptionResult>, TraciError> {
        let mut req = Request::new();
        for (id, state) in states {
            variable::push_set(
                &mut req,
                traffic_light::CMD_SET,
                traffic_light::VAR_STATE,
                id,
                &Value::String((*state).to_owned()),
            )?;
        }
        control::push_simulation_step(&mut req, 0.0)?;
        self.exchange(&req, |r| {
            for _ in states {
                crate::traci::framing::read_status(r, traffic_light::CMD_SET)?;
            }
            control::read_simulation_step(r)
        })
    }

    /// Queues in the step's message the state sets of `states` and one simulation step;
    /// returns the number of sets (each gets a status in the reply).
    fn push_sets_and_step<'a>(
        &mut self,
        states: impl Iterator<Item = (&'a str, &'a [u8])>,
    ) -> Result<usize, TraciError> {
        self.step.clear();
        let mut sets = 0;
        for (light, state) in states {
            step_presence::push_set_state(&mut self.step, &mut self.scratch, light, state)?;
            sets += 1;
        }
        control::push_simulation_step(&mut self.step, 0.0)?;
        Ok(sets)
    }

    /// Sets each `(light, state)` of `states` and runs one simulation step in one message, then
    /// reads every loop of `gets` in a second, both sent in one write; writes each loop's bit (in
    /// [`LoopGets::ids`] order) into `presence`. Allocates nothing once its buffers have grown.
    ///
    /// # Errors
    /// A refused state (wrong length, unknown light) or loop, or a malformed reply.
    pub fn set_states_and_step_presence<'a>(
        &mut self,
        states: impl Iterator<Item = (&'a str, &'a [u8])>,
        gets: &LoopGets,
        presence: &mut [bool],
    ) -> Result<(), TraciError> {
        let sets = self.push_sets_and_step(states)?;
        if gets.request().is_empty() {
            // SUMO sends no reply to an empty message: without a loop, the step alone.
            let body = self.transport.exchange(&self.step)?;
            return read_whole(body, |r| step_presence::read_step(r, sets));
        }
        let (step, loops) = self.transport.exchange_two(&self.step, gets.request())?;
        read_whole(step, |r| step_presence::read_step(r, sets))?;
        read_whole(loops, |r| step_presence::read_loop_bits(r, gets, presence))
    }

    /// As [`set_states_and_step_presence`](Self::set_states_and_step_presence), reading only the
    /// loops `quiet` cannot tell free: the watched lanes' vehicle numbers go with the step (in
    /// the same write), then the loops of the lanes not known empty in a third message; the
    /// others' bits are "no vehicle" (`src/traci/quiet_lanes.rs`).
    ///
    /// # Errors
    /// As [`set_states_and_step_presence`](Self::set_states_and_step_presence).
    pub fn set_states_and_step_quiet<'a>(
        &mut self,
        states: impl Iterator<Item = (&'a str, &'a [u8])>,
        gets: &LoopGets,
        quiet: &mut QuietLanes,
        presence: &mut [bool],
    ) -> Result<(), TraciError> {
        if quiet.is_empty() {
            return self.set_states_and_step_presence(states, gets, presence);
        }
        let sets = self.push_sets_and_step(states)?;
        let (step, lanes) = self.transport.exchange_two(&self.step, quiet.lane_gets().request())?;
        read_whole(step, |r| step_presence::read_step(r, sets))?;
        read_whole(lanes, |r| quiet.read_occupied(r))?;
        let wanted = quiet.plan(presence);
        self.loops.clear();
        gets.push_selected(wanted, &mut self.loops)?;
        if self.loops.is_empty() {
            // SUMO sends no reply to an empty message: no loop to read.
            return read_whole(&[], |r| step_presence::read_selected_bits(r, gets, wanted, presence));
        }
        let body = self.transport.exchange(&self.loops)?;
        read_whole(body, |r| step_presence::read_selected_bits(r, gets, wanted, presence))
    }

    /// Reads every loop of `gets` (their bits of the step last run) into `presence`, without
    /// stepping.
    ///
    /// # Errors
    /// A refused loop or a malformed reply.
    pub fn read_presence(&mut self, gets: &LoopGets, presence: &mut [bool]) -> Result<(), TraciError> {
        let body = self.transport.exchange(gets.request())?;
        read_whole(body, |r| step_presence::read_loop_bits(r, gets, presence))
    }

    /// Runs the simulation up to `target` seconds (several steps in one exchange), discarding
    /// subscription results.
    ///
    /// # Errors
    /// A refusal or a malformed reply.
    pub fn step_to(&mut self, target: f64) -> Result<(), TraciError> {
        let mut req = Request::new();
        control::push_simulation_step(&mut req, target)?;
        self.exchange(&req, control::read_simulation_step).map(|_| ())
    }

    /// Ends the simulation: SUMO writes its outputs and exits.
    ///
    /// # Errors
    /// A refusal or a broken connection.
    pub fn close(mut self) -> Result<(), TraciError> {
        let mut req = Request::new();
        control::push_close(&mut req)?;
        self.exchange(&req, |r| crate::traci::framing::read_status(r, control::CMD_CLOSE))
    }
}

/// Reads `body` with `read`, which must consume all of it.
fn read_whole<T>(
    body: &[u8],
    read: impl FnOnce(&mut Reader<'_>) -> Result<T, TraciError>,
) -> Result<T, TraciError> {
    let mut r = Reader::new(body);
    let out = read(&mut r)?;
    if r.remaining() != 0 {
        return Err(TraciError::LengthMismatch { what: "reply", declared: body.len(), actual: r.position() });
    }
    Ok(out)
}
