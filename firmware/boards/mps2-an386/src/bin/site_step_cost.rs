//! Instructions per control tick of the compiled-in site's node on the emulated board, for every
//! method, under `-icount shift=0` (tools/qemu-board.sh site-step-cost), calibrated as
//! `step_cost` is.
//!
//! The figure is the node's whole lock-step tick over the protocol: decode and E2E-check the
//! sync and the site detector pages, assemble the pages, run the site's loop front end, the
//! phase controller and the site monitor, emit the site lamp pages (and every 10th tick the
//! status), SLCAN-encode what goes out; minus the same loop reading its inputs only. Inputs are
//! [`SiteRun`]'s pseudo-random detector presence (`site_digest` checks the output of the
//! same ticks). Also the control step alone
//! (`SiteCore::tick`). Reports the worst method against the 5000-instruction target of the
//! two-group node (the four-phase site's tick is above it today, and says so) and exits 1 only
//! when a tick costs [`GUARD`] instructions or more (a regression guard), 2 without
//! `-icount shift=0`.
#![no_std]
#![no_main]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use core::hint::black_box;

use cortex_m::peripheral::Peripherals;
use sotl_board_mps2_an386::clock::{CounterWrapped, CycleCounter};
use sotl_board_mps2_an386::exit::{ExitCode, exit};
use sotl_board_mps2_an386::icount::{Calibration, Tenths};
use sotl_board_mps2_an386::site;
use sotl_board_mps2_an386::site_ticks::{G, L, N, P, SiteRun};
use sotl_firmware::{Instant, Method};
use sotl_firmware_node::clock::Millis;
use sotl_firmware_node::site_node::{SiteCore, SiteNode};
use sotl_protocol::{CanFrame, slcan};

/// The target of one control tick, instructions (the two-group node's).
const TARGET: u64 = 5000;
/// A tick at or above this fails the run: about 1.5 times the four-phase site's figure today.
const GUARD: u64 = 20_000;

/// `frame` SLCAN-encoded into `line`, its length: out of line, as a board's UART driver is
/// called. Whether the encoder is inlined into the measured loop otherwise depends on the rest
/// of this binary, and moves the figure by some 50 instructions.
#[inline(never)]
fn encode(frame: &CanFrame, line: &mut slcan::Line) -> usize {
    slcan::encode_into(frame, line);
    black_box(&*line).as_bytes().len()
}

fn run() -> Result<bool, CounterWrapped> {
    let Some(mut p) = Peripherals::take() else { exit(ExitCode::Fault) };
    let mut cc = CycleCounter::new(&mut p.SYST);
    let cal = Calibration::run_or_exit(&mut cc, "site_step_cost", "site-step-cost")?;

    let mut samples = [0u64; N];
    let Some(run) = SiteRun::new(&mut samples) else { exit(ExitCode::Fault) };
    let (ticks, used) = (run.ticks, run.used);
    let (base_samples, ()) = cc.measure(|| {
        for s in &samples {
            black_box(s);
        }
    })?;
    let (base, ()) = cc.measure(|| {
        for frames in ticks {
            for f in frames.iter().take(used) {
                black_box(f);
            }
        }
    })?;
    let mut worst = 0u64;
    for method in Method::ALL {
        let config = run.config(method);
        let Ok(mut node) = SiteNode::<G, P, L>::new(&config, &run.site, run.card) else {
            exit(ExitCode::Fault)
        };
        // The lamps and frames are read in their queue slots and each frame is encoded into
        // one reused line, as a board hands them to its drivers.
        let mut line = slcan::Line::empty();
        let (counts, bytes) = cc.measure(|| {
            let mut bytes = 0usize;
            for frames in ticks {
                for f in frames.iter().take(used) {
                    node.handle_frame(Millis::ZERO, black_box(f));
                }
                while node.poll_lamps_with(|lamps| black_box(lamps).as_slice().len()).is_some() {}
                while let Some(n) = node.poll_transmit_with(|out| encode(out, &mut line)) {
                    bytes += n;
                }
            }
            bytes
        })?;
        if node.stats().dropped() != 0 {
            defmt::error!("site_step_cost: the node dropped frames: {}", node.stats());
            exit(ExitCode::Fault);
        }
        // The control step alone: the same samples into the site core (loops, controller, monitor).
        let Ok(mut core) = SiteCore::<G, P, L>::new(&config, &run.site, run.card) else {
            exit(ExitCode::Fault)
        };
        let (core_counts, ()) = cc.measure(|| {
            for (t, s) in (0u32..).zip(samples.iter()) {
                black_box(core.tick(Instant(t), black_box(*s), 0, false));
            }
        })?;
        let core_tick = cal.tenths_per_step(u64::from(core_counts.saturating_sub(base_samples)), N as u64);
        defmt::info!(
            "{=str} on {=str}: SiteCore::tick (loop front end, phase controller, site monitor) {} instr/tick",
            method.name(),
            site::NAME,
            Tenths(core_tick)
        );
        let tick = cal.tenths_per_step(u64::from(counts.saturating_sub(base)), N as u64);
        worst = worst.max(tick);
        defmt::info!(
            "{=str} on {=str}: site node tick over the protocol ({=usize} frames in, E2E, pages, loops, controller, monitor, lamp pages out, SLCAN) {} instr/tick ({=usize} SLCAN bytes out)",
            method.name(),
            site::NAME,
            used,
            Tenths(tick),
            bytes
        );
    }
    let ok = worst < GUARD * 10;
    defmt::info!(
        "site_step_cost: worst site node tick {} instructions on {=str} ({=usize} groups, {=usize} detectors): {=str} the {=u64} target; guard {=u64}: {=str}",
        Tenths(worst),
        site::NAME,
        G,
        L,
        if worst < TARGET * 10 { "within" } else { "OVER" },
        TARGET,
        GUARD,
        if ok { "ok" } else { "over" }
    );
    Ok(ok)
}

#[cortex_m_rt::entry]
fn main() -> ! {
    match run() {
        Ok(ok) => sotl_board_mps2_an386::exit::exit_with(ok),
        Err(CounterWrapped) => {
            defmt::error!("site_step_cost: a measurement overflowed SysTick's 24 bits; lower N");
            exit(ExitCode::Fault)
        }
    }
}
