//! CMSDK APB UART0 of the MPS2-AN386 (`0x4000_4000`, QEMU's `serial0`), polled.
//!
//! Bytes are read and written by polling. The RX interrupt (IRQ 0) is enabled only to wake the
//! core from `wfi`: its handler clears the interrupt and leaves the byte in the data register,
//! so nothing is lost and no queue is needed. QEMU holds further input back while the data
//! register is full, which gives flow control for free.

use core::ptr::{read_volatile, write_volatile};

const BASE: usize = 0x4000_4000;
const DATA: usize = BASE;
/// bit 0 TX buffer full, bit 1 RX buffer full.
const STATE: usize = BASE + 0x04;
/// bit 0 TX enable, bit 1 RX enable, bit 3 RX interrupt enable.
const CTRL: usize = BASE + 0x08;
/// Write 1 to clear: bit 0 TX, bit 1 RX.
const INTCLEAR: usize = BASE + 0x0C;
const BAUDDIV: usize = BASE + 0x10;

const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;
const CTRL_RX_INT_EN: u32 = 1 << 3;
const INT_RX: u32 = 1 << 1;

/// The IRQ number of UART0's receive interrupt on the AN386.
pub const RX_IRQ: i16 = 0;

fn read(addr: usize) -> u32 {
    // SAFETY: `addr` is one of UART0's registers above, a valid aligned MMIO word on this board.
    unsafe { read_volatile(addr as *const u32) }
}

fn write(addr: usize, value: u32) {
    // SAFETY: as in `read`; the registers have no memory-safety side effects.
    unsafe { write_volatile(addr as *mut u32, value) }
}

/// Enables transmit, receive and the receive interrupt (unmask IRQ 0 in the NVIC separately).
pub fn init() {
    write(BAUDDIV, 16); // the smallest legal divisor; QEMU does not pace by baud rate
    write(CTRL, CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN);
}

/// Unmasks UART0's receive interrupt in the NVIC, so that a received byte wakes `wfi`.
pub fn unmask_rx_interrupt() {
    // SAFETY: the handler (`on_rx_interrupt`, called from DefaultHandler) only clears the
    // interrupt flag; it shares no state with the code it interrupts.
    unsafe { cortex_m::peripheral::NVIC::unmask(RxIrq) }
}

/// Called from the default handler for IRQ 0: acknowledges the interrupt, keeps the byte.
pub fn on_rx_interrupt() {
    write(INTCLEAR, INT_RX);
}

/// True when a received byte waits in the data register.
#[must_use]
pub fn rx_ready() -> bool {
    read(STATE) & STATE_RX_FULL != 0
}

/// The next received byte, if one waits.
#[must_use]
pub fn read_byte() -> Option<u8> {
    // The data register holds one byte: the truncation keeps exactly it.
    #[allow(clippy::cast_possible_truncation)]
    rx_ready().then(|| (read(DATA) & 0xFF) as u8)
}

/// Sends one byte, waiting while the transmit buffer is full.
pub fn write_byte(byte: u8) {
    while read(STATE) & STATE_TX_FULL != 0 {}
    write(DATA, u32::from(byte));
}

/// Sends every byte of `bytes`.
pub fn write_all(bytes: &[u8]) {
    for &b in bytes {
        write_byte(b);
    }
}

/// IRQ 0 as the NVIC API wants it.
#[derive(Clone, Copy)]
struct RxIrq;

// SAFETY: 0 is UART0 RX's IRQ number on this board, an interrupt that exists.
unsafe impl cortex_m::interrupt::InterruptNumber for RxIrq {
    fn number(self) -> u16 {
        0
    }
}
