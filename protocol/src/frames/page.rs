//! [`Page`] and [`PageSet`]: the multiplexing of the site frames, whose content for one tick
//! spans up to four frames on one id.
//!
//! Each page carries its index (2 bits) and a `last` flag, set on the tick's final page; a sender
//! emits the pages of a tick in index order, `0..=last`, each with the next alive counter. A
//! receiver has the whole tick when it holds pages `0..=k` of one tick echo and page `k` had
//! `last` set; [`PageSet`] does that bookkeeping.

use crate::tick_echo::TickEcho;

/// A page index, `0..=3`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Page(u8);

impl Page {
    /// The number of pages a site frame can have.
    pub const COUNT: u8 = 4;
    /// The first page.
    pub const FIRST: Page = Page(0);
    /// The last possible page.
    pub const MAX: Page = Page(Page::COUNT - 1);

    /// The page with index `index`, `None` when `index > 3`.
    #[must_use]
    pub const fn new(index: u8) -> Option<Page> {
        if index < Page::COUNT { Some(Page(index)) } else { None }
    }

    /// The page of the low two bits of `bits` (total).
    #[must_use]
    pub const fn from_bits(bits: u8) -> Page {
        Page(bits & 0b11)
    }

    /// The index, `0..=3`.
    #[must_use]
    pub const fn get(self) -> u8 {
        self.0
    }

    /// The number of pages for `items` items at `per_page` each: `ceil(items / per_page)`, at
    /// least 1 (an empty site still sends one page a tick, so its receiver sees it alive), `None`
    /// beyond four pages.
    #[must_use]
    pub const fn count_for(items: usize, per_page: usize) -> Option<u8> {
        if per_page == 0 {
            return None;
        }
        let pages = if items == 0 { 1 } else { items.div_ceil(per_page) };
        if pages <= Page::COUNT as usize { Some(pages as u8) } else { None }
    }
}

impl Page {
    /// The index of the first item on this page at `per_page` items a page: item `slot` of the
    /// page is `first_item(per_page) + slot`.
    #[must_use]
    pub const fn first_item(self, per_page: usize) -> usize {
        per_page * self.0 as usize
    }
}

/// Byte 1 of a site frame, the same in every site frame: the page (bits 4..=5), `last` (bit 6)
/// and the frame's own flag (bit 7: card fault, fail-safe).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PageByte {
    /// The page.
    pub page: Page,
    /// The tick's last page.
    pub last: bool,
    /// The frame's own flag.
    pub flag: bool,
}

impl PageByte {
    /// Decodes byte 1 (bits 0..=3 are reserved and ignored).
    pub(crate) const fn parse(b1: u8) -> PageByte {
        PageByte { page: Page::from_bits(b1 >> 4), last: (b1 >> 6) & 1 == 1, flag: (b1 >> 7) & 1 == 1 }
    }

    /// Encodes byte 1.
    pub(crate) const fn emit(self) -> u8 {
        (self.page.get() << 4) | ((self.last as u8) << 6) | ((self.flag as u8) << 7)
    }
}

/// Why a page does not fit the pages already held for its tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PageError {
    /// The same page twice for one tick.
    Duplicate {
        /// The page.
        page: Page,
    },
    /// A page after the one flagged last, or a second, different last page.
    BeyondLast {
        /// The page.
        page: Page,
        /// The page flagged last before it.
        last: Page,
    },
}

impl core::fmt::Display for PageError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            PageError::Duplicate { page } => write!(f, "page {} twice for one tick", page.get()),
            PageError::BeyondLast { page, last } => {
                write!(f, "page {} after page {} was flagged last", page.get(), last.get())
            }
        }
    }
}

impl core::error::Error for PageError {}

/// The pages of one tick a receiver holds so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct PageSet {
    tick: Option<TickEcho>,
    held: u8,
    last: Option<Page>,
}

impl PageSet {
    /// A set holding no page.
    #[must_use]
    pub const fn new() -> PageSet {
        PageSet { tick: None, held: 0, last: None }
    }

