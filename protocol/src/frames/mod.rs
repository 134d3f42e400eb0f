//! The message catalogue: one module per message, each with a typed `Repr` whose `parse` reads a
//! frame and whose `emit` builds one.
//!
//! | function | id | message | sender → receiver | E2E |
//! |---|---|---|---|---|
//! | 0 | `0x000` | [`sync`] | master (node 0) → all | yes |
//! | 1 | `0x080 + node` | [`fault_report`] | any node → master, monitors | yes |
//! | 2 | `0x100 + node` | [`lamp_state`] | controller → lamp driver | yes |
//! | 3 | `0x180 + node` | [`detector_counts`] | zone-counting card → controller | yes |
//! | 4 | `0x200 + node` | [`loop_presence`] | loop-detector card → controller | yes |
//! | 5 | `0x280 + node` | [`status`] | controller → master, monitors | no |
//! | 6 | `0x300 + node` | [`site_lamp_state`] | site controller → lamp driver (paged) | yes |
//! | 7 | `0x380 + node` | [`site_detectors`] | site detector card → controller (paged) | yes |
//! | 8 | `0x400 + node` | [`event_record`] | controller → logger, only when logging | no |
//! | 9 | `0x480 + node` | [`beyond`] | detector card → controller, only for the methods that read it | yes |
//!
//! Every `Repr` holds the node and (for protected messages) the alive counter, so
//! `Repr::parse(&repr.emit()) == Ok(repr)` for every value a `Repr` can hold, and a frame that
//! parses emits back to the same bytes. No `parse` panics, whatever the frame.

mod banked;
pub mod beyond;
pub mod detector_counts;
pub mod event_record;
pub mod fault_report;
pub mod lamp_state;
pub mod loop_presence;
pub mod page;
pub mod site_detectors;
pub mod site_lamp_state;
pub mod status;
pub mod sync;

use embedded_can::{Frame, StandardId};

use crate::classify::classify;
use crate::e2e::{self, AliveCounter};
use crate::error::DecodeError;
use crate::frame::CanFrame;
use crate::id::{Function, NodeId};

/// Checks id, kind and length of a frame expected to carry `expected`; returns its node, id and
/// payload.
fn open(frame: &impl Frame, expected: Function) -> Result<(NodeId, StandardId, [u8; 8]), DecodeError> {
    let (function, node) = classify(frame.id())?;
    if function != expected {
        return Err(DecodeError::WrongFunction { expected, got: function });
    }
    if frame.is_remote_frame() {
        return Err(DecodeError::RemoteFrame { function });
    }
    let got = u8::try_from(frame.data().len()).unwrap_or(u8::MAX);
    let wrong_length = DecodeError::WrongLength { function, expected: function.dlc(), got };
    if got != function.dlc() {
        return Err(wrong_length);
    }
    let bytes = <[u8; 8]>::try_from(frame.data()).map_err(|_| wrong_length)?;
    Ok((node, function.id(node), bytes))
}

/// [`open`] plus the E2E CRC check; returns node, alive counter and payload.
pub(crate) fn open_protected(
    frame: &impl Frame,
    expected: Function,
) -> Result<(NodeId, AliveCounter, [u8; 8]), DecodeError> {
    let (node, id, bytes) = open(frame, expected)?;
    let counter = e2e::verify(id, expected, node, &bytes)?;
    Ok((node, counter, bytes))
}

/// [`open`] for a message without E2E header; returns node and payload.
pub(crate) fn open_plain(frame: &impl Frame, expected: Function) -> Result<(NodeId, [u8; 8]), DecodeError> {
    let (node, _, bytes) = open(frame, expected)?;
    Ok((node, bytes))
}

/// A protected frame: counter and CRC sealed into a payload whose byte 0 and byte 1's low nibble
/// the caller left free.
pub(crate) fn seal(function: Function, node: NodeId, counter: AliveCounter, bytes: [u8; 8]) -> CanFrame {
    let id = function.id(node);
    CanFrame::from_array(id, e2e::seal(id, counter, bytes))
}

