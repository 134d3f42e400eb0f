//! Bus load of the lock-step traffic per control tick, from the lengths of the actual frames.
//!
//! ```text
//! cargo run -p sotl-protocol --example bus_load
//! ```
//!
//! Per tick the bus carries one sync, then per intersection its detector frame (zone counts, or
//! loop presence when the controller derives the counts itself) and its lamp state; every
//! intersection sends a status heartbeat every `HEARTBEAT_PERIOD_TICKS` ticks. Fault reports
//! are events and come out of the headroom. Two lengths per frame: the worst case over all
//! payloads (Davis et al. 2007, every stuff bit that can occur), and the exact stuffed length
//! of the frames the encoder emits, serialized bit by bit (mean and maximum over 2000 ticks of
//! seeded random field values).

use sotl_protocol::bit_timing::{frame_bits, worst_case_bits};
use sotl_protocol::frames::status::HEARTBEAT_PERIOD_TICKS;
use sotl_protocol::frames::{detector_counts, lamp_state, loop_presence, status, sync};
use sotl_protocol::{
    AliveCounter, Aspect, Bank, CanFrame, FaultFlags, Function, LoopBits, MethodCode, Mode, Node, TickEcho,
    U12, U24, ZoneCounts,
};

/// xorshift64*.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: u64) -> u16 {
        (self.next() % n) as u16
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Detectors {
    /// Zone-counting cards: DetectorCounts.
    Counts,
    /// Loop cards: LoopPresence.
    Loops,
}

/// The frames of one tick for `nodes` intersections.
fn tick_frames(rng: &mut Rng, tick: u32, nodes: u8, det: Detectors, out: &mut Vec<CanFrame>) {
    let c = AliveCounter::wrapping(tick as u8);
    out.push(sync::Repr { counter: c, tick, period_ms: 100, ..Default::default() }.emit());
    for n in 1..=nodes {
        let node = Node::new(n).unwrap();
        let echo = TickEcho::of(tick);
        out.push(match det {
            Detectors::Counts => {
                // The paper's grid: at most 16 vehicles per block, omega = 4.
                let mut z = || ZoneCounts::saturating(rng.below(17), rng.below(5), rng.below(17));
                detector_counts::Repr {
                    node,
                    counter: c,
                    bank: Bank::AB,
                    degraded: false,
                    tick: echo,
                    counts: [z(), z()],
                }
                .emit()
            }
            Detectors::Loops => loop_presence::Repr {
                node,
                counter: c,
                presence: LoopBits(rng.next() as u16 & 0x00FF),
                tick: echo,
                ..Default::default()
            }
            .emit(),
        });
        let green = rng.next() & 1 == 0;
        out.push(
            lamp_state::Repr {
                node,
                counter: c,
                aspects: [
                    if green { Aspect::Green } else { Aspect::Red },
                    if green { Aspect::Red } else { Aspect::Green },
                    Aspect::Red,
                    Aspect::Red,
                ],
                tick: echo,
                kappa: U12::saturating(u32::from(rng.below(200))),
                phase: U12::saturating(u32::from(rng.below(100))),
                ..Default::default()
            }
            .emit(),
        );
        if (tick + u32::from(n)).is_multiple_of(HEARTBEAT_PERIOD_TICKS) {
            out.push(
                status::Repr {
                    node,
                    method: MethodCode::new(4).unwrap(),
                    mode: Mode::Normal,
                    faults: FaultFlags::NONE,
                    uptime: U24::wrapping(tick),
                    ..Default::default()
                }
                .emit(),
            );
        }
    }
}

/// Frames in the busiest tick: the sync, two per intersection, and the heartbeats, which the
/// intersections stagger (`(tick + node) % period == 0`), so `ceil(nodes / period)` of them.
fn frames_per_tick(nodes: u32) -> u32 {
    1 + 2 * nodes + nodes.div_ceil(HEARTBEAT_PERIOD_TICKS)
}

/// Worst-case bits of the busiest tick: every frame is 8 bytes with an 11-bit id.
fn worst_tick_bits(nodes: u32) -> f64 {
    f64::from(frames_per_tick(nodes) * worst_case_bits(Function::Sync.dlc(), false))
}

fn main() {
    const TICKS: u32 = 2000;
    println!("Frame length, 8 data bytes, 11-bit id: worst case {} bits", worst_case_bits(8, false));
    println!();
    println!(
        "| detectors | intersections | frames in the busiest tick | bits, busiest tick, worst case | bits/tick, actual frames: mean (max) | bitrate | load at 10 ticks/s (worst) | max ticks/s at 100 % (worst) | max ticks/s at 50 % |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for det in [Detectors::Counts, Detectors::Loops] {
        for nodes in [1u8, 100] {
            let mut rng = Rng(0x5EED_0000 + u64::from(nodes));
            let mut frames = Vec::new();
            let (mut total, mut max) = (0u64, 0u64);
            for tick in 0..TICKS {
                frames.clear();
                tick_frames(&mut rng, tick, nodes, det, &mut frames);
                let bits: u64 = frames.iter().map(|f| u64::from(frame_bits(f))).sum();
                total += bits;
                max = max.max(bits);
            }
            let mean = total as f64 / f64::from(TICKS);
            let worst = worst_tick_bits(u32::from(nodes));
            let per_tick_frames = frames_per_tick(u32::from(nodes));
            for bitrate in [125_000.0f64, 500_000.0] {
                println!(
                    "| {} | {nodes} | {per_tick_frames} | {worst:.0} | {mean:.1} ({max}) | {} kbit/s | {:.1} % | {:.1} | {:.1} |",
                    if det == Detectors::Counts { "zone counts" } else { "loop presence" },
                    bitrate / 1000.0,
                    100.0 * worst * 10.0 / bitrate,
                    bitrate / worst,
                    0.5 * bitrate / worst,
                );
            }
        }
    }
}
