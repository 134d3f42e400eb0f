//! Variable subscriptions: `[begin f64][end f64][object string][n u8][var u8 ...]` to a domain's
//! subscribe command (`0xD0` induction loops, `0xD2` traffic lights, `0xDD` lane-area detectors),
//! answered now and after every simulation step by the response command `subscribe + 0x10` with
//! `[object][n u8]` and per variable `[var][status u8][typed value]` (on a status other than 0,
//! a typed string with SUMO's message).

use crate::traci::error::TraciError;
use crate::traci::framing::{Request, read_command, read_status};
use crate::traci::reader::Reader;
use crate::traci::value::{Value, emit_string};

/// Subscribe to induction-loop variables.
pub const CMD_SUBSCRIBE_INDUCTION_LOOP: u8 = 0xD0;
/// Subscribe to traffic-light variables.
pub const CMD_SUBSCRIBE_TRAFFIC_LIGHT: u8 = 0xD2;
/// Subscribe to lane-area detector variables.
pub const CMD_SUBSCRIBE_LANE_AREA: u8 = 0xDD;

/// SUMO's "whole simulation" time bounds of a subscription.
const BEGIN_ALWAYS: f64 = -1073741824.0;
const END_ALWAYS: f64 = 1073741824.0;

/// One object's subscribed values after a step.
#[derive(Clone, Debug, PartialEq)]
pub struct SubscriptionResult {
    /// The response command id (`subscribe + 0x10`).
    pub response: u8,
    /// The object.
    pub object: String,
    /// Per variable: its id and its value, or SUMO's message when it could not be read.
    pub values: Vec<(u8, Result<Value, String>)>,
}

impl SubscriptionResult {
    /// The value of `var`.
    ///
    /// # Errors
    /// [`TraciError::Shape`] when `var` is missing, [`TraciError::Refused`] when SUMO reported it
    /// as unreadable.
    pub fn value(&self, var: u8) -> Result<&Value, TraciError> {
        match self.values.iter().find(|(v, _)| *v == var) {
            Some((_, Ok(value))) => Ok(value),
            Some((_, Err(message))) => {
                Err(TraciError::Refused { command: self.response, status: 1, message: message.clone() })
            }
            None => Err(TraciError::Shape {
                what: "subscription result",
                detail: format!("`{}` has no variable 0x{var:02x}", self.object),
            }),
        }
    }
}

/// Queues a subscription of `vars` of `object` for the whole simulation.
///
/// # Errors
/// [`TraciError::TooLarge`] for more than 255 variables or an oversized id.
pub fn push_subscribe(req: &mut Request, domain: u8, object: &str, vars: &[u8]) -> Result<(), TraciError> {
    let n = u8::try_from(vars.len()).map_err(|_| TraciError::TooLarge(vars.len()))?;
    let mut content = Vec::with_capacity(24 + object.len() + vars.len());
    content.extend_from_slice(&BEGIN_ALWAYS.to_be_bytes());
    content.extend_from_slice(&END_ALWAYS.to_be_bytes());
    emit_string(object, &mut content)?;
    content.push(n);
    content.extend_from_slice(vars);
    req.push(domain, &content)
}

/// Reads the status and the first result of a subscription queued by [`push_subscribe`].
///
/// # Errors
/// A refusal, a result for another domain or object, or a malformed reply.
pub fn read_subscribe(
    r: &mut Reader<'_>,
    domain: u8,
    object: &str,
) -> Result<SubscriptionResult, TraciError> {
    read_status(r, domain)?;
    let result = read_subscription_result(r)?;
    let expected = domain.wrapping_add(0x10);
    if result.response != expected {
        return Err(TraciError::WrongCommand { expected, got: result.response });
    }
    if result.object != object {
        return Err(TraciError::WrongObject { expected: object.to_owned(), got: result.object });
    }
    Ok(result)
}

