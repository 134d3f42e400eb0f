//! Shared input decoding for the fuzz targets: raw bytes to CAN frames.
//!
//! One record is a 4-byte little-endian header and the data bytes:
//! header bits 0..=28 the id (masked to 11 bits unless extended), bit 31 extended, bit 30
//! remote, bit 29 "seal" (the target rewrites byte 0 with the valid E2E CRC, so the fuzzer gets
//! past the CRC and into the alive-counter logic); then one DLC byte (low nibble; more than 8
//! is cut to 8) and that many data bytes (remote frames carry none).

use embedded_can::Frame;
use sotl_protocol::CanFrame;

/// One decoded record.
pub struct Record {
    /// The frame.
    pub frame: CanFrame,
    /// Whether the target should seal it with a valid CRC.
    pub seal: bool,
}

/// The next record of `input`, and the rest; `None` when `input` is too short.
pub fn next_record(input: &[u8]) -> Option<(Record, &[u8])> {
    let (header, rest) = input.split_first_chunk::<4>()?;
    let header = u32::from_le_bytes(*header);
    let (extended, remote, seal) = (header >> 31 == 1, (header >> 30) & 1 == 1, (header >> 29) & 1 == 1);
    let raw = if extended { header & 0x1FFF_FFFF } else { header & 0x7FF };
    let (&dlc, rest) = rest.split_first()?;
    let dlc = usize::from(dlc & 0x0F).min(8);
    let (frame, rest) = if remote {
        let id = id(raw, extended)?;
        (CanFrame::new_remote(id, dlc)?, rest)
    } else {
        let (data, rest) = rest.split_at_checked(dlc)?;
        (CanFrame::new(id(raw, extended)?, data)?, rest)
    };
    Some((Record { frame, seal }, rest))
}

fn id(raw: u32, extended: bool) -> Option<embedded_can::Id> {
    if extended {
        embedded_can::ExtendedId::new(raw).map(embedded_can::Id::Extended)
    } else {
        embedded_can::StandardId::new(u16::try_from(raw).ok()?).map(embedded_can::Id::Standard)
    }
}

/// `frame` with byte 0 replaced by the E2E CRC its id calls for (standard 8-byte data frames only).
pub fn sealed(frame: &CanFrame) -> CanFrame {
    let (Some(id), Ok(mut bytes)) = (frame.standard_id(), <[u8; 8]>::try_from(frame.data())) else {
        return *frame;
    };
    bytes[0] = sotl_protocol::e2e::crc8(sotl_protocol::e2e::data_id(id), &bytes[1..]);
    CanFrame::from_array(id, bytes)
}
