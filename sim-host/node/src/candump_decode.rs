//! `sotl-sim candump-decode`: a candump `-L` log decoded with the DBC into readable lines.
//!
//! The DBC (`protocol/sotl.dbc`, built in; another with `--dbc`) is parsed with `can-dbc`, and
//! every frame is decoded by the DBC alone: the message is looked up by `id & 0x780` (its node-0
//! entry, under the plain name; `sotl.dbc` also lists it at every node as `Name_N` for stock
//! tools; the node is `id & 0x7F`), each signal is read at its bit
//! position and width (Intel order, the only one the catalogue uses), scaled by its factor and
//! offset, and named by its `VAL_` table; a multiplexed message shows the signals of its
//! multiplexor's value. Lines that are no candump `-L` frame, unknown ids, remote and extended
//! frames, and frames whose length is not the DBC's are reported, never a panic.
//!
//! Two checks ride along: E2E-protected frames (those with a `CRC` signal) are checked against
//! the protocol's CRC-8/AUTOSAR, and every frame is decoded a second time by the project's own
//! decoder (`sotl_protocol::Message::parse` and `for_each_signal`), which must give the same
//! raw values. `--expect-out FILE` writes the decoded raw values in the `--expect` format of
//! `protocol/tools/check_dbc.py`, so that python `cantools` can be held against this decoder.

use std::fmt::{self, Write as _};
use std::io::{BufRead, Write};
use std::path::PathBuf;

use can_dbc::{ByteOrder, Dbc, MessageId, MultiplexIndicator, ValueType};
use clap::Args;
use embedded_can::Frame;
use sotl_protocol::id::FUNCTION_MASK;
use sotl_protocol::{CanFrame, DecodeError, Message};

pub use crate::error::DbcError;
use crate::error::HostError;

/// The project's DBC, built in.
pub const SOTL_DBC: &str = include_str!("../../../protocol/sotl.dbc");

#[derive(Clone, Debug, PartialEq)]
enum Mux {
    Plain,
    Switch,
    When(u64),
}

#[derive(Clone, Debug, PartialEq)]
struct DbcSignal {
    name: String,
    start: u32,
    size: u32,
    signed: bool,
    factor: f64,
    offset: f64,
    mux: Mux,
    values: Vec<(i64, String)>,
}

#[derive(Clone, Debug, PartialEq)]
struct DbcMessage {
    id: u16,
    name: String,
    size: usize,
    signals: Vec<DbcSignal>,
}

/// A DBC ready to decode frames.
#[derive(Clone, Debug, PartialEq)]
pub struct DbcDecoder {
    messages: Vec<DbcMessage>,
}

/// Why a frame could not be decoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum FrameError {
    /// An extended (29-bit) id: the catalogue has none.
    #[error("extended id {0:08X}: not in the DBC")]
    Extended(u32),
    /// A remote frame.
    #[error("remote frame {0:03X}: not in the DBC")]
    Remote(u16),
    /// No DBC message for this id.
    #[error("unknown id {0:03X}")]
    UnknownId(u16),
    /// The frame's length is not the message's.
    #[error("{name} ({id:03X}): {got} data bytes, the DBC says {want}")]
    BadLength {
        /// The frame's id.
        id: u16,
        /// The message's name.
        name: String,
        /// Bytes the DBC gives it.
        want: usize,
        /// Bytes the frame has.
        got: usize,
    },
}

/// One signal's value in a decoded frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalValue<'a> {
    /// Its name.
    pub name: &'a str,
    /// Raw value (sign-extended for signed signals).
    pub raw: i64,
    /// `raw · factor + offset`.
    pub physical: f64,
    /// Its `VAL_` name, if the table has one.
    pub label: Option<&'a str>,
}

/// A frame decoded by the DBC.
#[derive(Clone, Debug, PartialEq)]
pub struct Decoded<'a> {
    /// The frame's id.
    pub id: u16,
    /// The message's name.
    pub name: &'a str,
    /// The node (`id & 0x7F`).
    pub node: u8,
    /// The active signals, in DBC order.
    pub signals: Vec<SignalValue<'a>>,
}

impl fmt::Display for Decoded<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:03X} {} node={}", self.id, self.name, self.node)?;
        for s in &self.signals {
            match s.label {
                Some(l) => write!(f, " {}={l}", s.name)?,
                None if s.physical.fract() == 0.0 && s.physical.abs() < 1e15 => {
                    write!(f, " {}={}", s.name, s.physical as i64)?;
                }
                None => write!(f, " {}={}", s.name, s.physical)?,
            }
        }
        Ok(())
    }
}

