//! How a run on the emulated board ends: semihosting exit codes, the HardFault handler, panics.
//!
//! `panic-probe` logs a panic's message over defmt and then executes `udf`, which faults into
//! [`HardFault`]: it logs the faulting program counter and exits QEMU with [`ExitCode::Fault`],
//! so a panic or fault can never look like a pass or hang a CI job.

use cortex_m_rt::{ExceptionFrame, exception};

/// The exit codes the binaries of this board return to the host.
#[derive(Clone, Copy, Debug, PartialEq, Eq, defmt::Format)]
pub enum ExitCode {
    /// Every check passed.
    Pass = 0,
    /// A check failed (selftest) or a measurement is out of its bounds (step_cost).
    Fail = 1,
    /// The semihosting command line could not be read or named a bad setting.
    BadArgs = 2,
    /// HardFault or panic.
    Fault = 3,
}

/// Ends the QEMU run with `code` (`SYS_EXIT` over semihosting).
pub fn exit(code: ExitCode) -> ! {
    semihosting::process::exit(code as i32)
}

/// Ends the run with [`ExitCode::Pass`] when `ok`, else [`ExitCode::Fail`].
pub fn exit_with(ok: bool) -> ! {
    exit(if ok { ExitCode::Pass } else { ExitCode::Fail })
}

/// Reports the fault and exits: on the emulated board a fault is a failed run.
#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    defmt::error!("HardFault at pc={=u32:#010x} lr={=u32:#010x}", frame.pc(), frame.lr());
    exit(ExitCode::Fault)
}

// A panic: panic-probe has logged the message; fault into HardFault's report-and-exit.
#[defmt::panic_handler]
fn defmt_panic() -> ! {
    cortex_m::asm::udf()
}
