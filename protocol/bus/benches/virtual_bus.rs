//! Frames per second through the virtual bus in the simulator's pattern, against a direct
//! hand-over of the same frames (the "direct function call" path).
//!
//! One tick of the 100-intersection lock-step run: the simulator's endpoint sends one sync frame
//! and one detector frame per intersection, a round delivers them, each of the 100 node
//! endpoints (filtered to the sync id and its own detector id) receives its frames and sends one
//! lamp frame, a second round delivers the 100 lamp frames to the simulator, which receives them.
//! 201 frames per tick. The direct path copies the same frames into per-node slots and back.
//! Each figure is the best of 3 runs.
//!
//!     cargo bench -p sotl-bus --bench virtual_bus            (release profile)
//!     cargo bench -p sotl-bus --bench virtual_bus -- --quick (fewer ticks, for a smoke run)
//!     cargo bench -p sotl-bus --bench virtual_bus -- --no-faults (skip the fault-injection run)

use embedded_can::nb::Can;
use embedded_can::{Frame, StandardId};
use sotl_bus::{BusConfig, CanFrame, EndpointConfig, Filter, Latency, Probability, VirtualBus};
use std::hint::black_box;
use std::time::Instant;

const NODES: u16 = 100;
const SYNC: u16 = 0x010;
const DETECTOR: u16 = 0x200; // + node
const LAMP: u16 = 0x400; // + node

fn sid(raw: u16) -> StandardId {
    StandardId::new(raw).unwrap_or(StandardId::ZERO)
}

fn frame(id: u16, tick: u64) -> CanFrame {
    CanFrame::new(sid(id), &tick.to_le_bytes()).unwrap_or_else(|| unreachable!())
}

/// Runs `ticks` lock-step ticks over the bus; returns a checksum of what the simulator got.
fn over_bus(config: BusConfig, ticks: u64) -> u64 {
    let mut bus = VirtualBus::<CanFrame>::new(config);
    let sim = bus.add_endpoint(EndpointConfig::new()).unwrap_or_else(|| unreachable!());
    let nodes: Vec<_> = (0..NODES)
        .map(|n| {
            let filters = [Filter::exact(sid(SYNC)), Filter::exact(sid(DETECTOR + n))];
            bus.add_endpoint(EndpointConfig::new().with_filters(&filters)).unwrap_or_else(|| unreachable!())
        })
        .collect();
    let mut sum = 0u64;
    for tick in 0..ticks {
        bus.advance_to(sotl_bus::BusTime::from_millis(100 * tick));
        let mut port = bus.port(sim);
        let _ = port.transmit(&frame(SYNC, tick));
        for n in 0..NODES {
            let _ = port.transmit(&frame(DETECTOR + n, tick));
        }
        bus.deliver();
        for (n, &ep) in nodes.iter().enumerate() {
            let mut port = bus.port(ep);
            let mut acc = 0u8;
            while let Ok(f) = port.receive() {
                acc ^= f.data().first().copied().unwrap_or(0);
            }
            let _ = port.transmit(&frame(LAMP + n as u16, tick ^ u64::from(acc)));
        }
        bus.deliver();
        let mut port = bus.port(sim);
        while let Ok(f) = port.receive() {
            sum = sum.wrapping_add(u64::from(f.data().first().copied().unwrap_or(0)));
        }
    }
    sum
}

/// The same hand-over without a bus: frames copied into per-node slots and back.
fn direct(ticks: u64) -> u64 {
    let mut inbox: Vec<[Option<CanFrame>; 2]> = vec![[None, None]; usize::from(NODES)];
    let mut lamps: Vec<CanFrame> = Vec::with_capacity(usize::from(NODES));
    let mut sum = 0u64;
    for tick in 0..ticks {
        let sync = frame(SYNC, tick);
        for (n, slot) in inbox.iter_mut().enumerate() {
            *slot = [Some(sync), Some(frame(DETECTOR + n as u16, tick))];
        }
        lamps.clear();
        for (n, slot) in inbox.iter_mut().enumerate() {
            let mut acc = 0u8;
            for f in slot.iter_mut().filter_map(Option::take) {
                acc ^= f.data().first().copied().unwrap_or(0);
            }
            lamps.push(frame(LAMP + n as u16, tick ^ u64::from(acc)));
        }
        for f in black_box(&lamps) {
            sum = sum.wrapping_add(u64::from(f.data().first().copied().unwrap_or(0)));
        }
    }
    sum
}

/// Best of 3 timed runs after a warm-up (the machine is shared: the minimum is the least noisy).
fn measure(name: &str, ticks: u64, run: impl Fn(u64) -> u64) -> f64 {
    black_box(run(ticks / 10 + 1)); // warm-up
    let mut s = f64::INFINITY;
    let mut sum = 0;
    for _ in 0..3 {
        let t0 = Instant::now();
        sum = black_box(run(ticks));
        s = s.min(t0.elapsed().as_secs_f64());
    }
    let frames = ticks as f64 * (2.0 * f64::from(NODES) + 1.0);
    println!(
        "{name:<34} {ticks:>6} ticks {:>9.1} us/tick {:>8.1} ns/frame {:>6.2} Mframes/s (checksum {sum})",
        s / ticks as f64 * 1e6,
        s / frames * 1e9,
        frames / s / 1e6
    );
    s / ticks as f64
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let ticks = if quick { 2_000 } else { 20_000 };
    println!("virtual bus, 100 nodes, 201 frames/tick (sync + 100 detector + 100 lamp)");
    let d = measure("direct hand-over", ticks, direct);
    let b = measure("virtual bus", ticks, |t| over_bus(BusConfig::DEFAULT, t));
    let faults = BusConfig::DEFAULT
        .with_seed(1)
        .with_loss(Probability::new(0.01).unwrap_or(Probability::NEVER))
        .with_latency(Latency::uniform(0, 50_000));
    if std::env::args().any(|a| a == "--no-faults") {
        return;
    }
    let f = measure("virtual bus, 1% loss, 0-50us jitter", ticks, |t| over_bus(faults, t));
    println!("bus cost per tick: {:.1} us over direct ({:.1} us with faults)", (b - d) * 1e6, (f - d) * 1e6);
}
