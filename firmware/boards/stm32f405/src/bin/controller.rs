//! The signal controller: lamps, loops, CAN, watchdog, on the control tick.
//!
//! `cargo run --release` flashes it with probe-rs (see the board README).
#![no_std]
#![no_main]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use sotl_board_node::control::ControlCore;
use sotl_board_stm32f4::config::{self, NODE, TICK_MS};
use sotl_board_stm32f4::pins::Board;
use sotl_board_stm32f4::watchdog::HealthWatchdog;
use sotl_board_stm32f4::{can_bus, tick};
use sotl_firmware::PerGroup;
use stm32f4xx_hal::pac;
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Config;

#[cortex_m_rt::entry]
fn main() -> ! {
    let (Some(dp), Some(cp)) = (pac::Peripherals::take(), cortex_m::Peripherals::take()) else {
        defmt::panic!("peripherals taken twice")
    };
    let mut rcc = dp.RCC.freeze(
        Config::hse(config::HSE_HZ.Hz()).sysclk(168.MHz()).hclk(168.MHz()).pclk1(42.MHz()).pclk2(84.MHz()),
    );
    defmt::info!(
        "sotl controller: node {=u8}, {=str}, tick {=u32} ms, sysclk {=u32} Hz, pclk1 {=u32} Hz",
        NODE,
        config::METHOD.name(),
        TICK_MS,
        rcc.clocks.sysclk().raw(),
        rcc.clocks.pclk1().raw()
    );
    let mut board = Board::new(dp.GPIOA, dp.GPIOB, dp.GPIOC, &mut rcc);
    let mut core = match ControlCore::new(&config::core_config()) {
        Ok(c) => c,
        Err(e) => defmt::panic!("configuration refused: {}", e),
    };
    let _can = can_bus::start(dp.CAN1, board.can, &mut rcc, [StandardIdZero::ID; 4]);
    tick::start_millis(cp.SYST, &rcc.clocks);
    if tick::start_control_tick(dp.TIM2, &mut rcc, TICK_MS).is_err() {
        defmt::panic!("TIM2 cannot tick every {=u32} ms", TICK_MS);
    }
    let mut watchdog = HealthWatchdog::start(dp.IWDG, &dp.DBGMCU, TICK_MS, 4);
    defmt::info!("watchdog: {=u32} ms", watchdog.timeout_ms());

    let mut flash_on = false;
    loop {
        while let Some(frame) = can_bus::receive() {
            defmt::debug!("rx id {}", defmt::Debug2Format(&frame.id()));
        }
        let due = tick::take_due();
        if due > 0 {
            if due > 1 {
                defmt::warn!("control loop late: {=u32} ticks fell due at once", due);
            }
            let samples = match board.loops.sample() {
                Ok(s) => s,
                Err(e) => match e {},
            };
            let lamps = core.tick(samples);
            flash_on = !flash_on;
            let shown =
                PerGroup::new(board.heads.0.show(lamps.a, flash_on), board.heads.1.show(lamps.b, flash_on));
            if cfg!(feature = "lamp-readback") {
                let read = PerGroup::new(board.readback.0.read(), board.readback.1.read());
                if let Some(fault) = core.supervisor_mut().observe_readback(read) {
                    defmt::error!("conflict monitor tripped on read-back: {}", fault);
                }
            }
            let _ = shown;
            watchdog.tick_completed(due == 1);
        }
        cortex_m::interrupt::free(|_| {
            if !tick::is_due() && !can_bus::has_received() {
                cortex_m::asm::wfi();
            }
        });
    }
}

/// Placeholder id until the protocol's filters are wired.
struct StandardIdZero;
impl StandardIdZero {
    const ID: bxcan::StandardId = bxcan::StandardId::ZERO;
}
