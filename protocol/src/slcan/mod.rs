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

/// The longest line, CR included: `T` + 8 id + 1 DLC + 16 data + 4 timestamp + CR = 31.
pub const MAX_LINE: usize = 32;

const CR: u8 = b'\r';
const BEL: u8 = 0x07;

/// An encoded line, CR included. Equal lines are those of equal bytes (a reused buffer's bytes
/// past the line are not part of it).
#[derive(Clone, Copy, Debug)]
pub struct Line {
    bytes: [u8; MAX_LINE],
    len: u8,
}

impl Line {
    /// No byte: a buffer for [`encode_into`].
    #[must_use]
    pub const fn empty() -> Line {
        Line { bytes: [0; MAX_LINE], len: 0 }
    }

    fn push(&mut self, b: u8) {
        if let Some(slot) = self.bytes.get_mut(usize::from(self.len)) {
            *slot = b;
            self.len += 1;
        }
    }

    /// The line's bytes, ending in CR (or a lone BEL for [`nack`]).
    #[must_use]
    pub fn as_bytes(&self) -> &[u8] {
        self.bytes.get(..usize::from(self.len)).unwrap_or(&[])
    }
}

impl PartialEq for Line {
    fn eq(&self, other: &Line) -> bool {
        self.as_bytes() == other.as_bytes()
    }
}

impl Eq for Line {}

impl core::hash::Hash for Line {
    fn hash<H: core::hash::Hasher>(&self, state: &mut H) {
        self.as_bytes().hash(state);
    }
}

impl AsRef<[u8]> for Line {
    fn as_ref(&self) -> &[u8] {
        self.as_bytes()
    }
}

const HEX: &[u8; 16] = b"0123456789ABCDEF";

/// Every byte's two upper-case hex digits, most significant first (512 bytes in flash: a data
/// byte is one lookup rather than two shifts, masks and lookups).
// Evaluated at compile time: an index out of range fails the build, it never runs.
#[allow(clippy::indexing_slicing)]
const HEX_PAIRS: [[u8; 2]; 256] = {
    let mut pairs = [[0u8; 2]; 256];
    let mut b = 0;
    while b < 256 {
        pairs[b] = [HEX[b >> 4], HEX[b & 0xF]];
        b += 1;
    }
    pairs
};

/// The upper-case hex digit of `value`'s low four bits.
fn hex_digit(value: u32) -> u8 {
    HEX.get((value & 0xF) as usize).copied().unwrap_or(b'0')
}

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
    let mut line = Line::empty();
    encode_with(frame, None, &mut line);
    line
}

/// [`encode`] written into `line` in place (a sender's one line buffer, reused for every
/// frame), whatever it held before.
pub fn encode_into(frame: &impl Frame, line: &mut Line) {
    encode_with(frame, None, line);
}

/// The line of a frame with a 16-bit timestamp (ms), as an adapter with `Z1` sends it.
#[must_use]
pub fn encode_with_timestamp(frame: &impl Frame, timestamp: u16) -> Line {
    let mut line = Line::empty();
    encode_with(frame, Some(timestamp), &mut line);
    line
}

fn encode_with(frame: &impl Frame, timestamp: Option<u16>, line: &mut Line) {
    if timestamp.is_none()
        && !frame.is_remote_frame()
        && let (Id::Standard(id), Ok(data)) = (frame.id(), <&[u8; 8]>::try_from(frame.data()))
    {
        encode_standard_8(id.as_raw(), data, line);
        return;
    }
    // Written through a cursor over the line's bytes whose count is stored at the end, so
    // that the length stays in a register rather than going back to memory after every digit.
    let mut out = Cursor { bytes: &mut line.bytes, len: 0 };
    let remote = frame.is_remote_frame();
    match frame.id() {
        Id::Standard(id) => {
            out.push(if remote { b'r' } else { b't' });
            out.push_hex(u32::from(id.as_raw()), 3);
        }
        Id::Extended(id) => {
            out.push(if remote { b'R' } else { b'T' });
            out.push_hex(id.as_raw(), 8);
        }
    }
    if remote {
        out.push_hex(frame.dlc().min(8) as u32, 1);
    } else {
        let data = frame.data().get(..frame.data().len().min(8)).unwrap_or(&[]);
        out.push_hex(data.len() as u32, 1);
        for &b in data {
            out.push_byte(b);
        }
    }
    if let Some(ts) = timestamp {
        out.push_hex(u32::from(ts), 4);
    }
    out.push(CR);
    line.len = u8::try_from(out.len).unwrap_or(0);
}

/// The line of a standard-id data frame of 8 bytes, every frame of the catalogue:
/// `tIII8DDDDDDDDDDDDDDDD` and CR, 22 bytes written at their fixed places.
fn encode_standard_8(id: u16, data: &[u8; 8], line: &mut Line) {
    let pair = |b: u8| HEX_PAIRS.get(usize::from(b)).copied().unwrap_or([b'0'; 2]);
    let [i1, i2] = pair((id & 0xFF) as u8);
    let [d0, d1, d2, d3, d4, d5, d6, d7] = *data;
    let ([h0, l0], [h1, l1], [h2, l2], [h3, l3]) = (pair(d0), pair(d1), pair(d2), pair(d3));
    let ([h4, l4], [h5, l5], [h6, l6], [h7, l7]) = (pair(d4), pair(d5), pair(d6), pair(d7));
    let id0 = hex_digit(u32::from(id) >> 8);
    let head = [b't', id0, i1, i2, b'8', h0, l0, h1, l1, h2, l2, h3, l3, h4, l4, h5, l5, h6, l6, h7, l7, CR];
    if let Some(out) = line.bytes.get_mut(..head.len()) {
        out.copy_from_slice(&head);
        line.len = head.len() as u8;
    }
}

/// A line being written: its bytes and the count written so far.
struct Cursor<'a> {
    bytes: &'a mut [u8; MAX_LINE],
    len: usize,
}

impl Cursor<'_> {
    fn push(&mut self, b: u8) {
        if let Some(slot) = self.bytes.get_mut(self.len) {
            *slot = b;
            self.len += 1;
        }
    }

    /// Appends the low `digits` hex digits of `value`, most significant first.
    fn push_hex(&mut self, value: u32, digits: u32) {
        for i in (0..digits).rev() {
            self.push(hex_digit(value >> (4 * i)));
        }
    }

    /// Appends a byte's two hex digits (one lookup in [`HEX_PAIRS`]).
    fn push_byte(&mut self, b: u8) {
        if let (Some(out), Some(pair)) =
            (self.bytes.get_mut(self.len..self.len + 2), HEX_PAIRS.get(usize::from(b)))
        {
            out.copy_from_slice(pair);
            self.len += 2;
        }
    }
}

mod decoder;

pub use decoder::{Decoder, Item, SlcanError};

#[cfg(test)]
mod tests;
