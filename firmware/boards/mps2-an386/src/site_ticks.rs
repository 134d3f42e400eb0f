//! The cost binaries' site runs (`site_step_cost`, `site_digest`): the compiled-in site, its
//! monitor card, and the master's frames of [`N`] ticks, per tick the sync and this node's
//! detector pages, pseudo-random detector presence with a new sample every second of the site
//! (each detector on with probability 1/4), so phases change and every rule runs. Both
//! binaries run the same [`SiteRun`], so the digest of one checks the output of the run the
//! other measures.

use core::sync::atomic::{AtomicBool, Ordering};

use sotl_firmware::Method;
use sotl_firmware::safety::MonitorProgram;
use sotl_firmware::site::Intersection;
use sotl_firmware_node::rng::SplitMix64;
use sotl_firmware_node::site_node::{SiteNode, SiteNodeConfig};
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::sync;
use sotl_protocol::{AliveCounter, CanFrame, NodeId, Page, TickEcho};

use crate::site;

/// The compiled-in site's groups, phases and detectors: the node's capacities.
pub const G: usize = site::GROUPS;
/// See [`G`].
pub const P: usize = site::PHASES;
/// See [`G`].
pub const L: usize = site::DETECTORS;
/// Ticks per run.
pub const N: usize = 512;

/// The master's frames of a tick: the sync and up to four detector pages.
pub const FRAMES: usize = 1 + Page::COUNT as usize;

/// An unused frame slot.
pub const EMPTY: CanFrame = CanFrame::from_array(embedded_can::StandardId::ZERO, [0; 8]);

/// The seed of the detector samples.
const SEED: u64 = 0x5175;

/// Every tick's frames (40 KiB: a static, not the stack).
static mut TICKS: [[CanFrame; FRAMES]; N] = [[EMPTY; FRAMES]; N];
/// True once [`SiteRun::new`] has taken [`TICKS`].
static TAKEN: AtomicBool = AtomicBool::new(false);

/// One run of the compiled-in site's node: the site, the node's address and monitor card,
/// each tick's frames and presence bits.
pub struct SiteRun {
    /// The validated site.
    pub site: Intersection<G, P, L>,
    /// The node's address (7).
    pub node_id: NodeId,
    /// The monitor card programmed from the site.
    pub card: MonitorProgram<G>,
    /// Each tick's frames, the first [`used`](Self::used) of each sent.
    pub ticks: &'static [[CanFrame; FRAMES]; N],
    /// The frames sent per tick: the sync and the site's pages.
    pub used: usize,
}

impl SiteRun {
    /// The run, each tick's presence bits written into `samples` (for the core-only figure);
    /// `None` when the site or its card is refused, or on a second call (the ticks are one
    /// static).
    pub fn new(samples: &mut [u64; N]) -> Option<SiteRun> {
        if TAKEN.swap(true, Ordering::AcqRel) {
            return None;
        }
        // SAFETY: the only reference to TICKS ever made: TAKEN lets one call through, and no
        // interrupt touches it.
        let ticks: &'static mut [[CanFrame; FRAMES]; N] = unsafe { &mut *core::ptr::addr_of_mut!(TICKS) };
        let site = site::site::<G, P, L>().ok()?;
        let node_id = NodeId::new(7).unwrap_or(NodeId::MAX);
        let card = MonitorProgram::from_site(&site.safety_program().ok()?).ok()?;
        let used = fill(&site, node_id, ticks, samples);
        Some(SiteRun { site, node_id, card, ticks, used })
    }

    /// The field configuration of this node running `method`.
    #[must_use]
    pub fn config(&self, method: Method) -> SiteNodeConfig {
        SiteNodeConfig::field(self.node_id, method, self.site.tick())
    }

    /// A fresh node of this site running `method`, `None` when it refuses the site.
    pub fn node(&self, method: Method) -> Option<SiteNode<G, P, L>> {
        SiteNode::new(&self.config(method), &self.site, self.card).ok()
    }
}

/// Writes each tick's frames for node `node` of `site` into `ticks`, and each tick's presence
/// bits into `samples`; returns the frames used per tick (the sync and the site's pages).
fn fill<const G: usize, const P: usize, const L: usize>(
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
