use super::*;
use crate::frame::CanFrame;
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
fn frames_are_encoded_as_slcan_lines() {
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
fn slcan_lines_decode_to_frames_and_commands() {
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
fn each_bad_line_is_one_error_and_decoding_resumes() {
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
fn decoding_resynchronizes_at_a_letter_that_starts_a_line() {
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
        (0u16..=0x7FF, 0usize..=8)
            .prop_map(|(id, n)| CanFrame::new_remote(StandardId::new(id).unwrap(), n).unwrap()),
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

#[test]
fn a_line_encoded_into_a_reused_buffer_equals_the_line_encoded_afresh() {
    let long = CanFrame::new(embedded_can::ExtendedId::new(0x1ABC_DEF0).unwrap(), &[1, 2, 3, 4, 5, 6, 7, 8])
        .unwrap();
    let short = CanFrame::new(embedded_can::StandardId::new(0x123).unwrap(), &[0xAB]).unwrap();
    let mut line = Line::empty();
    encode_into(&long, &mut line);
    assert_eq!(line, encode(&long));
    encode_into(&short, &mut line);
    assert_eq!(line.as_bytes(), b"t1231AB\r");
    assert_eq!(line, encode(&short), "the longer line's leftover bytes are not part of it");
}

proptest! {
    #[test]
    fn a_standard_frame_of_eight_bytes_is_written_as_the_general_encoder_writes_it(
        id in 0u16..=0x7FF,
        data in proptest::array::uniform8(any::<u8>()),
    ) {
        let frame = CanFrame::new(StandardId::new(id).unwrap(), &data).unwrap();
        let hex: String = data.iter().map(|b| format!("{b:02X}")).collect();
        let expected = format!("t{id:03X}8{hex}\r");
        let line = encode(&frame);
        prop_assert_eq!(line.as_bytes(), expected.as_bytes());
        // The same frame with a timestamp takes the general path: the same bytes before it.
        let stamped = encode_with_timestamp(&frame, 0x1234);
        prop_assert_eq!(&stamped.as_bytes()[..21], &expected.as_bytes()[..21]);
    }
}
