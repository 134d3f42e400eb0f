//! The E2E receiver fed arbitrary frame sequences (many with a valid CRC, so the alive-counter
//! logic is reached): never a panic, every frame counted once, the checker's verdicts consistent
//! with the counters it saw.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sotl_protocol::{E2eConfig, E2eReceiver, Freshness, Message, RxError};
use sotl_protocol_fuzz::{next_record, sealed};

fuzz_target!(|input: &[u8]| {
    let Some((&cfg, mut rest)) = input.split_first() else { return };
    let config = E2eConfig::new(1 + cfg % 14).unwrap_or_default();
    let mut rx = E2eReceiver::new(config);
    let mut fed = 0u32;
    while let Some((record, tail)) = next_record(rest) {
        rest = tail;
        let frame = if record.seal { sealed(&record.frame) } else { record.frame };
        let before = Message::parse(&frame)
            .ok()
            .and_then(|m| m.counter().map(|_| rx.checker(m.function(), m.node()).and_then(|c| c.last())));
        let outcome = rx.receive(&frame);
        fed += 1;
        match outcome {
            Ok(r) => match r.freshness {
                Freshness::Initial => assert_eq!(before, Some(None)),
                Freshness::InSequence { lost } => {
                    assert!(lost < config.max_delta());
                    let last = before.flatten().expect("in sequence needs a reference");
                    let counter = r.message.counter().expect("protected");
                    assert_eq!(last.delta_to(counter), lost + 1);
                }
                Freshness::Unprotected => assert!(r.message.counter().is_none()),
            },
            Err(RxError::Repeated { counter, .. }) => assert_eq!(before.flatten(), Some(counter)),
            Err(RxError::Stale { expected, received, .. }) => {
                let last = before.flatten().expect("stale needs a reference");
                assert_eq!(last.next(), expected);
                assert!(last.delta_to(received) > config.max_delta());
            }
            Err(_) => {}
        }
    }
    let s = rx.stats();
    assert_eq!(s.accepted.wrapping_add(s.dropped()), fed);
});