/// `Err(InvalidValue)` at `byte` unless `bits` is zero (a reserved field).
pub(crate) fn reserved_zero(function: Function, byte: u8, bits: u8) -> Result<(), DecodeError> {
    if bits == 0 { Ok(()) } else { Err(DecodeError::InvalidValue { function, byte }) }
}

/// Bit `n` of `byte` as a flag.
pub(crate) const fn bit(byte: u8, n: u8) -> bool {
    (byte >> n) & 1 == 1
}

/// `flag` as bit `n`.
pub(crate) const fn flag(flag: bool, n: u8) -> u8 {
    (flag as u8) << n
}

#[cfg(test)]
pub(crate) mod test_util {
    //! Helpers for the frames' tests: build raw frames, recompute a CRC after a deliberate edit.

    use super::*;

    /// A data frame with raw standard id `raw` and `data`.
    pub fn raw(raw: u16, data: &[u8]) -> CanFrame {
        CanFrame::new(StandardId::new(raw).unwrap(), data).unwrap()
    }

    /// `bytes` with a valid CRC for `function`/`node` (the counter nibble is kept as given).
    pub fn with_crc(function: Function, node: u8, mut bytes: [u8; 8]) -> CanFrame {
        let id = function.id(NodeId::new(node).unwrap());
        bytes[0] = e2e::crc8(e2e::data_id(id), &bytes[1..]);
        CanFrame::from_array(id, bytes)
    }

    /// The payload of a frame as an array.
    pub fn bytes(frame: &CanFrame) -> [u8; 8] {
        frame.data().try_into().unwrap()
    }

    /// `frame` with byte `i` XORed with `mask` (CRC left stale).
    pub fn corrupt(frame: &CanFrame, i: usize, mask: u8) -> CanFrame {
        let mut b = bytes(frame);
        b[i] ^= mask;
        CanFrame::from_array(frame.standard_id().unwrap(), b)
    }
}

#[cfg(test)]
pub(crate) mod strategies {
    //! proptest strategies producing every value each `Repr` can hold.

    use proptest::prelude::*;

    use super::*;
    use crate::frames::detector_counts::{Bank, ZoneCounts};
    use crate::frames::fault_report::FaultCode;
    use crate::frames::loop_presence::LoopBits;
    use crate::frames::status::{FaultFlags, MethodCode, Mode};
    use crate::message::Message;
    use crate::signal_group::Aspect;
    use crate::site_aspect::SiteAspect;
    use crate::tick_echo::TickEcho;
    use crate::wire_uint::{U12, U24};

    pub fn node() -> impl Strategy<Value = NodeId> {
        (0u8..=127).prop_map(|n| NodeId::new(n).unwrap())
    }
    pub fn counter() -> impl Strategy<Value = AliveCounter> {
        (0u8..=15).prop_map(|c| AliveCounter::new(c).unwrap())
    }
    fn aspect() -> impl Strategy<Value = Aspect> {
        (0u8..=3).prop_map(Aspect::from_bits)
    }
    fn u12() -> impl Strategy<Value = U12> {
        (0u16..=4095).prop_map(|v| U12::new(v).unwrap())
    }
    fn zone() -> impl Strategy<Value = ZoneCounts> {
        (0u16..=63, 0u16..=15, 0u16..=63).prop_map(|(a, n, s)| ZoneCounts::saturating(a, n, s))
    }

