//! The `candump -L` log format of can-utils: one frame per line,
//! `(1700000000.123456) vcan0 123#DEADBEEF`.
//!
//! [`mod@write`] formats frames (a [`CandumpWriter`] over any `io::Write`, a [`CandumpTap`] for the
//! virtual bus); [`mod@parse`] reads such lines back into any [`embedded_can::Frame`] with typed
//! errors. The frame text follows can-utils' `lib.c`: a standard id as 3 upper-case hex digits, an
//! extended one as 8, `#`, then the data bytes as upper-case hex pairs, or `R` and a DLC digit
//! (omitted when 0) for a remote frame. CAN FD (`##`), error frames and DLCs above 8 are not
//! classic CAN 2.0 data and are rejected by the parser with their own errors.

pub mod parse;
mod timestamp;
pub mod write;

pub use parse::{LogError, LogRecord, ParseError, parse_frame, parse_line, parse_log};
pub use timestamp::Timestamp;
pub use write::{CandumpLine, CandumpTap, CandumpWriter, FrameText, format_frame};
