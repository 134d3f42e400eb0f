//! Peak stack use, measured by painting: a pattern written below the stack pointer at start,
//! scanned for the deepest overwritten word at the end.
//!
//! The figure (bytes from the top of the stack to the deepest word any code wrote) is what the
//! real board's stack reservation is sized from: the control code is the same on both boards.

use core::ptr::{addr_of, read_volatile, write_volatile};

const PATTERN: u32 = 0x5A5A_A5A5;
/// How deep below the stack pointer at [`paint`] the pattern reaches.
pub const PAINTED: usize = 64 * 1024;
/// Room left for [`paint`]'s own frame.
const MARGIN: usize = 256;

unsafe extern "C" {
    static _stack_start: u32;
}

fn top() -> usize {
    // Only the symbol's address is taken; the linker script defines it.
    addr_of!(_stack_start) as usize
}

/// Paints [`PAINTED`] bytes below the current stack pointer (call first thing in `main`).
pub fn paint() {
    let sp = cortex_m::register::msp::read() as usize;
    let (low, high) = (sp.saturating_sub(PAINTED), sp.saturating_sub(MARGIN));
    let mut p = low & !3;
    while p < high {
        // SAFETY: [low, high) lies below the live stack in this board's 4 MiB RAM, unused by
        // any object (statics sit at the bottom of RAM, far below).
        unsafe { write_volatile(p as *mut u32, PATTERN) };
        p += 4;
    }
}

/// Bytes of stack used at the deepest point since [`paint`].
#[must_use]
pub fn peak() -> usize {
    let top = top();
    // [top - PAINTED, sp - MARGIN) is painted whatever `sp` was at `paint` (it is at most the
    // top): start there, never below the painted floor (a `main` of a small frame puts the
    // floor within a kibibyte of `top - PAINTED`, where unpainted RAM would read as written).
    let mut p = (top.saturating_sub(PAINTED) + 3) & !3;
    // The first non-pattern word above the painted floor is the deepest one written.
    while p < top {
        // SAFETY: reads of RAM words between the painted floor and the stack's top.
        if unsafe { read_volatile(p as *const u32) } != PATTERN {
            break;
        }
        p += 4;
    }
    top - p
}
