//! `Message::parse` and every message's `Repr::parse` on arbitrary frames: never a panic, and a
//! frame that parses is canonical (emits back to itself) and its signals can be listed.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sotl_protocol::Message;
use sotl_protocol::frames::{
    detector_counts, fault_report, lamp_state, loop_presence, site_detectors, site_lamp_state, status, sync,
};
use sotl_protocol_fuzz::{next_record, sealed};

fuzz_target!(|input: &[u8]| {
    let mut rest = input;
    while let Some((record, tail)) = next_record(rest) {
        rest = tail;
        let frame = if record.seal { sealed(&record.frame) } else { record.frame };
        let _ = sync::Repr::parse(&frame);
        let _ = fault_report::Repr::parse(&frame);
        let _ = lamp_state::Repr::parse(&frame);
        let _ = detector_counts::Repr::parse(&frame);
        let _ = loop_presence::Repr::parse(&frame);
        let _ = status::Repr::parse(&frame);
        if let Ok(page) = site_lamp_state::Repr::parse(&frame) {
            assert_eq!(page.emit(), frame, "a site lamp page emits back to itself");
        }
        if let Ok(page) = site_detectors::Repr::parse(&frame) {
            assert_eq!(page.emit(), frame, "a site detector page emits back to itself");
        }
        match Message::parse(&frame) {
            Ok(m) => {
                assert_eq!(m.emit(), frame, "a parsed frame emits back to itself");
                assert_eq!(Message::parse(&m.emit()), Ok(m));
                let mut n = 0;
                m.for_each_signal(|_, _| n += 1);
                assert!(n > 0);
            }
            Err(e) => {
                let _ = e.name();
            }
        }
    }
});
