//! The get/set variable command family: `get` is `[var u8][object string]` to a domain's get
//! command (`0xA0` induction loops, `0xA2` traffic lights, ...), answered by the response
//! command `get + 0x10` with `[var][object][typed value]`; `set` is `[var][object][typed value]`
//! to the domain's set command (`0xC2` traffic lights), answered by a status only.

use crate::traci::error::TraciError;
use crate::traci::framing::{Request, read_command, read_status};
use crate::traci::reader::Reader;
use crate::traci::value::{Value, emit_string};

/// Queues a get of `var` of `object` in the domain whose get command is `domain`.
///
/// # Errors
/// [`TraciError::TooLarge`].
pub fn push_get(req: &mut Request, domain: u8, var: u8, object: &str) -> Result<(), TraciError> {
    let mut content = vec![var];
    emit_string(object, &mut content)?;
    req.push(domain, &content)
}

/// Reads the status and the response of a get queued by [`push_get`].
///
/// # Errors
/// A refusal, a response for another command, variable or object, or a malformed value.
pub fn read_get(r: &mut Reader<'_>, domain: u8, var: u8, object: &str) -> Result<Value, TraciError> {
    read_status(r, domain)?;
    let mut cmd = read_command(r)?;
    let expected = domain.wrapping_add(0x10);
    if cmd.id != expected {
        return Err(TraciError::WrongCommand { expected, got: cmd.id });
    }
    let got_var = cmd.content.u8("variable id")?;
    if got_var != var {
        return Err(TraciError::Shape {
            what: "get response",
            detail: format!("variable 0x{got_var:02x}, expected 0x{var:02x}"),
        });
    }
    let got = cmd.content.string("object id")?;
    if got != object {
        return Err(TraciError::WrongObject { expected: object.to_owned(), got });
    }
    let value = Value::read(&mut cmd.content, "variable value")?;
    if cmd.content.remaining() != 0 {
        return Err(TraciError::LengthMismatch {
            what: "get response",
            declared: cmd.content.position() + cmd.content.remaining(),
            actual: cmd.content.position(),
        });
    }
    Ok(value)
}

/// Queues a set of `var` of `object` to `value` with the domain's set command `domain`.
///
/// # Errors
/// [`TraciError::TooLarge`].
pub fn push_set(
    req: &mut Request,
    domain: u8,
    var: u8,
    object: &str,
    value: &Value,
) -> Result<(), TraciError> {
    let mut content = vec![var];
    emit_string(object, &mut content)?;
    value.emit(&mut content)?;
    req.push(domain, &content)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SUMO 1.28's reply to a traffic light's red-yellow-green state (0xA2, 0x20) of `B1`.
    const STATE_REPLY: &[u8] = &[
        7, 0xA2, 0, 0, 0, 0, 0, // status OK
        18, 0xB2, 0x20, 0, 0, 0, 2, b'B', b'1', 0x0C, 0, 0, 0, 4, b'G', b'G', b'r', b'r',
    ];

    #[test]
    fn a_get_request_is_the_variable_and_the_object() {
        let mut req = Request::new();
        assert!(push_get(&mut req, 0xA2, 0x27, "B1").is_ok());
        // As the Python client sends it.
        assert_eq!(req.to_bytes().ok(), Some(vec![0, 0, 0, 0x0d, 0x09, 0xa2, 0x27, 0, 0, 0, 2, 0x42, 0x31]));
    }

    #[test]
    fn a_get_reply_gives_the_typed_value() {
        let v = read_get(&mut Reader::new(STATE_REPLY), 0xA2, 0x20, "B1");
        assert_eq!(v.ok(), Some(Value::String("GGrr".into())));
    }

    #[test]
    fn a_reply_about_another_object_is_refused() {
        let v = read_get(&mut Reader::new(STATE_REPLY), 0xA2, 0x20, "C1");
        assert!(matches!(v, Err(TraciError::WrongObject { .. })));
    }

    #[test]
    fn a_reply_with_a_wrong_response_id_is_refused() {
        let mut bytes = STATE_REPLY.to_vec();
        bytes[8] = 0xB0;
        let v = read_get(&mut Reader::new(&bytes), 0xA2, 0x20, "B1");
        assert!(matches!(v, Err(TraciError::WrongCommand { expected: 0xB2, got: 0xB0 })));
    }

    #[test]
    fn a_set_request_carries_the_typed_value() {
        let mut req = Request::new();
        assert!(push_set(&mut req, 0xC2, 0x20, "B1", &Value::String("rrrr".into())).is_ok());
        assert_eq!(
            req.to_bytes().ok(),
            Some(vec![
                0, 0, 0, 22, 18, 0xC2, 0x20, 0, 0, 0, 2, b'B', b'1', 0x0C, 0, 0, 0, 4, b'r', b'r', b'r', b'r'
            ])
        );
    }
}
