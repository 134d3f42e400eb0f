//! The controller node (`sotl-firmware-node`: what every board runs) fed arbitrary frame sequences
//! interleaved with clock steps, timeouts, local ticks and lamp read-back: it never panics, the
//! lamps it returns and the lamp frames it sends never show two conflicting groups permissive
//! (green or yellow) at once, a node in fail-safe drives flashing red, and every frame it sends
//! decodes.
//!
//! Input: 4 configuration bytes (method, detector source and local start, start-up sequence,
//! timing profile), then operations, each an op byte: `op & 3` = 0 a frame record follows
//! (`sotl_protocol_fuzz::next_record`; sealed records get a valid CRC), 1 the clock moves on
//! by `(op >> 2) * 7` ms and the node polls its timeouts, 2 a local tick, 3 a lamp read-back
//! of `op >> 2`. Loop pins (for the pin-sampling source) read `op >> 2`'s bits.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sotl_firmware::detector::{LoopApproachConfig, LoopSample};
use sotl_firmware::safety::supervisor::{MonitorSource, SupervisorMode};
use sotl_firmware::safety::{LampReading, MonitorConfig, StartupSequence};
use sotl_firmware::{Aspect, Lamps, Method, Params, PerGroup, Site, Ticks};
use sotl_firmware_node::control::CoreConfig;
use sotl_firmware_node::node::{DetectorSource, LocalStart, Node, NodeConfig};
use sotl_protocol::{Message, Node as NodeId};
use sotl_protocol_fuzz::{next_record, sealed};

fn permissive(a: Aspect) -> bool {
    matches!(a, Aspect::Green | Aspect::Yellow)
}

fn check(lamps: Option<Lamps>, node: &Node) {
    if let Some(l) = lamps {
        assert!(!(permissive(l.a) && permissive(l.b)), "conflicting lamps {l:?}");
        if matches!(node.core().supervisor().mode(), SupervisorMode::FailSafe(_)) {
            assert_eq!(l, PerGroup::splat(Aspect::FlashingRed), "fail-safe must flash red");
        }
    }
}

fn pins(bits: u8) -> PerGroup<LoopSample> {
    let s = |b: u8| LoopSample { entry: b & 1 != 0, near: b & 2 != 0, queue: b & 4 != 0, stop: b & 8 != 0 };
    PerGroup::new(s(bits), s(bits >> 4))
}

fn drain(node: &mut Node) {
    while let Some(f) = node.poll_transmit() {
        let m = Message::parse(&f).expect("a node sends only valid frames");
        if let Message::LampState(l) = m {
            let (a, b) = (l.aspect(sotl_protocol::Group::A), l.aspect(sotl_protocol::Group::B));
            let p = |x: sotl_protocol::Aspect| {
                matches!(x, sotl_protocol::Aspect::Green | sotl_protocol::Aspect::Yellow)
            };
            assert!(!(p(a) && p(b)), "conflicting lamp frame {l:?}");
        }
    }
}

fuzz_target!(|input: &[u8]| {
    let Some((cfg, mut rest)) = input.split_first_chunk::<4>() else { return };
    let method = Method::from_code(cfg[0] % 7).unwrap_or(Method::SotlPlatoon);
    let detectors = match cfg[1] % 3 {
        0 => DetectorSource::LoopPresence,
        1 => DetectorSource::DetectorCounts,
        _ => DetectorSource::Pins,
    };
    let local_start = if cfg[1] & 4 != 0 { LocalStart::AtBoot } else { LocalStart::AfterSyncLoss };
    let startup =
        StartupSequence { flash: Ticks(u32::from(cfg[2] & 3)), all_red: Ticks(u32::from((cfg[2] >> 2) & 3)) };
    let params = Params {
        period: Ticks(10 + u32::from(cfg[3] & 0x1F)),
        phi_min: Ticks(u32::from(cfg[3] >> 5) * 3),
        yellow: Ticks(1 + u32::from(cfg[2] >> 6)),
        all_red: Ticks(u32::from((cfg[2] >> 4) & 1)),
        cutoff_min_green: Ticks(u32::from(cfg[3] >> 5)),
        max_green: if cfg[1] & 8 != 0 { Some(Ticks(40)) } else { None },
        ..Params::PAPER
    };
    let source = if cfg[1] & 16 != 0 { MonitorSource::ReadBack } else { MonitorSource::Commanded };
    let config = NodeConfig {
        node: NodeId::new(1 + (cfg[0] >> 4)).unwrap_or(NodeId::MASTER),
        core: CoreConfig {
            method,
            params,
            site: Site { x: i16::from(cfg[0]), y: -i16::from(cfg[3]), r: 80 },
            monitor: MonitorConfig::PAPER,
            source,
            startup,
            loops: LoopApproachConfig::simulation(params.lambda),
            seed: u64::from(cfg[0]),
        },
        detectors,
        local_start,
        sync_timeout_ms: 300,
        detector_timeout_ms: 50,
        heartbeat_ticks: 1 + u32::from(cfg[1] >> 5),
    };
    let Ok(mut node) = Node::new(&config) else { return };
    let mut now = 0u32;
    while let Some((&op, tail)) = rest.split_first() {
        rest = tail;
        let arg = op >> 2;
        let lamps = match op & 3 {
            0 => {
                let Some((record, tail)) = next_record(rest) else { break };
                rest = tail;
                let frame = if record.seal { sealed(&record.frame) } else { record.frame };
                now = now.wrapping_add(1);
                node.receive(now, &frame, || pins(arg))
            }
            1 => {
                now = now.wrapping_add(u32::from(arg) * 7);
                node.poll(now)
            }
            2 => node.local_tick(|| pins(arg)),
            _ => {
                let reading = |bits: u8| LampReading {
                    red: bits & 1 != 0,
                    yellow: bits & 2 != 0,
                    green: bits & 4 != 0,
                };
                let _ = node
                    .core_mut()
                    .supervisor_mut()
                    .observe_readback(PerGroup::new(reading(arg), reading(arg >> 3)));
                None
            }
        };
        check(lamps, &node);
        drain(&mut node);
    }
});
