//! [`TraciError`]: every way a TraCI exchange can fail, with what was expected and found.

use std::string::FromUtf8Error;

/// A refused command, a malformed reply or a broken connection.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TraciError {
    /// SUMO answered a command with a status other than 0 (`0x01` failed, `0xFF` not
    /// implemented), and its message.
    #[error("SUMO refused command 0x{command:02x} (status 0x{status:02x}): {message}")]
    Refused {
        /// The refused command's id.
        command: u8,
        /// The status byte.
        status: u8,
        /// SUMO's description.
        message: String,
    },
    /// The reply ended before `what` was complete.
    #[error("TraCI reply too short: {what} needs {needed} bytes at offset {offset}, {left} left")]
    ShortRead {
        /// What was being read.
        what: &'static str,
        /// Offset in the message.
        offset: usize,
        /// Bytes needed.
        needed: usize,
        /// Bytes left.
        left: usize,
    },
    /// A reply for another command than the one sent.
    #[error("TraCI reply for command 0x{got:02x}, expected 0x{expected:02x}")]
    WrongCommand {
        /// The command id expected.
        expected: u8,
        /// The command id found.
        got: u8,
    },
    /// A value of another type than the one the command returns.
    #[error("TraCI value {what}: type byte 0x{got:02x}, expected 0x{expected:02x}")]
    WrongType {
        /// Which value.
        what: &'static str,
        /// The type byte expected.
        expected: u8,
        /// The type byte found.
        got: u8,
    },
    /// A type byte this client does not know.
    #[error("TraCI value {what}: unknown type byte 0x{got:02x}")]
    UnknownType {
        /// Which value.
        what: &'static str,
        /// The type byte found.
        got: u8,
    },
    /// A declared length that does not match the bytes it frames.
    #[error("TraCI {what}: declared length {declared}, actual {actual}")]
    LengthMismatch {
        /// What the length frames.
        what: &'static str,
        /// The declared length.
        declared: usize,
        /// The actual length.
        actual: usize,
    },
    /// A negative count or length.
    #[error("TraCI {what}: negative length {value}")]
    NegativeLength {
        /// What was counted.
        what: &'static str,
        /// The value found.
        value: i32,
    },
    /// A reply about another object than the one asked for.
    #[error("TraCI reply about `{got}`, expected `{expected}`")]
    WrongObject {
        /// The object asked for.
        expected: String,
        /// The object the reply names.
        got: String,
    },
    /// A value whose structure is not the one the variable has.
    #[error("TraCI value {what}: {detail}")]
    Shape {
        /// Which value.
        what: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// A string that is not UTF-8.
    #[error("TraCI string in {what} is not UTF-8")]
    BadUtf8 {
        /// Which value.
        what: &'static str,
        /// The decoding error.
        #[source]
        source: FromUtf8Error,
    },
    /// A request too large for TraCI's 32-bit lengths.
    #[error("TraCI request too large: {0} bytes")]
    TooLarge(usize),
    /// The socket failed or SUMO closed it.
    #[error("TraCI connection: {0}")]
    Io(#[from] std::io::Error),
}
