//! Faults on the real board: report over defmt, then reset.
//!
//! `panic-probe` logs a panic's message and executes `udf`, which faults into [`HardFault`]. A
//! controller must not sit in a fault loop with its lamps frozen: after the report the chip
//! resets, the lamp outputs fall dark (the cabinet's flasher takes over), and the start-up
//! sequence runs again. With probe-rs attached, the run stops at the fault and shows the report.

use cortex_m_rt::{ExceptionFrame, exception};

#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    defmt::error!("HardFault at pc={=u32:#010x} lr={=u32:#010x}: resetting", frame.pc(), frame.lr());
    cortex_m::peripheral::SCB::sys_reset()
}

#[defmt::panic_handler]
fn defmt_panic() -> ! {
    cortex_m::asm::udf()
}
