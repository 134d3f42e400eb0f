//! TIM2 as the control tick, SysTick as the millisecond clock.
//!
//! The TIM2 update interrupt only counts due ticks ([`take_due`] hands them to the control
//! loop), so the control step runs in thread mode, never inside an interrupt. A count above 1
//! when the loop takes it means a tick was late: the loop reports it and withholds the
//! watchdog's feed. SysTick is the millisecond clock both boards share (`sotl_firmware_node::systick_millis!`).

use core::sync::atomic::{AtomicU32, Ordering};

use fugit::TimerDurationU32;
use stm32f4xx_hal::pac::{self, TIM2, interrupt};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Rcc;
use stm32f4xx_hal::timer::{Counter, Event, Flag};

static DUE: AtomicU32 = AtomicU32::new(0);

/// Timer interrupt state: the counter, handed to the interrupt once.
/// TIM2 counts at 10 kHz: the prescaler (TIM2 clock 84 MHz / 10 kHz = 8400) fits its 16 bits,
/// and the 32-bit counter holds any period up to days.
const TIMER_HZ: u32 = 10_000;

static TIMER: critical_section::Mutex<core::cell::RefCell<Option<Counter<TIM2, TIMER_HZ>>>> =
    critical_section::Mutex::new(core::cell::RefCell::new(None));

/// Why the tick timer did not start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, defmt::Format)]
pub struct TickTimerError;

/// Starts both clocks of a controller: SysTick as the millisecond clock at the core clock
/// `rcc` runs, and TIM2 as the control tick every `period_ms`.
///
/// # Errors
/// [`TickTimerError`] when the timer cannot produce the period.
pub fn start(
    syst: &mut cortex_m::peripheral::SYST,
    tim2: TIM2,
    rcc: &mut Rcc,
    period_ms: u32,
) -> Result<(), TickTimerError> {
    start_millis(syst, rcc.clocks.hclk().raw());
    start_control_tick(tim2, rcc, period_ms)
}

/// Starts TIM2 with a `period_ms` update interrupt.
///
/// # Errors
/// [`TickTimerError`] when the timer cannot produce the period.
pub fn start_control_tick(tim2: TIM2, rcc: &mut Rcc, period_ms: u32) -> Result<(), TickTimerError> {
    let mut timer = tim2.counter::<TIMER_HZ>(rcc);
    let ticks = period_ms.checked_mul(TIMER_HZ / 1000).ok_or(TickTimerError)?;
    timer.start(TimerDurationU32::<TIMER_HZ>::from_ticks(ticks)).map_err(|_| TickTimerError)?;
    timer.listen(Event::Update);
    critical_section::with(|cs| TIMER.borrow(cs).replace(Some(timer)));
    // SAFETY: the TIM2 handler below only touches TIMER (behind the critical section) and DUE.
    unsafe { cortex_m::peripheral::NVIC::unmask(pac::Interrupt::TIM2) };
    Ok(())
}

/// Control ticks that fell due since the last call (normally 0 or 1).
pub fn take_due() -> u32 {
    DUE.swap(0, Ordering::AcqRel)
}

/// True when a control tick is due (for the idle check before `wfi`).
#[must_use]
pub fn is_due() -> bool {
    DUE.load(Ordering::Acquire) > 0
}

#[interrupt]
fn TIM2() {
    critical_section::with(|cs| {
        if let Some(t) = TIMER.borrow(cs).borrow_mut().as_mut() {
            t.clear_flags(Flag::Update);
        }
    });
    DUE.fetch_add(1, Ordering::AcqRel);
}

sotl_firmware_node::systick_millis!();
