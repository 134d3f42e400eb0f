//! TraCI framing: a message is a 4-byte big-endian length (itself included) and commands; a
//! command is `[len u8][id u8][content]`, or `[0][len i32][id u8][content]` when longer than
//! 255 bytes. SUMO answers every command with a status command (`[len][id][status u8][string]`),
//! followed by a response command for the queries.

use crate::traci::error::TraciError;
use crate::traci::reader::Reader;

/// Commands queued for one message, and the ids whose status replies are due.
#[derive(Clone, Debug, Default)]
pub struct Request {
    body: Vec<u8>,
    ids: Vec<u8>,
}

impl Request {
    /// An empty message.
    #[must_use]
    pub fn new() -> Request {
        Request::default()
    }

    /// Appends command `id` with `content`, in the short form when it fits.
    ///
    /// # Errors
    /// [`TraciError::TooLarge`] for content past `i32::MAX` bytes.
    pub fn push(&mut self, id: u8, content: &[u8]) -> Result<(), TraciError> {
        let short = content.len() + 2;
        if let Ok(len) = u8::try_from(short) {
            self.body.push(len);
        } else {
            let long = i32::try_from(content.len() + 6).map_err(|_| TraciError::TooLarge(content.len()))?;
            self.body.push(0);
            self.body.extend_from_slice(&long.to_be_bytes());
        }
        self.body.push(id);
        self.body.extend_from_slice(content);
        self.ids.push(id);
        Ok(())
    }

    /// The ids of the queued commands, in order.
    #[must_use]
    pub fn ids(&self) -> &[u8] {
        &self.ids
    }

    /// True when no command is queued.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Empties the message, keeping its buffers (a step loop reuses one request).
    pub fn clear(&mut self) {
        self.body.clear();
        self.ids.clear();
    }

    /// The whole message, its length in front.
    ///
    /// # Errors
    /// [`TraciError::TooLarge`] past `i32::MAX` bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>, TraciError> {
        let mut out = Vec::with_capacity(self.body.len() + 4);
        self.write_to(&mut out)?;
        Ok(out)
    }

    /// Writes the whole message, its length in front, into `out` (replacing its contents).
    ///
    /// # Errors
    /// [`TraciError::TooLarge`] past `i32::MAX` bytes.
    pub fn write_to(&self, out: &mut Vec<u8>) -> Result<(), TraciError> {
        out.clear();
        self.append_to(out)
    }

    /// Appends the whole message, its length in front, to `out` (messages sent in one write).
    ///
    /// # Errors
    /// [`TraciError::TooLarge`] past `i32::MAX` bytes.
    pub fn append_to(&self, out: &mut Vec<u8>) -> Result<(), TraciError> {
        let len = i32::try_from(self.body.len() + 4).map_err(|_| TraciError::TooLarge(self.body.len()))?;
        out.extend_from_slice(&len.to_be_bytes());
        out.extend_from_slice(&self.body);
        Ok(())
    }
}

/// The body of a whole message (length prefix checked and removed).
///
/// # Errors
/// [`TraciError::ShortRead`] below 4 bytes, [`TraciError::LengthMismatch`] when the prefix
/// disagrees with the bytes.
pub fn message_body(message: &[u8]) -> Result<&[u8], TraciError> {
    let mut r = Reader::new(message);
    let declared = r.count("message length")?;
    if declared != message.len() {
        return Err(TraciError::LengthMismatch { what: "message", declared, actual: message.len() });
    }
    r.take(declared - 4, "message body")
}

/// One command read from a reply: its id and its content.
#[derive(Clone, Debug)]
pub struct Command<'a> {
    /// The command id.
    pub id: u8,
    /// The content after the id.
    pub content: Reader<'a>,
}

