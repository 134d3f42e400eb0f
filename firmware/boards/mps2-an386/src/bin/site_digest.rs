//! The output of the compiled-in site's node on `site_step_cost`'s ticks ([`site_ticks`]), for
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
use sotl_board_mps2_an386::site_ticks::{self, EMPTY, FRAMES};
use sotl_firmware::Method;
use sotl_firmware::safety::MonitorProgram;
use sotl_firmware_node::clock::Millis;
use sotl_firmware_node::site_node::site_wire::aspect_of;
use sotl_firmware_node::site_node::{SiteNode, SiteNodeConfig};
use sotl_protocol::{CanFrame, NodeId, slcan};

const G: usize = site::GROUPS;
const P: usize = site::PHASES;
const L: usize = site::DETECTORS;
/// Ticks per run: `site_step_cost`'s.
const N: usize = 512;

static mut TICKS: [[CanFrame; FRAMES]; N] = [[EMPTY; FRAMES]; N];

/// FNV-1a, 32 bits.
struct Fnv(u32);

impl Fnv {
    fn eat(&mut self, byte: u8) {
        self.0 = (self.0 ^ u32::from(byte)).wrapping_mul(0x0100_0193);
    }
}

#[cortex_m_rt::entry]
fn main() -> ! {
    let Ok(site) = site::site::<G, P, L>() else { exit(ExitCode::Fault) };
    let node_id = NodeId::new(7).unwrap_or(NodeId::MAX);
    // SAFETY: the only access to TICKS; no interrupt touches it.
    let ticks: &mut [[CanFrame; FRAMES]; N] = unsafe { &mut *core::ptr::addr_of_mut!(TICKS) };
    let mut samples = [0u64; N];
    let used = site_ticks::fill(&site, node_id, ticks, &mut samples);
    let Ok(safety) = site.safety_program() else { exit(ExitCode::Fault) };
    let Ok(card) = MonitorProgram::from_site(&safety) else { exit(ExitCode::Fault) };
    let mut ok = true;
    for method in Method::ALL {
        let config = SiteNodeConfig::field(node_id, method, site.tick());
        let Ok(mut node) = SiteNode::<G, P, L>::new(&config, &site, card) else { exit(ExitCode::Fault) };
        let mut digest = Fnv(0x811c_9dc5);
        let (mut states, mut bytes) = (0usize, 0usize);
        for frames in ticks.iter() {
            for f in frames.iter().take(used) {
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
