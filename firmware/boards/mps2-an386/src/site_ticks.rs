//! The master's frames of the cost binaries' site runs (`site_step_cost`, `site_digest`): per
//! tick the sync and this node's detector pages, pseudo-random detector presence with a new
//! sample every second of the site (each detector on with probability 1/4), so phases change
//! and every rule runs. Both binaries feed the same ticks, so the digest of one checks the
//! output of the run the other measures.

use sotl_firmware::site::Intersection;
use sotl_firmware_node::rng::SplitMix64;
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::sync;
use sotl_protocol::{AliveCounter, CanFrame, NodeId, Page, TickEcho};

/// The master's frames of a tick: the sync and up to four detector pages.
pub const FRAMES: usize = 1 + Page::COUNT as usize;

/// An unused frame slot.
pub const EMPTY: CanFrame = CanFrame::from_array(embedded_can::StandardId::ZERO, [0; 8]);

/// The seed of the detector samples.
const SEED: u64 = 0x5175;

/// Writes each tick's frames for node `node` of `site` into `ticks`, and each tick's presence
/// bits into `samples` (for the core-only figure); returns the frames used per tick (the sync
/// and the site's pages).
pub fn fill<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    node: NodeId,
    ticks: &mut [[CanFrame; FRAMES]],
    samples: &mut [u64],
) -> usize {
    let pages = Page::count_for(site.detectors().len(), DETECTORS_PER_PAGE).unwrap_or(Page::COUNT);
    let (mut sc, mut dc) = (AliveCounter::ZERO, AliveCounter::ZERO);
    let mut rng = SplitMix64::new(SEED);
    let mut presence = 0u64;
    let per_second = 1000 / site.tick().millis().max(1);
    for (t, frames) in (0u32..).zip(ticks.iter_mut()) {
        if t % per_second == 0 {
            presence = rng.next() & rng.next();
        }
        sc = sc.next();
        if let Some(f) = frames.first_mut() {
            *f = sync::Repr { counter: sc, tick: t, ..Default::default() }.emit();
        }
        for (p, f) in (0..pages).zip(frames.iter_mut().skip(1)) {
            dc = dc.next();
            *f = site_detectors::Repr::page_of_word(node, dc, (p, pages), presence, TickEcho::of(t)).emit();
        }
    }
    let mut rng = SplitMix64::new(SEED);
    let mut bits = 0u64;
    for (t, s) in (0u32..).zip(samples.iter_mut()) {
        if t % per_second == 0 {
            bits = rng.next() & rng.next();
        }
        *s = bits;
    }
    1 + usize::from(pages)
}
