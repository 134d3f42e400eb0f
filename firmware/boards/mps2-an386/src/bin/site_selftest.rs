//! The compiled-in site's node on the target: every method through pseudo-random detector pages
//! for 300 s of the site, as the master sends them (a sync and the site detector pages each
//! tick). Every lamp state the node hands out is judged by the site's lamp-sequence rule set
//! (`LampRules::for_site`), its lamp pages must carry exactly those lamps, every pedestrian group
//! must get a walk, and the monitor must never trip. Exits 0 when all hold, 1 otherwise.
//! First, with the stack painted, every method's node runs alone, built as the STM32F405
//! site_controller builds it (the site and the node each in a `cortex_m::singleton!` static,
//! the node built there by `SiteNode::new_in`): that peak stack plus the real board's static
//! RAM is the figure tools/board-size.sh holds against the board's 16 KiB.
#![no_std]
#![no_main]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use core::mem::MaybeUninit;

use sotl_board_mps2_an386::exit::{ExitCode, exit, exit_with};
use sotl_board_mps2_an386::site;
use sotl_firmware::Method;
use sotl_firmware::lamp_sequence::{LampRules, site_shown};
use sotl_firmware::safety::MonitorProgram;
use sotl_firmware::site::{Indication, Intersection};
use sotl_firmware_node::clock::Millis;
use sotl_firmware_node::rng::SplitMix64;
use sotl_firmware_node::site_node::site_wire::indication_of;
use sotl_firmware_node::site_node::{SiteNode, SiteNodeConfig};
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::sync;
use sotl_protocol::{AliveCounter, Message, NodeId, Page, TickEcho};

const G: usize = site::GROUPS;
const P: usize = site::PHASES;
const L: usize = site::DETECTORS;

/// The master's side of the site's frames: the node it addresses, the number of detector pages
/// of the site, and the alive counters of its sync and detector streams.
struct Master {
    node: NodeId,
    pages: u8,
    sync: AliveCounter,
    detectors: AliveCounter,
}

impl Master {
    fn new(node: NodeId, site: &Intersection<G, P, L>) -> Master {
        let pages = Page::count_for(site.detectors().len(), DETECTORS_PER_PAGE).unwrap_or(Page::COUNT);
        Master { node, pages, sync: AliveCounter::ZERO, detectors: AliveCounter::ZERO }
    }

    /// Tick `t` at `now` as the master sends it to `node`: the sync, then the site's `presence`
    /// bits as its detector pages, sixteen detectors a page.
    fn send_tick(&mut self, node: &mut SiteNode<G, P, L>, now: Millis, t: u32, presence: u64) {
        self.sync = self.sync.next();
        node.handle_message(
            now,
            Message::Sync(sync::Repr { counter: self.sync, tick: t, ..Default::default() }),
        );
        for p in 0..self.pages {
            self.detectors = self.detectors.next();
            let page = site_detectors::Repr::page_of_word(
                self.node,
                self.detectors,
                (p, self.pages),
                presence,
                TickEcho::of(t),
            );
            node.handle_frame(now, &page.emit());
        }
    }
}

