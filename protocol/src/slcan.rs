//! SLCAN (Lawicel CAN232/CANUSB) ASCII framing: CAN frames and adapter commands over a serial
//! line. The emulated board (QEMU has no CAN controller) and the HIL harness carry the bus
//! over a UART with it.
//!
//! Lines end in `\r` (CR). Hex digits are written upper case and read in either case.
//!
//! | line | meaning |
//! |---|---|
//! | `tIIILDD..` | standard data frame: 3 hex id digits, DLC `0..=8`, 2 hex digits per byte |
//! | `TIIIIIIIILDD..` | extended data frame: 8 hex id digits |
//! | `rIIIL`, `RIIIIIIIIL` | standard / extended remote frame |
//! | any frame line `+ TTTT` | optional 16-bit timestamp (ms, 4 hex digits), accepted on input |
//! | `O`, `C`, `L` | open the channel, close it, open listen-only |
//! | `S0`..`S8` | bit rate 10k, 20k, 50k, 100k, 125k, 250k, 500k, 800k, 1M (`S6` = 500 kbit/s) |
//! | `Z0`, `Z1` | timestamps off / on |
//! | `V` | version request |
//! | empty line | the adapter's OK |
//! | `z`, `Z` | the adapter's "frame queued" (after `t` / `T`) |
//! | BEL (`0x07`) alone | the adapter's error reply |
//!
//! [`Decoder`] is a streaming decoder fed one byte at a time, with a fixed 32-byte line buffer.
//! It resynchronizes after garbage: a bad line yields one [`SlcanError`] and decoding resumes
//! at the next CR, and at once at any letter that can only start a line (`t T r R O S L V Z z`,
//! none of them a hex digit), so a frame line is never lost to the garbage before it.

use embedded_can::{Frame, Id};

use crate::frame::{CanFrame, raw_to_id};

/// The longest line, CR included: `T` + 8 id + 1 DLC + 16 data + 4 timestamp + CR = 31.
pub const MAX_LINE: usize = 32;

const CR: u8 = b'\r';
const BEL: u8 = 0x07;

/// An encoded line, CR included.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Line {
    bytes: [u8; MAX_LINE],
    len: u8,
}

impl Line {
    const fn empty() -> Line {
        Line { bytes: [0; MAX_LINE], len: 0 }
    }

    fn push(&mut self, b: u8) {
        if let Some(slot) = self.bytes.get_mut(usize::from(self.len)) {
            *slot = b;
            self.len += 1;
        }
    }

    fn push_hex(&mut self, value: u32, digits: u32) {
        for i in (0..digits).rev() {
            self.push(HEX.get(((value >> (4 * i)) & 0xF) as usize).copied().unwrap_or(b'0'));
        }
    }

    /// The line's bytes, ending in CR (or a lone BEL for [`nack`]).
    #[must_use]
    pub fn as_bytes(&self) -> &[u8] {
        self.bytes.get(..usize::from(self.len)).unwrap_or(&[])
    }
}

impl AsRef<[u8]> for Line {
    fn as_ref(&self) -> &[u8] {
        self.as_bytes()
    }
}

const HEX: &[u8; 16] = b"0123456789ABCDEF";

/// SLCAN bit rates (`S0`..`S8`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Bitrate {
    /// `S0`: 10 kbit/s.
    K10 = 0,
    /// `S1`: 20 kbit/s.
    K20 = 1,
    /// `S2`: 50 kbit/s.
    K50 = 2,
    /// `S3`: 100 kbit/s.
    K100 = 3,
    /// `S4`: 125 kbit/s.
    K125 = 4,
    /// `S5`: 250 kbit/s.
    K250 = 5,
    /// `S6`: 500 kbit/s, the bus's nominal rate.
    K500 = 6,
    /// `S7`: 800 kbit/s.
    K800 = 7,
    /// `S8`: 1 Mbit/s.
    M1 = 8,
}

