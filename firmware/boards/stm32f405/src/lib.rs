//! # sotl-board-stm32f405: the signal controller on an STM32F405RG board
//!
//! Board support for a real cabinet controller: lamp outputs and loop-detector inputs on GPIO,
//! the sotl protocol on bxCAN1 at 500 kbit/s, a hardware-timer control tick, an independent
//! watchdog fed only by a healthy control loop, `defmt` over RTT.
//!
//! ## Layers
//! - [`config`]: build-time settings (node, method, tick, crystal) and the field timing profile.
//! - [`clocks`]: the 168 MHz clock tree both controllers run on.
//! - [`pins`]: the wiring, as code: which pin is which lamp and which loop.
//! - [`site`]: the site compiled in from its TOML file by `build.rs` (`SOTL_SITE`), run by
//!   `site_controller`.
//! - [`tick`]: TIM2 as the control tick, SysTick as the millisecond clock.
//! - [`can_bus`]: bxCAN1: bit timing, acceptance filters, the receive interrupt and its queue.
//! - [`watchdog`]: the IWDG, fed only after a control tick completed on time.
//! - [`fault`]: HardFault reports over defmt and resets; panics fault into it.
//!
//! The control logic itself is board-independent: `sotl_firmware_node`.
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs, clippy::undocumented_unsafe_blocks)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

pub mod can_bus;
pub mod clocks;
pub mod config;
pub mod fault;
pub mod pins;
pub mod site;
pub mod tick;
pub mod watchdog;

// The defmt transport and the panic handler are linked into every binary through this crate.
use defmt_rtt as _;
use panic_probe as _;