impl DbcDecoder {
    /// Parses DBC text.
    ///
    /// # Errors
    /// [`DbcError`] when it does not parse, or uses what this decoder does not read (Motorola
    /// byte order, extended multiplexing, extended ids, signals past 64 bits, whatever their
    /// start bit: `start_bit + size` is checked without wrapping).
    pub fn parse(text: &str) -> Result<DbcDecoder, DbcError> {
        let dbc = Dbc::try_from(text)?;
        let mut messages = Vec::new();
        for m in &dbc.messages {
            let id = match m.id {
                MessageId::Standard(id) => id,
                MessageId::Extended(id) => return Err(DbcError::ExtendedId { message: m.name.clone(), id }),
            };
            let mut signals = Vec::new();
            for s in &m.signals {
                if s.byte_order != ByteOrder::LittleEndian {
                    return Err(DbcError::Motorola { message: m.name.clone(), signal: s.name.clone() });
                }
                if s.size == 0 || s.start_bit.checked_add(s.size).is_none_or(|end| end > 64) {
                    return Err(DbcError::OutsideFrame {
                        message: m.name.clone(),
                        signal: s.name.clone(),
                        start_bit: s.start_bit,
                        size: s.size,
                    });
                }
                let mux = match s.multiplexer_indicator {
                    MultiplexIndicator::Plain => Mux::Plain,
                    MultiplexIndicator::Multiplexor => Mux::Switch,
                    MultiplexIndicator::MultiplexedSignal(v) => Mux::When(v),
                    MultiplexIndicator::MultiplexorAndMultiplexedSignal(_) => {
                        return Err(DbcError::ExtendedMultiplexing {
                            message: m.name.clone(),
                            signal: s.name.clone(),
                        });
                    }
                };
                let values = dbc
                    .value_descriptions_for_signal(m.id, &s.name)
                    .map(|v| v.iter().map(|d| (d.id, d.description.clone())).collect())
                    .unwrap_or_default();
                signals.push(DbcSignal {
                    name: s.name.clone(),
                    start: s.start_bit as u32,
                    size: s.size as u32,
                    signed: s.value_type == ValueType::Signed,
                    factor: s.factor,
                    offset: s.offset,
                    mux,
                    values,
                });
            }
            messages.push(DbcMessage {
                id,
                name: m.name.clone(),
                size: usize::try_from(m.size).unwrap_or(usize::MAX),
                signals,
            });
        }
        Ok(DbcDecoder { messages })
    }

    /// The project's DBC ([`SOTL_DBC`]).
    ///
    /// # Errors
    /// Only if the built-in DBC were broken (a test proves it is not).
    pub fn sotl() -> Result<DbcDecoder, HostError> {
        DbcDecoder::parse(SOTL_DBC)
            .map_err(|source| HostError::Dbc { path: PathBuf::from("protocol/sotl.dbc"), source })
    }

    /// Decodes `frame` by the DBC alone.
    ///
    /// # Errors
    /// [`FrameError`] for a frame the DBC does not describe.
    pub fn decode(&self, frame: &CanFrame) -> Result<Decoded<'_>, FrameError> {
        let id = match frame.id() {
            embedded_can::Id::Standard(s) => s.as_raw(),
            embedded_can::Id::Extended(e) => return Err(FrameError::Extended(e.as_raw())),
        };
        if frame.is_remote_frame() {
            return Err(FrameError::Remote(id));
        }
        let m = self.messages.iter().find(|m| m.id == id & FUNCTION_MASK).ok_or(FrameError::UnknownId(id))?;
        let data = frame.data();
        if data.len() != m.size {
            return Err(FrameError::BadLength { id, name: m.name.clone(), want: m.size, got: data.len() });
        }
        let mut bytes = [0u8; 8];
        for (b, d) in bytes.iter_mut().zip(data) {
            *b = *d;
        }
        let word = u64::from_le_bytes(bytes);
        let raw_of = |s: &DbcSignal| -> i64 {
            let mask = if s.size == 64 { u64::MAX } else { (1u64 << s.size) - 1 };
            let bits = (word >> s.start) & mask;
            if s.signed && s.size < 64 {
                let shift = 64 - s.size;
                ((bits << shift) as i64) >> shift
            } else {
                bits as i64
            }
        };
        let switch = m.signals.iter().find(|s| s.mux == Mux::Switch).map(raw_of);
        let signals = m
            .signals
            .iter()
            .filter(|s| match s.mux {
                Mux::Plain | Mux::Switch => true,
                Mux::When(v) => switch.is_some_and(|w| u64::try_from(w).ok() == Some(v)),
            })
            .map(|s| {
                let raw = raw_of(s);
                SignalValue {
                    name: &s.name,
                    raw,
                    physical: raw as f64 * s.factor + s.offset,
                    label: s.values.iter().find(|(v, _)| *v == raw).map(|(_, l)| l.as_str()),
                }
            })
            .collect();
        Ok(Decoded { id, name: &m.name, node: (id & 0x7F) as u8, signals })
    }
}

