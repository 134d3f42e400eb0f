//! The default handler: every interrupt without its own handler lands here.
//!
//! Only UART0's receive interrupt is expected; any other interrupt or exception is a bug,
//! reported and turned into a failed run.

use cortex_m_rt::exception;

use crate::exit::{ExitCode, exit};
use crate::uart;

#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if irqn == uart::RX_IRQ {
        uart::on_rx_interrupt();
    } else {
        defmt::error!("unexpected interrupt or exception {=i16}", irqn);
        exit(ExitCode::Fault);
    }
}
