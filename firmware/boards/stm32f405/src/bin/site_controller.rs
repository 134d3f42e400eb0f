//! A site's controller cabinet: the compiled-in site (`SOTL_SITE`, default the four-phase site)
//! run by the site node (`sotl_firmware_node::site_node`) on CAN1.
//!
//! The site's detector card sends its site detector pages and a lamp driver applies the site
//! lamp pages (a site has more groups than this board has lamp pins): the board is the
//! controller and the monitor between them. Lock-step on the master's syncs, the site's own
//! tick (TIM2, the site's tick length) when the master is lost; every step's lamp pages, status
//! and fault reports go out on CAN1. The watchdog is fed only by a control loop that stepped on
//! time. `cargo run --release --bin site_controller` flashes it with probe-rs.
#![no_std]
#![no_main]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use core::mem::MaybeUninit;

use sotl_board_stm32f405::config::{self, NODE};
use sotl_board_stm32f405::watchdog::HealthWatchdog;
use sotl_board_stm32f405::{can_bus, clocks, site, tick};
use sotl_firmware::site::Intersection;
use sotl_firmware_node::site_node::{SiteNode, SiteNodeConfig};
use sotl_protocol::{Function, NodeId};
use stm32f4xx_hal::pac;

const G: usize = site::GROUPS;
const P: usize = site::PHASES;
const L: usize = site::DETECTORS;

/// The acceptance filter's four ids: the sync and this node's site detector pages (each twice:
/// a 16-bit list bank holds exactly four).
fn accepted_ids(node: NodeId) -> [bxcan::StandardId; 4] {
    let raw = |f: Function, n: NodeId| f.id(n).as_raw();
    let ids = [
        raw(Function::Sync, NodeId::MASTER),
        raw(Function::SiteDetectors, node),
        raw(Function::Sync, NodeId::MASTER),
        raw(Function::SiteDetectors, node),
    ];
    ids.map(|id| bxcan::StandardId::new(id).unwrap_or(bxcan::StandardId::ZERO))
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(dp), Some(mut cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        defmt::panic!("peripherals taken twice")
    };
    let mut rcc = clocks::freeze(dp.RCC);
    // The site and the node live in statics (`.bss`), each built there: on `main`'s stack they
    // and their copies on the way in were most of the board's RAM. `cortex_m::singleton!`
    // because both boards already depend on cortex-m (its critical section is this single-core
    // chip's); `static_cell` would add a crate for the same `&'static mut MaybeUninit` slot.
    let (Some(site_slot), Some(slot)) = (
        cortex_m::singleton!(: MaybeUninit<Intersection<G, P, L>> = MaybeUninit::uninit()),
        cortex_m::singleton!(: MaybeUninit<SiteNode<G, P, L>> = MaybeUninit::uninit()),
    ) else {
        defmt::panic!("the site's or the node's storage taken twice")
    };
    let Some((site, card)) = site::load(site_slot) else {
        defmt::panic!("the compiled-in site or its monitor program does not validate")
    };
    let tick_ms = site.tick().millis();
    let node_id = NodeId::new(NODE).unwrap_or(NodeId::MAX);
    let node_config = SiteNodeConfig::field(node_id, config::METHOD, site.tick());
    let node = match SiteNode::new_in(slot, &node_config, site, card) {
        Ok(n) => n,
        Err(e) => defmt::panic!("site node refused to start: {}", e),
    };
    defmt::info!(
        "sotl site controller: node {=u8}, site {=str} ({=usize} groups, {=usize} detectors), {=str}, tick {=u32} ms",
        NODE,
        site::NAME,
        G,
        L,
        config::METHOD.name(),
        tick_ms
    );
    let board = sotl_board_stm32f405::pins::Board::new(dp.GPIOA, dp.GPIOB, dp.GPIOC, &mut rcc);
    let mut can = can_bus::start(dp.CAN1, board.can, &mut rcc, accepted_ids(node_id));
    if tick::start(&mut cp.SYST, dp.TIM2, &mut rcc, tick_ms).is_err() {
        defmt::panic!("TIM2 cannot tick every {=u32} ms", tick_ms);
    }
    let mut watchdog = HealthWatchdog::start(dp.IWDG, &dp.DBGMCU, tick_ms, 4);
    let mut last_step = tick::millis();
    let mut ticks_lost = false;
    let mut mode = None;
    loop {
        let now = tick::millis();
        let mut stepped = false;
        while let Some(frame) = can_bus::receive() {
            node.handle_frame(now, &frame);
        }
        let due = tick::take_due();
        if due > 1 {
            ticks_lost = true;
        }
        if due > 0 {
            node.handle_local_tick();
        }
        node.handle_timeout(now);
        while node.poll_lamps().is_some() {
            // The lamp driver applies the lamp pages; the board drives no lamp pin.
            stepped = true;
        }
        if mode != Some(node.status().mode) {
            mode = Some(node.status().mode);
            defmt::info!("site controller mode: {}", node.status().mode);
        }
        if stepped {
            last_step = now;
            ticks_lost = false;
        }
        can.send_queued(|| node.poll_transmit());
        watchdog.service_tick(now, last_step, node.is_local(), tick_ms, ticks_lost);
        can_bus::sleep_until_work();
    }
}