    /// Records `page` of `tick` (`last`: the frame's last flag) and tells whether the tick is now
    /// complete. A page of another tick than the one held starts over with that tick (the older
    /// tick's missing pages are lost; its alive counters say so).
    pub fn insert(&mut self, tick: TickEcho, page: Page, last: bool) -> Result<bool, PageError> {
        if self.tick != Some(tick) {
            *self = PageSet { tick: Some(tick), held: 0, last: None };
        }
        let bit = 1u8 << page.get();
        if self.held & bit != 0 {
            return Err(PageError::Duplicate { page });
        }
        if let Some(l) = self.last
            && (page > l || last)
        {
            return Err(PageError::BeyondLast { page, last: l });
        }
        if last {
            let later = self.held & !((bit << 1) - 1);
            if later != 0 {
                let page_after = Page::from_bits(later.trailing_zeros() as u8);
                return Err(PageError::BeyondLast { page: page_after, last: page });
            }
            self.last = Some(page);
        }
        self.held |= bit;
        Ok(self.is_complete())
    }

    /// True when every page `0..=last` of the held tick is here.
    #[must_use]
    pub const fn is_complete(&self) -> bool {
        match self.last {
            Some(l) => self.held == (2u8 << l.get()) - 1,
            None => false,
        }
    }

    /// The tick the held pages belong to.
    #[must_use]
    pub const fn tick(&self) -> Option<TickEcho> {
        self.tick
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_byte_round_trips_and_ignores_the_reserved_low_bits() {
        for (page, last, flag) in [(0, false, false), (2, false, true), (3, true, false), (1, true, true)] {
            let b = PageByte { page: Page::from_bits(page), last, flag };
            assert_eq!(PageByte::parse(b.emit()), b);
            assert_eq!(PageByte::parse(b.emit() | 0x0F), b);
        }
        assert_eq!(PageByte { page: Page::from_bits(2), last: true, flag: false }.emit(), 0x60);
        assert_eq!(Page::from_bits(2).first_item(16), 32);
    }

    fn p(i: u8) -> Page {
        Page::new(i).unwrap()
    }

    #[test]
    fn a_tick_is_complete_once_every_page_up_to_the_last_is_held() {
        let mut set = PageSet::new();
        assert_eq!(set.insert(TickEcho(7), p(0), false), Ok(false));
        assert_eq!(set.insert(TickEcho(7), p(2), true), Ok(false));
        assert_eq!(set.insert(TickEcho(7), p(1), false), Ok(true));
        // One page that is also the last.
        assert_eq!(set.insert(TickEcho(8), p(0), true), Ok(true));
        assert_eq!(set.tick(), Some(TickEcho(8)));
    }

    #[test]
    fn a_lost_page_leaves_the_tick_incomplete_and_the_next_tick_starts_over() {
        let mut set = PageSet::new();
        assert_eq!(set.insert(TickEcho(1), p(0), false), Ok(false));
        assert_eq!(set.insert(TickEcho(1), p(2), true), Ok(false));
        assert!(!set.is_complete());
        assert_eq!(set.insert(TickEcho(2), p(0), false), Ok(false));
        assert_eq!(set.insert(TickEcho(2), p(1), true), Ok(true));
    }

    #[test]
    fn duplicate_and_out_of_range_pages_are_errors() {
        let mut set = PageSet::new();
        set.insert(TickEcho(1), p(0), false).unwrap();
        assert_eq!(set.insert(TickEcho(1), p(0), false), Err(PageError::Duplicate { page: p(0) }));
        set.insert(TickEcho(1), p(1), true).unwrap();
        assert_eq!(
            set.insert(TickEcho(1), p(3), false),
            Err(PageError::BeyondLast { page: p(3), last: p(1) })
        );
        let mut set = PageSet::new();
        set.insert(TickEcho(1), p(3), false).unwrap();
        assert_eq!(
            set.insert(TickEcho(1), p(1), true),
            Err(PageError::BeyondLast { page: p(3), last: p(1) })
        );
    }

    #[test]
    fn page_counts_cover_the_site_capacities() {
        assert_eq!(Page::count_for(32, 8), Some(4));
        assert_eq!(Page::count_for(33, 8), None);
        assert_eq!(Page::count_for(64, 16), Some(4));
        assert_eq!(Page::count_for(17, 16), Some(2));
        assert_eq!(Page::count_for(0, 16), Some(1));
        assert_eq!(Page::count_for(2, 8), Some(1));
        assert_eq!(Page::new(4), None);
    }
}
