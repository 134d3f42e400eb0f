//! Simulation control: get version (`0x00`), simulation step (`0x02`), close (`0x7F`).

use crate::traci::error::TraciError;
use crate::traci::framing::{Request, read_command, read_status};
use crate::traci::reader::Reader;
use crate::traci::subscription::{SubscriptionResult, read_subscription_result};

/// Get version.
pub const CMD_GET_VERSION: u8 = 0x00;
/// Simulation step.
pub const CMD_SIMULATION_STEP: u8 = 0x02;
/// Close.
pub const CMD_CLOSE: u8 = 0x7F;

/// SUMO's API level and version text (`22`, `SUMO 1.28.0`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Version {
    /// The TraCI API level.
    pub api: i32,
    /// The version text.
    pub text: String,
}

/// Queues get version.
///
/// # Errors
/// Never in practice ([`TraciError::TooLarge`] is impossible for an empty command).
pub fn push_get_version(req: &mut Request) -> Result<(), TraciError> {
    req.push(CMD_GET_VERSION, &[])
}

/// Reads the reply to get version.
///
/// # Errors
/// A refusal or a malformed reply.
pub fn read_version(r: &mut Reader<'_>) -> Result<Version, TraciError> {
    read_status(r, CMD_GET_VERSION)?;
    let mut cmd = read_command(r)?;
    if cmd.id != CMD_GET_VERSION {
        return Err(TraciError::WrongCommand { expected: CMD_GET_VERSION, got: cmd.id });
    }
    let api = cmd.content.i32("API version")?;
    let text = cmd.content.string("version text")?;
    Ok(Version { api, text })
}

/// Queues one simulation step to `target` seconds (0: exactly one step).
///
/// # Errors
/// Never in practice.
pub fn push_simulation_step(req: &mut Request, target: f64) -> Result<(), TraciError> {
    req.push(CMD_SIMULATION_STEP, &target.to_be_bytes())
}

/// Reads the reply to a simulation step: the subscription results of this step.
///
/// # Errors
/// A refusal or a malformed reply.
pub fn read_simulation_step(r: &mut Reader<'_>) -> Result<Vec<SubscriptionResult>, TraciError> {
    read_status(r, CMD_SIMULATION_STEP)?;
    let n = r.count("subscription result count")?;
    let mut out = Vec::with_capacity(n.min(r.remaining()));
    for _ in 0..n {
        out.push(read_subscription_result(r)?);
    }
    Ok(out)
}

/// Queues close: SUMO ends the simulation, writes its outputs and exits.
///
/// # Errors
/// Never in practice.
pub fn push_close(req: &mut Request) -> Result<(), TraciError> {
    req.push(CMD_CLOSE, &[])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traci::framing::message_body;

    #[test]
    fn the_version_reply_of_sumo_1_28_reads_as_api_22() {
        // Bytes SUMO 1.28.0 sent, with the message length in front.
        let msg: &[u8] = &[
            0, 0, 0, 0x20, 7, 0, 0, 0, 0, 0, 0, 0x15, 0, 0, 0, 0, 0x16, 0, 0, 0, 0x0b, b'S', b'U', b'M',
            b'O', b' ', b'1', b'.', b'2', b'8', b'.', b'0',
        ];
        let body = message_body(msg).unwrap_or_default();
        let v = read_version(&mut Reader::new(body));
        assert_eq!(v.ok(), Some(Version { api: 22, text: "SUMO 1.28.0".into() }));
    }

    #[test]
    fn a_step_request_is_a_raw_double() {
        let mut req = Request::new();
        assert!(push_simulation_step(&mut req, 0.0).is_ok());
        assert_eq!(req.to_bytes().ok(), Some(vec![0, 0, 0, 0x0e, 0x0a, 0x02, 0, 0, 0, 0, 0, 0, 0, 0]));
    }

    #[test]
    fn a_step_reply_without_subscriptions_is_empty() {
        let reply = [7, 0x02, 0, 0, 0, 0, 0, 0, 0, 0, 0];
        assert_eq!(read_simulation_step(&mut Reader::new(&reply)).ok(), Some(Vec::new()));
    }

    #[test]
    fn a_step_reply_promising_more_results_than_it_has_is_a_short_read() {
        let reply = [7, 0x02, 0, 0, 0, 0, 0, 0, 0, 0, 2];
        assert!(matches!(read_simulation_step(&mut Reader::new(&reply)), Err(TraciError::ShortRead { .. })));
    }
}
