//! The signal controller: lamps, loops, the sotl protocol on CAN1, the health-gated watchdog.
//!
//! Stand-alone from power-on: TIM2 ticks, the loop inputs feed the controller. When a master's
//! sync frames arrive, each sync is the tick instead (lock-step), with loop samples from the pins
//! or from detector frames (`SOTL_DETECTORS`); on sync loss TIM2 takes over again. Every loop
//! turn reads the loop inputs once and hands them to the node (`Node::handle_samples`) before
//! that turn's frames and local tick. Every step's lamps are driven, in order
//! (`Node::poll_lamps`), and this node's lamp-state frame sent; every 10 steps a status frame. With `lamp-readback` each driven state is read back at once, and a
//! monitor trip drives flashing red in the same loop turn.
//! `cargo run --release` flashes it with probe-rs (see the board README).
#![no_std]
#![no_main]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use sotl_board_stm32f405::config::{self, NODE, TICK_MS};
use sotl_board_stm32f405::pins::{Board, LampPin, ReadbackInputs, SensePin};
use sotl_board_stm32f405::watchdog::HealthWatchdog;
use sotl_board_stm32f405::{can_bus, clocks, tick};
use sotl_firmware::detector::LoopSample;
use sotl_firmware::{Lamps, PerGroup};
use sotl_firmware_node::loop_inputs::LoopInputs;
use sotl_firmware_node::node::Node;
use sotl_firmware_node::signal_head::SignalHead;
use sotl_protocol::{Function, NodeId};
use stm32f4xx_hal::pac;

fn sample(loops: &mut LoopInputs<SensePin>) -> PerGroup<LoopSample> {
    match loops.sample() {
        Ok(s) => s,
        Err(e) => match e {},
    }
}

/// The acceptance filter's four ids (a 16-bit list bank holds exactly four): sync, this node's
/// presence, counts and beyond frames (spillback and downstream queues, which sotl-2012 and
/// max-pressure read; the master sends them only for those methods).
fn accepted_ids(node: NodeId) -> [bxcan::StandardId; 4] {
    let raw = |f: Function, n: NodeId| f.id(n).as_raw();
    let ids = [
        raw(Function::Sync, NodeId::MASTER),
        raw(Function::LoopPresence, node),
        raw(Function::DetectorCounts, node),
        raw(Function::Beyond, node),
    ];
    ids.map(|id| bxcan::StandardId::new(id).unwrap_or(bxcan::StandardId::ZERO))
}

/// Group A's and group B's signal heads.
type Heads = (SignalHead<LampPin>, SignalHead<LampPin>);
/// Group A's and group B's lamp read-back inputs.
type Readback = (ReadbackInputs, ReadbackInputs);

/// The lamp outputs' state between loop turns.
struct Outputs {
    /// The lit half of flashing red, toggled on every lamp state driven.
    flash_on: bool,
    /// The lamps driven last (logged on change).
    last: Option<Lamps>,
}

impl Outputs {
    /// Drives every lamp state the node queued, in order; with `lamp-readback`, reads each back
    /// at once, so a trip's flashing red (queued by the node ahead of anything else) is driven
    /// in this same call, before the next control step. Returns true when anything was driven.
    fn drive(&mut self, node: &mut Node, heads: &mut Heads, readback: &mut Readback) -> bool {
        let mut driven = false;
        while let Some(lamps) = node.poll_lamps() {
            driven = true;
            self.flash_on = !self.flash_on;
            let shown = (heads.0.show(lamps.a, self.flash_on), heads.1.show(lamps.b, self.flash_on));
            if let (Err(e), _) | (_, Err(e)) = shown {
                match e {}
            }
            if cfg!(feature = "lamp-readback") {
                let read = PerGroup::new(readback.0.read(), readback.1.read());
                if let Some(fault) = node.observe_readback(read) {
                    defmt::error!("conflict monitor tripped on lamp read-back: {}; flashing red now", fault);
                }
            }
            if self.last != Some(lamps) {
                defmt::info!(
                    "lamps: A {} B {}{=str}",
                    lamps.a,
                    lamps.b,
                    if node.is_local() { "" } else { " (synced)" }
                );
                self.last = Some(lamps);
            }
        }
        driven
    }
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(dp), Some(mut cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        defmt::panic!("peripherals taken twice")
    };
    let mut rcc = clocks::freeze(dp.RCC);
    defmt::info!(
        "sotl controller: node {=u8}, {=str}, detectors {}, tick {=u32} ms, sysclk {=u32} Hz, pclk1 {=u32} Hz",
        NODE,
        config::METHOD.name(),
        config::DETECTORS,
        TICK_MS,
        rcc.clocks.sysclk().raw(),
        rcc.clocks.pclk1().raw()
    );
    let node_config = config::node_config();
    let mut node = match Node::new(&node_config) {
        Ok(n) => n,
        Err(e) => defmt::panic!("configuration refused: {}", e),
    };
    let mut board = Board::new(dp.GPIOA, dp.GPIOB, dp.GPIOC, &mut rcc);
    let mut can = can_bus::start(dp.CAN1, board.can, &mut rcc, accepted_ids(node_config.node));
    if tick::start(&mut cp.SYST, dp.TIM2, &mut rcc, TICK_MS).is_err() {
        defmt::panic!("TIM2 cannot tick every {=u32} ms", TICK_MS);
    }
    let mut watchdog = HealthWatchdog::start(dp.IWDG, &dp.DBGMCU, TICK_MS, 4);
    defmt::info!("watchdog: {=u32} ms", watchdog.timeout_ms());

    let mut outputs = Outputs { flash_on: false, last: None };
    let mut last_step = tick::millis();
    let mut ticks_lost = false;
    loop {
        let now = tick::millis();
        let mut stepped = false;
        node.handle_samples(now, sample(&mut board.loops));
        while let Some(frame) = can_bus::receive() {
            node.handle_frame(now, &frame);
            stepped |= outputs.drive(&mut node, &mut board.heads, &mut board.readback);
        }
        let due = tick::take_due();
        if due > 1 {
            defmt::warn!("control loop late: {=u32} ticks fell due at once", due);
            ticks_lost = true;
        }
        if due > 0 {
            node.handle_local_tick();
            stepped |= outputs.drive(&mut node, &mut board.heads, &mut board.readback);
        }
        node.handle_timeout(now);
        stepped |= outputs.drive(&mut node, &mut board.heads, &mut board.readback);
        if stepped {
            last_step = now;
            ticks_lost = false;
        }
        can.send_queued(|| node.poll_transmit());
        watchdog.service_tick(now, last_step, node.is_local(), TICK_MS, ticks_lost);
        can_bus::sleep_until_work();
    }
}
