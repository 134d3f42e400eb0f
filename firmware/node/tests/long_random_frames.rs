//! Millions of node steps driven by random frame scripts (`sotl_firmware_node::frame_script`, the
//! format the `node_frames` fuzz target runs): lock-step traffic with syncs carrying reset,
//! flash and end bits, early, repeated, skipped and backward syncs, detector frames of either
//! bank and kind, for another node or the previous tick, lost detector frames, clock steps,
//! local ticks and rare lamp read-backs, on the paper profile (and its monitor) and on the
//! field profile (`FieldTiming`, and its monitor). Every lamp state the node hands out must keep
//! the lamp-sequence rule set. 10 million steps take about 35 s in a release build on a shared
//! 2-core machine.
//!
//! `SOTL_LONG_STEPS` sets the number of node steps (default 200 000, a few seconds in a debug
//! build); CI's long tier runs
//! `SOTL_LONG_STEPS=10000000 cargo test --release -p sotl-firmware-node --test long_random_frames`.

use sotl_firmware_node::frame_script::{self, CONFIG_LEN};
use sotl_firmware_node::rng::SplitMix64;

struct Gen(SplitMix64);

impl Gen {
    fn byte(&mut self) -> u8 {
        (self.0.next() >> 56) as u8
    }

    fn below(&mut self, n: u32) -> u32 {
        (((self.0.next() >> 32) * u64::from(n)) >> 32) as u32
    }

    fn chance(&mut self, per_mille: u32) -> bool {
        self.below(1000) < per_mille
    }
}

/// A random script of about `ops` operations.
fn script(g: &mut Gen, ops: u32) -> Vec<u8> {
    let mut s: Vec<u8> = (0..CONFIG_LEN).map(|_| g.byte()).collect();
    // Half the scripts use the field profile; its period selector keeps yellows short enough to
    // see many cycles.
    s[4] = if g.chance(500) { 1 | (((5 + g.below(5)) as u8) << 1) } else { 0 };
    let mut flashing = 0u32;
    for _ in 0..ops {
        let sync_flags = |g: &mut Gen, flashing: bool| {
            let mut f = 0u8;
            f |= u8::from(g.chance(4)); // reset
            f |= u8::from(flashing) << 1;
            f |= u8::from(g.chance(1)) << 2; // end
            f |= (if g.chance(30) { 1 + g.below(3) as u8 } else { 0 }) << 3; // tick step
            f |= u8::from(g.chance(50)) << 5; // timed
            f |= u8::from(g.chance(5)) << 6; // repeated counter
            f
        };
        if flashing == 0 && g.chance(3) {
            flashing = 1 + g.below(20);
        }
        let roll = g.below(1000);
        match roll {
            // A lock-step tick, or a burst of them (no flash: the sync op below carries it).
            0..=449 if flashing == 0 => s.extend([6, g.byte()]),
            450..=599 if flashing == 0 => s.extend([7, g.byte()]),
            // A sync with random bits, then (mostly) its detector frame.
            0..=799 => {
                let flags = sync_flags(g, flashing > 0);
                flashing = flashing.saturating_sub(1);
                s.extend([1, flags]);
                if g.chance(900) {
                    s.extend([2, 0, g.byte()]);
                }
            }
            // A detector frame of the other bank, kind, node or tick, then the real one.
            800..=879 => {
                let odd = [1u8, 2, 4, 8, 16][g.below(5) as usize];
                s.extend([2, odd, g.byte(), 2, 0, g.byte()]);
            }
            // Time passes: detector timeouts, sync loss.
            880..=949 => s.extend([3, g.byte()]),
            950..=989 => s.extend([4, g.byte()]),
            // A raw frame (CRC sealed or not).
            990..=998 => {
                let dlc = g.below(9) as u8;
                s.extend([0, g.byte() & 1, g.byte(), g.byte() & 7, dlc]);
                s.extend((0..dlc).map(|_| g.byte()));
            }
            // A lamp read-back of random lamps, rarely: it trips a read-back monitor, which then
            // latches the fail-safe for the rest of the script.
            _ if g.chance(100) => s.extend([5, g.byte()]),
            _ => s.extend([3, 0]),
        }
    }
    s
}

#[test]
fn random_frame_scripts_with_resets_flash_banks_and_late_syncs_keep_the_lamp_rules_on_handed_out_lamps() {
    let total: u64 = std::env::var("SOTL_LONG_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let mut g = Gen(SplitMix64::new(0x5071_f4a3));
    let (mut steps, mut scripts, mut fail_safe) = (0u64, 0u64, 0u64);
    while steps < total {
        let ops = 500 + g.below(3000);
        let s = script(&mut g, ops);
        match frame_script::run(&s) {
            Ok(Some(ran)) => {
                steps += ran.steps;
                fail_safe += ran.fail_safe_steps;
            }
            Ok(None) => {}
            Err(e) => {
                let path = std::env::temp_dir().join(format!("long_random_frames-{scripts}.bin"));
                let _ = std::fs::write(&path, &s);
                panic!("script #{scripts} (after {steps} steps; bytes in {}): {e}", path.display());
            }
        }
        scripts += 1;
    }
    eprintln!(
        "long random frames: {steps} node steps in {scripts} scripts ({fail_safe} in fail-safe), lamp rules kept"
    );
    assert!(steps >= total);
}
