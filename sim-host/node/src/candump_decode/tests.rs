//! The decoder on hand-made logs and arbitrary bytes, and the DBC's refusals.

use super::*;
use sotl_protocol::frames::lamp_state;
use sotl_protocol::{AliveCounter, Aspect, NodeId, TickEcho, U12};

fn decode(text: &str) -> (DecodeSummary, String, String, String) {
    let dbc = DbcDecoder::sotl().unwrap();
    let (mut out, mut err, mut exp) = (Vec::new(), Vec::new(), Vec::new());
    let sum = decode_log(&dbc, text.as_bytes(), Some(&mut out), &mut err, Some(&mut exp)).unwrap();
    let s = |v: Vec<u8>| String::from_utf8(v).unwrap();
    (sum, s(out), s(err), s(exp))
}

#[test]
fn a_lamp_state_reads_as_its_signals() {
    let f = lamp_state::Repr {
        node: NodeId::new(5).unwrap(),
        counter: AliveCounter::ZERO,
        aspects: [Aspect::Green, Aspect::Red, Aspect::Red, Aspect::Red],
        tick: TickEcho(0x1234),
        kappa: U12::new(41).unwrap(),
        phase: U12::new(20).unwrap(),
        fail_safe: false,
        local: true,
    }
    .emit();
    let line = format!("(1700000000.000001) vcan0 {}\n", sotl_bus::candump::format_frame(&f));
    let (sum, out, err, exp) = decode(&line);
    assert!(sum.clean(), "{sum} {err}");
    assert_eq!(sum.frames, 1);
    assert!(out.contains("105 LampState node=5 CRC="), "{out}");
    assert!(out.contains("Local=1 AspectA=green AspectB=red"), "{out}");
    assert!(out.contains("TickEcho=4660 Kappa=41 Phase=20"), "{out}");
    assert!(
        exp.starts_with("105#") && exp.contains(" LampState node=5 ") && exp.contains(" AspectA=2 "),
        "{exp}"
    );
}

#[test]
fn bad_lines_unknown_ids_lengths_and_crcs_are_reported() {
    let log = "\
(1.000000) vcan0 7FF#00
(1.000001) vcan0 101#00
garbage
(1.000002) vcan0 12345678#00
(1.000003) vcan0 101#R
(1.000004) vcan0 101#0000000000000000
";
    let (sum, out, err, _) = decode(log);
    assert_eq!(sum.frames, 5);
    assert_eq!(sum.bad_lines, 1);
    assert_eq!(sum.unknown, 3, "7FF, extended, remote: {err}");
    assert_eq!(sum.bad_length, 1);
    assert_eq!(sum.crc_mismatches, 1);
    assert!(out.contains("E2E-CRC-MISMATCH"));
    assert!(!sum.clean());
}

#[test]
fn the_multiplexed_detector_counts_show_their_bank_only() {
    let f = sotl_protocol::frames::detector_counts::Repr {
        node: NodeId::new(3).unwrap(),
        counts: [
            sotl_protocol::ZoneCounts::saturating(9, 2, 4),
            sotl_protocol::ZoneCounts::saturating(1, 0, 0),
        ],
        ..Default::default()
    }
    .emit();
    let (sum, out, err, _) = decode(&format!("(2.000000) can0 {}\n", sotl_bus::candump::format_frame(&f)));
    assert!(sum.clean(), "{err}");
    assert!(out.contains("Bank=AB") && out.contains("A_Approaching=9 A_Near=2 A_Stopped=4"), "{out}");
    assert!(!out.contains("C_Approaching"), "{out}");
}

#[test]
fn arbitrary_bytes_never_panic() {
    let dbc = DbcDecoder::sotl().unwrap();
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    for _ in 0..20_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let id = embedded_can::StandardId::new((x & 0x7FF) as u16).unwrap();
        let len = ((x >> 11) % 9) as usize;
        let data = (x >> 16).to_le_bytes();
        let f = CanFrame::new(id, &data[..len]).unwrap();
        if let Ok(d) = dbc.decode(&f) {
            let _ = d.to_string();
            let _ = agrees_with_protocol(&f, &d);
            if Message::parse(&f).is_ok() {
                assert_eq!(agrees_with_protocol(&f, &d), Ok(true), "{f:?}");
            }
        }
    }
    assert!(DbcDecoder::parse("not a dbc").is_err());
}

#[test]
fn a_start_bit_near_u64_max_is_refused_not_wrapped() {
    // start_bit + size wraps to 3 in u64: a wrapping check would take it for a signal at bit 3.
    let start = u64::MAX - 4;
    let text = SOTL_DBC.replacen(" SG_ CRC : 0|8@1+", &format!(" SG_ CRC : {start}|8@1+"), 1);
    assert_ne!(text, SOTL_DBC);
    match DbcDecoder::parse(&text) {
        Err(DbcError::OutsideFrame { message, signal, start_bit, size }) => {
            assert_eq!((message.as_str(), signal.as_str(), start_bit, size), ("Sync", "CRC", start, 8));
        }
        other => panic!("accepted or refused for another reason: {other:?}"),
    }
}

#[test]
fn a_motorola_signal_is_refused_naming_its_message_and_signal() {
    let text = SOTL_DBC.replacen(" SG_ CRC : 0|8@1+", " SG_ CRC : 0|8@0+", 1);
    assert_ne!(text, SOTL_DBC);
    match DbcDecoder::parse(&text) {
        Err(e @ DbcError::Motorola { .. }) => {
            assert_eq!(e.to_string(), "DBC: signal CRC of message Sync is Motorola order");
        }
        other => panic!("accepted or refused for another reason: {other:?}"),
    }
}

#[test]
fn an_extended_id_is_refused_naming_its_message_and_id() {
    // Bit 31 of a DBC message id marks a 29-bit id: 0x8000_0000 | 0x1234 is extended id 0x1234.
    let text = SOTL_DBC.replacen("BO_ 0 Sync:", "BO_ 2147488308 Sync:", 1);
    assert_ne!(text, SOTL_DBC);
    match DbcDecoder::parse(&text) {
        Err(e @ DbcError::ExtendedId { .. }) => {
            assert_eq!(e.to_string(), "DBC: message Sync has the extended id 0x1234");
        }
        other => panic!("accepted or refused for another reason: {other:?}"),
    }
}

#[test]
fn a_line_that_is_not_utf8_is_counted_and_the_rest_of_the_log_is_decoded() {
    let good = "(1.000000) vcan0 000#0000000000000000";
    let mut log = format!("{good}\n").into_bytes();
    log.extend_from_slice(b"(1.5) vcan0 \xff\x1b[31m#00\n");
    log.extend_from_slice(format!("{good}\n{good}\n").as_bytes());
    let dbc = DbcDecoder::sotl().unwrap();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let sum = decode_log(&dbc, &log[..], Some(&mut out), &mut err, None).unwrap();
    assert_eq!(sum.bad_lines, 1);
    assert_eq!(sum.frames, 3, "the frames after the bad line are decoded too");
    let err = String::from_utf8(err).unwrap();
    assert!(err.contains("line 2: not UTF-8"), "{err}");
    assert!(!err.contains('\u{1b}'), "a control character printed raw: {err}");
}

#[test]
fn a_bad_line_with_control_characters_is_shown_escaped() {
    let (sum, _, err, _) = decode("(1.0) vcan0 \u{1b}[2J\r#00\n");
    assert_eq!(sum.bad_lines, 1);
    assert!(!err.contains('\u{1b}') && !err.contains('\r'), "{err:?}");
    assert!(err.contains("\\u{1b}[2J\\r"), "{err}");
}
