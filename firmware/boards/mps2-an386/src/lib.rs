//! # sotl-board-mps2-an386: the emulated board
//!
//! Board support for the Arm MPS2-AN386 (Cortex-M4F) as `qemu-system-arm -machine mps2-an386`
//! emulates it. QEMU emulates no CAN controller here, so CAN frames cross CMSDK UART0 in SLCAN
//! (Lawicel) framing; `defmt` logs leave over semihosting; tests end with a semihosting exit code.
//!
//! ## Layers
//! - [`uart`]: polled CMSDK APB UART0 at `0x4000_4000` whose RX interrupt only wakes the core.
//! - [`clock`]: SysTick as a millisecond clock (timeouts and heartbeat, never the control tick
//!   of a lock-step run) and as a cycle counter for cost measurements.
//! - [`icount`]: the instruction-count calibration and figures of the cost binaries.
//! - [`node_args`]: the `node` binary's settings from its semihosting command line.
//! - [`site`]: the site compiled in from its TOML file by `build.rs` (`SOTL_SITE`, default the
//!   four-phase site).
//! - [`site_story_args`]: `site_hil`'s command line, the site story to play.
//! - [`stack`]: peak stack use, by painting.
//! - [`exit`]: semihosting exit codes, the HardFault handler that reports and exits, the
//!   panic handler (`panic-probe` prints over defmt, then faults into the handler).
//!
//! The binaries: `node` (a sotl controller node over SLCAN), `selftest` (the controller through
//! a scripted detector timeline), `step_cost` (instructions per control step under `-icount`),
//! `site_selftest` (the compiled-in site's node through random detector pages, every lamp state
//! judged by the site's lamp-sequence rule set) and `site_step_cost` (instructions per site
//! node tick under `-icount`).
#![no_std]
#![deny(unsafe_op_in_unsafe_fn)]
#![warn(missing_docs, clippy::undocumented_unsafe_blocks)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

pub mod clock;
pub mod exit;
pub mod icount;
mod interrupts;
pub mod node_args;
pub mod site;
pub mod site_story_args;
pub mod site_ticks;
pub mod stack;
pub mod uart;

// The defmt transport and the panic handler are linked into every binary through this crate.
use defmt_semihosting as _;
use panic_probe as _;