    pub fn sync() -> impl Strategy<Value = sync::Repr> {
        (counter(), any::<u32>(), any::<u16>(), any::<[bool; 3]>()).prop_map(
            |(counter, tick, period_ms, [reset, flash, end])| sync::Repr {
                counter,
                tick,
                period_ms,
                reset,
                flash,
                end,
            },
        )
    }
    pub fn fault_report() -> impl Strategy<Value = fault_report::Repr> {
        (
            node(),
            counter(),
            proptest::sample::select(&FaultCode::ALL[..]),
            any::<u8>(),
            any::<[bool; 2]>(),
            any::<u32>(),
        )
            .prop_map(|(node, counter, code, detail, [active, latched], tick)| fault_report::Repr {
                node,
                counter,
                code,
                detail,
                active,
                latched,
                tick,
            })
    }
    pub fn lamp_state() -> impl Strategy<Value = lamp_state::Repr> {
        (
            node(),
            counter(),
            [aspect(), aspect(), aspect(), aspect()],
            any::<u16>(),
            u12(),
            u12(),
            any::<[bool; 2]>(),
        )
            .prop_map(|(node, counter, aspects, tick, kappa, phase, [fail_safe, local])| {
                lamp_state::Repr {
                    node,
                    counter,
                    aspects,
                    tick: TickEcho(tick),
                    kappa,
                    phase,
                    fail_safe,
                    local,
                }
            })
    }
    pub fn detector_counts() -> impl Strategy<Value = detector_counts::Repr> {
        (
            node(),
            counter(),
            prop_oneof![Just(Bank::AB), Just(Bank::CD)],
            any::<bool>(),
            any::<u16>(),
            [zone(), zone()],
        )
            .prop_map(|(node, counter, bank, degraded, tick, counts)| detector_counts::Repr {
                node,
                counter,
                bank,
                degraded,
                tick: TickEcho(tick),
                counts,
            })
    }
    pub fn loop_presence() -> impl Strategy<Value = loop_presence::Repr> {
        (node(), counter(), any::<u16>(), any::<u16>(), any::<bool>(), any::<u16>()).prop_map(
            |(node, counter, p, f, card_fault, tick)| loop_presence::Repr {
                node,
                counter,
                presence: LoopBits(p),
                loop_fault: LoopBits(f),
                card_fault,
                tick: TickEcho(tick),
            },
        )
    }
    fn page() -> impl Strategy<Value = page::Page> {
        (0u8..=3).prop_map(|p| page::Page::new(p).unwrap())
    }
    fn site_aspect() -> impl Strategy<Value = SiteAspect> {
        proptest::sample::select(&SiteAspect::ALL[..])
    }
    pub fn site_lamp_state() -> impl Strategy<Value = site_lamp_state::Repr> {
        (
            node(),
            counter(),
            page(),
            any::<[bool; 2]>(),
            proptest::array::uniform8(site_aspect()),
            any::<u16>(),
        )
            .prop_map(|(node, counter, page, [last, fail_safe], aspects, tick)| {
                site_lamp_state::Repr { node, counter, page, last, fail_safe, aspects, tick: TickEcho(tick) }
            })
    }
    pub fn site_detectors() -> impl Strategy<Value = site_detectors::Repr> {
        (node(), counter(), page(), any::<[bool; 2]>(), any::<[u16; 3]>()).prop_map(
            |(node, counter, page, [last, card_fault], [presence, fault, tick])| site_detectors::Repr {
                node,
                counter,
                page,
                last,
                card_fault,
                presence,
                fault,
                tick: TickEcho(tick),
            },
        )
    }
    pub fn status() -> impl Strategy<Value = status::Repr> {
        (
            node(),
            prop_oneof![(0u8..=14).prop_map(|m| MethodCode::new(m).unwrap()), Just(MethodCode::NONE)],
            (0u8..=4).prop_map(|m| Mode::from_code(m).unwrap()),
            (0u8..=0x7F).prop_map(|f| FaultFlags::from_bits(f).unwrap()),
            (0u32..=0xFF_FFFF).prop_map(|u| U24::new(u).unwrap()),
            any::<[u8; 3]>(),
        )
            .prop_map(
                |(node, method, mode, faults, uptime, [crc_errors, sequence_errors, malformed])| {
                    status::Repr {
                        node,
                        method,
                        mode,
                        faults,
                        uptime,
                        crc_errors,
                        sequence_errors,
                        malformed,
                    }
                },
            )
    }
    pub fn event_record() -> impl Strategy<Value = event_record::Repr> {
        (node(), any::<[u8; 2]>(), 0u8..=6, 0u8..=31, 0u64..=event_record::Tenths::MAX.get()).prop_map(
            |(node, [code, parameter], reason, sequence, time)| event_record::Repr {
                node,
                code,
                parameter,
                reason: event_record::Reason::new(reason).unwrap(),
                sequence,
                time: event_record::Tenths::new(time).unwrap(),
            },
        )
    }
    pub fn beyond() -> impl Strategy<Value = beyond::Repr> {
        let group = (0u16..=63, any::<bool>(), 0u16..=255)
            .prop_map(|(x, l, d)| beyond::BeyondCounts::saturating(x, l, d));
        (node(), counter(), prop_oneof![Just(Bank::AB), Just(Bank::CD)], any::<u16>(), [group.clone(), group])
            .prop_map(|(node, counter, bank, tick, groups)| beyond::Repr {
                node,
                counter,
                bank,
                tick: TickEcho(tick),
                groups,
            })
    }
    pub fn message() -> impl Strategy<Value = Message> {
        prop_oneof![
            sync().prop_map(Message::Sync),
            fault_report().prop_map(Message::FaultReport),
            lamp_state().prop_map(Message::LampState),
            detector_counts().prop_map(Message::DetectorCounts),
            loop_presence().prop_map(Message::LoopPresence),
            status().prop_map(Message::Status),
            site_lamp_state().prop_map(Message::SiteLampState),
            site_detectors().prop_map(Message::SiteDetectors),
            event_record().prop_map(Message::EventRecord),
            beyond().prop_map(Message::Beyond),
        ]
    }
}