/// Reads one variable-subscription result command.
///
/// # Errors
/// [`TraciError::Shape`] for a context subscription (never made by this client), or a malformed
/// result.
pub fn read_subscription_result(r: &mut Reader<'_>) -> Result<SubscriptionResult, TraciError> {
    let mut cmd = read_command(r)?;
    if !(0xE0..=0xEF).contains(&cmd.id) {
        return Err(TraciError::Shape {
            what: "subscription result",
            detail: format!("command 0x{:02x} is not a variable subscription result", cmd.id),
        });
    }
    let object = cmd.content.string("subscribed object")?;
    let n = cmd.content.u8("subscribed variable count")?;
    let mut values = Vec::with_capacity(usize::from(n));
    for _ in 0..n {
        let var = cmd.content.u8("subscribed variable")?;
        let status = cmd.content.u8("subscribed variable status")?;
        let value = Value::read(&mut cmd.content, "subscribed value")?;
        let entry = if status == 0 {
            Ok(value)
        } else {
            Err(value
                .as_str("subscription error")
                .map(str::to_owned)
                .unwrap_or_else(|_| format!("{value:?}")))
        };
        values.push((var, entry));
    }
    if cmd.content.remaining() != 0 {
        return Err(TraciError::LengthMismatch {
            what: "subscription result",
            declared: cmd.content.position() + cmd.content.remaining(),
            actual: cmd.content.position(),
        });
    }
    Ok(SubscriptionResult { response: cmd.id, object, values })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result_bytes(object: &str, vars: &[(u8, u8, Value)]) -> Vec<u8> {
        let mut content = Vec::new();
        let _ = emit_string(object, &mut content);
        content.push(u8::try_from(vars.len()).unwrap_or(0));
        for (var, status, value) in vars {
            content.push(*var);
            content.push(*status);
            let _ = value.emit(&mut content);
        }
        let mut bytes = vec![u8::try_from(content.len() + 2).unwrap_or(0), 0xE0];
        bytes.extend_from_slice(&content);
        bytes
    }

    #[test]
    fn a_subscribe_request_spans_the_whole_simulation() {
        let mut req = Request::new();
        assert!(push_subscribe(&mut req, CMD_SUBSCRIBE_INDUCTION_LOOP, "d1", &[0x10, 0x13]).is_ok());
        let bytes = req.to_bytes().unwrap_or_default();
        assert_eq!(bytes[5], 0xD0);
        assert_eq!(&bytes[6..14], &BEGIN_ALWAYS.to_be_bytes());
        assert_eq!(&bytes[bytes.len() - 3..], &[2, 0x10, 0x13]);
    }

    #[test]
    fn a_result_gives_each_variable() {
        let bytes = result_bytes("d1", &[(0x10, 0, Value::Int(2)), (0x13, 0, Value::Double(37.5))]);
        let result = read_subscription_result(&mut Reader::new(&bytes));
        let result = result.unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(result.object, "d1");
        assert_eq!(result.value(0x10).ok(), Some(&Value::Int(2)));
        assert_eq!(result.value(0x13).ok(), Some(&Value::Double(37.5)));
        assert!(matches!(result.value(0x16), Err(TraciError::Shape { .. })));
    }

    #[test]
    fn a_variable_sumo_could_not_read_keeps_its_message() {
        let bytes = result_bytes("d1", &[(0x10, 0xFF, Value::String("no such variable".into()))]);
        let result = read_subscription_result(&mut Reader::new(&bytes)).unwrap_or_else(|e| panic!("{e}"));
        assert!(
            matches!(result.value(0x10), Err(TraciError::Refused { ref message, .. }) if message == "no such variable")
        );
    }

    #[test]
    fn a_result_with_trailing_bytes_is_a_length_mismatch() {
        let mut bytes = result_bytes("d1", &[(0x10, 0, Value::Int(0))]);
        bytes.push(0);
        bytes[0] += 1;
        assert!(matches!(
            read_subscription_result(&mut Reader::new(&bytes)),
            Err(TraciError::LengthMismatch { .. })
        ));
    }

    #[test]
    fn a_result_for_another_object_is_refused() {
        let mut bytes = vec![7, CMD_SUBSCRIBE_INDUCTION_LOOP, 0, 0, 0, 0, 0];
        bytes.extend(result_bytes("d2", &[(0x10, 0, Value::Int(0))]));
        assert!(matches!(
            read_subscribe(&mut Reader::new(&bytes), CMD_SUBSCRIBE_INDUCTION_LOOP, "d1"),
            Err(TraciError::WrongObject { .. })
        ));
    }
}