// Not inlined: its rule set stays out of `main`'s frame, under the node-alone measurement.
#[inline(never)]
fn check_method(site: &Intersection<G, P, L>, slot: &mut NodeSlot, method: Method) -> bool {
    let node_id = NodeId::new(7).unwrap_or(NodeId::MAX);
    let config = SiteNodeConfig::field(node_id, method, site.tick());
    let Ok(safety) = site.safety_program() else { return false };
    let Ok(card) = MonitorProgram::from_site(&safety) else { return false };
    let Ok(node) = SiteNode::new_in(slot, &config, site, card) else {
        defmt::error!("site_selftest: {=str}: the node refused the site", method.name());
        return false;
    };
    let mut rules = LampRules::<G>::for_site(site);
    let ticks = 300 * (1000 / site.tick().millis().max(1));
    let mut master = Master::new(node_id, site);
    let mut rng = SplitMix64::new(0x5173);
    let mut walked = 0u64;
    let mut presence = 0u64;
    for t in 0..ticks {
        let now = Millis::new(t.wrapping_mul(100));
        // Every second a new sample: each detector on with probability 1/4.
        if t % 10 == 0 {
            presence = rng.next() & rng.next();
        }
        master.send_tick(node, now, t, presence);
        let mut lamps = None;
        while let Some(l) = node.poll_lamps() {
            lamps = Some(l);
        }
        let Some(lamps) = lamps else {
            defmt::error!("site_selftest: {=str}: tick {=u32} not stepped", method.name(), t);
            return false;
        };
        let shown = lamps.as_slice();
        if let Err(v) = rules.observe(site_shown::<G>(shown)) {
            defmt::error!(
                "site_selftest: {=str}: tick {=u32}: {}",
                method.name(),
                t,
                defmt::Display2Format(&v)
            );
            return false;
        }
        let mut from_pages = [Indication::Dark; 32];
        while let Some(frame) = node.poll_transmit() {
            if let Ok(Message::SiteLampState(p)) = Message::parse(&frame) {
                let first = usize::from(p.page.get()) * 8;
                for (cell, a) in from_pages.iter_mut().skip(first).zip(p.aspects) {
                    *cell = indication_of(a);
                }
            }
        }
        if from_pages.get(..shown.len()) != Some(shown) {
            defmt::error!(
                "site_selftest: {=str}: tick {=u32}: the lamp pages differ from the lamps",
                method.name(),
                t
            );
            return false;
        }
        for (g, i) in shown.iter().enumerate() {
            if *i == Indication::Walk {
                walked |= 1 << g;
            }
        }
    }
    let pedestrians = site
        .groups()
        .iter()
        .enumerate()
        .filter(|(_, g)| g.is_pedestrian())
        .fold(0u64, |bits, (g, _)| bits | (1 << g));
    let ok = node.supervisor().fault().is_none() && walked & pedestrians == pedestrians;
    defmt::info!(
        "site_selftest: {=str} on {=str}: {=u32} ticks, every lamp state within the rules, walks {=u64:b} of {=u64:b}, monitor {}",
        method.name(),
        site::NAME,
        ticks,
        walked & pedestrians,
        pedestrians,
        if node.supervisor().fault().is_none() { "quiet" } else { "TRIPPED" }
    );
    ok
}

/// The node's storage, in a static as the STM32F405 site_controller keeps it.
type NodeSlot = MaybeUninit<SiteNode<G, P, L>>;

/// Every method's node through 60 s of the site's pages with nothing else on the stack: the
/// node built in `slot` (a static) with the monitor card `card`, as in the STM32F405
/// site_controller's `main`. Returns whether every node stepped every tick.
#[inline(never)]
fn run_node_alone(site: &Intersection<G, P, L>, card: MonitorProgram<G>, slot: &mut NodeSlot) -> bool {
    let node_id = NodeId::new(7).unwrap_or(NodeId::MAX);
    let mut stepped = true;
    for method in Method::ALL {
        let config = SiteNodeConfig::field(node_id, method, site.tick());
        let Ok(node) = SiteNode::new_in(slot, &config, site, card) else { return false };
        let mut master = Master::new(node_id, site);
        let mut rng = SplitMix64::new(0x5174);
        let mut presence = 0u64;
        for t in 0..60 * (1000 / site.tick().millis().max(1)) {
            let now = Millis::new(t.wrapping_mul(site.tick().millis()));
            if t % 10 == 0 {
                presence = rng.next() & rng.next();
            }
            master.send_tick(node, now, t, presence);
            let mut any = false;
            while node.poll_lamps().is_some() {
                any = true;
            }
            while node.poll_transmit().is_some() {}
            stepped &= any;
        }
    }
    stepped
}

#[cortex_m_rt::entry]
fn main() -> ! {
    // Stack painting first: the node alone (as the STM32F405 site_controller runs it), then
    // the judged runs; tools/board-size.sh reads the node's figure.
    sotl_board_mps2_an386::stack::paint();
    let (Some(site_slot), Some(slot)) = (
        cortex_m::singleton!(: MaybeUninit<Intersection<G, P, L>> = MaybeUninit::uninit()),
        cortex_m::singleton!(: NodeSlot = MaybeUninit::uninit()),
    ) else {
        exit(ExitCode::Fault)
    };
    let Some((site, card)) = site::load(site_slot) else {
        defmt::error!("site_selftest: the compiled-in site or its monitor card does not validate");
        exit(ExitCode::Fault)
    };
    let alone = run_node_alone(site, card, slot);
    defmt::info!(
        "site_selftest: peak stack {=usize} bytes on {=str}: the site, its card and its node's start (the node in a static), every method for 60 s{=str}",
        sotl_board_mps2_an386::stack::peak(),
        site::NAME,
        if alone { "" } else { " (a tick was NOT stepped)" }
    );
    if !alone {
        exit(ExitCode::Fault);
    }
    let mut ok = true;
    for method in Method::ALL {
        ok &= check_method(site, slot, method);
    }
    defmt::info!(
        "site_selftest: peak stack with the judging rule set {=usize} bytes (the selftest's alone)",
        sotl_board_mps2_an386::stack::peak()
    );
    exit_with(ok)
}
