//! SiteDetectors (function 7, id `0x380 + node`): presence and faults of up to 64 detectors of a
//! site, inductive loops and pedestrian push buttons alike, sixteen per frame ([`Page`]).
//!
//! Sent by the detector card of intersection `node` once per tick, after the sync, as pages
//! `0..=last` in order (a site of `d` detectors sends `ceil(d / 16)` pages; each page takes the
//! next alive counter of the id). Bit `k` of page `p` is detector `16p + k` in the site's
//! detector order (loops per lane and push buttons as the site file lists them): for a loop,
//! a vehicle is over it; for a push button, it was pressed since the last tick's sample (the
//! card latches a press shorter than a tick), a call for its pedestrian group. Bits past the
//! site's last detector are 0. The controller uses a tick's sample once it holds all its pages
//! ([`crate::frames::page::PageSet`]). E2E protected.
//!
//! | byte | bits | field |
//! |---|---|---|
//! | 0 | 0..=7 | CRC-8 ([`crate::e2e`]) |
//! | 1 | 0..=3 | alive counter |
//! | 1 | 4..=5 | `page`, `0..=3` (the DBC's multiplexer) |
//! | 1 | 6 | `last`: this is the tick's last page |
//! | 1 | 7 | `card_fault`: the card itself failed (self-test, supply) |
//! | 2..=3 | | `presence` (u16 LE): bit `k` set = detector `16 * page + k` occupied or pressed |
//! | 4..=5 | | `fault` (u16 LE): bit `k` set = the card sees that loop or button input open or shorted |
//! | 6..=7 | | `tick`, [`TickEcho`]: the tick the sample was taken at |
//!
//! Every bit pattern is a valid frame: nothing is reserved.

use embedded_can::{Frame, StandardId};

use super::page::{Page, PageByte};
use super::{open_protected, seal};
use crate::e2e::AliveCounter;
use crate::error::DecodeError;
use crate::frame::CanFrame;
use crate::id::{Function, NodeId};
use crate::tick_echo::TickEcho;

/// Detectors per page.
pub const DETECTORS_PER_PAGE: usize = 16;
/// The most detectors a site detector sample carries (four pages).
pub const MAX_DETECTORS: usize = DETECTORS_PER_PAGE * Page::COUNT as usize;

/// One decoded page of a site detector sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Repr {
    /// The intersection's node.
    pub node: NodeId,
    /// The alive counter.
    pub counter: AliveCounter,
    /// Which sixteen detectors this frame carries.
    pub page: Page,
    /// This is the tick's last page.
    pub last: bool,
    /// The card itself failed.
    pub card_fault: bool,
    /// Presence (loops) or a call (push buttons), bit `k` = detector `16 * page + k`.
    pub presence: u16,
    /// Card-detected input faults, same bit order.
    pub fault: u16,
    /// The tick the sample was taken at.
    pub tick: TickEcho,
}

impl Repr {
    /// The message's function.
    pub const FUNCTION: Function = Function::SiteDetectors;

    /// The id, `0x380 + node`.
    #[must_use]
    pub const fn id(&self) -> StandardId {
        Repr::FUNCTION.id(self.node)
    }

    /// Page `page` of the `pages` of a fault-free sample that holds every detector's presence in
    /// one word, bit `d` = detector `d`: the sixteen bits from detector `16 * page`.
    #[must_use]
    pub fn page_of_word(
        node: NodeId,
        counter: AliveCounter,
        (page, pages): (u8, u8),
        presence: u64,
        tick: TickEcho,
    ) -> Repr {
        let bits = presence.checked_shr(u32::from(page) * DETECTORS_PER_PAGE as u32).unwrap_or(0);
        Repr {
            node,
            counter,
            page: Page::from_bits(page),
            last: u16::from(page) + 1 == u16::from(pages),
            card_fault: false,
            presence: (bits & 0xFFFF) as u16,
            fault: 0,
            tick,
        }
    }

    /// The site detector index of bit `slot` of this page.
    #[must_use]
    pub const fn detector_of_slot(&self, slot: usize) -> usize {
        self.page.first_item(DETECTORS_PER_PAGE) + slot
    }