impl Bitrate {
    /// The rate in bit/s.
    #[must_use]
    pub const fn bits_per_second(self) -> u32 {
        match self {
            Bitrate::K10 => 10_000,
            Bitrate::K20 => 20_000,
            Bitrate::K50 => 50_000,
            Bitrate::K100 => 100_000,
            Bitrate::K125 => 125_000,
            Bitrate::K250 => 250_000,
            Bitrate::K500 => 500_000,
            Bitrate::K800 => 800_000,
            Bitrate::M1 => 1_000_000,
        }
    }

    const fn from_digit(d: u8) -> Option<Bitrate> {
        match d {
            b'0' => Some(Bitrate::K10),
            b'1' => Some(Bitrate::K20),
            b'2' => Some(Bitrate::K50),
            b'3' => Some(Bitrate::K100),
            b'4' => Some(Bitrate::K125),
            b'5' => Some(Bitrate::K250),
            b'6' => Some(Bitrate::K500),
            b'7' => Some(Bitrate::K800),
            b'8' => Some(Bitrate::M1),
            _ => None,
        }
    }
}

/// An adapter command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Command {
    /// `O`: open the channel.
    Open,
    /// `C`: close the channel.
    Close,
    /// `L`: open the channel listen-only.
    ListenOnly,
    /// `Sn`: set the bit rate (channel closed).
    Bitrate(Bitrate),
    /// `Z0` / `Z1`: timestamps off / on.
    Timestamps(bool),
    /// `V`: version request.
    Version,
}

impl Command {
    /// The command's line.
    #[must_use]
    pub fn encode(self) -> Line {
        let mut line = Line::empty();
        match self {
            Command::Open => line.push(b'O'),
            Command::Close => line.push(b'C'),
            Command::ListenOnly => line.push(b'L'),
            Command::Bitrate(rate) => {
                line.push(b'S');
                line.push(b'0' + rate as u8);
            }
            Command::Timestamps(on) => {
                line.push(b'Z');
                line.push(if on { b'1' } else { b'0' });
            }
            Command::Version => line.push(b'V'),
        }
        line.push(CR);
        line
    }
}

/// The adapter's OK reply: a lone CR.
#[must_use]
pub fn ack() -> Line {
    let mut line = Line::empty();
    line.push(CR);
    line
}

/// The adapter's error reply: a lone BEL.
#[must_use]
pub fn nack() -> Line {
    let mut line = Line::empty();
    line.push(BEL);
    line
}

/// The line of a frame (any [`Frame`] implementation), without timestamp. Frames that claim
/// more than 8 data bytes are cut to 8.
#[must_use]
pub fn encode(frame: &impl Frame) -> Line {
    encode_with(frame, None)
}

/// The line of a frame with a 16-bit timestamp (ms), as an adapter with `Z1` sends it.
#[must_use]
pub fn encode_with_timestamp(frame: &impl Frame, timestamp: u16) -> Line {
    encode_with(frame, Some(timestamp))
}

fn encode_with(frame: &impl Frame, timestamp: Option<u16>) -> Line {
    let mut line = Line::empty();
    let remote = frame.is_remote_frame();
    match frame.id() {
        Id::Standard(id) => {
            line.push(if remote { b'r' } else { b't' });
            line.push_hex(u32::from(id.as_raw()), 3);
        }
        Id::Extended(id) => {
            line.push(if remote { b'R' } else { b'T' });
            line.push_hex(id.as_raw(), 8);
        }
    }
    if remote {
        line.push_hex(frame.dlc().min(8) as u32, 1);
    } else {
        let data = frame.data().get(..frame.data().len().min(8)).unwrap_or(&[]);
        line.push_hex(data.len() as u32, 1);
        for &b in data {
            line.push_hex(u32::from(b), 2);
        }
    }
    if let Some(ts) = timestamp {
        line.push_hex(u32::from(ts), 4);
    }
    line.push(CR);
    line
}