/// True when `frame` carries a `CRC` signal whose value is wrong (the E2E check).
fn crc_mismatch(frame: &CanFrame, decoded: &Decoded<'_>) -> bool {
    let Some(crc) = decoded.signals.iter().find(|s| s.name == "CRC") else { return false };
    let (Some(id), Some(protected)) = (frame.standard_id(), frame.data().get(1..)) else { return true };
    i64::from(sotl_protocol::e2e::crc8(sotl_protocol::e2e::data_id(id), protected)) != crc.raw
}

/// Whether the project's own decoder reads the same raw values: `Ok(false)` when the values
/// differ, its [`DecodeError`] when it refuses the frame.
fn agrees_with_protocol(frame: &CanFrame, decoded: &Decoded<'_>) -> Result<bool, DecodeError> {
    let m = Message::parse(frame)?;
    let mut ours = Vec::new();
    m.for_each_signal(|name, v| ours.push((name, v)));
    let dbc: Vec<(&str, u64)> = decoded.signals.iter().map(|s| (s.name, s.raw as u64)).collect();
    Ok(ours == dbc)
}

/// Options of `sotl-sim candump-decode`.
#[derive(Args, Clone, Debug, PartialEq)]
pub struct DecodeArgs {
    /// The candump -L log ('-' for standard input).
    pub log: PathBuf,
    /// Decode with this DBC instead of the built-in protocol/sotl.dbc.
    #[arg(long)]
    pub dbc: Option<PathBuf>,
    /// Write every frame's raw signal values here, in check_dbc.py's --expect format.
    #[arg(long, value_name = "FILE")]
    pub expect_out: Option<PathBuf>,
    /// Print only the summary.
    #[arg(long)]
    pub quiet: bool,
    /// Exit non-zero on any bad line, unknown id, bad length, CRC mismatch or disagreement.
    #[arg(long)]
    pub strict: bool,
}

/// The counts of a decoded log.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DecodeSummary {
    /// Frames read.
    pub frames: u64,
    /// Lines that are no candump -L frame line.
    pub bad_lines: u64,
    /// Frames with an id the DBC does not have (remote and extended frames included).
    pub unknown: u64,
    /// Frames whose length is not the DBC's.
    pub bad_length: u64,
    /// E2E CRC mismatches.
    pub crc_mismatches: u64,
    /// Frames the project's decoder refused although the DBC decodes them (bad CRC, reserved
    /// bits set, an undefined code).
    pub refused_by_protocol: u64,
    /// Frames both decode but to different values: a bug in one of them.
    pub disagreements: u64,
}

impl DecodeSummary {
    /// True when every frame decoded, checked and agreed.
    #[must_use]
    pub fn clean(&self) -> bool {
        self.bad_lines
            + self.unknown
            + self.bad_length
            + self.crc_mismatches
            + self.refused_by_protocol
            + self.disagreements
            == 0
    }
}

impl fmt::Display for DecodeSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "candump-decode: {} frames, {} bad lines, {} unknown id, {} bad length, {} E2E CRC mismatches, \
             {} refused by sotl-protocol, {} disagreements with sotl-protocol",
            self.frames,
            self.bad_lines,
            self.unknown,
            self.bad_length,
            self.crc_mismatches,
            self.refused_by_protocol,
            self.disagreements
        )
    }
}