    /// Presence of site detector `detector`, `None` when it is not on this page.
    #[must_use]
    pub const fn present(&self, detector: usize) -> Option<bool> {
        match detector.checked_sub(self.detector_of_slot(0)) {
            Some(slot) if slot < DETECTORS_PER_PAGE => Some((self.presence >> slot) & 1 == 1),
            _ => None,
        }
    }

    /// Decodes one page of a site detector sample.
    pub fn parse(frame: &impl Frame) -> Result<Repr, DecodeError> {
        let (node, counter, [_, b1, p0, p1, f0, f1, e0, e1]) = open_protected(frame, Repr::FUNCTION)?;
        let header = PageByte::parse(b1);
        Ok(Repr {
            node,
            counter,
            page: header.page,
            last: header.last,
            card_fault: header.flag,
            presence: u16::from_le_bytes([p0, p1]),
            fault: u16::from_le_bytes([f0, f1]),
            tick: TickEcho(u16::from_le_bytes([e0, e1])),
        })
    }

    /// Encodes the frame.
    #[must_use]
    pub fn emit(&self) -> CanFrame {
        let [p0, p1] = self.presence.to_le_bytes();
        let [f0, f1] = self.fault.to_le_bytes();
        let [e0, e1] = self.tick.0.to_le_bytes();
        let b1 = PageByte { page: self.page, last: self.last, flag: self.card_fault }.emit();
        seal(Repr::FUNCTION, self.node, self.counter, [0, b1, p0, p1, f0, f1, e0, e1])
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::*;
    use super::*;

    // Node 100, counter 15, page 2 (detectors 32..=47), not last, card fault; detectors 32 and
    // 47 occupied, 33 faulty; tick echo 0xBEEF.
    static BYTES: [u8; 8] = [0x00, 0xAF, 0x01, 0x80, 0x02, 0x00, 0xEF, 0xBE];

    fn repr() -> Repr {
        Repr {
            node: NodeId::new(100).unwrap(),
            counter: AliveCounter::MAX,
            page: Page::new(2).unwrap(),
            last: false,
            card_fault: true,
            presence: 0x8001,
            fault: 0x0002,
            tick: TickEcho(0xBEEF),
        }
    }

    #[test]
    fn a_presence_word_is_cut_into_its_pages() {
        let node = NodeId::new(7).unwrap();
        let word = 0x0004_0003_0002_8001_u64;
        let pages: Vec<Repr> =
            (0..4).map(|p| Repr::page_of_word(node, AliveCounter::ZERO, (p, 3), word, TickEcho(9))).collect();
        assert_eq!(pages.iter().map(|r| r.presence).collect::<Vec<_>>(), [0x8001, 0x0002, 0x0003, 0x0004]);
        assert_eq!(pages.iter().map(|r| r.last).collect::<Vec<_>>(), [false, false, true, false]);
        assert_eq!(
            (pages[2].page.get(), pages[2].present(32), pages[2].present(33)),
            (2, Some(true), Some(true))
        );
        assert!(
            pages.iter().all(|r| !r.card_fault && r.fault == 0 && r.tick == TickEcho(9) && r.node == node)
        );
    }

    #[test]
    fn a_page_parses_to_its_detectors_and_emits_the_same_bytes() {
        let f = with_crc(Function::SiteDetectors, 100, BYTES);
        let r = Repr::parse(&f).unwrap();
        assert_eq!(r, repr());
        assert_eq!(f.raw_id(), 0x3E4);
        assert_eq!(repr().emit(), f);
        assert_eq!((r.present(32), r.present(33), r.present(47)), (Some(true), Some(false), Some(true)));
        assert_eq!((r.present(31), r.present(48)), (None, None));
    }

    #[test]
    fn every_corrupted_byte_fails_the_crc() {
        for i in 0..8 {
            let f = corrupt(&repr().emit(), i, 0x80);
            assert!(matches!(Repr::parse(&f), Err(DecodeError::CrcError { .. })), "byte {i}");
        }
    }

    #[test]
    fn a_detector_frame_on_the_lamp_id_is_the_wrong_function() {
        let f = with_crc(Function::SiteLampState, 100, BYTES);
        assert_eq!(
            Repr::parse(&f),
            Err(DecodeError::WrongFunction {
                expected: Function::SiteDetectors,
                got: Function::SiteLampState
            })
        );
    }
}
