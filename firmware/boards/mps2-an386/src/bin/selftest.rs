//! On-target selftest: the controller through every scripted detector timeline of
//! `sotl_firmware_node::scenario`, checked tick by tick; exits 0 when all pass, 1 otherwise.
//!
//! `cargo run --release --bin selftest` (QEMU through tools/qemu-run.sh), or tools/qemu-board.sh.
//! Two arguments test the test itself: `wrong-expectation` adds a scenario whose expected
//! switch tick is off by one (the run must exit 1), `panic` panics after the scenarios (the
//! HardFault handler must exit 3).
#![no_std]
#![no_main]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use sotl_board_mps2_an386::exit::{ExitCode, exit, exit_with};
use sotl_firmware::Aspect::{Green as G, Red as R, Yellow as Y};
use sotl_firmware_node::scenario::{self, Scenario};

/// sotl-request with its switch expected one tick early: must be reported as failed.
const WRONG: Scenario = Scenario {
    name: "deliberately wrong expectation (must FAIL)",
    expected: &[(0, G, R), (11, Y, R), (12, R, G)],
    ..scenario::SOTL_REQUEST
};

#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    Normal,
    WrongExpectation,
    Panic,
}

fn mode() -> Result<Mode, ExitCode> {
    let args = semihosting::experimental::env::args::<128>().map_err(|_| ExitCode::BadArgs)?;
    let mut mode = Mode::Normal;
    for arg in (&args).skip(1) {
        mode = match arg.map_err(|_| ExitCode::BadArgs)? {
            "wrong-expectation" => Mode::WrongExpectation,
            "panic" => Mode::Panic,
            other => {
                defmt::error!("selftest: unknown argument {=str}", other);
                return Err(ExitCode::BadArgs);
            }
        };
    }
    Ok(mode)
}

#[cortex_m_rt::entry]
fn main() -> ! {
    sotl_board_mps2_an386::stack::paint();
    let mode = mode().unwrap_or_else(|code| exit(code));
    let extra: &[Scenario] = if mode == Mode::WrongExpectation { &[WRONG] } else { &[] };
    let total = scenario::ALL.len() + extra.len();
    defmt::info!("selftest: {=usize} scenarios", total);
    let mut failed = 0u32;
    for s in scenario::ALL.iter().chain(extra) {
        match s.run(|_, _| ()) {
            Ok(p) => {
                defmt::info!("pass: {=str} ({=u32} ticks, {=u16} lamp changes)", s.name, p.ticks, p.changes)
            }
            Err(e) => {
                failed += 1;
                defmt::error!("FAIL: {=str}: {}", s.name, e);
            }
        }
    }
    if mode == Mode::Panic {
        // Tests the panic path: panic-probe logs, `udf` faults, HardFault exits with 3.
        #[allow(clippy::panic)]
        {
            panic!("selftest: deliberate panic");
        }
    }
    defmt::info!("selftest: peak stack {=usize} bytes", sotl_board_mps2_an386::stack::peak());
    if failed == 0 {
        defmt::info!("selftest: all {=usize} scenarios passed", total);
    } else {
        defmt::error!("selftest: {=u32} of {=usize} scenarios FAILED", failed, total);
    }
    exit_with(failed == 0)
}
