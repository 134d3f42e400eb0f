//! The clock tree both controllers run on: SYSCLK and HCLK at 168 MHz from the HSE crystal
//! ([`config::HSE_HZ`]), PCLK1 at 42 MHz (the base of the CAN bit timing,
//! [`can_bus::BTR_500K_AT_42MHZ`](crate::can_bus::BTR_500K_AT_42MHZ), and of TIM2 at twice
//! that), PCLK2 at 84 MHz.

use stm32f4xx_hal::pac;
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::{Config, Rcc};

use crate::config;

/// Sets the clock tree and freezes it.
#[must_use]
pub fn freeze(rcc: pac::RCC) -> Rcc {
    rcc.freeze(
        Config::hse(config::HSE_HZ.Hz()).sysclk(168.MHz()).hclk(168.MHz()).pclk1(42.MHz()).pclk2(84.MHz()),
    )
}
