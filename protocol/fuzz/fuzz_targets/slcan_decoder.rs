//! The SLCAN decoder on arbitrary bytes: never a panic, every decoded frame re-encodes to a
//! line that decodes to the same frame, and a valid line after the garbage is always decoded.
#![no_main]

use embedded_can::{Frame, StandardId};
use libfuzzer_sys::fuzz_target;
use sotl_protocol::CanFrame;
use sotl_protocol::slcan::{self, Decoder, Item};

fuzz_target!(|input: &[u8]| {
    let mut d = Decoder::new();
    for r in d.feed(input) {
        if let Ok(Item::Frame { frame, .. }) = r {
            assert!(frame.dlc() <= 8);
            let mut again = Decoder::new();
            let items: Vec<_> = again.feed(slcan::encode(&frame).as_bytes()).collect();
            assert_eq!(items, [Ok(Item::Frame { frame, timestamp: None })]);
        }
    }
    // Resynchronization: whatever came before, this frame comes through.
    let probe = CanFrame::new(StandardId::new(0x123).unwrap(), &[0xDE, 0xAD]).unwrap();
    let last = d.feed(slcan::encode(&probe).as_bytes()).last();
    assert_eq!(last, Some(Ok(Item::Frame { frame: probe, timestamp: None })));
});