/// What one line decodes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Item {
    /// A CAN frame, with the adapter's timestamp when it sent one.
    Frame {
        /// The frame.
        frame: CanFrame,
        /// Milliseconds (`Z1` mode), `None` without.
        timestamp: Option<u16>,
    },
    /// An adapter command.
    Command(Command),
    /// An empty line: the adapter's OK.
    Ack,
    /// A lone BEL: the adapter's error reply.
    Nack,
    /// `z` / `Z`: the adapter queued a standard / extended frame.
    Queued {
        /// True after an extended frame (`Z`).
        extended: bool,
    },
}

/// Why a line was rejected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SlcanError {
    /// The line starts with a byte that is no command.
    UnknownCommand {
        /// The first byte.
        byte: u8,
    },
    /// A byte where a hex digit belongs is not one.
    BadHex,
    /// The DLC digit is not `0..=8`.
    InvalidDlc,
    /// The line is longer or shorter than its command and DLC allow.
    WrongLength,
    /// An extended id above `0x1FFF_FFFF`.
    IdOutOfRange,
    /// No CR within [`MAX_LINE`] bytes.
    LineTooLong,
    /// A line cut short by the start of another line or a BEL: bytes were lost.
    Interrupted,
}

impl core::fmt::Display for SlcanError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            SlcanError::UnknownCommand { byte } => write!(f, "unknown SLCAN command {byte:#04x}"),
            SlcanError::BadHex => f.write_str("SLCAN line: bad hex digit"),
            SlcanError::InvalidDlc => f.write_str("SLCAN line: DLC not 0..=8"),
            SlcanError::WrongLength => f.write_str("SLCAN line: wrong length for its DLC"),
            SlcanError::IdOutOfRange => f.write_str("SLCAN line: id out of range"),
            SlcanError::LineTooLong => f.write_str("SLCAN line longer than 32 bytes"),
            SlcanError::Interrupted => f.write_str("SLCAN line interrupted"),
        }
    }
}

impl core::error::Error for SlcanError {}

/// Letters that only ever start a line: seeing one inside a line means the line was cut.
const fn starts_line(b: u8) -> bool {
    matches!(b, b't' | b'T' | b'r' | b'R' | b'O' | b'S' | b'L' | b'V' | b'Z' | b'z')
}

/// Streaming SLCAN decoder: push bytes, get an [`Item`] or an [`SlcanError`] per line.
#[derive(Clone, Debug)]
pub struct Decoder {
    buf: [u8; MAX_LINE],
    len: usize,
    overflow: bool,
}

impl Default for Decoder {
    fn default() -> Decoder {
        Decoder::new()
    }
}

impl Decoder {
    /// A decoder at the start of a line.
    #[must_use]
    pub const fn new() -> Decoder {
        Decoder { buf: [0; MAX_LINE], len: 0, overflow: false }
    }

    /// Feeds one byte; returns the outcome of the line it completes, if any.
    pub fn push(&mut self, byte: u8) -> Option<Result<Item, SlcanError>> {
        match byte {
            CR => Some(self.finish()),
            BEL if self.len == 0 && !self.overflow => Some(Ok(Item::Nack)),
            BEL => {
                self.clear();
                Some(Err(SlcanError::Interrupted))
            }
            b'\n' if self.len == 0 && !self.overflow => None,
            b if starts_line(b) && (self.len > 0 || self.overflow) => {
                let err = if self.overflow { SlcanError::LineTooLong } else { SlcanError::Interrupted };
                self.clear();
                self.append(b);
                Some(Err(err))
            }
            b => {
                self.append(b);
                None
            }
        }
    }

    /// Feeds `bytes`; the iterator yields the outcome of every line they complete.
    pub fn feed<'a>(&'a mut self, bytes: &'a [u8]) -> impl Iterator<Item = Result<Item, SlcanError>> + 'a {
        bytes.iter().filter_map(move |&b| self.push(b))
    }

    fn append(&mut self, b: u8) {
        match self.buf.get_mut(self.len) {
            Some(slot) if !self.overflow => {
                *slot = b;
                self.len += 1;
            }
            _ => {
                self.overflow = true;
                self.len = 0;
            }
        }
    }