/// Reads one command (short or long length form).
///
/// # Errors
/// [`TraciError::ShortRead`], or [`TraciError::LengthMismatch`] for a length below its own header.
pub fn read_command<'a>(r: &mut Reader<'a>) -> Result<Command<'a>, TraciError> {
    let short = usize::from(r.u8("command length")?);
    let (len, header) = if short == 0 { (r.count("command length")?, 6) } else { (short, 2) };
    if len < header {
        return Err(TraciError::LengthMismatch { what: "command", declared: len, actual: header });
    }
    let id = r.u8("command id")?;
    let content = r.take(len - header, "command content")?;
    Ok(Command { id, content: Reader::new(content) })
}

/// Reads the status reply to command `expected`; a status other than 0 is a refusal.
///
/// # Errors
/// [`TraciError::WrongCommand`], [`TraciError::Refused`] with SUMO's message, or a malformed
/// status.
pub fn read_status(r: &mut Reader<'_>, expected: u8) -> Result<(), TraciError> {
    let mut cmd = read_command(r)?;
    if cmd.id != expected {
        return Err(TraciError::WrongCommand { expected, got: cmd.id });
    }
    let status = cmd.content.u8("status")?;
    let message = cmd.content.string("status message")?;
    if cmd.content.remaining() != 0 {
        return Err(TraciError::LengthMismatch {
            what: "status",
            declared: cmd.content.position() + cmd.content.remaining(),
            actual: cmd.content.position(),
        });
    }
    if status != 0 {
        return Err(TraciError::Refused { command: expected, status, message });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_command_has_a_one_byte_length() {
        let mut req = Request::new();
        assert!(req.push(0x02, &[0; 8]).is_ok());
        assert_eq!(req.to_bytes().ok(), Some(vec![0, 0, 0, 14, 10, 0x02, 0, 0, 0, 0, 0, 0, 0, 0]));
    }

    #[test]
    fn a_long_command_has_a_zero_then_an_i32_length() {
        let mut req = Request::new();
        assert!(req.push(0xC2, &[7; 300]).is_ok());
        let bytes = req.to_bytes().unwrap_or_default();
        assert_eq!(&bytes[4..10], &[0, 0, 0, 1, 0x32, 0xC2]);
        assert_eq!(bytes.len(), 4 + 6 + 300);
        let body = message_body(&bytes).unwrap_or_default();
        let mut r = Reader::new(body);
        let cmd = read_command(&mut r);
        assert!(matches!(cmd, Ok(Command { id: 0xC2, ref content }) if content.remaining() == 300));
    }

    #[test]
    fn a_status_other_than_zero_is_a_refusal_with_sumos_message() {
        // The status SUMO sends for an unknown traffic light.
        let mut bytes = vec![0, 0xC2, 0x01, 0, 0, 0, 6];
        bytes.extend_from_slice(b"no tls");
        bytes[0] = u8::try_from(bytes.len()).unwrap_or(0);
        let err = read_status(&mut Reader::new(&bytes), 0xC2);
        assert!(
            matches!(err, Err(TraciError::Refused { command: 0xC2, status: 1, ref message }) if message == "no tls"),
            "{err:?}"
        );
    }

    #[test]
    fn a_status_for_another_command_is_refused() {
        let bytes = [7, 0x7F, 0, 0, 0, 0, 0];
        assert!(matches!(
            read_status(&mut Reader::new(&bytes), 0x02),
            Err(TraciError::WrongCommand { expected: 0x02, got: 0x7F })
        ));
    }

    #[test]
    fn a_message_length_that_disagrees_with_the_bytes_is_a_mismatch() {
        assert!(matches!(
            message_body(&[0, 0, 0, 9, 1, 2]),
            Err(TraciError::LengthMismatch { what: "message", declared: 9, actual: 6 })
        ));
    }

    #[test]
    fn a_command_length_below_its_header_is_a_mismatch() {
        assert!(matches!(read_command(&mut Reader::new(&[1, 0x02])), Err(TraciError::LengthMismatch { .. })));
    }

    #[test]
    fn a_truncated_command_is_a_short_read() {
        assert!(matches!(read_command(&mut Reader::new(&[9, 0x02, 0])), Err(TraciError::ShortRead { .. })));
    }
}