#[cfg(test)]
mod round_trip {
    use proptest::prelude::*;

    use super::strategies;
    use super::*;
    use crate::message::Message;

    proptest! {
        #[test]
        fn prop_event_record(r in strategies::event_record()) {
            prop_assert_eq!(event_record::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_beyond(r in strategies::beyond()) {
            prop_assert_eq!(beyond::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_sync(r in strategies::sync()) {
            prop_assert_eq!(sync::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_fault_report(r in strategies::fault_report()) {
            prop_assert_eq!(fault_report::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_lamp_state(r in strategies::lamp_state()) {
            prop_assert_eq!(lamp_state::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_detector_counts(r in strategies::detector_counts()) {
            prop_assert_eq!(detector_counts::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_loop_presence(r in strategies::loop_presence()) {
            prop_assert_eq!(loop_presence::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_status(r in strategies::status()) {
            prop_assert_eq!(status::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_site_lamp_state(r in strategies::site_lamp_state()) {
            prop_assert_eq!(site_lamp_state::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_site_detectors(r in strategies::site_detectors()) {
            prop_assert_eq!(site_detectors::Repr::parse(&r.emit()), Ok(r));
        }
        #[test]
        fn prop_message(m in strategies::message()) {
            let f = m.emit();
            prop_assert_eq!(f.id(), embedded_can::Id::Standard(m.id()));
            prop_assert_eq!(Message::parse(&f), Ok(m));
        }

        /// Any frame at all: parse never panics, and a frame that parses emits back to itself.
        #[test]
        fn prop_parse_any_frame(id in 0u16..=0x7FF, data in proptest::collection::vec(any::<u8>(), 0..=8)) {
            let f = CanFrame::new(StandardId::new(id).unwrap(), &data).unwrap();
            if let Ok(m) = Message::parse(&f) {
                prop_assert_eq!(m.emit(), f);
            }
        }

        /// A single flipped bit in a protected frame is always caught by the CRC.
        #[test]
        fn prop_bit_flip_detected(m in strategies::message(), bit in 0usize..64) {
            prop_assume!(m.function().is_protected());
            let mut b = test_util::bytes(&m.emit());
            b[bit / 8] ^= 1 << (bit % 8);
            let f = CanFrame::from_array(m.id(), b);
            let crc_error = matches!(Message::parse(&f), Err(DecodeError::CrcError { .. }));
            prop_assert!(crc_error);
        }
    }
}