    fn clear(&mut self) {
        self.len = 0;
        self.overflow = false;
    }

    fn finish(&mut self) -> Result<Item, SlcanError> {
        let result = if self.overflow {
            Err(SlcanError::LineTooLong)
        } else {
            parse_line(self.buf.get(..self.len).unwrap_or(&[]))
        };
        self.clear();
        result
    }
}

/// The value of one hex digit.
const fn hex_digit(b: u8) -> Option<u8> {
    match b {
        b'0'..=b'9' => Some(b - b'0'),
        b'A'..=b'F' => Some(b - b'A' + 10),
        b'a'..=b'f' => Some(b - b'a' + 10),
        _ => None,
    }
}

/// The value of a run of hex digits (at most 8).
fn hex(digits: &[u8]) -> Result<u32, SlcanError> {
    digits
        .iter()
        .try_fold(0u32, |acc, &d| Ok((acc << 4) | u32::from(hex_digit(d).ok_or(SlcanError::BadHex)?)))
}

/// Decodes one line, CR removed.
fn parse_line(line: &[u8]) -> Result<Item, SlcanError> {
    let Some((&cmd, rest)) = line.split_first() else {
        return Ok(Item::Ack);
    };
    let simple = |item: Item| if rest.is_empty() { Ok(item) } else { Err(SlcanError::WrongLength) };
    match cmd {
        b't' => parse_frame(rest, 3, false, false),
        b'T' => parse_frame(rest, 8, true, false),
        b'r' => parse_frame(rest, 3, false, true),
        b'R' => parse_frame(rest, 8, true, true),
        b'O' => simple(Item::Command(Command::Open)),
        b'C' => simple(Item::Command(Command::Close)),
        b'L' => simple(Item::Command(Command::ListenOnly)),
        b'V' => simple(Item::Command(Command::Version)),
        b'z' => simple(Item::Queued { extended: false }),
        b'Z' => match rest {
            [] => Ok(Item::Queued { extended: true }),
            [b'0'] => Ok(Item::Command(Command::Timestamps(false))),
            [b'1'] => Ok(Item::Command(Command::Timestamps(true))),
            _ => Err(SlcanError::WrongLength),
        },
        b'S' => match rest {
            [d] => {
                Bitrate::from_digit(*d).map(|r| Item::Command(Command::Bitrate(r))).ok_or(SlcanError::BadHex)
            }
            _ => Err(SlcanError::WrongLength),
        },
        byte => Err(SlcanError::UnknownCommand { byte }),
    }
}