/// Decodes the log `input` with `dbc`: readable lines to `out`, problems to `err`, raw values
/// in the `--expect` format to `expect`.
///
/// # Errors
/// [`HostError::Io`] when reading or writing fails (a line that is not UTF-8 is no error: it
/// is counted as a bad line).
pub fn decode_log(
    dbc: &DbcDecoder,
    input: impl BufRead,
    mut out: Option<&mut dyn Write>,
    err: &mut dyn Write,
    mut expect: Option<&mut dyn Write>,
) -> Result<DecodeSummary, HostError> {
    let mut sum = DecodeSummary::default();
    let mut line_text = String::new();
    let mut input = input;
    let mut bytes = Vec::new();
    for lineno in 1.. {
        bytes.clear();
        if input.read_until(b'\n', &mut bytes)? == 0 {
            break;
        }
        let Ok(line) = std::str::from_utf8(&bytes) else {
            // One bad byte loses this line only: counted, shown escaped, and the log goes on.
            sum.bad_lines += 1;
            writeln!(
                err,
                "line {lineno}: not UTF-8: {}",
                printable(String::from_utf8_lossy(&bytes).trim_end())
            )?;
            continue;
        };
        let line = line.trim_end_matches(['\n', '\r']);
        if line.trim().is_empty() {
            continue;
        }
        let record = match sotl_bus::candump::parse_line::<CanFrame>(line) {
            Ok(r) => r,
            Err(e) => {
                sum.bad_lines += 1;
                writeln!(err, "line {lineno}: not a candump -L frame ({e}): {}", printable(line))?;
                continue;
            }
        };
        sum.frames += 1;
        let frame = record.frame;
        let decoded = match dbc.decode(&frame) {
            Ok(d) => d,
            Err(e) => {
                match e {
                    FrameError::BadLength { .. } => sum.bad_length += 1,
                    _ => sum.unknown += 1,
                }
                writeln!(err, "line {lineno}: {e}")?;
                continue;
            }
        };
        let crc_bad = crc_mismatch(&frame, &decoded);
        if crc_bad {
            sum.crc_mismatches += 1;
            writeln!(err, "line {lineno}: {} node {}: E2E CRC mismatch", decoded.name, decoded.node)?;
        }
        match agrees_with_protocol(&frame, &decoded) {
            Ok(true) => {}
            Ok(false) => {
                sum.disagreements += 1;
                writeln!(err, "line {lineno}: {}: sotl-protocol decodes other values", decoded.name)?;
            }
            Err(why) => {
                sum.refused_by_protocol += 1;
                if !crc_bad {
                    writeln!(err, "line {lineno}: {}: sotl-protocol refuses it: {why}", decoded.name)?;
                }
            }
        }
        if let Some(o) = out.as_deref_mut() {
            line_text.clear();
            let _ = write!(line_text, "({}) {} {decoded}", record.timestamp, record.interface);
            if crc_bad {
                line_text.push_str(" E2E-CRC-MISMATCH");
            }
            writeln!(o, "{line_text}")?;
        }
        if let Some(x) = expect.as_deref_mut() {
            write!(x, "{} {} node={}", sotl_bus::candump::format_frame(&frame), decoded.name, decoded.node)?;
            for s in &decoded.signals {
                write!(x, " {}={}", s.name, s.raw)?;
            }
            writeln!(x)?;
        }
    }
    Ok(sum)
}

/// `s` with every control character (an escape sequence, a carriage return) written as its Rust
/// escape, so a hostile log line cannot drive the terminal.
fn printable(s: &str) -> String {
    s.chars().map(|c| if c.is_control() { c.escape_debug().to_string() } else { c.to_string() }).collect()
}

/// `sotl-sim candump-decode`: returns the summary (the caller decides the exit status).
///
/// # Errors
/// [`HostError`] for an unreadable log or DBC, or a failed write.
pub fn run_decode(args: &DecodeArgs) -> Result<DecodeSummary, HostError> {
    let dbc = match &args.dbc {
        Some(p) => DbcDecoder::parse(&std::fs::read_to_string(p).map_err(HostError::file(p))?)
            .map_err(|source| HostError::Dbc { path: p.clone(), source })?,
        None => DbcDecoder::sotl()?,
    };
    let input: Box<dyn BufRead> = if args.log.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else {
        Box::new(std::io::BufReader::new(std::fs::File::open(&args.log).map_err(HostError::file(&args.log))?))
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let mut err = std::io::stderr().lock();
    let mut expect = match &args.expect_out {
        Some(p) => Some((p, std::io::BufWriter::new(std::fs::File::create(p).map_err(HostError::file(p))?))),
        None => None,
    };
    let sum = decode_log(
        &dbc,
        input,
        if args.quiet { None } else { Some(&mut out) },
        &mut err,
        expect.as_mut().map(|(_, w)| w as &mut dyn Write),
    )?;
    out.flush()?;
    if let Some((p, w)) = expect.as_mut() {
        w.flush().map_err(HostError::file(p.as_path()))?;
    }
    Ok(sum)
}

#[cfg(test)]
mod tests;
