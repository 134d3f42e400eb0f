//! The output of the compiled-in site's node on `site_step_cost`'s ticks ([`SiteRun`]), for
//! every method: the number of lamp states and SLCAN bytes and an FNV-1a digest of every lamp
//! state handed out (each group's wire aspect code) and every SLCAN byte sent
//! (tools/qemu-board.sh site-digest). A change to the node, the core or the protocol that must
//! not change what the node does prints the same digests before and after: the same lamps tick
//! for tick and the same bytes out. A binary of its own, so that `site_step_cost`'s measured
//! code is not compiled differently for it.
#![no_std]
#![no_main]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing)]

use sotl_board_mps2_an386::exit::{ExitCode, exit, exit_with};
use sotl_board_mps2_an386::site;
use sotl_board_mps2_an386::site_ticks::{N, SiteRun};
use sotl_firmware::Method;
use sotl_firmware_node::clock::Millis;
use sotl_firmware_node::site_node::site_wire::aspect_of;
use sotl_protocol::slcan;

/// FNV-1a, 32 bits.
struct Fnv(u32);

impl Fnv {
    fn eat(&mut self, byte: u8) {
        self.0 = (self.0 ^ u32::from(byte)).wrapping_mul(0x0100_0193);
    }
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let Some(run) = SiteRun::new(&mut [0u64; N]) else { exit(ExitCode::Fault) };
    let mut ok = true;
    for method in Method::ALL {
        let Some(mut node) = run.node(method) else { exit(ExitCode::Fault) };
        let mut digest = Fnv(0x811c_9dc5);
        let (mut states, mut bytes) = (0usize, 0usize);
        for frames in run.ticks {
            for f in frames.iter().take(run.used) {
                node.handle_frame(Millis::ZERO, f);
            }
            while let Some(lamps) = node.poll_lamps() {
                states += 1;
                for shown in lamps.as_slice() {
                    digest.eat(aspect_of(*shown).code());
                }
                digest.eat(0xFF);
            }
            while let Some(out) = node.poll_transmit() {
                for b in slcan::encode(&out).as_bytes() {
                    digest.eat(*b);
                    bytes += 1;
                }
            }
        }
        ok &= states == N && node.stats().dropped() == 0;
        defmt::info!(
            "{=str} on {=str}: {=usize} lamp states, {=usize} SLCAN bytes, digest {=u32:08x}",
            method.name(),
            site::NAME,
            states,
            bytes,
            digest.0
        );
    }
    exit_with(ok)
}