/// Decodes the part of a frame line after its command letter.
fn parse_frame(rest: &[u8], id_digits: usize, extended: bool, remote: bool) -> Result<Item, SlcanError> {
    let (id_hex, rest) = rest.split_at_checked(id_digits).ok_or(SlcanError::WrongLength)?;
    let (&dlc_digit, rest) = rest.split_first().ok_or(SlcanError::WrongLength)?;
    let raw_id = hex(id_hex)?;
    let dlc = match dlc_digit {
        b'0'..=b'8' => usize::from(dlc_digit - b'0'),
        _ => return Err(SlcanError::InvalidDlc),
    };
    let data_digits = if remote { 0 } else { 2 * dlc };
    let (data_hex, ts_hex) = rest.split_at_checked(data_digits).ok_or(SlcanError::WrongLength)?;
    let timestamp = match ts_hex.len() {
        0 => None,
        4 => Some(u16::try_from(hex(ts_hex)?).map_err(|_| SlcanError::BadHex)?),
        _ => return Err(SlcanError::WrongLength),
    };
    let id = raw_to_id(raw_id, extended).ok_or(SlcanError::IdOutOfRange)?;
    let frame = if remote {
        CanFrame::new_remote(id, dlc)
    } else {
        let mut data = [0u8; 8];
        for (slot, pair) in data.iter_mut().zip(data_hex.chunks_exact(2)) {
            *slot = u8::try_from(hex(pair)?).map_err(|_| SlcanError::BadHex)?;
        }
        CanFrame::new(id, data.get(..dlc).unwrap_or(&[]))
    };
    let frame = frame.ok_or(SlcanError::WrongLength)?;
    Ok(Item::Frame { frame, timestamp })
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_can::{ExtendedId, StandardId};
    use proptest::prelude::*;

    fn std_frame(id: u16, data: &[u8]) -> CanFrame {
        CanFrame::new(StandardId::new(id).unwrap(), data).unwrap()
    }

    fn decode_all(bytes: &[u8]) -> std::vec::Vec<Result<Item, SlcanError>> {
        let mut d = Decoder::new();
        d.feed(bytes).collect()
    }

    #[test]
    fn test_encode() {
        assert_eq!(encode(&std_frame(0x105, &[0x2e, 0x20, 0xAB])).as_bytes(), b"t10532E20AB\r");
        let ext = CanFrame::new(ExtendedId::new(0x1ABC_DEF0).unwrap(), &[]).unwrap();
        assert_eq!(encode(&ext).as_bytes(), b"T1ABCDEF00\r");
        let rtr = CanFrame::new_remote(StandardId::new(0x7FF).unwrap(), 8).unwrap();
        assert_eq!(encode(&rtr).as_bytes(), b"r7FF8\r");
        assert_eq!(encode_with_timestamp(&std_frame(0, &[]), 0xEA5F).as_bytes(), b"t0000EA5F\r");
        assert_eq!(Command::Bitrate(Bitrate::K500).encode().as_bytes(), b"S6\r");
        assert_eq!(Command::Open.encode().as_bytes(), b"O\r");
        assert_eq!(Command::Close.encode().as_bytes(), b"C\r");
        assert_eq!(ack().as_bytes(), b"\r");
        assert_eq!(nack().as_bytes(), b"\x07");
    }

    #[test]
    fn test_decode() {
        let items = decode_all(b"S6\rO\rt10532e20ab\rT1ABCDEF00\rr7FF8\rt00001234\r\r\x07z\rZ\rZ1\rC\r");
        let ext = CanFrame::new(ExtendedId::new(0x1ABC_DEF0).unwrap(), &[]).unwrap();
        let rtr = CanFrame::new_remote(StandardId::new(0x7FF).unwrap(), 8).unwrap();
        assert_eq!(
            items,
            [
                Ok(Item::Command(Command::Bitrate(Bitrate::K500))),
                Ok(Item::Command(Command::Open)),
                Ok(Item::Frame { frame: std_frame(0x105, &[0x2e, 0x20, 0xAB]), timestamp: None }),
                Ok(Item::Frame { frame: ext, timestamp: None }),
                Ok(Item::Frame { frame: rtr, timestamp: None }),
                Ok(Item::Frame { frame: std_frame(0, &[]), timestamp: Some(0x1234) }),
                Ok(Item::Ack),
                Ok(Item::Nack),
                Ok(Item::Queued { extended: false }),
                Ok(Item::Queued { extended: true }),
                Ok(Item::Command(Command::Timestamps(true))),
                Ok(Item::Command(Command::Close)),
            ]
        );
    }

    #[test]
    fn test_bad_lines() {
        assert_eq!(decode_all(b"t1239\r"), [Err(SlcanError::InvalidDlc)]);
        assert_eq!(decode_all(b"t1232AA\r"), [Err(SlcanError::WrongLength)]);
        assert_eq!(decode_all(b"t1231AAB\r"), [Err(SlcanError::WrongLength)]);
        assert_eq!(decode_all(b"t12G0\r"), [Err(SlcanError::BadHex)]);
        assert_eq!(decode_all(b"T200000000\r"), [Err(SlcanError::IdOutOfRange)]);
        assert_eq!(decode_all(b"t8000\r"), [Err(SlcanError::IdOutOfRange)]);
        assert_eq!(decode_all(b"X\r"), [Err(SlcanError::UnknownCommand { byte: b'X' })]);
        assert_eq!(decode_all(b"S9\r"), [Err(SlcanError::BadHex)]);
        assert_eq!(decode_all(b"Ox\r"), [Err(SlcanError::WrongLength)]);
        assert_eq!(decode_all(&[b'1'; 40]), []);
        assert_eq!(decode_all(&[[b'1'; 40].as_slice(), b"\r"].concat()), [Err(SlcanError::LineTooLong)]);
    }

    #[test]
    fn test_resync_at_start_letter() {
        let items = decode_all(b"12\xFFt1\x07t1230\rjunk? t1230\r\nt1230\r");
        let f = Ok(Item::Frame { frame: std_frame(0x123, &[]), timestamp: None });
        assert_eq!(
            items,
            [
                Err(SlcanError::Interrupted), // "12\xFF" cut by 't'
                Err(SlcanError::Interrupted), // "t1" cut by BEL
                f,
                Err(SlcanError::Interrupted), // "junk? " cut by 't'
                f,
                f, // LF at a line start is skipped
            ]
        );
        // Overflow ends at the next start letter too.
        let long = [[b'9'; 50].as_slice(), b"t1230\r"].concat();
        assert_eq!(decode_all(&long), [Err(SlcanError::LineTooLong), f]);
    }

    fn arb_frame() -> impl Strategy<Value = CanFrame> {
        let data = proptest::collection::vec(any::<u8>(), 0..=8);
        prop_oneof![
            (0u16..=0x7FF, data.clone()).prop_map(|(id, d)| std_frame(id, &d)),
            (0u32..=0x1FFF_FFFF, data)
                .prop_map(|(id, d)| CanFrame::new(ExtendedId::new(id).unwrap(), &d).unwrap()),
            (0u16..=0x7FF, 0usize..=8).prop_map(|(id, n)| CanFrame::new_remote(
                StandardId::new(id).unwrap(),
                n
            )
            .unwrap()),
            (0u32..=0x1FFF_FFFF, 0usize..=8).prop_map(|(id, n)| CanFrame::new_remote(
                ExtendedId::new(id).unwrap(),
                n
            )
            .unwrap()),
        ]
    }

    proptest! {
        #[test]
        fn prop_round_trip(frames in proptest::collection::vec(arb_frame(), 0..20), ts in proptest::option::of(any::<u16>())) {
            let mut bytes = std::vec::Vec::new();
            for f in &frames {
                let line = match ts { Some(t) => encode_with_timestamp(f, t), None => encode(f) };
                prop_assert!(line.as_bytes().len() < MAX_LINE);
                bytes.extend_from_slice(line.as_bytes());
            }
            let expected: std::vec::Vec<_> = frames.iter().map(|&frame| Ok(Item::Frame { frame, timestamp: ts })).collect();
            prop_assert_eq!(decode_all(&bytes), expected);
        }

        /// Whatever garbage came first, every frame after it is decoded, in order, and at most one
        /// error (the garbage's own unfinished line) shows up once the frames begin.
        #[test]
        fn prop_resync_after_garbage(
            garbage in proptest::collection::vec(any::<u8>(), 0..80),
            frames in proptest::collection::vec(arb_frame(), 1..10),
        ) {
            let mut d = Decoder::new();
            let _ = d.feed(&garbage).count();
            let mut out = std::vec::Vec::new();
            for f in &frames {
                out.extend(d.feed(encode(f).as_bytes()));
            }
            if matches!(out.first(), Some(Err(_))) {
                let _ = out.remove(0);
            }
            let expected: std::vec::Vec<_> = frames.iter().map(|&frame| Ok(Item::Frame { frame, timestamp: None })).collect();
            prop_assert_eq!(out, expected);
        }

        #[test]
        fn prop_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let mut d = Decoder::new();
            for r in d.feed(&bytes) {
                if let Ok(Item::Frame { frame, .. }) = r {
                    prop_assert!(frame.dlc() <= 8);
                }
            }
        }
    }
}
